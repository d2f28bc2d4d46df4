// The name server client [yarp os/impl/NameClient.cpp, NameServer.cpp, NameConfig.cpp], on the
// reply formats of the capture in ../shared/datasets/yarp-wire-sample.
#include "icv/hw/yarp/name_server.hpp"

#include <unistd.h>

#include <array>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

namespace icv::hw::yarp {

namespace {

constexpr std::string_view kEndOfMessage = "*** end of message";
constexpr std::size_t kMaxReply = std::size_t{1} << 20;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

bool reply_complete(const std::string& reply, bool one_line) {
  if (one_line) return reply.find('\n') != std::string::npos;
  const auto at = reply.find(kEndOfMessage);
  return at != std::string::npos && reply.find('\n', at) != std::string::npos;
}

}  // namespace

std::filesystem::path yarp_config_home() {
  if (const std::string v = env("YARP_CONFIG_HOME"); !v.empty()) return v;
  if (const std::string v = env("XDG_CONFIG_HOME"); !v.empty()) return std::filesystem::path(v) / "yarp";
  if (const std::string v = env("HOME"); !v.empty()) return std::filesystem::path(v) / ".config" / "yarp";
  return {};
}

Endpoint read_yarp_conf(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw NetworkError(file.string() + ": cannot read");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string host, port_text, mode;
    if (!(fields >> host)) continue;  // blank lines before the address
    fields >> port_text >> mode;
    int port = 0;
    const auto [ptr, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (port_text.empty() || ec != std::errc() || ptr != port_text.data() + port_text.size() || port < 1 ||
        port > 65535) {
      throw NetworkError(file.string() + ": expected 'HOST PORT [yarp]', got '" + line + "'");
    }
    if (!mode.empty() && mode != "yarp") {
      throw NetworkError(file.string() + ": name server mode '" + mode + "' is not supported (only yarp)");
    }
    return {host, port};
  }
  throw NetworkError(file.string() + ": no name server address in it");
}

NameServerLocation find_name_server(const std::string& override_text) {
  if (!override_text.empty()) return {parse_endpoint(override_text), "override"};
  const std::filesystem::path home = yarp_config_home();
  if (!home.empty()) {
    const std::filesystem::path conf = home / "yarp.conf";
    std::error_code ec;
    if (std::filesystem::exists(conf, ec)) return {read_yarp_conf(conf), conf.string()};
  }
  return {{"127.0.0.1", kDefaultNameServerPort}, "default"};
}

std::vector<Contact> parse_registrations(std::string_view reply) {
  std::vector<Contact> out;
  std::istringstream lines{std::string(reply)};
  for (std::string line; std::getline(lines, line);) {
    std::istringstream t(line);
    std::string word, name, ip_key, ip, port_key, port_text, type_key, carrier;
    t >> word;
    if (word != "registration") continue;
    t >> name >> name >> ip_key >> ip >> port_key >> port_text >> type_key >> carrier;
    int port = 0;
    const auto [ptr, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (ip_key != "ip" || port_key != "port" || ec != std::errc() || port < 0 || port > 65535) continue;
    out.push_back({name, {ip, port}, type_key == "type" ? carrier : "tcp"});
  }
  return out;
}

NameClient::NameClient(Endpoint server, std::chrono::milliseconds timeout, const Canceller* cancel)
    : server_(std::move(server)), timeout_(timeout), cancel_(cancel) {}

std::string NameClient::request(const std::string& command) {
  // "announce" is answered by one line ("[ok]") and no end marker.
  const bool one_line = command.rfind("announce ", 0) == 0;
  const Deadline deadline = deadline_in(timeout_);
  const std::string what = "name server " + server_.text();
  try {
    Socket s = Socket::connect(server_, deadline, cancel_);
    local_host_ = s.local().host;
    const std::string text = "NAME_SERVER " + command + "\n";
    s.send_all({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, deadline, cancel_);
    std::string reply;
    std::array<std::uint8_t, 4096> buffer{};
    while (!reply_complete(reply, one_line)) {
      const std::size_t n = s.receive_some(buffer, deadline, cancel_);
      if (n == 0) break;  // the server closed: whatever came is the reply
      reply.append(reinterpret_cast<const char*>(buffer.data()), n);
      if (reply.size() > kMaxReply) throw NetworkError("reply over 1 MiB");
    }
    return reply;
  } catch (const CancelledError&) {
    throw;
  } catch (const NetworkError& e) {
    throw NetworkError(what + ": " + e.what());
  }
}

std::optional<Contact> NameClient::query(const std::string& port_name) {
  for (Contact& c : parse_registrations(request("query " + port_name))) {
    if (c.name == port_name) return std::move(c);
  }
  return std::nullopt;
}

Contact NameClient::register_port(const std::string& port_name, const Endpoint& at) {
  const std::string reply =
      request("register " + port_name + " tcp " + at.host + " " + std::to_string(at.port));
  for (Contact& c : parse_registrations(reply)) {
    if (c.name == port_name) return std::move(c);
  }
  throw NetworkError("name server " + server_.text() + ": registering " + port_name + " failed (reply '" +
                     reply.substr(0, 200) + "')");
}

void NameClient::announce(const std::string& port_name, const std::string& ip) {
  request("set " + port_name + " offers tcp fast_tcp text_ack");
  request("set " + port_name + " accepts tcp fast_tcp text text_ack");
  request("set " + port_name + " ips " + ip);
  request("set " + port_name + " process " + std::to_string(::getpid()));
  request("announce " + port_name);
}

void NameClient::unregister(const std::string& port_name) { request("unregister " + port_name); }

}  // namespace icv::hw::yarp
