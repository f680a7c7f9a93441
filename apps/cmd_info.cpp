#include <cstdio>

#include "cli_commands.h"
#include "distributed/job.h"
#include "octrace/octree_layout.h"
#include "octrace/registry.h"

namespace octrace::cli {

std::function<int()> register_info(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("info", "list backends, devices and layouts");
  return [sub]() {
    if (!sub->parsed()) return -1;
    std::printf("octrace %s\n\nbackends (the order --backend auto prefers):\n", OCTRACE_VERSION);
    for (const auto& s : backend_statuses())
      std::printf("  %-7s %-13s %s\n", s.name.c_str(),
                  s.usable ? "usable" : (s.compiled ? "no device" : "not compiled"),
                  s.detail.c_str());
    std::printf("\ndevices:\n");
    for (const auto& l : backend_info_lines()) std::printf("  %s\n", l.c_str());
    std::printf("\nlayouts:");
    for (Layout l : all_layouts()) std::printf(" %s", layout_name(l));
    std::printf("\ntraversals:");
    for (Traversal t : all_traversals()) std::printf(" %s", traversal_name(t));
    std::printf("\npairings (layout:traversal):");
    for (const auto& [l, t] : layout_traversal_pairs())
      std::printf(" %s:%s", layout_name(l), traversal_name(t));
    std::printf("\n\nMPI rendering (octrace render under mpirun, docs/distributed.md): %s\n",
                dist::mpi_compiled()
                    ? ("built, " + dist::mpi_version()).c_str()
                    : "not built (Open MPI's libopenmpi-dev was not found when this was built)");
    return 0;
  };
}

}  // namespace octrace::cli
