// The one-rank job: a run without an MPI launcher, or any run of a build without MPI. It has
// nobody to talk to, so the scheduler never sends; a call that would is a logic error.
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "job.h"
#include "octrace/error.h"

namespace octrace::cli::dist {

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_SIZE") != nullptr;
}

namespace {

[[noreturn]] void no_peers() { throw std::logic_error("a one-rank job has no rank to message"); }

class LocalJob final : public Job {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::string host() const override { return "localhost"; }
  bool all_ok(bool ok) override { return ok; }
  std::vector<std::uint64_t> all_gather(std::uint64_t v) override { return {v}; }
  std::vector<double> all_gather(double v) override { return {v}; }
  std::vector<std::string> all_gather(const std::string& s) override { return {s}; }
  void barrier() override {}
  void send_result(std::vector<std::uint8_t>&) override { no_peers(); }
  void wait_sent() override {}
  std::int64_t recv_assignment() override { no_peers(); }
  bool try_recv_assignment(std::int64_t&) override { no_peers(); }
  bool try_recv_result(int&, std::vector<std::uint8_t>&) override { no_peers(); }
  void recv_result(int&, std::vector<std::uint8_t>&) override { no_peers(); }
  void send_assignment(int, std::int64_t) override { no_peers(); }
  [[noreturn]] void abort(int code) override { std::exit(code); }
};

}  // namespace

std::unique_ptr<Job> make_local_job() { return std::make_unique<LocalJob>(); }

#ifndef OCTRACE_HAVE_MPI
bool mpi_compiled() { return false; }
std::string mpi_version() { return {}; }

std::unique_ptr<Job> Job::start() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (!size) size = std::getenv("PMI_SIZE");
  if (size && std::atoi(size) > 1)
    throw Error(
        "this octrace was built without MPI (libopenmpi-dev was not found when it was "
        "configured), so under mpirun each of the " +
        std::string(size) +
        " ranks would render the whole image; rebuild with Open MPI or run one process");
  return make_local_job();
}
#endif

}  // namespace octrace::cli::dist
