// The far side of the client's sockets in the network tests: the recorded session read from the
// pcap, blocking POSIX sockets with timeouts (independent of the client's own socket layer), a
// name server speaking the recorded text protocol, and threads that play a recorded peer.
// Every wait is bounded (a few seconds), so a test that goes wrong fails instead of hanging.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "yarp_test_util.hpp"

namespace yarp_test {

// ---- the capture ----

inline std::uint32_t be16(const std::uint8_t* p) { return std::uint32_t{p[0]} << 8 | p[1]; }
inline std::uint32_t be32(const std::uint8_t* p) { return be16(p) << 16 | be16(p + 2); }
inline std::uint32_t le32u(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

// The TCP streams of loopback-session.pcap (Ethernet, IPv4), one a direction of a connection, in
// the order their SYNs were captured; the same Stream records as parse_session() gives.
inline std::vector<Stream> read_pcap(const std::filesystem::path& path) {
  const Bytes d = read_bytes(path);
  std::vector<Stream> streams;
  std::map<std::string, std::size_t> current;
  std::map<std::string, int> pair_connection, pair_syns;
  int connections = 0;
  if (d.size() < 24 || le32u(d.data()) != 0xa1b2c3d4u) {
    ADD_FAILURE() << path << ": not a little-endian pcap";
    return streams;
  }
  for (std::size_t off = 24; off + 16 <= d.size();) {
    const std::size_t incl = le32u(d.data() + off + 8);
    const std::uint8_t* pkt = d.data() + off + 16;
    off += 16 + incl;
    if (off > d.size() || incl < 14 + 20 + 20 || be16(pkt + 12) != 0x0800) continue;
    const std::uint8_t* ip = pkt + 14;
    const std::size_t ihl = (ip[0] & 15u) * 4u;
    const std::size_t ip_total = be16(ip + 2);
    if (ip[9] != 6) continue;  // not TCP
    const std::uint8_t* tcp = ip + ihl;
    const std::string from = std::to_string(be16(tcp)), to = std::to_string(be16(tcp + 2));
    const std::size_t doff = (tcp[12] >> 4) * 4u;
    const std::uint8_t flags = tcp[13];
    const std::string key = from + " -> " + to;
    const std::string pair = from < to ? from + " " + to : to + " " + from;
    if (flags & 0x02) {  // SYN: a new connection's stream in this direction
      int& syns = pair_syns[pair];
      if (syns == 0 || syns == 2) {
        pair_connection[pair] = ++connections;
        syns = 0;
      }
      ++syns;
      streams.push_back({from, to, {}, false, pair_connection[pair]});
      current[key] = streams.size() - 1;
      continue;
    }
    const std::size_t payload = ip_total - ihl - doff;
    if (payload == 0 || !current.count(key)) continue;
    Bytes& out = streams[current[key]].bytes;
    out.insert(out.end(), tcp + doff, tcp + doff + payload);
  }
  return streams;
}

// The bytes from `from` to `to` of the connection whose stream that direction is, by ports.
inline const Bytes& stream_bytes(const std::vector<Stream>& streams, const std::string& from,
                                 const std::string& to) {
  for (const Stream& s : streams) {
    if (s.from == from && s.to == to && !s.bytes.empty()) return s.bytes;
  }
  throw std::runtime_error("no captured stream " + from + " -> " + to);
}

inline Bytes slice(const Bytes& b, std::size_t at, std::size_t n) {
  if (at + n > b.size()) throw std::runtime_error("slice past the end of a captured stream");
  return Bytes(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
}
inline std::string text_of(const Bytes& b) { return std::string(b.begin(), b.end()); }

// Polls `condition` every 5 ms until it holds (true) or `within` has passed (false): the bound is
// only there to fail a test whose event never comes, so it is far longer than any event takes.
template <typename F>
bool eventually(F condition, std::chrono::milliseconds within = std::chrono::seconds{30}) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// ---- blocking sockets with timeouts ----

// Long: a peer waits for an event (bytes, a close), and a loaded machine may be slow to bring it;
// a test that passes never waits this long.
constexpr int kPeerTimeoutMs = 30000;

class RawSocket {
 public:
  RawSocket() = default;
  explicit RawSocket(int fd) : fd_(fd) {
    timeval tv{kPeerTimeoutMs / 1000, (kPeerTimeoutMs % 1000) * 1000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~RawSocket() { close(); }
  RawSocket(RawSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  RawSocket& operator=(RawSocket&& o) noexcept {
    std::swap(fd_, o.fd_);
    return *this;
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool is_open() const { return fd_ >= 0; }

  static RawSocket connect(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      throw std::runtime_error("test peer: cannot connect to port " + std::to_string(port));
    }
    return RawSocket(fd);
  }

  void send(const Bytes& b) { send(b.data(), b.size()); }
  void send(const std::string& s) { send(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); }
  void send(const std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      const ssize_t k = ::send(fd_, p, n, MSG_NOSIGNAL);
      if (k <= 0) throw std::runtime_error("test peer: send failed");
      p += k;
      n -= static_cast<std::size_t>(k);
    }
  }
  // Exactly n bytes; throws on timeout or close.
  Bytes receive(std::size_t n) {
    Bytes out(n);
    std::size_t got = 0;
    while (got < n) {
      const ssize_t k = ::recv(fd_, out.data() + got, n - got, 0);
      if (k <= 0)
        throw std::runtime_error("test peer: expected " + std::to_string(n) + " bytes, got " +
                                 std::to_string(got));
      got += static_cast<std::size_t>(k);
    }
    return out;
  }
  // Up to and including `delimiter`.
  std::string receive_until(const std::string& delimiter, std::size_t limit = 1 << 20) {
    std::string out;
    while (out.size() < delimiter.size() ||
           out.compare(out.size() - delimiter.size(), delimiter.size(), delimiter) != 0) {
      char c = 0;
      if (::recv(fd_, &c, 1, 0) != 1)
        throw std::runtime_error("test peer: no '" + delimiter + "' after '" + out + "'");
      out += c;
      if (out.size() > limit) throw std::runtime_error("test peer: line too long");
    }
    return out;
  }
  // What arrives next (at least a byte); throws on timeout or close.
  Bytes receive_some(std::size_t max = 1 << 16) {
    Bytes out(max);
    const ssize_t k = ::recv(fd_, out.data(), max, 0);
    if (k <= 0) throw std::runtime_error("test peer: the connection closed or timed out");
    out.resize(static_cast<std::size_t>(k));
    return out;
  }
  // True when the peer closed (EOF or reset) within the timeout.
  // (Bytes still on their way are read and dropped first.)
  bool closed_by_peer() {
    std::uint8_t buffer[4096];
    for (;;) {
      const ssize_t k = ::recv(fd_, buffer, sizeof buffer, 0);
      if (k > 0) continue;
      return k == 0 || errno == ECONNRESET;
    }
  }

 private:
  int fd_ = -1;
};

class RawListener {
 public:
  RawListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 16) != 0) {
      throw std::runtime_error("test peer: cannot listen");
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~RawListener() { ::close(fd_); }
  RawListener(const RawListener&) = delete;
  RawListener& operator=(const RawListener&) = delete;
  int port() const { return port_; }
  // The next connection within timeout_ms; throws when none comes.
  RawSocket accept(int timeout_ms = kPeerTimeoutMs) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) throw std::runtime_error("test peer: nobody connected");
    return RawSocket(::accept(fd_, nullptr, nullptr));
  }
  bool pending(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) == 1;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// A thread playing a peer; its exception becomes a test failure at join().
class PeerThread {
 public:
  explicit PeerThread(std::function<void()> body)
      : thread_([this, body = std::move(body)] {
          try {
            body();
          } catch (const std::exception& e) {
            std::lock_guard lock(mutex_);
            error_ = e.what();
          }
        }) {}
  ~PeerThread() { join(); }
  void join() {
    if (!thread_.joinable()) return;
    thread_.join();
    std::lock_guard lock(mutex_);
    if (!error_.empty()) ADD_FAILURE() << "peer: " << error_;
  }

 private:
  std::mutex mutex_;
  std::string error_;
  std::thread thread_;
};

// Ends the test program with a message when a test takes longer than `limit`: a client that
// waits for a frame that never comes fails loudly instead of hanging the test run.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit = std::chrono::seconds{120})
      : thread_([this, limit] {
          std::unique_lock lock(mutex_);
          if (!cv_.wait_for(lock, limit, [&] { return done_; })) {
            const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
            std::fprintf(stderr, "watchdog: %s.%s still running after %lld s: aborting\n",
                         test ? test->test_suite_name() : "?", test ? test->name() : "?",
                         static_cast<long long>(limit.count()));
            std::abort();
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

// ---- the name server ----

// Answers as yarpserver does in the capture: "registration name N ip H port P type tcp\r\n"
// then "*** end of message\r\n"; "[ok]\r\n" to announce. Keeps the requests it got.
class FakeNameServer {
 public:
  FakeNameServer() : thread_([this] { run(); }) {}
  ~FakeNameServer() {
    stop_ = true;
    thread_.join();
  }
  int port() const { return listener_.port(); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port()); }

  void add(const std::string& name, int port) {
    std::lock_guard lock(mutex_);
    table_[name] = port;
  }
  void remove(const std::string& name) {
    std::lock_guard lock(mutex_);
    table_.erase(name);
  }
  int port_of(const std::string& name) const {
    std::lock_guard lock(mutex_);
    const auto it = table_.find(name);
    return it == table_.end() ? 0 : it->second;
  }
  std::vector<std::string> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }
  bool got(const std::string& request) const {
    for (const auto& r : requests()) {
      if (r == request) return true;
    }
    return false;
  }

  static std::string registration(const std::string& name, int port) {
    return "registration name " + name + " ip 127.0.0.1 port " + std::to_string(port) + " type tcp\r\n";
  }
  static constexpr const char* kEnd = "*** end of message\r\n";

  // The reply to one request line (without "NAME_SERVER ").
  std::string answer(const std::string& command) {
    std::istringstream words(command);
    std::string verb, name;
    words >> verb >> name;
    std::lock_guard lock(mutex_);
    if (verb == "query") {
      const auto it = table_.find(name);
      return it == table_.end() ? kEnd : registration(name, it->second) + kEnd;
    }
    if (verb == "register") {
      std::string carrier, ip;
      int p = 0;
      words >> carrier >> ip >> p;
      table_[name] = p;
      return registration(name, p) + kEnd;
    }
    if (verb == "unregister") {
      table_.erase(name);
      return kEnd;
    }
    if (verb == "announce") return "[ok]\r\n";
    if (verb == "set") {
      std::string key, rest;
      words >> key;
      std::getline(words, rest);
      return "port " + name + " property " + key + " =" + rest + "\r\n" + kEnd;
    }
    return kEnd;
  }

 private:
  void run() {
    while (!stop_) {
      if (!listener_.pending(20)) continue;
      RawSocket s = listener_.accept();
      try {
        const std::string line = s.receive_until("\n");
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(line);
        }
        std::string command = line.substr(0, line.find_last_not_of("\r\n") + 1);
        if (command.rfind("NAME_SERVER ", 0) == 0) command = command.substr(12);
        s.send(answer(command));
      } catch (const std::exception&) {
        // a client that went away mid-request: the next one is served
      }
    }
  }

  RawListener listener_;
  mutable std::mutex mutex_;
  std::map<std::string, int> table_;
  std::vector<std::string> requests_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// What YARP sends as the header of a tcp connection from `name`.
inline Bytes tcp_header(const std::string& name) {
  Bytes b = {'Y', 'A', 0xe4, 0x1e, 0, 0, 'R', 'P'};
  const auto n = static_cast<std::uint32_t>(name.size() + 1);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
  b.insert(b.end(), name.begin(), name.end());
  b.push_back(0);
  return b;
}
inline Bytes yarp_number(std::int32_t n) {
  Bytes b = {'Y', 'A'};
  for (int i = 0; i < 4; ++i)
    b.push_back(static_cast<std::uint8_t>(static_cast<std::uint32_t>(n) >> (8 * i)));
  b.push_back('R');
  b.push_back('P');
  return b;
}

// Feeds what `s` receives to `d` until an event completes (`pending` keeps the bytes after it).
inline icv::hw::yarp::StreamDecoder::Event next_event(RawSocket& s, icv::hw::yarp::StreamDecoder& d,
                                                      Bytes& pending) {
  for (;;) {
    if (pending.empty()) pending = s.receive_some();
    const std::size_t used = d.feed(pending);
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
    if (d.event() != icv::hw::yarp::StreamDecoder::Event::none) return d.event();
  }
}

// One admin exchange as `yarp connect` makes it; returns the reply lines up to "<ACK>".
inline std::string admin(int port, const std::string& command) {
  RawSocket a = RawSocket::connect(port);
  a.send("CONNACK admin\r\n");
  const std::string welcome = a.receive_until("\r\n");
  if (welcome != "Welcome admin\r\n") throw std::runtime_error("admin handshake answered '" + welcome + "'");
  a.send("a\r\n" + command + "\r\n");
  const std::string reply = a.receive_until("<ACK>\r\n");
  return reply.substr(0, reply.size() - 7);
}

// A whole message of the wire from the stream, at `at`: index, lengths, payload.
inline std::size_t message_length(const Bytes& stream, std::size_t at) {
  const std::size_t nblocks = stream.at(at + 8), nreplies = stream.at(at + 9);
  std::size_t total = 18 + 4 * (nblocks + nreplies);
  for (std::size_t i = 0; i < nblocks + nreplies; ++i) total += le32u(stream.data() + at + 18 + 4 * i);
  return total;
}

}  // namespace yarp_test
