#include "icv/pipeline/gaze_port.hpp"

#include <cgpip/dataset.hpp>
#include <icv/hw/yarp/gaze_commands.hpp>
#include <icv/hw/yarp/port.hpp>
#include <memory>

namespace icv {
namespace y = hw::yarp;

std::optional<GazeCommand> gaze_command(const nlohmann::json& line, double depth_m) {
  const auto t = line.find("target");
  if (t == line.end() || !t->is_object()) return std::nullopt;
  const bool tracking = t->value("source", std::string()) == "object";
  if (!t->value("new", false) && !tracking) return std::nullopt;
  const auto point = t->find("point");
  if (point != t->end() && point->is_array() && point->size() == 3) {
    return GazeCommand{
        GazeCommand::Kind::xd,
        y::gaze_xd_bottle((*point)[0].get<double>(), (*point)[1].get<double>(), (*point)[2].get<double>())};
  }
  const auto pixel = t->find("pixel");
  if (pixel == t->end() || !pixel->is_array() || pixel->size() != 2) return std::nullopt;
  return GazeCommand{GazeCommand::Kind::mono,
                     y::gaze_mono_bottle(t->value("eye", std::string("left")), (*pixel)[0].get<double>(),
                                         (*pixel)[1].get<double>(), depth_m)};
}

std::pair<std::string, std::string> gaze_port_names(const std::string& base) {
  std::string b = base;
  if (b.size() > 2 && b.compare(b.size() - 2, 2, ":o") == 0) b.resize(b.size() - 2);
  return {b + "/xd:o", b + "/mono:o"};
}

std::function<void(const nlohmann::json&)> make_gaze_publisher(const GazePortOptions& options) {
  const std::string what = "--gaze-port yarp:" + options.base;
  if (options.yarp_version != 3 && options.yarp_version != 4)
    throw icv::InputError(what + ": YARP version " + std::to_string(options.yarp_version) + " (3 or 4)");
  if (!(options.depth_m > 0.0)) throw icv::InputError("--gaze-depth: must be > 0 (metres)");
  struct Ports {
    std::unique_ptr<y::Port> xd, mono;
    y::TagSet tags;
    double depth_m;
  };
  auto ports = std::make_shared<Ports>();
  ports->tags = options.yarp_version == 4 ? y::TagSet::yarp4() : y::TagSet::yarp3();
  ports->depth_m = options.depth_m;
  const auto [xd_name, mono_name] = gaze_port_names(options.base);
  try {
    y::PortOptions po;
    po.server = y::find_name_server(options.server).address;
    po.log = options.log;
    po.name = xd_name;
    ports->xd = std::make_unique<y::Port>(po);
    po.name = mono_name;
    ports->mono = std::make_unique<y::Port>(po);
  } catch (const std::exception& e) {
    throw icv::InputError(what + ": " + e.what());
  }
  if (options.log) options.log(what + ": 3D targets on " + xd_name + ", pixel targets on " + mono_name);
  return [ports](const nlohmann::json& line) {
    const auto command = gaze_command(line, ports->depth_m);
    if (!command) return;
    // Stamped with the frame, as the detections are; write() never waits for readers.
    const y::Envelope stamp{line.value("frame", std::int64_t{0}), line.value("time", 0.0)};
    (command->kind == GazeCommand::Kind::xd ? ports->xd : ports->mono)
        ->write(command->bottle, stamp, ports->tags);
  };
}

}  // namespace icv
