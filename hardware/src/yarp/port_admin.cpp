// Text connections to a port and the admin commands they carry [yarp os/impl/PortCore.cpp
// adminBlock, TextCarrier.cpp]: "CONNACK name" is answered "Welcome name"; then "a" and a command
// Bottle as text, answered by the reply Bottle as text and, for text_ack, "<ACK>". Reply texts
// follow YARP's ("Added connection from A to B\r\n"), as `yarp connect` prints them.
#include <string>

#include "icv/hw/yarp/port.hpp"
#include "port_link.hpp"

namespace icv::hw::yarp {

namespace {

using Event = StreamDecoder::Event;

std::string text_of(const Value& v) {
  if (v.is(Type::string)) return v.as_string();
  if (v.is(Type::vocab32)) return vocab_text(v.as_vocab32());
  return to_text(v);
}

Value vocab(std::string_view text) { return Value::vocab32(text); }

// (from A) (to B) (carrier C), as [list] [in|out] NAME gives it.
void describe(const Route& r, Bottle& out) {
  out.push_back(Bottle{"from", r.from});
  out.push_back(Bottle{"to", r.to});
  out.push_back(Bottle{"carrier", r.carrier});
}

// "tcp://r" (YARP's carrier + ":/" + port name) -> carrier "tcp", port "/r".
void split_target(const std::string& target, std::string& carrier, std::string& port) {
  const auto sep = target.find(":/");
  if (sep == std::string::npos || target.front() == '/') {
    port = target;
    return;
  }
  carrier = target.substr(0, sep);
  port = target.substr(sep + 1);
  if (port.rfind("//", 0) == 0) port = port.substr(1);
}

}  // namespace

void Port::serve_text(Connection& c) {
  const bool acks = c.carrier() == Carrier::text_ack;
  const auto timeout = options_.timeout;
  try {
    if (acks) c.send_text("Welcome " + c.peer_name() + "\r\n", deadline_in(timeout));
    for (;;) {
      // Admin exchanges are one command or a few; an idle session is not kept for ever.
      if (c.next(deadline_in(std::chrono::seconds{60})) != Event::line) continue;
      const std::string command(c.line());
      if (command.empty()) continue;
      if (command == "q") return;
      if (command != "a" && command != "d" && command != "D") {
        log(name() + ": ignoring the text command '" + command.substr(0, 40) + "' from " + c.peer_name());
        continue;
      }
      while (c.next(deadline_in(timeout)) != Event::line) {
      }
      std::string reply;
      if (command == "a") {
        reply = to_text(admin(parse_text(c.line(), options_.limits))) + "\r\n";
      } else if (command == "d" && on_request_) {
        reply = to_text(on_request_(parse_text(c.line(), options_.limits), c.peer_name())) + "\r\n";
      } else {
        log(name() + ": text data from " + c.peer_name() + " is not read (only the binary tcp carrier is)");
      }
      if (acks) reply += "<ACK>\r\n";
      if (!reply.empty()) c.send_text(reply, deadline_in(timeout));
    }
  } catch (const ConnectionClosed&) {
  } catch (const CancelledError&) {
  } catch (const ProtocolError& e) {
    log(name() + ": closing the admin connection from " + c.peer_name() + ": malformed: " + e.what());
  } catch (const std::exception& e) {
    log(name() + ": admin connection from " + c.peer_name() + ": " + e.what());
  }
}

Bottle Port::admin(const Bottle& command) {
  if (command.empty() || !command[0].is(Type::vocab32)) {
    return {vocab("fail"), "send [help] for the admin commands"};
  }
  const std::string verb = vocab_text(command[0].as_vocab32());
  const auto arg = [&](std::size_t i) { return i < command.size() ? text_of(command[i]) : std::string(); };

  if (verb == "help") {
    return {vocab("many"),
            "[help]                  # give this help",
            "[ver]                   # report protocol version information",
            "[add] $portname         # add an output connection",
            "[add] $portname $car    # add an output with a given protocol (tcp, fast_tcp)",
            "[del] $portname         # remove an input or output connection",
            "[list] [in]             # list input connections",
            "[list] [out]            # list output connections",
            "[list] [in]  $portname  # give details for input",
            "[list] [out] $portname  # give details for output"};
  }
  if (verb == "ver") return {vocab("ver"), 1, 2, 3};
  if (verb == "add") {
    const std::string target = arg(1);
    if (target.empty()) return {-1, "[add] needs a port name\r\n"};
    std::string carrier = command.size() > 2 ? arg(2) : "tcp";
    std::string port;
    split_target(target, carrier, port);
    if (carrier != "tcp" && carrier != "fast_tcp") {
      return {-1, "Carrier " + carrier + " is not supported by " + name() + " (tcp, fast_tcp)\r\n"};
    }
    try {
      const std::string r = add_output(port, carrier == "tcp" ? Carrier::tcp : Carrier::fast_tcp);
      if (r.rfind("Added", 0) != 0) return {-1, r};
      return {0, "Added connection from " + name() + " to " + target + "\r\n"};
    } catch (const NetworkError& e) {
      return {-1, std::string(e.what()) + "\r\n"};
    }
  }
  if (verb == "del") {
    std::string carrier, other;
    split_target(arg(1), carrier, other);
    std::string text;
    for (const Route& r : routes()) {
      if ((r.input && r.from == other) || (!r.input && r.to == other)) {
        text += "Removed connection from " + r.from + " to " + r.to + "\r\n";
      }
    }
    if (!remove(other)) return {-1, "Could not find a connection to or from " + other + "\r\n"};
    return {0, text};
  }
  if (verb == "list") {
    const bool in = arg(1) == "in";
    const std::string target = arg(2);
    Bottle out;
    for (const Route& r : routes()) {
      if (r.input != in) continue;
      const std::string& other = in ? r.from : r.to;
      if (target.empty()) {
        out.push_back(other);
      } else if (other == target) {
        describe(r, out);
      }
    }
    return out;
  }
  return {vocab("fail"), "send [help] for the admin commands"};
}

}  // namespace icv::hw::yarp
