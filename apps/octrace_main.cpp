// octrace: the command line tool. Every error a user can cause ends here as a message and a
// non-zero exit; nothing is written when a command fails.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli_commands.h"
#include "octrace/error.h"

int main(int argc, char** argv) {
  CLI::App app{"octrace: octree ray tracing on TBB, OpenCL and CUDA from one kernel source"};
  app.require_subcommand(1);
  const auto actions = {octrace::cli::register_render(app), octrace::cli::register_info(app),
                        octrace::cli::register_trace(app), octrace::cli::register_check(app)};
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "octrace: error: %s\n", e.what());
    return 2;
  }
}
