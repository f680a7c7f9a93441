// The band scheduler of band_scheduler.h. A worker's result message is its band's pixels behind
// one header pixel that carries the band's index; an assignment is a band index or -1 (no more).
// Each worker starts with two bands known to every rank (first_band_of) and rank 0 answers each
// result with one more, so a worker always holds its next band while it renders the current one.
#include "band_scheduler.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>

#include "octrace/error.h"

namespace octrace::cli::dist {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void set_header(OctPixel& p, std::int64_t band) {
  p = OctPixel{};
  std::memcpy(&p.color, &band, sizeof band);
}

std::int64_t header_of(const OctPixel& p) {
  std::int64_t band = 0;
  std::memcpy(&band, &p.color, sizeof band);
  return band;
}

// Renders band i and accounts for it.
void render_one(const std::vector<Band>& bands, std::size_t i, RankWork& w,
                const std::function<void(const Band&, std::vector<OctPixel>&)>& render,
                std::vector<OctPixel>& pixels) {
  const auto t0 = std::chrono::steady_clock::now();
  render(bands[i], pixels);
  w.render_ms += ms_since(t0);
  ++w.bands;
  w.pixels += pixels.size();
}

// Bands 2(r-1) and 2(r-1)+1 start on worker r without being asked for, so no worker waits for
// rank 0 (busy with its own first band) before it starts.
constexpr std::size_t kReserve = 2;

std::size_t first_band_of(int rank) { return kReserve * static_cast<std::size_t>(rank - 1); }

RankWork run_worker(Job& job, const std::vector<Band>& bands,
                    const std::function<void(const Band&, std::vector<OctPixel>&)>& render) {
  RankWork w;
  std::vector<OctPixel> msg, pixels;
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
    render_one(bands, static_cast<std::size_t>(b), w, render, pixels);
    msg.resize(pixels.size() + 1);
    set_header(msg[0], b);
    std::copy(pixels.begin(), pixels.end(), msg.begin() + 1);
    job.send_result(msg);
    ++outstanding;
    std::int64_t next = -1;
    while (outstanding > 0 && job.try_recv_assignment(next)) take(next);
  }
  job.wait_sent();
  return w;
}

RankWork run_coordinator(
    Job& job, const std::vector<Band>& bands,
    const std::function<void(const Band&, std::vector<OctPixel>&)>& render,
    const std::function<void(const Band&, const OctPixel*, std::size_t)>& deliver) {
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
  std::vector<OctPixel> msg, pixels;
  auto handle = [&](int from) {
    const std::int64_t b = header_of(msg[0]);
    const std::size_t r = static_cast<std::size_t>(from);
    if (b < 0 || static_cast<std::uint64_t>(b) >= bands.size() || held[r] == 0)
      throw Error(fmt::format("MPI: rank {} returned band {} it did not hold", from, b));
    deliver(bands[static_cast<std::size_t>(b)], msg.data() + 1, msg.size() - 1);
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
    if (next < bands.size()) {
      const std::size_t b = next++;
      render_one(bands, b, w, render, pixels);
      deliver(bands[b], pixels.data(), pixels.size());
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

RankWork run_bands(Job& job, const std::vector<Band>& bands,
                   const std::function<void(const Band&, std::vector<OctPixel>&)>& render,
                   const std::function<void(const Band&, const OctPixel*, std::size_t)>& deliver) {
  if (job.size() == 1) {
    RankWork w;
    std::vector<OctPixel> pixels;
    for (std::size_t i = 0; i < bands.size(); ++i) {
      render_one(bands, i, w, render, pixels);
      deliver(bands[i], pixels.data(), pixels.size());
    }
    return w;
  }
  return job.rank() == 0 ? run_coordinator(job, bands, render, deliver)
                         : run_worker(job, bands, render);
}

}  // namespace octrace::cli::dist
