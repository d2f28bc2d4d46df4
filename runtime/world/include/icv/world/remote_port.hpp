// A remote world model behind a YARP RPC port, as icv-run's --world-port names it:
//   mobee:/MoBeE/world     MoBeE's world port (make_mobee_world)
//   opc:/NAME/rpc          an objectsPropertiesCollector (make_opc_world)
// The link is a hw::yarp::RpcClient (tcp, 'd' messages, as `yarp rpc` sends them). Opening
// connects and sends one harmless command, so that a port that is missing, does not answer, or
// refuses is found before the first frame: MoBeE "ls" (any reply will do), the collector
// "[ask] (all)" (it must answer [ack]).
#pragma once

#include <chrono>
#include <functional>
#include <icv/hw/yarp/rpc_client.hpp>
#include <memory>
#include <string>

#include "icv/world/remote_world.hpp"

namespace icv::world {

struct RemotePortOptions {
  std::string server;  // the name server "HOST:PORT"; empty: yarp.conf, else 127.0.0.1:10000
  std::string local_name = "/icv/world/rpc";  // our name in the connection's header
  std::chrono::milliseconds timeout{2000};
  MobeeOptions mobee;
  OpcOptions opc;
};

// Throws std::invalid_argument for a spec that is not KIND:/PORT (KIND mobee or opc), and
// std::runtime_error when the port cannot be reached or refuses the probe; both name the spec.
// The RemoteWorld's name() is the spec.
std::unique_ptr<RemoteWorld> open_remote_world(const std::string& spec, const RemotePortOptions& options);

// The probe commands.
hw::yarp::Bottle mobee_probe();
hw::yarp::Bottle opc_probe();

}  // namespace icv::world
