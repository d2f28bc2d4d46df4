#include "peer_watch.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>

namespace icv::mpi {

namespace {

// poll() waits at most this long, so that a stop request is seen soon; a death wakes it at once.
constexpr int kIntervalMs = 50;

struct Watched {
  std::string tool;
  int rank = 0;
  Places places;
  std::vector<pollfd> polled;  // the links
  std::vector<int> ranks;      // the rank at the other end of each link
};

// The rank that died, if one did within kIntervalMs. A rank that ends normally sends kGoodbye
// before it closes its links, and its link is watched no more; a link that reaches end-of-file (or
// an error) without it belongs to a rank that died.
std::optional<int> dead_rank(Watched& w) {
  if (::poll(w.polled.data(), w.polled.size(), kIntervalMs) <= 0) return std::nullopt;
  for (std::size_t k = 0; k < w.polled.size(); ++k) {
    if (w.polled[k].fd < 0 || w.polled[k].revents == 0) continue;
    char byte = 0;
    if (::recv(w.polled[k].fd, &byte, 1, 0) == 1 && byte == kGoodbye) {
      w.polled[k].fd = -1;  // poll() skips negative descriptors
      continue;
    }
    return w.ranks[k];
  }
  return std::nullopt;
}

void watch(const std::stop_token& stop, Watched w) {
  std::optional<int> dead;
  while (!dead) {
    if (stop.stop_requested() ||
        std::all_of(w.polled.begin(), w.polled.end(), [](const pollfd& p) { return p.fd < 0; }))
      return;
    dead = dead_rank(w);
  }
  if (stop.stop_requested()) return;
  // Rank 0 tells of any death; rank 0's own is told by rank 1.
  if (w.rank == 0 || (*dead == 0 && w.rank == 1))
    std::fprintf(
        stderr,
        "%s: rank %d (%s) died during the run; the job ends without output (a --checkpoint written so "
        "far stays usable)\n",
        w.tool.c_str(), *dead, w.places.at(static_cast<std::size_t>(*dead)).c_str());
  std::fflush(stderr);
  ::_exit(1);
}

}  // namespace

PeerWatch::PeerWatch(std::string tool, int rank, Places places, const std::vector<Link>& links) {
  if (links.empty()) return;
  Watched w{std::move(tool), rank, std::move(places), {}, {}};
  for (const Link& link : links) {
    w.polled.push_back({link.fd(), POLLIN, 0});
    w.ranks.push_back(link.rank());
  }
  thread_ = std::jthread([w = std::move(w)](std::stop_token stop) mutable { watch(stop, std::move(w)); });
}

}  // namespace icv::mpi
