// Telling a dead rank from Ctrl-C (issue 16). When a rank dies, mpirun sends the others SIGTERM,
// the same signal it passes Ctrl-C on as, and SIGKILL a second later, so without more the job
// ends with mpirun's status and no word from the tool. A rank cannot tell the two apart from the
// signal, but it can watch the other ranks: through the liveness links (links.hpp), whose other
// end reads end-of-file the moment a rank dies, on any node; or, where the links could not be
// opened, through the pids of the ranks on its own host. A rank that ends normally says goodbye on
// its links first; without links, MPI_Finalize's fence keeps it from exiting before the others
// finalise. So a rank gone without a word has died.
#pragma once

#include <string>
#include <thread>
#include <vector>

#include "links.hpp"

namespace icv::mpi {

struct LocalRank {
  int rank = 0;
  long long pid = 0;
};

// Where each rank runs, by rank, for the message: "pid 4711 on node01".
using Places = std::vector<std::string>;

// Watches until destroyed: rank 0 its links to every rank, the others their link to rank 0; without
// links, the ranks of `local` (this host's, this one included). When a rank has gone, one rank
// prints "<tool>: rank R (pid P on HOST) died ..." on stderr (rank 0, or rank 1 when rank 0 died; without
// links, the lowest live rank of the host), and the rank ends at once with status 1, before its
// collectives wait on the dead rank: no output file is written.
class PeerWatch {
 public:
  PeerWatch(std::string tool, int rank, Places places, const std::vector<Link>& links,
            std::vector<LocalRank> local);
  PeerWatch(const PeerWatch&) = delete;
  PeerWatch& operator=(const PeerWatch&) = delete;

 private:
  std::jthread thread_;
};

}  // namespace icv::mpi
