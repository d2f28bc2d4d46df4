// The localisation stages of icv-run: for every filter with a blob in both eyes, the blob centres
// and the robot's pose of that moment give a 3D position, by triangulation through the iCub's
// kinematics (geometric) or by a model trained with icv-learn-loc.
#pragma once

#include <functional>
#include <icv/geometry/calibration.hpp>
#include <icv/geometry/kinematics.hpp>
#include <icv/hw/encoders.hpp>
#include <icv/localisation/localiser.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace icv {

struct LocalisationConfig {
  geometry::HeadVersion head_version = geometry::HeadVersion::v2;
  // Recordings (hw::EncoderLog) or live ports (hw::yarp::EncoderReader). Head: 6 values (neck
  // pitch, roll, yaw, eyes tilt, version, vergence); torso: 3 (yaw, roll, pitch), absent: all zero.
  std::shared_ptr<const hw::EncoderHistory> head;
  std::shared_ptr<const hw::EncoderHistory> torso;
  double encoder_tolerance = 0.05;  // seconds between a frame and its encoder reading
  // Seconds by which a frame's stamp is later than the instant its image was taken (exposure,
  // readout, grabbing); the joints are those of the stamp minus this.
  double camera_latency = 0.0;
  // Interpolate the readings either side of the frame's time (linear) or take the nearest one.
  hw::EncoderSync encoder_sync = hw::EncoderSync::linear;
  // Frames taken while a joint turns faster than this (deg/s), or when the speed is unknown, get no
  // position: images and encoders are not sampled at the same instant, and the pose of a moving
  // head is uncertain.
  double max_joint_speed = std::numeric_limits<double>::infinity();
  // The geometric stage's distances (metres from the eyes) at which objects can be: rays that do
  // not meet within them give the point at the clamped range (geometry::locate_within, "source":
  // "clamped"). Absent: such rays give no position.
  std::optional<std::pair<double, double>> working_range_m;
  std::vector<std::string> filter_names;
};

// The robot's joints at a moment, from the head's and torso's readings around `timestamp` (the
// torso all zero when there is no torso history).
struct Joints {
  std::vector<double> head;   // 6 values, degrees
  std::vector<double> torso;  // 3 values, degrees
  // The fastest joint's speed, deg/s (hw::EncoderSample::rate); absent when a history has fewer
  // than two readings within the tolerance.
  std::optional<double> speed_dps;
};
// The joints when the frame stamped `timestamp` was taken (config.camera_latency before it, by
// config.encoder_sync), or why there are none ("no head encoder reading within 0.050 s of the
// frame").
std::variant<Joints, std::string> joints_at(const LocalisationConfig& config, double timestamp);
// Throws icv::InputError ("--encoders: ...") when there is no head history or a history's width
// does not fit the iCub's chains.
void check_encoders(const LocalisationConfig& config);

// The histories of --encoders HEAD[,TORSO], each spec opened by `open` (e.g. hw::open_encoders:
// a recording or a yarp: port), checked by check_encoders.
using EncoderOpener = std::function<std::shared_ptr<const hw::EncoderHistory>(const std::string& spec)>;
LocalisationConfig encoder_config(const std::string& specs, geometry::HeadVersion version, double tolerance,
                                  const EncoderOpener& open);

// Sets FrameData::localisation[NAME] for every filter: the point (root frame, metres), frame
//   "root", source "triangulated" with residual_m (distance between the two rays), or "clamped"
//   (config.working_range_m) with the range_m it was clamped to, the blob centres left_px and
//   right_px, joint_speed_dps (when known); or no point and the reason when there is no position
//   to give (a blob missing in one eye, no encoder reading near the frame, a joint faster than
//   config.max_joint_speed, rays that do not meet in front and no working range). The detection
//   lines write it as position_json (sinks.hpp).
// Throws icv::InputError at construction when the encoder logs do not fit the chains.
// `cameras` at their own resolution: they are scaled to each frame's.
std::unique_ptr<Stage> make_localisation_stage(geometry::StereoCalibration cameras,
                                               LocalisationConfig config);

// The same with an icv-learn-loc model: its blob-centre columns get the blob centres (scaled to the
// model's training resolution), its encoder columns the readings; the point is its targets in
// metres (divided by the model's units per metre), in the model's frame (frame "model"), and
// source where the position came from (localisation::Source: "triangulated", "clamped", "hybrid",
// "learned").
// Throws icv::InputError naming `what` when the model needs an input icv-run cannot give or
// does not predict a 3D position.
std::unique_ptr<Stage> make_model_localisation_stage(localisation::Localiser model, LocalisationConfig config,
                                                     const std::string& what);

}  // namespace icv
