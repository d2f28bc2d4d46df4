// Liveness links (issue 16): a TCP connection from every rank to rank 0, opened at the start and
// written to once more, at a normal end (kGoodbye). The kernel closes a process's sockets when it
// dies, however it dies, so the other end reads end-of-file without the goodbye at once: that is
// how a rank learns of a death on another node.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

namespace icv::mpi {

// A socket to another rank; closed when destroyed.
class Link {
 public:
  Link(int rank, int fd) : rank_(rank), fd_(fd) {}
  ~Link();
  Link(Link&& other) noexcept : rank_(other.rank_), fd_(other.fd_) { other.fd_ = -1; }
  Link& operator=(Link&&) = delete;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  int rank() const { return rank_; }
  int fd() const { return fd_; }

 private:
  int rank_;
  int fd_;
};

// What a rank that ends normally sends on its links before it closes them.
inline constexpr char kGoodbye = 'b';

// Sends kGoodbye on every link (at the end of a normal run, after this rank stopped watching).
void say_goodbye(const std::vector<Link>& links);

// Collective over `comm`: rank 0 gets a link to every other rank, each other rank one to rank 0,
// which it reaches at `rank0_host`, or over loopback when `beside_rank0` (the same host). Empty on
// every rank when any rank could not connect (a firewall, no route to rank 0's host name): then a
// death is told by mpirun alone.
std::vector<Link> open_links(MPI_Comm comm, int rank, int size, const std::string& rank0_host,
                             bool beside_rank0);

}  // namespace icv::mpi
