// The octrace subcommands; each registers itself on the app and runs when selected.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace octrace::cli {

// Each returns the action to run when its subcommand was given; the action returns the exit code.
std::function<int()> register_render(CLI::App& app);
std::function<int()> register_info(CLI::App& app);
std::function<int()> register_trace(CLI::App& app);
std::function<int()> register_check(CLI::App& app);

}  // namespace octrace::cli
