// MPI for the life of a tool's main: the ranks of MPI_COMM_WORLD as a cgpip::ProcessGroup.
#pragma once

#include <cgpip/process_group.hpp>
#include <memory>
#include <string>

namespace icv::mpi {

// Whether this build has MPI.
bool available();

// What this rank's collectives cost so far (docs/benchmarks.md, issue 16).
struct Traffic {
  long long collectives = 0;
  long long bytes_sent = 0;
  double seconds = 0.0;  // in the collectives, waiting for the slowest rank included
};

class Session : public cgpip::ProcessGroup {
 public:
  virtual Traffic traffic() const = 0;
  // Ends the job on every rank with `code` (MPI_Abort): for a failure the ranks did not agree on,
  // so that no rank waits for ever in a collective.
  [[noreturn]] virtual void abort(int code) = 0;
};

// Initialises MPI (funneled: only the main thread calls it; the islands' threads do not) on its
// own communicator with errors returned, not fatal. Throws cgpip::InputError naming --mpi when the
// build has no MPI, std::runtime_error when MPI fails to start. MPI is finalised when the session
// is destroyed.
std::unique_ptr<Session> open_session(int& argc, char**& argv);

// A collective: the first non-empty text by rank on every rank (empty when every rank gave none).
std::string first_error(cgpip::ProcessGroup& group, const std::string& mine);

}  // namespace icv::mpi
