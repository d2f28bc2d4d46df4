// The port core: registration, the accept loop, input and output connections, and their threads.
// The admin commands are in port_admin.cpp.
#include "icv/hw/yarp/port.hpp"

#include <algorithm>
#include <exception>
#include <utility>

#include "port_link.hpp"

namespace icv::hw::yarp {

using Event = StreamDecoder::Event;

// Removes a link when the connection's scope ends (declared after the Connection, so the link is
// gone before the socket closes and nobody shuts down a reused descriptor).
class Port::LinkGuard {
 public:
  LinkGuard(Port& port, std::shared_ptr<Link> link) : port_(port), link_(std::move(link)) {}
  ~LinkGuard() { port_.remove_link(link_); }
  LinkGuard(const LinkGuard&) = delete;
  LinkGuard& operator=(const LinkGuard&) = delete;

 private:
  Port& port_;
  std::shared_ptr<Link> link_;
};

Port::Port(PortOptions options, Handler on_message, RouteHandler on_route, Responder on_request)
    : options_(std::move(options)),
      on_message_(std::move(on_message)),
      on_route_(std::move(on_route)),
      on_request_(std::move(on_request)) {
  if (options_.name.empty() || options_.name.front() != '/' ||
      options_.name.find_first_of(" \t\r\n\"") != std::string::npos) {
    throw NetworkError("YARP port name '" + options_.name +
                       "': it must start with '/' and hold no spaces or quotes");
  }
  listener_ = Listener::open(options_.listen_host, 0);
  host_ = options_.listen_host;
  if (options_.register_name) {
    NameClient names(options_.server, options_.timeout, &cancel_);
    // The address other hosts reach us at: the one our connection to the name server leaves from.
    if (names.query(options_.name)) log(options_.name + ": already registered; taking the name over");
    if (host_ == "0.0.0.0" || host_ == "::" || host_.empty()) {
      host_ = names.local_host();
      // A name server on this host sees us as 127.0.0.1, which other hosts cannot reach.
      if (is_loopback(host_)) {
        if (const std::string external = non_loopback_address(); !external.empty()) host_ = external;
      }
    }
    const Contact got = names.register_port(options_.name, {host_, listener_.port()});
    if (got.address.port != listener_.port()) {
      names.unregister(options_.name);
      throw NetworkError("name server " + options_.server.text() + " registered " + options_.name +
                         " at port " + std::to_string(got.address.port) +
                         ", not at the port it listens on (" + std::to_string(listener_.port()) + ")");
    }
    registered_ = true;
    try {
      names.announce(options_.name, host_);
    } catch (const NetworkError& e) {
      log(options_.name + ": announcing failed (" + e.what() + "); the port is registered anyway");
    }
  } else if (host_ == "0.0.0.0" || host_ == "::" || host_.empty()) {
    host_ = "127.0.0.1";
  }
  accept_thread_ = std::thread([this] { accept_loop(); });
}

Port::~Port() {
  if (registered_) {
    // Unregistered first, so that nobody looks the port up while it closes; never cancelled.
    try {
      NameClient(options_.server, std::min(options_.timeout, std::chrono::milliseconds{1000}))
          .unregister(name());
    } catch (const NetworkError& e) {
      log(name() + ": unregistering failed: " + e.what());
    }
  }
  // What was written last reaches the readers still there (a program's final gaze target or
  // detection), within one message's timeout; a reader that is gone or stuck is not waited for.
  flush(deadline_in(options_.timeout));
  {
    std::lock_guard lock(workers_mutex_);
    closing_ = true;
  }
  cancel_.cancel();
  {
    std::lock_guard lock(mutex_);
    for (const auto& link : links_) link->stop_and_wake();
  }
  if (accept_thread_.joinable()) accept_thread_.join();
  for (;;) {
    std::list<Worker> finished;
    {
      std::lock_guard lock(workers_mutex_);
      if (workers_.empty()) break;
      finished.splice(finished.end(), workers_);
    }
    for (Worker& w : finished) w.thread.join();
  }
}

void Port::log(const std::string& line) const {
  if (!options_.log) return;
  std::lock_guard lock(log_mutex_);
  options_.log(line);
}

ConnectionOptions Port::connection_options() const {
  ConnectionOptions o;
  o.limits = options_.limits;
  o.handshake_timeout = options_.timeout;
  return o;
}

template <typename F>
void Port::spawn(F&& body) {
  std::lock_guard lock(workers_mutex_);
  if (closing_) throw CancelledError(name() + ": closing");
  // Threads that finished are joined here, so that a long-lived port does not collect them.
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (it->done.load(std::memory_order_acquire)) {
      it->thread.join();
      it = workers_.erase(it);
    } else {
      ++it;
    }
  }
  Worker& w = workers_.emplace_back();
  w.thread = std::thread([this, &w, body = std::forward<F>(body)]() mutable {
    try {
      body();
    } catch (const std::exception& e) {
      log(name() + ": " + e.what());
    }
    w.done.store(true, std::memory_order_release);
  });
}

std::shared_ptr<Port::Link> Port::add_link(Route route, int fd) {
  auto link = std::make_shared<Link>();
  link->route = std::move(route);
  link->fd = fd;
  link->cancel = &cancel_;
  {
    std::lock_guard lock(mutex_);
    links_.push_back(link);
  }
  if (on_route_) on_route_(link->route, true);
  return link;
}

void Port::remove_link(const std::shared_ptr<Link>& link) {
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find(links_.begin(), links_.end(), link);
    if (it == links_.end()) return;
    links_.erase(it);
  }
  if (on_route_) on_route_(link->route, false);
}

void Port::accept_loop() {
  while (!cancel_.cancelled()) {
    Socket s;
    try {
      s = listener_.accept(kNoDeadline, &cancel_);
    } catch (const CancelledError&) {
      return;
    } catch (const NetworkError& e) {
      log(name() + ": " + e.what());
      continue;
    }
    if (!s.is_open()) continue;
    try {
      spawn([this, s = std::move(s)]() mutable { serve(std::move(s)); });
    } catch (const CancelledError&) {
      return;
    }
  }
}

void Port::serve(Socket socket) {
  const Endpoint peer = socket.peer();
  std::optional<Connection> c;
  try {
    c.emplace(Connection::accept(std::move(socket), connection_options(), &cancel_));
  } catch (const CancelledError&) {
    return;
  } catch (const std::exception& e) {
    // A port scanner, a telnet typo, a peer that went away: not worth more than a line.
    log(name() + ": refused a connection from " + peer.text() + ": " + e.what());
    return;
  }
  if (carrier_is_text(c->carrier())) {
    serve_text(*c);
    return;
  }
  try {
    c->send_handshake_reply(listener_.port(), deadline_in(options_.timeout));
  } catch (const NetworkError& e) {
    log(name() + ": connection from " + c->peer_name() + ": " + e.what());
    return;
  }
  serve_input(*c, c->peer_name());
}

void Port::serve_input(Connection& c, const std::string& from) {
  auto link = add_link({from, name(), std::string(carrier_name(c.carrier())), true}, c.socket().fd());
  LinkGuard guard(*this, link);
  const bool acks = carrier_acks(c.carrier());
  try {
    for (;;) {
      if (c.next(kNoDeadline) != Event::message || c.payload().empty()) continue;
      const Payload p = parse_payload(c.payload(), options_.limits);
      const auto ack = [&] {
        if (acks) c.send_ack(deadline_in(options_.timeout));
      };
      const PortCommand::Kind kind = p.command.kind();
      if (kind == PortCommand::Kind::data_reply && on_request_) {
        // RPC: the reply Bottle's bytes, then the ack, on this connection [Protocol::endRead].
        const Bottle reply = on_request_(decode_bottle(p.body, {}, options_.limits), from);
        messages_in_.fetch_add(1, std::memory_order_relaxed);
        Bytes out;
        append_bottle(out, reply);
        if (acks) append_ack(out);
        c.send(out, deadline_in(options_.timeout));
        continue;
      }
      if (kind == PortCommand::Kind::data || kind == PortCommand::Kind::data_reply) {
        // Acknowledged before it is handled: the sender may prepare the next message meanwhile,
        // and the payload stays valid until the next read.
        ack();
        messages_in_.fetch_add(1, std::memory_order_relaxed);
        if (on_message_) on_message_(p, from);
        continue;
      }
      // Commands are acknowledged once done, so that the sender sees their effect.
      switch (kind) {
        case PortCommand::Kind::turnaround: {
          // From now on we write to this connection and it acknowledges (what a reader that
          // connected to us asks for).
          remove_link(link);
          auto out = add_link({name(), from, std::string(carrier_name(c.carrier())), false}, c.socket().fd());
          LinkGuard out_guard(*this, out);
          ack();
          serve_output(c, *out);
          return;
        }
        case PortCommand::Kind::quit:
          ack();
          return;
        case PortCommand::Kind::connect:
          try {
            add_output(std::string(p.command.argument()));
          } catch (const NetworkError& e) {
            log(name() + ": " + e.what());
          }
          ack();
          break;
        case PortCommand::Kind::disconnect_output:
          remove(std::string(p.command.argument()));
          ack();
          break;
        case PortCommand::Kind::disconnect_input:
          ack();
          if (p.command.argument() == from) return;
          remove(std::string(p.command.argument()));
          break;
        default:
          log(name() + ": ignoring a '" + std::string(1, p.command.command()) + "' command from " + from);
          ack();
          break;
      }
    }
  } catch (const ConnectionClosed&) {
    // The writer went away: what the routes callback reports.
  } catch (const CancelledError&) {
  } catch (const ProtocolError& e) {
    inputs_malformed_.fetch_add(1, std::memory_order_relaxed);
    log(name() + ": closing the connection from " + from + ": malformed message: " + e.what());
  } catch (const std::exception& e) {
    if (!link->stopped()) log(name() + ": closing the connection from " + from + ": " + e.what());
  }
}

void Port::serve_output(Connection& c, Link& link) {
  const bool acks = carrier_acks(c.carrier());
  try {
    while (link.next_message()) {
      c.send(link.sending, deadline_in(options_.timeout));
      if (acks) c.wait_ack(deadline_in(options_.timeout));
      messages_out_.fetch_add(1, std::memory_order_relaxed);
      link.sent();
    }
  } catch (const CancelledError&) {
  } catch (const TimeoutError&) {
    if (!link.stopped()) {
      readers_dropped_.fetch_add(1, std::memory_order_relaxed);
      log(name() + ": dropped the reader " + link.route.to + ": no acknowledgement within " +
          std::to_string(options_.timeout.count()) + " ms");
    }
  } catch (const ConnectionClosed& e) {
    if (!link.stopped()) log(name() + ": the reader " + link.route.to + " left (" + e.what() + ")");
  } catch (const std::exception& e) {
    if (!link.stopped()) {
      readers_dropped_.fetch_add(1, std::memory_order_relaxed);
      log(name() + ": dropped the reader " + link.route.to + ": " + e.what());
    }
  }
  link.finish();
}

bool Port::flush(Deadline deadline) {
  std::vector<std::shared_ptr<Link>> outputs;
  {
    std::lock_guard lock(mutex_);
    for (const auto& link : links_) {
      if (!link->route.input) outputs.push_back(link);
    }
  }
  bool all = true;
  for (const auto& link : outputs) all = link->wait_idle(deadline) && all;
  return all;
}

void Port::write(std::span<const std::uint8_t> message) {
  std::lock_guard lock(mutex_);
  for (const auto& link : links_) {
    if (!link->route.input && !link->offer(message)) not_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

void Port::write(const Bottle& bottle, const std::optional<Envelope>& envelope, const TagSet& tags) {
  std::lock_guard lock(write_mutex_);
  write_buffer_.clear();
  append_bottle_message(write_buffer_, bottle, envelope, tags);
  write(write_buffer_);
}

std::string Port::add_output(const std::string& target, Carrier carrier) {
  if (carrier != Carrier::tcp && carrier != Carrier::fast_tcp) {
    throw NetworkError("carrier " + std::string(carrier_name(carrier)) + " is not supported for outputs");
  }
  {
    std::lock_guard lock(mutex_);
    for (const auto& link : links_) {
      if (!link->route.input && link->route.to == target) {
        return "Desired connection already present from " + name() + " to " + target + "\r\n";
      }
    }
  }
  const std::optional<Contact> contact =
      NameClient(options_.server, options_.timeout, &cancel_).query(target);
  if (!contact) throw NetworkError("Cannot find port " + target);
  std::optional<Connection> opened;
  try {
    opened.emplace(Connection::open(contact->address, carrier, name(), connection_options(), &cancel_));
  } catch (const CancelledError&) {
    throw;
  } catch (const std::exception& e) {
    throw NetworkError("Cannot connect to " + target + " at " + contact->address.text() + ": " + e.what());
  }
  Connection c = std::move(*opened);
  auto link = add_link({name(), target, std::string(carrier_name(carrier)), false}, c.socket().fd());
  try {
    spawn([this, c = std::move(c), link]() mutable {
      {
        LinkGuard guard(*this, link);
        serve_output(c, *link);
      }
    });
  } catch (...) {
    remove_link(link);
    throw;
  }
  return "Added connection from " + name() + " to " + target + "\r\n";
}

bool Port::remove(const std::string& other) {
  bool found = false;
  std::lock_guard lock(mutex_);
  for (const auto& link : links_) {
    if (link->stopped()) continue;
    if ((link->route.input && link->route.from == other) || (!link->route.input && link->route.to == other)) {
      link->stop_and_wake();
      found = true;
    }
  }
  return found;
}

void Port::connect_reversed(const Contact& source) {
  Connection c = Connection::open(source.address, Carrier::tcp, name(), connection_options(), &cancel_);
  c.send(encode_command_message('r'), deadline_in(options_.timeout));
  c.wait_ack(deadline_in(options_.timeout));
  spawn([this, c = std::move(c), from = source.name]() mutable { serve_input(c, from); });
}

std::vector<Route> Port::routes() const {
  std::lock_guard lock(mutex_);
  std::vector<Route> out;
  for (const auto& link : links_) {
    if (!link->stopped()) out.push_back(link->route);  // a stopped link is on its way out
  }
  return out;
}

bool Port::has_input_from(const std::string& other) const {
  std::lock_guard lock(mutex_);
  return std::any_of(links_.begin(), links_.end(), [&](const auto& l) {
    return l->route.input && l->route.from == other && !l->stopped();
  });
}

std::size_t Port::output_count() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::count_if(
      links_.begin(), links_.end(), [](const auto& l) { return !l->route.input && !l->stopped(); }));
}

PortStats Port::stats() const {
  PortStats s;
  s.messages_in = messages_in_.load();
  s.messages_out = messages_out_.load();
  s.not_sent = not_sent_.load();
  s.readers_dropped = readers_dropped_.load();
  s.inputs_malformed = inputs_malformed_.load();
  return s;
}

}  // namespace icv::hw::yarp
