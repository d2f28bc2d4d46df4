// icv-run --gaze-port yarp:/BASE: the gaze targets on two YARP output ports, in the forms the
// iCub's gaze controller reads on its streaming inputs (hw/yarp/gaze_commands.hpp):
//   BASE/xd:o    (x y z)        targets with a 3D point (root frame, metres): for /iKinGazeCtrl/xd:i
//   BASE/mono:o  (left u v z)   targets with only a pixel, z = GazePortOptions::depth_m: for
//                               /iKinGazeCtrl/mono:i
// (a trailing ":o" of BASE is dropped: yarp:/icv/gaze:o gives /icv/gaze/xd:o and /icv/gaze/mono:o).
// A target is sent when it is new, and every frame while a filter's object is tracked (its pixel
// or point moves with it); a held saliency target is not sent again, since its pixel was where it
// was when the head had not moved yet. Frames without a target send nothing.
#pragma once

#include <functional>
#include <icv/hw/yarp/bottle.hpp>
#include <icv/pipeline/gaze_sink.hpp>
#include <optional>
#include <string>

namespace icv {

struct GazePortOptions {
  std::string base;      // "/icv/gaze" (or "/icv/gaze:o")
  std::string server;    // the name server "HOST:PORT"; empty: yarp.conf, else 127.0.0.1:10000
  int yarp_version = 3;  // Bottle tags
  double depth_m = 1.0;  // z of pixel-only targets (what IGazeControl::lookAtMonoPixel assumes)
  std::function<void(const std::string&)> log;
  std::string label = "gaze-port";  // what messages call the port setting (icv-run: its flag)
};

struct GazeCommand {
  enum class Kind { xd, mono } kind;
  hw::yarp::Bottle bottle;
};

// What a target of make_gaze_sink's sends, or nullopt when it sends nothing.
std::optional<GazeCommand> gaze_command(const GazeTarget& target, double depth_m);

// The two port names for a base.
std::pair<std::string, std::string> gaze_port_names(const std::string& base);

// Opens and registers both ports; the function writes each target's command (GazeConfig::publish).
// Throws icv::InputError naming --gaze-port when a port cannot be registered.
GazePublisher make_gaze_publisher(const GazePortOptions& options);

}  // namespace icv
