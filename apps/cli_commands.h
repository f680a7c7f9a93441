// The octrace subcommands; each registers itself on the app and runs when selected.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace octrace::cli {

// Each returns the action to run when its subcommand was given; the action returns the exit code.
// The action owns the values the subcommand's options are bound to: keep it alive as long as the
// app is parsed (dropping it makes the parse write into freed memory).
std::function<int()> register_render(CLI::App& app);
std::function<int()> register_info(CLI::App& app);
std::function<int()> register_trace(CLI::App& app);
std::function<int()> register_check(CLI::App& app);
std::function<int()> register_view(CLI::App& app);

}  // namespace octrace::cli
