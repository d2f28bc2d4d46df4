#include "links.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace icv::mpi {

Link::~Link() {
  if (fd_ >= 0) ::close(fd_);
}

void say_goodbye(const std::vector<Link>& links) {
  for (const Link& link : links) ::send(link.fd(), &kGoodbye, 1, MSG_NOSIGNAL);
}

namespace {

// Binds `fd` to the wildcard address `any` on a port the kernel chooses and listens; the port, or
// 0 (and fd closed) on failure.
int bind_and_listen(int fd, sockaddr_storage any, socklen_t length) {
  auto* address = reinterpret_cast<sockaddr*>(&any);
  if (::bind(fd, address, length) == 0 && ::listen(fd, SOMAXCONN) == 0 &&
      ::getsockname(fd, address, &length) == 0)
    return ntohs(any.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&any)->sin6_port
                                           : reinterpret_cast<sockaddr_in*>(&any)->sin_port);
  ::close(fd);
  return 0;
}

// IPv6 with IPv4 peers mapped when the kernel has IPv6, else IPv4.
int listen_anywhere(int& port) {
  if (const int fd = ::socket(AF_INET6, SOCK_STREAM | SOCK_CLOEXEC, 0); fd >= 0) {
    const int off = 0;
    ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &off, sizeof off);
    sockaddr_storage any{};
    auto& v6 = reinterpret_cast<sockaddr_in6&>(any);
    v6.sin6_family = AF_INET6;
    v6.sin6_addr = in6addr_any;
    if ((port = bind_and_listen(fd, any, sizeof v6)) != 0) return fd;
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_storage any{};
  auto& v4 = reinterpret_cast<sockaddr_in&>(any);
  v4.sin_family = AF_INET;
  v4.sin_addr.s_addr = htonl(INADDR_ANY);
  return (port = bind_and_listen(fd, any, sizeof v4)) != 0 ? fd : -1;
}

// Connects to host:port within `timeout_ms` (a host that drops the packets must not hang the
// start) and sends this rank's number; -1 on failure.
int connect_to(const std::string& host, int port, int rank, int timeout_ms) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return -1;
  int fd = -1;
  for (addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) continue;
    bool ok = ::connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    if (!ok && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      int error = 0;
      socklen_t size = sizeof error;
      ok = ::poll(&p, 1, timeout_ms) == 1 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &size) == 0 &&
           error == 0;
    }
    if (!ok) {
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  if (fd < 0) return -1;
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  const int value = rank;
  if (::send(fd, &value, sizeof value, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof value)) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Reads the rank number a connecting rank sent; -1 on failure.
int read_rank(int fd) {
  int value = -1;
  std::size_t got = 0;
  while (got < sizeof value) {
    const ssize_t n = ::recv(fd, reinterpret_cast<char*>(&value) + got, sizeof value - got, 0);
    if (n <= 0) return -1;
    got += static_cast<std::size_t>(n);
  }
  return value;
}

}  // namespace

std::vector<Link> open_links(MPI_Comm comm, int rank, int size, const std::string& rank0_host,
                             bool beside_rank0) {
  std::vector<Link> links;
  if (size < 2) return links;
  int port = 0;  // 0: rank 0 could not listen
  const int listener = rank == 0 ? listen_anywhere(port) : -1;
  MPI_Bcast(&port, 1, MPI_INT, 0, comm);
  int connected = port != 0;
  if (connected && rank != 0) {
    const int fd = connect_to(beside_rank0 ? "127.0.0.1" : rank0_host, port, rank, 5000);
    connected = fd >= 0;
    if (fd >= 0) links.emplace_back(0, fd);
  }
  // Every rank learns whether all connected: a link from some ranks only would watch half a job.
  int all = 0;
  MPI_Allreduce(&connected, &all, 1, MPI_INT, MPI_MIN, comm);
  if (rank == 0 && all == 1) {
    // The connections wait in the listen queue; each says which rank it is.
    for (int k = 1; k < size; ++k) {
      const int fd = ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) break;
      const int from = read_rank(fd);
      links.emplace_back(from, fd);
    }
  }
  if (listener >= 0) ::close(listener);
  int complete = rank != 0 || static_cast<int>(links.size()) == size - 1;
  MPI_Allreduce(MPI_IN_PLACE, &complete, 1, MPI_INT, MPI_MIN, comm);
  if (all != 1 || complete != 1) links.clear();
  return links;
}

}  // namespace icv::mpi
