#include "icv/world/remote_port.hpp"

#include <stdexcept>

namespace icv::world {
namespace yarp = hw::yarp;

namespace {

// Names the remote by its spec ("mobee:/MoBeE/world"), so that errors say which flag's port.
class NamedRemote final : public RemoteWorld {
 public:
  NamedRemote(std::string spec, std::shared_ptr<yarp::RpcClient> client, std::unique_ptr<RemoteWorld> inner)
      : spec_(std::move(spec)), client_(std::move(client)), inner_(std::move(inner)) {}
  std::string name() const override { return spec_; }
  void update(const ObjectState& s, Update u) override { inner_->update(s, u); }
  void lost(const ObjectState& s) override { inner_->lost(s); }

 private:
  std::string spec_;
  std::shared_ptr<yarp::RpcClient> client_;  // kept alive for inner_'s Rpc
  std::unique_ptr<RemoteWorld> inner_;
};

}  // namespace

yarp::Bottle mobee_probe() { return yarp::Bottle{"ls"}; }
yarp::Bottle opc_probe() { return yarp::Bottle{yarp::Value::vocab32("ask"), yarp::Bottle{"all"}}; }

std::unique_ptr<RemoteWorld> open_remote_world(const std::string& spec, const RemotePortOptions& options) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  if (colon == std::string::npos || (kind != "mobee" && kind != "opc")) {
    throw std::invalid_argument("'" + spec + "': expected mobee:/PORT or opc:/PORT, e.g. mobee:/MoBeE/world");
  }
  const std::string port = spec.substr(colon + 1);
  if (port.size() < 2 || port.front() != '/' || port.find_first_of(" \t\r\n\"") != std::string::npos)
    throw std::invalid_argument("'" + spec + "': needs a port name after " + kind + ":, e.g. " +
                                (kind == "mobee" ? "mobee:/MoBeE/world" : "opc:/memory/rpc"));
  yarp::RpcOptions ro;
  ro.target = port;
  ro.local_name = options.local_name;
  ro.timeout = options.timeout;
  try {
    ro.server = yarp::find_name_server(options.server).address;
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + spec + "': " + e.what());
  }
  auto client = std::make_shared<yarp::RpcClient>(ro);
  const yarp::Bottle probe = kind == "mobee" ? mobee_probe() : opc_probe();
  yarp::Bottle reply;
  try {
    reply = client->call(probe);
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + spec + "': " + e.what());
  }
  if (kind == "opc" &&
      (reply.empty() || !reply[0].is(yarp::Type::vocab32) || reply[0].as_vocab32() != yarp::vocab32("ack"))) {
    throw std::runtime_error("'" + spec + "': \"" + yarp::to_text(probe) + "\" was answered \"" +
                             yarp::to_text(reply) + "\"");
  }
  Rpc rpc = [c = client.get()](const yarp::Bottle& command) { return c->call(command); };
  auto inner = kind == "mobee" ? make_mobee_world(std::move(rpc), options.mobee)
                               : make_opc_world(std::move(rpc), options.opc);
  return std::make_unique<NamedRemote>(spec, std::move(client), std::move(inner));
}

}  // namespace icv::world
