#include "icv/world/remote_world.hpp"

#include <map>
#include <stdexcept>

namespace icv::world {
namespace yarp = hw::yarp;

namespace {

yarp::Bottle xyz(const Eigen::Vector3d& p) { return yarp::Bottle{p.x(), p.y(), p.z()}; }

yarp::Bottle box_list(const Box& b) { return yarp::Bottle{b.x, b.y, b.w, b.h}; }

std::runtime_error refused(const std::string& who, const yarp::Bottle& command, const yarp::Bottle& reply) {
  return std::runtime_error(who + ": \"" + yarp::to_text(command) + "\" was answered \"" +
                            yarp::to_text(reply) + "\"");
}

class MobeeWorld final : public RemoteWorld {
 public:
  MobeeWorld(Rpc rpc, MobeeOptions options) : rpc_(std::move(rpc)), options_(std::move(options)) {
    if (options_.shape != "sph" && options_.shape != "box" && options_.shape != "cyl")
      throw std::invalid_argument("MoBeE shape '" + options_.shape + "': expected sph, box or cyl");
  }
  std::string name() const override { return "MoBeE"; }

  void update(const ObjectState& s, Update u) override {
    auto it = remote_.find(s.name);
    if (it == remote_.end()) {
      const yarp::Bottle command = mobee_make(options_.shape, options_.size_m, s.position);
      const yarp::Bottle reply = rpc_(command);
      // MoBeE answers the name it gave the new object.
      if (reply.empty() || !reply[0].is(yarp::Type::string) || reply[0].as_string().empty())
        throw refused(name(), command, reply);
      it = remote_.emplace(s.name, Remote{reply[0].as_string(), s.position}).first;
      if (!options_.role.empty()) rpc_(yarp::Bottle{"def", it->second.name, options_.role});
      return;
    }
    if (u != Update::reacquired && (s.position - it->second.sent).norm() < options_.min_move_m) return;
    rpc_(mobee_set(it->second.name, s.position));
    it->second.sent = s.position;
  }

  void lost(const ObjectState& s) override {
    const auto it = remote_.find(s.name);
    if (!options_.remove_lost || it == remote_.end()) return;
    rpc_(yarp::Bottle{"rm", it->second.name});
    remote_.erase(it);
  }

 private:
  struct Remote {
    std::string name;
    Eigen::Vector3d sent;
  };
  Rpc rpc_;
  MobeeOptions options_;
  std::map<std::string, Remote> remote_;
};

class OpcWorld final : public RemoteWorld {
 public:
  OpcWorld(Rpc rpc, OpcOptions options) : rpc_(std::move(rpc)), options_(options) {}
  std::string name() const override { return "objectsPropertiesCollector"; }

  void update(const ObjectState& s, Update u) override {
    auto it = remote_.find(s.name);
    if (it == remote_.end()) {
      const yarp::Bottle command = opc_add(s);
      const yarp::Bottle reply = rpc_(command);
      const auto id = opc_id_from_reply(reply);
      if (!id) throw refused(name(), command, reply);
      remote_.emplace(s.name, Remote{*id, s.position});
      return;
    }
    if (u != Update::reacquired && (s.position - it->second.sent).norm() < options_.min_move_m) return;
    const yarp::Bottle command = opc_set(it->second.id, s);
    const yarp::Bottle reply = rpc_(command);
    if (reply.empty() || !reply[0].is(yarp::Type::vocab32) || reply[0].as_vocab32() != yarp::vocab32("ack"))
      throw refused(name(), command, reply);
    it->second.sent = s.position;
  }
  void lost(const ObjectState&) override {}  // the memory keeps what was seen; last_seen says when

 private:
  struct Remote {
    std::int32_t id;
    Eigen::Vector3d sent;
  };
  Rpc rpc_;
  OpcOptions options_;
  std::map<std::string, Remote> remote_;
};

}  // namespace

std::unique_ptr<RemoteWorld> make_mobee_world(Rpc rpc, MobeeOptions options) {
  return std::make_unique<MobeeWorld>(std::move(rpc), std::move(options));
}

std::unique_ptr<RemoteWorld> make_opc_world(Rpc rpc, OpcOptions options) {
  return std::make_unique<OpcWorld>(std::move(rpc), options);
}

yarp::Bottle mobee_make(const std::string& shape, double size_m, const Eigen::Vector3d& p) {
  yarp::Bottle b{"mk", shape};
  if (shape == "box") {
    for (int i = 0; i < 3; ++i) b.push_back(size_m);
  } else if (shape == "cyl") {
    b.push_back(size_m);
    b.push_back(size_m);
  } else {
    b.push_back(size_m);
  }
  for (int i = 0; i < 3; ++i) b.push_back(p[i]);
  return b;
}

yarp::Bottle mobee_set(const std::string& name, const Eigen::Vector3d& p) {
  return yarp::Bottle{"set", name, p.x(), p.y(), p.z()};
}

yarp::Bottle opc_properties(const ObjectState& s) {
  yarp::Bottle props{yarp::Bottle{"name", s.name}, yarp::Bottle{"position_3d", xyz(s.position)}};
  if (s.left) props.push_back(yarp::Bottle{"position_2d_left", box_list(*s.left)});
  if (s.right) props.push_back(yarp::Bottle{"position_2d_right", box_list(*s.right)});
  return props;
}

yarp::Bottle opc_add(const ObjectState& s) {
  return yarp::Bottle{yarp::Value::vocab32("add"), opc_properties(s)};
}

yarp::Bottle opc_set(std::int32_t id, const ObjectState& s) {
  yarp::Bottle props = opc_properties(s);
  props.items().erase(props.items().begin());  // the name does not change; the id says which
  props.items().insert(props.items().begin(), yarp::Value(yarp::Bottle{"id", id}));
  return yarp::Bottle{yarp::Value::vocab32("set"), props};
}

std::optional<std::int32_t> opc_id_from_reply(const yarp::Bottle& reply) {
  if (reply.size() < 2 || !reply[0].is(yarp::Type::vocab32) || reply[0].as_vocab32() != yarp::vocab32("ack"))
    return std::nullopt;
  // "(id K)" as the second item, or wrapped once more: "((id K))".
  const yarp::Value* v = &reply[1];
  if (v->is(yarp::Type::list) && v->as_list().size() == 1 && v->as_list()[0].is(yarp::Type::list))
    v = &v->as_list()[0];
  if (!v->is(yarp::Type::list)) return std::nullopt;
  const yarp::Bottle& pair = v->as_list();
  if (pair.size() != 2 || !pair[0].is(yarp::Type::string) || pair[0].as_string() != "id" ||
      !pair[1].is_integer())
    return std::nullopt;
  switch (pair[1].type()) {
    case yarp::Type::int8:
      return pair[1].as_int8();
    case yarp::Type::int16:
      return pair[1].as_int16();
    case yarp::Type::int32:
      return pair[1].as_int32();
    default:
      return static_cast<std::int32_t>(pair[1].as_int64());
  }
}

}  // namespace icv::world
