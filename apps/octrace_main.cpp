// octrace: the command line tool. Every error a user can cause ends here as a message and a
// non-zero exit; nothing is written when a command fails.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "cli_commands.h"
#include "octrace/error.h"

int main(int argc, char** argv) {
  CLI::App app{"octrace: octree ray tracing on TBB, OpenCL and CUDA from one kernel source"};
  app.require_subcommand(1);
  const auto actions = {octrace::cli::register_render(app), octrace::cli::register_info(app),
                        octrace::cli::register_trace(app), octrace::cli::register_check(app),
                        octrace::cli::register_view(app)};
  // CLI11 reports a mistyped command only as an unexpected argument, without naming it as one.
  const CLI::App& const_app = app;
  const auto all = [](const CLI::App*) { return true; };
  const auto is_command = [&](const char* name) {
    for (const CLI::App* sub : const_app.get_subcommands(all))
      if (sub->get_name() == name) return true;
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !is_command(argv[1])) {
    std::string known;
    for (const CLI::App* sub : const_app.get_subcommands(all))
      known += (known.empty() ? "" : ", ") + sub->get_name();
    std::fprintf(stderr, "octrace: error: unknown command '%s' (the commands are %s; see --help)\n",
                 argv[1], known.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
    for (const auto& act : actions) {
      const int rc = act();
      if (rc >= 0) return rc;
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const octrace::BackendUnavailable& e) {
    std::fprintf(stderr, "octrace: backend unavailable: %s\n", e.what());
    return 3;
  } catch (const std::bad_alloc&) {
    // Every large allocation is checked against --max-memory-mb first; this is the last resort.
    std::fprintf(stderr,
                 "octrace: error: out of memory (an allocation failed); lower the sizes asked for "
                 "or --max-memory-mb\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "octrace: error: %s\n", e.what());
    return 2;
  }
}
