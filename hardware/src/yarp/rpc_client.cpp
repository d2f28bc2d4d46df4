// The RPC client: tcp connection as `yarp rpc` makes it, 'd' messages, raw reply then ack.
#include "icv/hw/yarp/rpc_client.hpp"

#include <algorithm>
#include <array>

namespace icv::hw::yarp {

namespace {

constexpr std::array<std::uint8_t, kNumberSize> kAck = {'Y', 'A', 0, 0, 0, 0, 'R', 'P'};

bool ends_with_ack(const Bytes& b) {
  return b.size() >= kAck.size() && std::equal(kAck.begin(), kAck.end(), b.end() - kAck.size());
}

}  // namespace

RpcClient::RpcClient(RpcOptions options) : options_(std::move(options)) {
  if (options_.target.empty() || options_.target.front() != '/')
    throw NetworkError("YARP RPC: '" + options_.target + "' is not a port name (/NAME)");
}

void RpcClient::connect() {
  socket_.close();
  const auto deadline = deadline_in(options_.timeout);
  std::optional<Contact> contact;
  try {
    contact = NameClient(options_.server, options_.timeout).query(options_.target);
  } catch (const NetworkError& e) {
    throw NetworkError(options_.target + ": no name server at " + options_.server.text() + " (" + e.what() +
                       ")");
  }
  if (!contact) throw NetworkError(options_.target + " is not registered with the name server");
  try {
    Socket s = Socket::connect(contact->address, deadline);
    out_.clear();
    append_handshake(out_, Carrier::tcp, options_.local_name);
    s.send_all(out_, deadline);
    // The server's answer: its port number as a YARP number.
    std::array<std::uint8_t, kNumberSize> reply{};
    std::size_t got = 0;
    while (got < reply.size()) {
      const std::size_t n = s.receive_some(std::span(reply).subspan(got), deadline);
      if (n == 0) throw NetworkError("closed the connection during the handshake");
      got += n;
    }
    std::int32_t port = 0;
    if (!parse_number(reply, port)) throw NetworkError("answered the tcp handshake with something else");
    socket_ = std::move(s);
    ++stats_.connects;
  } catch (const NetworkError& e) {
    throw NetworkError(options_.target + " at " + contact->address.text() + ": " + e.what());
  }
}

Bottle RpcClient::call(const Bottle& command) {
  if (paused_until_ && Clock::now() < *paused_until_) {
    ++stats_.failures;
    throw NetworkError(options_.target + ": unavailable (" + last_error_ + "); retrying shortly");
  }
  try {
    const bool fresh = !socket_.is_open();
    if (fresh) connect();
    Bottle reply;
    try {
      reply = exchange(command);
    } catch (const TimeoutError&) {
      throw;
    } catch (const ProtocolError&) {
      throw;
    } catch (const NetworkError&) {
      // A link that worked before and is broken now (the server restarted, or closed it):
      // looked up again, reconnected once, and the command sent again.
      if (fresh) throw;
      connect();
      ++stats_.reconnects;
      reply = exchange(command);
    }
    ++stats_.calls;
    pause_ = std::chrono::milliseconds{0};
    paused_until_.reset();
    return reply;
  } catch (const std::exception& e) {
    last_error_ = e.what();
    failed();
    throw;
  }
}

void RpcClient::failed() {
  // The connection's state is unknown after a failure (a reply may still come): it is dropped.
  socket_.close();
  ++stats_.failures;
  pause_ = pause_.count() == 0 ? options_.backoff : std::min(pause_ * 2, options_.backoff_max);
  paused_until_ = Clock::now() + pause_;
}

Bottle RpcClient::exchange(const Bottle& command) {
  const auto deadline = deadline_in(options_.timeout);
  out_.clear();
  MessageBuilder m(out_, 2);
  append_data_command(out_, std::nullopt, /*reply_wanted=*/true);
  m.end_block();
  append_bottle(out_, command, options_.tags);
  m.end_block();
  m.finish();
  try {
    socket_.send_all(out_, deadline);
  } catch (const TimeoutError& e) {
    throw TimeoutError(options_.target + ": sending: " + e.what());
  }
  return read_reply(deadline);
}

Bottle RpcClient::read_reply(Deadline deadline) {
  // The reply is a Bottle's bytes with no framing of their own, followed by the ack: complete
  // when the bytes end with an ack and what comes before it is one whole Bottle.
  in_.clear();
  std::array<std::uint8_t, 4096> chunk{};
  for (;;) {
    std::size_t n = 0;
    try {
      n = socket_.receive_some(chunk, deadline);
    } catch (const TimeoutError&) {
      throw TimeoutError(options_.target + ": no reply within " + std::to_string(options_.timeout.count()) +
                         " ms");
    }
    if (n == 0) {
      // Closed: a whole Bottle without its ack still counts as the answer.
      if (!in_.empty()) {
        try {
          return decode_bottle(in_, options_.tags, options_.limits);
        } catch (const ProtocolError&) {
        }
      }
      throw NetworkError(options_.target + ": the connection closed before the reply");
    }
    in_.insert(in_.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n));
    if (in_.size() > options_.limits.max_message + kAck.size())
      throw ProtocolError(options_.target + ": a reply over the message limit");
    if (!ends_with_ack(in_)) continue;
    if (in_.size() == kAck.size()) return Bottle{};  // an empty reply
    try {
      return decode_bottle(std::span(in_).first(in_.size() - kAck.size()), options_.tags, options_.limits);
    } catch (const ProtocolError&) {
      // Eight bytes inside the Bottle that look like an ack: more is coming.
    }
  }
}

}  // namespace icv::hw::yarp
