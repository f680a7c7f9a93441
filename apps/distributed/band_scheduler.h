// Dynamic balancing of a render over the ranks of a job (docs/distributed.md). The work is a list
// of bands (a run of image rows of one frame); rank 0 hands them out in order, one at a time, to
// whichever rank asks next, renders bands itself between requests, and receives every band's
// pixels. Each worker holds two bands in reserve, so it does not wait idle for rank 0's answer.
// Bands cost unequal time (a band of sky against a band of glass), so a static split would wait
// for its slowest part.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "job.h"

namespace octrace::cli::dist {

struct Band {
  std::uint32_t frame = 0;      // index into the frames of the run
  std::uint32_t first_row = 0;  // image rows first_row .. first_row + row_count - 1
  std::uint32_t row_count = 0;
};

// The bands of `frames` frames of `height` rows, rows_per_band rows each (the last band of a frame
// may be shorter), frame by frame, top to bottom.
std::vector<Band> plan_bands(std::uint32_t frames, std::uint32_t height,
                             std::uint32_t rows_per_band);
// The default band height: about 16 bands per rank for one frame, at least 8 rows (the TBB tile
// and CUDA block height), so balancing has room and each band still fills the cores or GPU.
std::uint32_t default_band_rows(std::uint32_t height, int ranks);

// What one rank did in run_bands.
struct RankWork {
  std::uint64_t bands = 0;
  std::uint64_t pixels = 0;
  double render_ms = 0.0;  // wall time of its render calls
};

// Renders every band once, over all ranks of `job`; collective (every rank calls it with the same
// bands). `render(band, out)` renders a band on this rank and appends its result, packed as the
// caller likes, to out (whose first 8 bytes the scheduler owns); `deliver(band, data, size)` runs
// on rank 0 only, once per band, with that result, in the order they arrive. `pixels` of the
// returned share counts each band's width x row_count as given by pixels_of(band).
using RenderBand = std::function<void(const Band&, std::vector<std::uint8_t>&)>;
using DeliverBand = std::function<void(const Band&, const std::uint8_t*, std::size_t)>;
// With rank0_renders false (and more than one rank) rank 0 only hands out and gathers.
RankWork run_bands(Job& job, const std::vector<Band>& bands, std::uint32_t width,
                   const RenderBand& render, const DeliverBand& deliver, bool rank0_renders = true);

}  // namespace octrace::cli::dist
