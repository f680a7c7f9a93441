// The options of `octrace render`, shared by its one-process path (cmd_render.cpp) and its
// distributed path (distributed/render_distributed.cpp: under mpirun, or with --frames-from).
#pragma once

#include <optional>
#include <string>

#include "cli_common.h"

namespace octrace::cli {

struct RenderArgs {
  SceneOptions scene;
  ViewOptions view;
  std::string output = "octrace.png";
  std::optional<int> frames;
  std::string stats_json;
  std::string hits;
  std::string frames_from;             // a camera path: render its frames as a sequence
  std::optional<unsigned> band_rows;   // rows per band of the distributed scheduler
  std::optional<unsigned> threads;     // TBB worker threads of this process (0: all)
  bool dedicated_coordinator = false;  // rank 0 hands out and gathers bands, renders none
};

namespace dist {
class Job;
}

// The distributed render: the image (or each frame of --frames-from) split into bands over the
// job's ranks, gathered on rank 0, which writes the outputs (docs/distributed.md).
int run_render_distributed(const RenderArgs& a, dist::Job& job);

}  // namespace octrace::cli
