#include "icv/pipeline/gaze_port.hpp"

#include <cgpip/dataset.hpp>
#include <icv/hw/yarp/gaze_commands.hpp>
#include <icv/hw/yarp/port.hpp>
#include <memory>

namespace icv {
namespace y = hw::yarp;

std::optional<GazeCommand> gaze_command(const GazeTarget& target, double depth_m) {
  const bool tracking = target.source == GazeTarget::Source::object;
  if (!target.fresh && !tracking) return std::nullopt;
  if (target.point) {
    const cv::Point3d& p = *target.point;
    return GazeCommand{GazeCommand::Kind::xd, y::gaze_xd_bottle(p.x, p.y, p.z)};
  }
  return GazeCommand{GazeCommand::Kind::mono,
                     y::gaze_mono_bottle(target.eye, target.pixel.x, target.pixel.y, depth_m)};
}

std::pair<std::string, std::string> gaze_port_names(const std::string& base) {
  std::string b = base;
  if (b.size() > 2 && b.compare(b.size() - 2, 2, ":o") == 0) b.resize(b.size() - 2);
  return {b + "/xd:o", b + "/mono:o"};
}

GazePublisher make_gaze_publisher(const GazePortOptions& options) {
  const std::string what = options.label + " yarp:" + options.base;
  if (options.yarp_version != 3 && options.yarp_version != 4)
    throw icv::InputError(what + ": YARP version " + std::to_string(options.yarp_version) + " (3 or 4)");
  if (!(options.depth_m > 0.0))
    throw icv::SettingError({icv::Setting{"gaze-depth"}, ": must be > 0 (metres)"});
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
  return [ports](const GazeTarget& target, std::int64_t frame, double time) {
    const auto command = gaze_command(target, ports->depth_m);
    if (!command) return;
    // Stamped with the frame, as the detections are; write() never waits for readers.
    const y::Envelope stamp{frame, time};
    (command->kind == GazeCommand::Kind::xd ? ports->xd : ports->mono)
        ->write(command->bottle, stamp, ports->tags);
  };
}

}  // namespace icv
