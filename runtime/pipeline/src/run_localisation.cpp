// build_pipeline's localisation stage and gaze sink (run_parts.hpp).
#include <cmath>
#include <icv/base/files.hpp>
#include <icv/pipeline/gaze_port.hpp>
#include <icv/pipeline/gaze_sink.hpp>
#include <optional>
#include <stdexcept>

#include "run_parts.hpp"

namespace icv {

std::optional<std::pair<double, double>> parse_working_range(const std::string& text,
                                                             const std::string& label) {
  if (text == "off") return std::nullopt;
  const auto bad = [&] {
    return InputError(label + " '" + text + "': expected MIN,MAX metres with 0 < MIN <= MAX, or off");
  };
  const auto comma = text.find(',');
  if (comma == std::string::npos) throw bad();
  double lo = 0, hi = 0;
  try {
    std::size_t used_lo = 0, used_hi = 0;
    lo = std::stod(text.substr(0, comma), &used_lo);
    hi = std::stod(text.substr(comma + 1), &used_hi);
    if (used_lo != comma || used_hi != text.size() - comma - 1) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!(lo > 0.0 && lo <= hi && std::isfinite(hi))) throw bad();
  return std::make_pair(lo, hi);
}

namespace run_parts {
namespace {

// The encoders HEAD[,TORSO] and how a frame's joints are found, as the localiser and the gaze
// sink's pose use them.
LocalisationConfig encoder_settings(const RunConfig& c, const EncoderOpener& open) {
  LocalisationConfig config =
      encoder_config(c.encoders, c.head_version == 1 ? geometry::HeadVersion::v1 : geometry::HeadVersion::v2,
                     c.encoder_tolerance, open);
  try {
    config.encoder_sync = hw::parse_encoder_sync(c.encoder_sync);
  } catch (const std::invalid_argument& e) {
    throw InputError(c.label("encoder-sync") + " " + e.what());
  }
  config.max_joint_speed = c.max_joint_speed;
  config.camera_latency = c.camera_latency;
  config.working_range_m = parse_working_range(c.working_range, c.label("working-range"));
  return config;
}

}  // namespace

std::unique_ptr<Stage> make_localisation(const RunConfig& c, bool stereo,
                                         const std::vector<std::string>& names, const EncoderOpener& open) {
  const std::string localiser = c.label("localiser");
  const bool geometric = c.localiser == "geometric";
  if (!geometric && c.localiser.rfind("model:", 0) != 0)
    throw InputError(localiser + " '" + c.localiser + "': expected geometric or model:MODEL.json");
  if (!stereo)
    throw InputError(localiser + " needs both eyes (" + c.label("left") + " and " + c.label("right") + ")");
  // A model carries its cameras; it is read first so that a bad model is the error reported.
  std::optional<localisation::Localiser> model;
  const std::string model_file = geometric ? "" : c.localiser.substr(6);
  if (!geometric) {
    if (model_file.empty()) throw InputError(localiser + " model: needs a file, model:MODEL.json");
    model = localisation::Localiser::from_json(read_json_file(model_file, localiser),
                                               localiser + " " + model_file);
  }
  if (geometric && c.calibration.empty())
    throw InputError(localiser + " geometric needs " + c.label("calibration") + " icubEyes.ini");
  if (c.encoders.empty())
    throw InputError(localiser + " needs " + c.label("encoders") + " datadumper:HEAD[,datadumper:TORSO]");
  LocalisationConfig config = encoder_settings(c, open);
  config.filter_names = names;
  if (model)
    return make_model_localisation_stage(std::move(*model), std::move(config), localiser + " " + model_file);
  return make_localisation_stage(geometry::read_icub_eyes_ini(c.calibration), std::move(config));
}

std::unique_ptr<Sink> make_gaze(const RunConfig& c, bool stereo, const std::vector<std::string>& names,
                                const EncoderOpener& open,
                                const std::function<void(const std::string&)>& log) {
  GazeConfig gaze;
  gaze.file = c.gaze;
  gaze.filter_names = names;
  gaze.track = c.gaze_track;
  gaze.dwell_s = c.gaze_dwell;
  gaze.centre_prior = c.gaze_prior;
  gaze.attention.min_saliency = c.gaze_floor;
  gaze.attention.ior_decay_s = c.gaze_ior_decay;
  // With the robot's pose, visited places are remembered in its root frame.
  if (stereo && !c.calibration.empty() && !c.encoders.empty())
    gaze.pose = left_eye_pose(geometry::read_icub_eyes_ini(c.calibration), encoder_settings(c, open));
  if (!c.gaze_port.empty()) {
    if (c.gaze_port.rfind("yarp:/", 0) != 0 || c.gaze_port.size() < 7)
      throw InputError(c.label("gaze-port") + " '" + c.gaze_port +
                       "': expected yarp:/PORT, e.g. yarp:/icv/gaze");
    gaze.publish = make_gaze_publisher(
        {c.gaze_port.substr(5), c.yarp_server, c.yarp_version, c.gaze_depth, log, c.label("gaze-port")});
  }
  return make_gaze_sink(std::move(gaze));
}

}  // namespace run_parts
}  // namespace icv
