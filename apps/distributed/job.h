// The ranks of a distributed render (docs/distributed.md) as the render command sees them: this
// process's rank and the job's size, and the few messages the band scheduler (band_scheduler.h)
// and the statistics need. Under `mpirun` it is an MPI job (job_mpi.cpp, Open MPI, an optional
// build part); otherwise, or in a build without MPI, it is one rank and sends nothing
// (job_local.cpp), so a plain run behaves exactly as it did before MPI.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octrace::cli::dist {

// True when this process was started by an MPI launcher (mpirun, mpiexec, srun): Open MPI's
// OMPI_COMM_WORLD_SIZE, PMIx's PMIX_RANK or PMI's PMI_SIZE is set.
bool launched_by_mpi();
// Whether this build has MPI (OCTRACE_WITH_MPI found Open MPI at configure time), and the first
// line of its library's version ("Open MPI v4.1.4, ..."), empty without MPI.
bool mpi_compiled();
std::string mpi_version();

class Job {
 public:
  // The job of this process: MPI when launched_by_mpi() (MPI_Init here, MPI_Finalize in the
  // destructor), else one rank. Error in a build without MPI that mpirun started with more than
  // one rank, since every rank would render the whole image.
  static std::unique_ptr<Job> start();
  virtual ~Job() = default;

  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual std::string host() const = 0;  // this rank's processor name

  // Collective: true on every rank when `ok` is true on every rank.
  virtual bool all_ok(bool ok) = 0;
  // Collective: every rank's value, in rank order, on every rank.
  virtual std::vector<std::uint64_t> all_gather(std::uint64_t v) = 0;
  virtual std::vector<double> all_gather(double v) = 0;
  virtual std::vector<std::string> all_gather(const std::string& s) = 0;  // up to 255 bytes each
  virtual void barrier() = 0;

  // The scheduler's messages. A result is a band's packed pixels behind an 8-byte header
  // (band_scheduler.cpp); an assignment is a band index, -1 for none.
  // Worker: send a result without waiting for rank 0 to take it; the buffer is kept until
  // wait_sent() or the next send_result() of the other buffer finishes with it.
  virtual void send_result(std::vector<std::uint8_t>& msg) = 0;
  virtual void wait_sent() = 0;
  virtual std::int64_t recv_assignment() = 0;
  virtual bool try_recv_assignment(std::int64_t& band) = 0;
  // Rank 0: a result from any rank, when one has arrived (try_) or when the next arrives.
  virtual bool try_recv_result(int& from, std::vector<std::uint8_t>& msg) = 0;
  virtual void recv_result(int& from, std::vector<std::uint8_t>& msg) = 0;
  virtual void send_assignment(int to, std::int64_t band) = 0;

  // Milliseconds this rank has spent in the calls above (sending, receiving, waiting).
  double comm_ms() const { return comm_ms_; }
  // Ends every rank of the job at once, for an error after the ranks have started working
  // together (a rank that stopped alone would leave the others waiting for it).
  [[noreturn]] virtual void abort(int code) = 0;

 protected:
  double comm_ms_ = 0.0;
};

// The one-rank job, whatever the environment says (job_local.cpp).
std::unique_ptr<Job> make_local_job();

}  // namespace octrace::cli::dist
