// Stand-ins for the iCub's world models, built from the project's own Port (its RPC responder),
// registered on the tests' name server: MoBeE's /MoBeE/world and an objectsPropertiesCollector.
// Each keeps the commands it got, in their text form (shortest floats), and answers as icub-facts.md
// describes.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "icv/hw/yarp/port.hpp"

namespace yarp_test {

class FakeWorldServer {
 public:
  std::vector<std::string> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  std::vector<icv::hw::yarp::Bottle> bottles() const {
    std::lock_guard lock(mutex_);
    return bottles_;
  }
  void refuse(bool yes) {
    std::lock_guard lock(mutex_);
    refuse_ = yes;
  }
  // Answers the first n commands as usual and refuses the later ones.
  void refuse_after(int n) {
    std::lock_guard lock(mutex_);
    refuse_after_ = n;
  }
  const icv::hw::yarp::Port& port() const { return *port_; }

 protected:
  void open(const std::string& name, int name_server_port) {
    icv::hw::yarp::PortOptions o;
    o.name = name;
    o.server = {"127.0.0.1", name_server_port};
    port_ = std::make_unique<icv::hw::yarp::Port>(
        o, icv::hw::yarp::Port::Handler{}, icv::hw::yarp::Port::RouteHandler{},
        [this](const icv::hw::yarp::Bottle& command, const std::string&) {
          std::lock_guard lock(mutex_);
          commands_.push_back(
              icv::hw::yarp::to_text(command, {icv::hw::yarp::TextOptions::Floats::shortest}));
          bottles_.push_back(command);
          return answer(command);
        });
  }
  virtual icv::hw::yarp::Bottle answer(const icv::hw::yarp::Bottle& command) = 0;  // mutex_ held

  mutable std::mutex mutex_;
  std::vector<std::string> commands_;
  std::vector<icv::hw::yarp::Bottle> bottles_;
  bool refuse_ = false;
  int refuse_after_ = -1;
  bool refusing() const {
    return refuse_ || (refuse_after_ >= 0 && commands_.size() > std::size_t(refuse_after_));
  }
  std::unique_ptr<icv::hw::yarp::Port> port_;  // last: closed before the rest goes
};

// MoBeE: "mk sph R X Y Z" answers the new object's name (sph1, sph2...), "ls" the names.
class FakeMobee final : public FakeWorldServer {
 public:
  explicit FakeMobee(int name_server_port, const std::string& name = "/MoBeE/world") {
    open(name, name_server_port);
  }
  ~FakeMobee() { port_.reset(); }

 private:
  icv::hw::yarp::Bottle answer(const icv::hw::yarp::Bottle& c) override {
    namespace y = icv::hw::yarp;
    const std::string verb = !c.empty() && c[0].is(y::Type::string) ? c[0].as_string() : "";
    if (verb == "mk" && c.size() >= 2) {
      const std::string name = c[1].as_string() + std::to_string(++made_);
      names_.push_back(name);
      return {name};
    }
    if (verb == "ls") {
      y::Bottle names;
      for (const auto& n : names_) names.push_back(n);
      return names;
    }
    if (verb == "def" || verb == "set" || verb == "rm") return {"ok"};
    return {"unknown", "command"};
  }
  int made_ = 0;
  std::vector<std::string> names_;
};

// objectsPropertiesCollector: "[add] (props)" answers "[ack] (id K)"; "[set] ((id K) ...)"
// "[ack]" for a known id, "[nack]" otherwise; "[ask] (all)" "[ack] (id (K...))". Refusing, it
// answers "[nack]" to everything.
class FakeOpc final : public FakeWorldServer {
 public:
  explicit FakeOpc(int name_server_port, const std::string& name = "/memory/rpc") {
    open(name, name_server_port);
  }
  ~FakeOpc() { port_.reset(); }

 private:
  icv::hw::yarp::Bottle answer(const icv::hw::yarp::Bottle& c) override {
    namespace y = icv::hw::yarp;
    const auto ack = y::Value::vocab32("ack"), nack = y::Value::vocab32("nack");
    if (refusing() || c.empty() || !c[0].is(y::Type::vocab32)) return {nack};
    const std::string verb = y::vocab_text(c[0].as_vocab32());
    if (verb == "add") {
      ids_.push_back(next_id_);
      return {ack, y::Bottle{"id", next_id_++}};
    }
    if (verb == "set" && c.size() == 2) {
      const y::Bottle& props = c[1].as_list();
      const auto id = props.empty() ? -1 : props[0].as_list()[1].to_integer();
      for (int known : ids_) {
        if (known == id) return {ack};
      }
      return {nack};
    }
    if (verb == "ask") {
      y::Bottle ids;
      for (int id : ids_) ids.push_back(id);
      return {ack, y::Bottle{"id", ids}};
    }
    return {nack};
  }
  int next_id_ = 7;
  std::vector<int> ids_;
};

}  // namespace yarp_test
