// libFuzzer harness: the command-line parser. The input is split at NUL bytes into arguments and
// parsed by the same app the octrace tool builds (apps/cli_commands.h); the commands are not run,
// since running one renders. Parse errors are expected; crashes and other exceptions are not.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"octrace"};
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(static_cast<char>(data[i]));
    }
  }
  if (!cur.empty()) args.push_back(cur);
  if (args.size() > 64) return 0;
  CLI::App app{"octrace"};
  app.require_subcommand(1);
  // The actions own the values the options are bound to, so they live as long as the app: the
  // first version of this harness dropped them and parsed into freed memory (regressions/cli/).
  const auto actions = {octrace::cli::register_render(app), octrace::cli::register_info(app),
                        octrace::cli::register_trace(app), octrace::cli::register_check(app),
                        octrace::cli::register_view(app)};
  (void)actions;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
  }
  return 0;
}
