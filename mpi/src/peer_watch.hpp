// Telling a dead rank from Ctrl-C (issue 16). When a rank dies, mpirun sends the others SIGTERM,
// the same signal it passes Ctrl-C on as, and SIGKILL a second later, so without more the job
// ends with mpirun's status and no word from the tool. A rank cannot tell the two apart from the
// signal, but it can look at the ranks on its own host: after Ctrl-C they are all alive, after a
// death one is gone (mpirun reaps a rank before it ends the job, and MPI_Finalize's fence keeps a
// rank that finished from exiting before the others finalise, so a rank gone early has died).
#pragma once

#include <string>
#include <thread>
#include <vector>

namespace icv::mpi {

struct LocalRank {
  int rank = 0;
  long long pid = 0;
};

// Watches `local` (the ranks on this host, this one included) until destroyed. If one of them
// goes, the lowest live rank of this host prints
// "<tool>: rank R (pid P) died ..." on stderr and every live rank of the host ends at once with
// status 1, before the others' collectives wait on the dead rank: no output file is written.
class PeerWatch {
 public:
  PeerWatch(std::string tool, int rank, std::vector<LocalRank> local);
  ~PeerWatch();  // stops watching (before MPI_Finalize)
  PeerWatch(const PeerWatch&) = delete;
  PeerWatch& operator=(const PeerWatch&) = delete;

 private:
  std::jthread thread_;
};

}  // namespace icv::mpi
