// The MPI job (Open MPI from Debian): MPI_COMM_WORLD, point-to-point messages for the band
// scheduler and small collectives for agreeing on errors and gathering per-rank statistics.
// Only the thread that called MPI_Init calls MPI (MPI_THREAD_FUNNELED is enough).
#include <fmt/format.h>
#include <mpi.h>

#include <array>
#include <cstdio>
#include <cstring>

#include "job.h"
#include "octrace/error.h"
#include "octrace/timing.h"

namespace octrace::cli::dist {

namespace {

constexpr int kTagResult = 1;
constexpr int kTagAssign = 2;

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw Error(fmt::format("MPI: {} failed: {}", what, std::string(text, len)));
}

// Adds the wall time of its scope to a rank's communication time.
class CommTimer {
 public:
  explicit CommTimer(double& total) : total_(total), t0_(SteadyClock::now()) {}
  ~CommTimer() { total_ += ms_since(t0_); }

 private:
  double& total_;
  SteadyClock::time_point t0_;
};

class MpiJob final : public Job {
 public:
  MpiJob() {
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    // Errors come back as return codes, which check() turns into octrace errors.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    char name[MPI_MAX_PROCESSOR_NAME];
    int len = 0;
    MPI_Get_processor_name(name, &len);
    host_.assign(name, static_cast<std::size_t>(len));
  }
  ~MpiJob() override {
    for (MPI_Request& r : sends_)
      if (r != MPI_REQUEST_NULL) MPI_Wait(&r, MPI_STATUS_IGNORE);
    MPI_Finalize();
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::string host() const override { return host_; }

  bool all_ok(bool ok) override {
    CommTimer t(comm_ms_);
    int mine = ok ? 1 : 0, all = 0;
    check(MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
    return all == 1;
  }
  std::vector<std::uint64_t> all_gather(std::uint64_t v) override {
    CommTimer t(comm_ms_);
    std::vector<std::uint64_t> out(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&v, 1, MPI_UINT64_T, out.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
          "MPI_Allgather");
    return out;
  }
  std::vector<double> all_gather(double v) override {
    CommTimer t(comm_ms_);
    std::vector<double> out(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&v, 1, MPI_DOUBLE, out.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD),
          "MPI_Allgather");
    return out;
  }
  std::vector<std::string> all_gather(const std::string& s) override {
    CommTimer t(comm_ms_);
    std::array<char, 256> mine{};
    std::memcpy(mine.data(), s.data(), std::min<std::size_t>(s.size(), mine.size() - 1));
    std::vector<char> all(mine.size() * static_cast<std::size_t>(size_));
    check(MPI_Allgather(mine.data(), static_cast<int>(mine.size()), MPI_CHAR, all.data(),
                        static_cast<int>(mine.size()), MPI_CHAR, MPI_COMM_WORLD),
          "MPI_Allgather");
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r) out.emplace_back(all.data() + r * mine.size());
    return out;
  }
  void barrier() override {
    CommTimer t(comm_ms_);
    check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
  }

  void send_result(std::vector<std::uint8_t>& msg) override {
    CommTimer t(comm_ms_);
    // Two buffers take turns: the one sent before the last must be free before it is reused.
    MPI_Request& slot = sends_[next_slot_];
    if (slot != MPI_REQUEST_NULL) check(MPI_Wait(&slot, MPI_STATUS_IGNORE), "MPI_Wait(result)");
    buffers_[next_slot_].swap(msg);
    check(MPI_Isend(buffers_[next_slot_].data(), count_of(buffers_[next_slot_]), MPI_BYTE, 0,
                    kTagResult, MPI_COMM_WORLD, &slot),
          "MPI_Isend(result)");
    next_slot_ ^= 1u;
  }
  void wait_sent() override {
    CommTimer t(comm_ms_);
    for (MPI_Request& r : sends_)
      if (r != MPI_REQUEST_NULL) check(MPI_Wait(&r, MPI_STATUS_IGNORE), "MPI_Wait(result)");
  }
  std::int64_t recv_assignment() override {
    CommTimer t(comm_ms_);
    std::int64_t band = -1;
    check(MPI_Recv(&band, 1, MPI_INT64_T, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "MPI_Recv(assignment)");
    return band;
  }
  bool try_recv_assignment(std::int64_t& band) override {
    CommTimer t(comm_ms_);
    int flag = 0;
    check(MPI_Iprobe(0, kTagAssign, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE), "MPI_Iprobe");
    if (!flag) return false;
    check(MPI_Recv(&band, 1, MPI_INT64_T, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "MPI_Recv(assignment)");
    return true;
  }
  bool try_recv_result(int& from, std::vector<std::uint8_t>& msg) override {
    CommTimer t(comm_ms_);
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (!flag) return false;
    receive(st, from, msg);
    return true;
  }
  void recv_result(int& from, std::vector<std::uint8_t>& msg) override {
    CommTimer t(comm_ms_);
    MPI_Status st;
    check(MPI_Probe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &st), "MPI_Probe");
    receive(st, from, msg);
  }
  void send_assignment(int to, std::int64_t band) override {
    CommTimer t(comm_ms_);
    check(MPI_Send(&band, 1, MPI_INT64_T, to, kTagAssign, MPI_COMM_WORLD), "MPI_Send(assignment)");
  }
  [[noreturn]] void abort(int code) override {
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
  }

 private:
  static int count_of(const std::vector<std::uint8_t>& v) {
    const std::size_t bytes = v.size();
    if (bytes > static_cast<std::size_t>(INT32_MAX))
      throw Error(
          fmt::format("MPI: a band of {} bytes is larger than one message may be (2 GiB); "
                      "give fewer --band-rows",
                      bytes));
    return static_cast<int>(bytes);
  }
  void receive(MPI_Status& st, int& from, std::vector<std::uint8_t>& msg) {
    int bytes = 0;
    check(MPI_Get_count(&st, MPI_BYTE, &bytes), "MPI_Get_count");
    if (bytes < 8)
      throw Error(fmt::format("MPI: a result of {} bytes from rank {} has no header", bytes,
                              st.MPI_SOURCE));
    msg.resize(static_cast<std::size_t>(bytes));
    from = st.MPI_SOURCE;
    check(
        MPI_Recv(msg.data(), bytes, MPI_BYTE, from, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv(result)");
  }

  int rank_ = 0, size_ = 1;
  std::string host_;
  std::array<std::vector<std::uint8_t>, 2> buffers_;
  std::array<MPI_Request, 2> sends_{MPI_REQUEST_NULL, MPI_REQUEST_NULL};
  unsigned next_slot_ = 0;
};

}  // namespace

bool mpi_compiled() { return true; }

std::string mpi_version() {
  char text[MPI_MAX_LIBRARY_VERSION_STRING];
  int len = 0;
  if (MPI_Get_library_version(text, &len) != MPI_SUCCESS) return "MPI";
  const std::string v(text, static_cast<std::size_t>(len));
  const std::size_t end = v.find_first_of(",\n");
  return v.substr(0, end);
}

std::unique_ptr<Job> Job::start() {
  if (!launched_by_mpi()) return make_local_job();
  return std::make_unique<MpiJob>();
}

}  // namespace octrace::cli::dist
