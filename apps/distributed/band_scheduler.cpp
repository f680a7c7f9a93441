// The band scheduler of band_scheduler.h. A worker's result message is its band's packed result
// behind an 8-byte header that carries the band's index; an assignment is a band index or -1 (no
// more). Each worker starts with three bands known to every rank (first_band_of) and rank 0
// answers each result with one more, so a worker always holds two more bands while it renders one:
// rank 0 answers only between its own bands, so an answer can take one band's time.
#include "band_scheduler.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <deque>

#include "octrace/error.h"
#include "octrace/timing.h"

namespace octrace::cli::dist {

namespace {

constexpr std::size_t kHeader = sizeof(std::int64_t);

std::int64_t header_of(const std::vector<std::uint8_t>& msg) {
  std::int64_t band = 0;
  std::memcpy(&band, msg.data(), sizeof band);
  return band;
}

// Renders band i into out (the header, then the caller's result) and accounts for it.
void render_one(const std::vector<Band>& bands, std::size_t i, std::uint32_t width, RankWork& w,
                const RenderBand& render, std::vector<std::uint8_t>& out) {
  const auto t0 = SteadyClock::now();
  out.assign(kHeader, 0);
  const auto band = static_cast<std::int64_t>(i);
  std::memcpy(out.data(), &band, sizeof band);
  render(bands[i], out);
  w.render_ms += ms_since(t0);
  ++w.bands;
  w.pixels += static_cast<std::uint64_t>(width) * bands[i].row_count;
}

// Bands kReserve (r-1) .. kReserve r - 1 start on worker r without being asked for, so no worker
// waits for rank 0 (busy with its own first band) before it starts.
constexpr std::size_t kReserve = 3;

std::size_t first_band_of(int rank) { return kReserve * static_cast<std::size_t>(rank - 1); }

RankWork run_worker(Job& job, const std::vector<Band>& bands, std::uint32_t width,
                    const RenderBand& render) {
  RankWork w;
  std::vector<std::uint8_t> msg;
  std::deque<std::int64_t> queue;
  for (std::size_t i = first_band_of(job.rank()); i < bands.size() && queue.size() < kReserve; ++i)
    queue.push_back(static_cast<std::int64_t>(i));
  std::size_t outstanding = 0;  // answers rank 0 owes this rank, one per result sent
  auto take = [&](std::int64_t b) {
    --outstanding;
    if (b < 0) return;
    if (static_cast<std::uint64_t>(b) >= bands.size())
      throw Error(fmt::format("MPI: rank 0 assigned band {} of {}", b, bands.size()));
    queue.push_back(b);
  };
  while (!queue.empty() || outstanding > 0) {
    if (queue.empty()) {
      take(job.recv_assignment());
      continue;
    }
    const std::int64_t b = queue.front();
    queue.pop_front();
    render_one(bands, static_cast<std::size_t>(b), width, w, render, msg);
    job.send_result(msg);
    ++outstanding;
    std::int64_t next = -1;
    while (outstanding > 0 && job.try_recv_assignment(next)) take(next);
  }
  job.wait_sent();
  return w;
}

RankWork run_coordinator(Job& job, const std::vector<Band>& bands, std::uint32_t width,
                         const RenderBand& render, const DeliverBand& deliver, bool renders) {
  RankWork w;
  // Bands each worker holds (assigned, result not yet received): first its starting bands.
  std::vector<std::size_t> held(static_cast<std::size_t>(job.size()), 0);
  std::size_t next = 0;
  for (int r = 1; r < job.size(); ++r) {
    const std::size_t first = first_band_of(r);
    const std::size_t n = first < bands.size() ? std::min(kReserve, bands.size() - first) : 0;
    held[static_cast<std::size_t>(r)] = n;
    next = std::max(next, first + n);
  }
  next = std::min(next, bands.size());
  std::vector<std::uint8_t> msg, own;
  auto handle = [&](int from) {
    const std::int64_t b = header_of(msg);
    const std::size_t r = static_cast<std::size_t>(from);
    if (b < 0 || static_cast<std::uint64_t>(b) >= bands.size() || held[r] == 0)
      throw Error(fmt::format("MPI: rank {} returned band {} it did not hold", from, b));
    deliver(bands[static_cast<std::size_t>(b)], msg.data() + kHeader, msg.size() - kHeader);
    --held[r];
    const std::int64_t give = next < bands.size() ? static_cast<std::int64_t>(next++) : -1;
    if (give >= 0) ++held[r];
    job.send_assignment(from, give);
  };
  auto busy = [&] {
    return next < bands.size() ||
           std::any_of(held.begin(), held.end(), [](std::size_t h) { return h > 0; });
  };
  while (busy()) {
    int from = 0;
    while (job.try_recv_result(from, msg)) handle(from);
    if (renders && next < bands.size()) {
      const std::size_t b = next++;
      render_one(bands, b, width, w, render, own);
      deliver(bands[b], own.data() + kHeader, own.size() - kHeader);
    } else if (busy()) {
      job.recv_result(from, msg);
      handle(from);
    }
  }
  return w;
}

}  // namespace

std::vector<Band> plan_bands(std::uint32_t frames, std::uint32_t height,
                             std::uint32_t rows_per_band) {
  if (rows_per_band == 0) throw OptionError("--band-rows", "must be at least 1");
  std::vector<Band> out;
  for (std::uint32_t f = 0; f < frames; ++f)
    for (std::uint32_t y = 0; y < height; y += rows_per_band)
      out.push_back(Band{f, y, std::min(rows_per_band, height - y)});
  return out;
}

std::uint32_t default_band_rows(std::uint32_t height, int ranks) {
  const std::uint64_t bands = 16u * static_cast<std::uint64_t>(std::max(ranks, 1));
  const std::uint64_t rows = (height + bands - 1) / bands;
  return static_cast<std::uint32_t>(std::clamp<std::uint64_t>(rows, 8, std::max(height, 1u)));
}

RankWork run_bands(Job& job, const std::vector<Band>& bands, std::uint32_t width,
                   const RenderBand& render, const DeliverBand& deliver, bool rank0_renders) {
  if (job.size() == 1) {
    RankWork w;
    std::vector<std::uint8_t> out;
    for (std::size_t i = 0; i < bands.size(); ++i) {
      render_one(bands, i, width, w, render, out);
      deliver(bands[i], out.data() + kHeader, out.size() - kHeader);
    }
    return w;
  }
  return job.rank() == 0 ? run_coordinator(job, bands, width, render, deliver, rank0_renders)
                         : run_worker(job, bands, width, render);
}

}  // namespace octrace::cli::dist
