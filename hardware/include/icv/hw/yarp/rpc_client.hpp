// A YARP RPC client, as `yarp rpc /PORT` is one [yarp companion Companion.cmdRpc.cpp]: an
// unregistered sender that looks the server port up on the name server, connects to it with the
// tcp carrier and writes each command Bottle as a data message that wants a reply (port command
// 'd'); the server answers on the same connection with the reply Bottle's bytes, then the tcp ack
// [os/impl/Protocol.cpp write(), endRead()]:
//
//   C: YA e4 1e 00 00 RP <len> "/icv/rpc\0"                      tcp header (7908), our name
//   S: YA <port> RP                                               the server's port number
//   C: YA 0a 00 00 00 RP 02 01 ff*8 <8> <n> <0>  00 00 00 00 7e 64 00 01  <command Bottle>
//   S: <reply Bottle>  YA 00 00 00 00 RP
//
//   RpcOptions o; o.target = "/MoBeE/world"; o.server = find_name_server().address;
//   RpcClient rpc(o);
//   Bottle reply = rpc.call(Bottle{"mk", "sph", 0.04, -0.3, 0.0, 0.1});   // ("sph1")
//
// Every wait has a deadline (RpcOptions::timeout). A link found broken when a command is sent
// (closed by the server, a restarted process) is reconnected once and the command sent again;
// a second failure, a timeout or a malformed reply is an error, after which calls fail at once
// for a back-off period (so that a dead server costs a frame loop nothing but an exception), and
// the next call after it reconnects.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/name_server.hpp"
#include "icv/hw/yarp/socket.hpp"
#include "icv/hw/yarp/wire.hpp"

namespace icv::hw::yarp {

struct RpcOptions {
  std::string target;                   // the server port, "/MoBeE/world"
  std::string local_name = "/icv/rpc";  // our name in the handshake; never registered
  Endpoint server{"127.0.0.1", kDefaultNameServerPort};
  std::chrono::milliseconds timeout{2000};  // connecting, sending, and each reply
  std::chrono::milliseconds backoff{500};   // after a failure: first pause, doubled up to backoff_max
  std::chrono::milliseconds backoff_max{8000};
  Limits limits;
  TagSet tags;
};

struct RpcStats {
  std::int64_t calls = 0;       // commands answered
  std::int64_t failures = 0;    // calls that threw (refused during a back-off included)
  std::int64_t connects = 0;    // connections made (the first one included)
  std::int64_t reconnects = 0;  // of which: resends after a broken link
};

class RpcClient {
 public:
  explicit RpcClient(RpcOptions options);  // does not connect yet
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  // Looks the target up and connects now (call() does it when needed). Throws NetworkError
  // naming the port: not registered, no name server, refused, no answer to the handshake.
  void connect();
  // Sends `command` and returns the server's reply. Throws NetworkError (TimeoutError when no
  // reply came in time) or ProtocolError (a reply that is not a Bottle).
  Bottle call(const Bottle& command);

  bool connected() const { return socket_.is_open(); }
  const std::string& target() const { return options_.target; }
  RpcStats stats() const { return stats_; }

 private:
  Bottle exchange(const Bottle& command);
  Bottle read_reply(Deadline deadline);
  void failed();

  RpcOptions options_;
  Socket socket_;
  Bytes out_, in_;
  RpcStats stats_;
  std::chrono::milliseconds pause_{0};
  std::optional<Deadline> paused_until_;
  std::string last_error_;
};

}  // namespace icv::hw::yarp
