// The YARP name server's plain-text protocol (../shared/docs/yarp-protocol.md): one request a TCP
// connection, "NAME_SERVER <command>\n", answered by lines up to "*** end of message" (or until the
// server closes, as after "announce"). And where the server is: --yarp-server HOST:PORT, else the
// yarp.conf of YARP 3's configuration folder, else 127.0.0.1:10000.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "icv/hw/yarp/socket.hpp"

namespace icv::hw::yarp {

inline constexpr int kDefaultNameServerPort = 10000;

// A registered port: its name, where it listens, and its carrier ("tcp").
struct Contact {
  std::string name;
  Endpoint address;
  std::string carrier = "tcp";
};

struct NameServerLocation {
  Endpoint address;
  std::string origin;  // "override" (the address given), the yarp.conf path, or "default"
};

// YARP 3's configuration folder: $YARP_CONFIG_HOME, else $XDG_CONFIG_HOME/yarp, else
// $HOME/.config/yarp [yarp conf/dirs.h yarpconfighome]. Empty when none of them is set.
std::filesystem::path yarp_config_home();

// The name server a yarp.conf names: its first line is "HOST PORT [yarp|ros]". Throws
// NetworkError naming the file when it cannot be read or parsed.
Endpoint read_yarp_conf(const std::filesystem::path& file);

// `override_text` ("HOST:PORT") when not empty (std::invalid_argument when malformed); else
// yarp_config_home()/yarp.conf when it exists; else 127.0.0.1:10000 (YARP's default).
NameServerLocation find_name_server(const std::string& override_text = {});

// The registration lines of a reply: "registration name N ip H port P type C". Other lines are
// ignored; an unknown name's reply has none.
std::vector<Contact> parse_registrations(std::string_view reply);

class NameClient {
 public:
  explicit NameClient(Endpoint server, std::chrono::milliseconds timeout = std::chrono::milliseconds{2000},
                      const Canceller* cancel = nullptr);

  const Endpoint& server() const { return server_; }

  // Where `port_name` is registered; nullopt when the server does not know it.
  std::optional<Contact> query(const std::string& port_name);
  // Registers `port_name` as a tcp port at `at` and returns what the server recorded.
  Contact register_port(const std::string& port_name, const Endpoint& at);
  // The properties YARP ports set (carriers offered and accepted, ips, process), then "announce".
  void announce(const std::string& port_name, const std::string& ip);
  void unregister(const std::string& port_name);

  // One raw request: sends "NAME_SERVER <command>\n" and returns the whole reply (at most 1 MiB).
  std::string request(const std::string& command);

  // The local address of the last request's connection: the interface other hosts reach us on
  // when they reach the name server (what a port registers as its ip).
  const std::string& local_host() const { return local_host_; }

 private:
  Endpoint server_;
  std::chrono::milliseconds timeout_;
  const Canceller* cancel_;
  std::string local_host_;
};

}  // namespace icv::hw::yarp
