// Mirrors the world model into the iCub's own world models over a YARP RPC link:
//   MoBeE (/MoBeE/world):  "mk sph R X Y Z" (answers the new object's name, e.g. sph1), then
//                          "set NAME X Y Z" as the object moves (metres, root frame);
//   objectsPropertiesCollector (/<name>/rpc): "[add] ((name N) (position_3d (X Y Z)) ...)"
//                          answers "[ack] (id K)"; then "[set] ((id K) (position_3d (...)) ...)".
// Formats: ../shared/docs/icub-facts.md. The link is a function, so that the same code talks to a
// YARP port (the tcp carrier in hardware/yarp) or to anything else that answers Bottles.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <icv/hw/yarp/bottle.hpp>
#include <memory>
#include <string>

#include "icv/world/world_model.hpp"

namespace icv::world {

// Sends one command and returns the reply; throws std::runtime_error when the link is broken.
using Rpc = std::function<hw::yarp::Bottle(const hw::yarp::Bottle&)>;

// A remote world model the records are mirrored into. Throws std::runtime_error with the
// command and the reply when the remote refuses a command.
class RemoteWorld {
 public:
  virtual ~RemoteWorld() = default;
  virtual std::string name() const = 0;
  virtual void update(const ObjectState& s, Update u) = 0;  // created, updated or reacquired
  virtual void lost(const ObjectState& s) = 0;
};

struct MobeeOptions {
  std::string shape = "sph";  // sph, box or cyl
  double size_m = 0.04;       // the sphere's radius, the box's side, the cylinder's radius and height
  std::string role = "tgt";   // def NAME obs|tgt|gho after mk ("" to leave MoBeE's default)
  double min_move_m = 0.002;  // a "set" only when the position moved at least this much
  bool remove_lost = false;   // "rm NAME" when an object is lost
};
std::unique_ptr<RemoteWorld> make_mobee_world(Rpc rpc, MobeeOptions options = {});

struct OpcOptions {
  double min_move_m = 0.002;
};
std::unique_ptr<RemoteWorld> make_opc_world(Rpc rpc, OpcOptions options = {});

// The commands themselves.
hw::yarp::Bottle mobee_make(const std::string& shape, double size_m, const Eigen::Vector3d& p);
hw::yarp::Bottle mobee_set(const std::string& name, const Eigen::Vector3d& p);
// ((name N) (position_3d (X Y Z)) [(position_2d_left (X Y W H))] [(position_2d_right (...))])
hw::yarp::Bottle opc_properties(const ObjectState& s);
hw::yarp::Bottle opc_add(const ObjectState& s);
hw::yarp::Bottle opc_set(std::int32_t id, const ObjectState& s);
// The id of "[ack] (id K)"; nullopt for a [nack] or any other reply.
std::optional<std::int32_t> opc_id_from_reply(const hw::yarp::Bottle& reply);

}  // namespace icv::world
