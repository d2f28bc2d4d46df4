// Telling a dead rank from Ctrl-C (issue 16). When a rank dies, mpirun sends the others SIGTERM,
// the same signal it passes Ctrl-C on as, and SIGKILL a second later, so without more the job
// ends with mpirun's status and no word from the tool. A rank cannot tell the two apart from the
// signal, but it can watch the liveness links (links.hpp): a rank that ends normally says goodbye
// on them first, so a link that closes without a word belongs to a rank that died.
#pragma once

#include <string>
#include <thread>
#include <vector>

#include "links.hpp"

namespace icv::mpi {

// Where each rank runs, by rank, for the message: "pid 4711 on node01".
using Places = std::vector<std::string>;

// Watches `links` until destroyed: rank 0 its links to every rank, the others their link to
// rank 0. When a rank has died, rank 0 (rank 1 when rank 0 died) prints "<tool>: rank R (pid P on
// HOST) died ..." on stderr, and the rank ends at once with status 1, before its collectives wait
// on the dead rank: no output file is written. Without links it does nothing.
class PeerWatch {
 public:
  PeerWatch(std::string tool, int rank, Places places, const std::vector<Link>& links);
  PeerWatch(const PeerWatch&) = delete;
  PeerWatch& operator=(const PeerWatch&) = delete;

 private:
  std::jthread thread_;
};

}  // namespace icv::mpi
