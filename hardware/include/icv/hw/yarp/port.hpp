// A YARP port: a named TCP endpoint registered with the name server, which other ports connect
// to and which connects to them, as YARP's own ports do [yarp os/impl/PortCore.cpp]:
//  - it listens; whoever connects with tcp/fast_tcp writes messages to it (an input connection),
//    or sends 'r' and then reads what it writes (an output connection);
//  - text connections get the admin commands `yarp connect`, `yarp disconnect`, `yarp read` and
//    `yarp rpc` send: [add], [del], [list] [in]/[out] [name], [help], [ver];
//  - write() sends one message to every output connection. A reader still busy with the previous
//    message gets the newest one when it is done: messages written meanwhile are replaced by the
//    newer ones (counted as not sent), the latest is always sent. A reader that does not
//    acknowledge within PortOptions::timeout, or whose connection fails, is dropped: write()
//    never waits for readers. flush() waits, and so does the destructor (for one timeout), so
//    that the last message written before a program ends reaches every reader still connected.
//  - a malformed message closes the connection it came on, with the reason logged;
//  - with a Responder it is an RPC server as well: a 'd' message (data, reply wanted) is answered
//    with the responder's Bottle, sent raw before the ack as YARP does [Protocol::endRead], and
//    text "d" commands (old `yarp rpc`, text_ack) with its text form before "<ACK>".
// Every connection has its own thread; the destructor unregisters the name, closes every
// connection and joins every thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/connection.hpp"
#include "icv/hw/yarp/name_server.hpp"
#include "icv/hw/yarp/wire.hpp"

namespace icv::hw::yarp {

struct PortOptions {
  std::string name;  // "/icv/detections:o"
  Endpoint server{"127.0.0.1", kDefaultNameServerPort};
  bool register_name = true;  // false: not registered (it can still connect out with 'r')
  std::string listen_host = "0.0.0.0";
  std::chrono::milliseconds timeout{2000};  // handshakes, admin exchanges, each message's ack
  Limits limits;
  std::function<void(const std::string&)> log;  // one line per event worth telling; may be empty
};

// A connection as [list] describes it.
struct Route {
  std::string from, to, carrier;
  bool input = false;  // from another port to this one
};

struct PortStats {
  std::int64_t messages_in = 0;       // data messages received on input connections
  std::int64_t messages_out = 0;      // messages sent and acknowledged, summed over readers
  std::int64_t not_sent = 0;          // messages replaced by a newer one while a reader was busy
  std::int64_t readers_dropped = 0;   // output connections closed for a timeout or an error
  std::int64_t inputs_malformed = 0;  // input connections closed for malformed bytes
};

class Port {
 public:
  // Data messages of input connections, called on the connection's thread (so possibly from
  // several threads at once); the payload is valid during the call. An exception closes the
  // connection (ProtocolError: as malformed, with its reason logged).
  using Handler = std::function<void(const Payload& message, const std::string& from)>;
  // Told when a connection opens or closes.
  using RouteHandler = std::function<void(const Route& route, bool opened)>;
  // Answers an RPC command (a 'd' message's Bottle) from `from`; called on the connection's
  // thread. An exception closes that connection (the client sees it broken).
  using Responder = std::function<Bottle(const Bottle& command, const std::string& from)>;

  // Listens, registers and announces the name. Throws NetworkError (e.g. no name server).
  explicit Port(PortOptions options, Handler on_message = {}, RouteHandler on_route = {},
                Responder on_request = {});
  ~Port();
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;

  const std::string& name() const { return options_.name; }
  Endpoint address() const { return {host_, listener_.port()}; }  // as registered

  // One whole message (index and payload, e.g. from encode_bottle_message) to every reader.
  void write(std::span<const std::uint8_t> message);
  void write(const Bottle& bottle, const std::optional<Envelope>& envelope = {}, const TagSet& tags = {});
  // Waits until every output connection has sent (and had acknowledged) the newest message
  // written so far, or has ended; false when some had not by the deadline.
  bool flush(Deadline deadline);

  // [add]: connects an output to the port `target` (looked up on the name server) with tcp or
  // fast_tcp. Returns YARP's answer text; throws NetworkError when it cannot connect.
  std::string add_output(const std::string& target, Carrier carrier = Carrier::tcp);
  // [del]: closes every connection to or from `other`; false when there was none.
  bool remove(const std::string& other);
  // Connects to `source`, turns the connection around with 'r' and reads what `source` writes,
  // as an input connection. Throws NetworkError or ProtocolError.
  void connect_reversed(const Contact& source);

  std::vector<Route> routes() const;
  bool has_input_from(const std::string& other) const;
  std::size_t output_count() const;
  PortStats stats() const;

 private:
  struct Link;
  struct Worker {
    std::thread thread;
    std::atomic<bool> done{false};
  };
  class LinkGuard;

  void accept_loop();
  void serve(Socket socket);
  void serve_input(Connection& c, const std::string& from);
  void serve_output(Connection& c, Link& link);
  void serve_text(Connection& c);
  Bottle admin(const Bottle& command);
  std::shared_ptr<Link> add_link(Route route, int fd);
  void remove_link(const std::shared_ptr<Link>& link);
  template <typename F>
  void spawn(F&& body);
  void log(const std::string& line) const;
  ConnectionOptions connection_options() const;

  PortOptions options_;
  Handler on_message_;
  RouteHandler on_route_;
  Responder on_request_;
  Canceller cancel_;
  Listener listener_;
  std::string host_;
  bool registered_ = false;

  mutable std::mutex mutex_;  // links_
  std::vector<std::shared_ptr<Link>> links_;
  std::mutex write_mutex_;  // write_buffer_
  Bytes write_buffer_;

  std::mutex workers_mutex_;
  std::list<Worker> workers_;
  bool closing_ = false;
  std::thread accept_thread_;
  mutable std::mutex log_mutex_;

  std::atomic<std::int64_t> messages_in_{0}, messages_out_{0}, not_sent_{0}, readers_dropped_{0},
      inputs_malformed_{0};
};

}  // namespace icv::hw::yarp
