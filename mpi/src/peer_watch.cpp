#include "peer_watch.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

namespace icv::mpi {

namespace {

bool alive(long long pid) {
  // EPERM: the process exists but is not ours to signal.
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

std::optional<LocalRank> first_dead(const std::vector<LocalRank>& local, int rank) {
  for (const LocalRank& peer : local)
    if (peer.rank != rank && !alive(peer.pid)) return peer;
  return std::nullopt;
}

// The lowest rank of this host still alive: the one that speaks, so the host prints one line.
bool speaks(const std::vector<LocalRank>& local, int rank) {
  for (const LocalRank& peer : local)
    if (peer.rank < rank && alive(peer.pid)) return false;
  return true;
}

}  // namespace

PeerWatch::PeerWatch(std::string tool, int rank, std::vector<LocalRank> local) {
  if (local.size() < 2) return;  // no other rank here to look at
  std::sort(local.begin(), local.end(),
            [](const LocalRank& a, const LocalRank& b) { return a.rank < b.rank; });
  thread_ = std::jthread([tool = std::move(tool), rank, local = std::move(local)](std::stop_token stop) {
    std::mutex mutex;
    std::condition_variable_any wake;
    std::unique_lock lock(mutex);
    std::optional<LocalRank> dead;
    // A poll: nothing notifies a process of another's death. Every 50 ms, well inside the second
    // mpirun leaves between SIGTERM and SIGKILL.
    while (!dead) {
      wake.wait_for(lock, stop, std::chrono::milliseconds(50), [] { return false; });
      if (stop.stop_requested()) return;
      dead = first_dead(local, rank);
    }
    if (speaks(local, rank))
      std::fprintf(stderr,
                   "%s: rank %d (pid %lld) died during the run; the job ends without output (a --checkpoint "
                   "written so far stays usable)\n",
                   tool.c_str(), dead->rank, dead->pid);
    std::fflush(stderr);
    ::_exit(1);
  });
}

PeerWatch::~PeerWatch() = default;  // the jthread asks its thread to stop and joins it

}  // namespace icv::mpi
