#include "peer_watch.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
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

// Every 50 ms, well inside the second mpirun leaves between SIGTERM and SIGKILL.
constexpr int kIntervalMs = 50;

bool alive(long long pid) {
  // EPERM: the process exists but is not ours to signal.
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

struct Death {
  int rank = 0;
  bool speak = false;  // this rank prints the line
};

struct Watched {
  std::string tool;
  int rank = 0;
  Places places;
  std::vector<pollfd> polled;  // the links
  std::vector<int> ranks;      // the rank at the other end of each link
  std::vector<LocalRank> local;
};

// Waits up to kIntervalMs on the links. A rank that ends normally sends kGoodbye before it closes
// its links, and its link is watched no more; a link that reaches end-of-file (or an error)
// without it belongs to a rank that died.
std::optional<Death> dead_link(Watched& w) {
  if (::poll(w.polled.data(), w.polled.size(), kIntervalMs) <= 0) return std::nullopt;
  for (std::size_t k = 0; k < w.polled.size(); ++k) {
    if (w.polled[k].fd < 0 || w.polled[k].revents == 0) continue;
    char byte = 0;
    if (::recv(w.polled[k].fd, &byte, 1, 0) == 1 && byte == kGoodbye) {
      w.polled[k].fd = -1;  // poll() skips negative descriptors
      continue;
    }
    // Rank 0 tells of any death; rank 0's own is told by rank 1.
    return Death{w.ranks[k], w.rank == 0 || (w.ranks[k] == 0 && w.rank == 1)};
  }
  return std::nullopt;
}

std::optional<Death> dead_local(const Watched& w) {
  for (const LocalRank& peer : w.local) {
    if (peer.rank == w.rank || alive(peer.pid)) continue;
    // The lowest rank of this host still alive speaks, so the host prints one line.
    const bool lowest = std::none_of(w.local.begin(), w.local.end(), [&](const LocalRank& other) {
      return other.rank < w.rank && other.rank != peer.rank && alive(other.pid);
    });
    return Death{peer.rank, lowest};
  }
  return std::nullopt;
}

void watch(const std::stop_token& stop, Watched w) {
  std::mutex mutex;
  std::condition_variable_any wake;
  std::unique_lock lock(mutex);
  std::optional<Death> death;
  while (!death && !stop.stop_requested()) {
    if (!w.polled.empty()) {
      if (std::all_of(w.polled.begin(), w.polled.end(), [](const pollfd& p) { return p.fd < 0; })) return;
      death = dead_link(w);
    } else {
      wake.wait_for(lock, stop, std::chrono::milliseconds(kIntervalMs), [] { return false; });
      if (!stop.stop_requested()) death = dead_local(w);
    }
  }
  if (stop.stop_requested()) return;
  if (death->speak)
    std::fprintf(
        stderr,
        "%s: rank %d (%s) died during the run; the job ends without output (a --checkpoint written so "
        "far stays usable)\n",
        w.tool.c_str(), death->rank, w.places.at(static_cast<std::size_t>(death->rank)).c_str());
  std::fflush(stderr);
  ::_exit(1);
}

}  // namespace

PeerWatch::PeerWatch(std::string tool, int rank, Places places, const std::vector<Link>& links,
                     std::vector<LocalRank> local) {
  Watched w{std::move(tool), rank, std::move(places), {}, {}, {}};
  for (const Link& link : links) {
    w.polled.push_back({link.fd(), POLLIN, 0});
    w.ranks.push_back(link.rank());
  }
  if (links.empty()) w.local = std::move(local);  // else the links see every death, on any node
  if (w.polled.empty() && w.local.size() < 2) return;
  thread_ = std::jthread([w = std::move(w)](std::stop_token stop) mutable { watch(stop, std::move(w)); });
}

}  // namespace icv::mpi
