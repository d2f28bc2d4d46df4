// icv-run's gaze stage: from each frame's detections and saliency, the next fixation target.
//
// Exploring (the default), the target is the winner of the Itti-Koch saliency map of the eyes
// (both eyes' maps combined when stereo), with the blobs the filters found masked out (those
// objects are known already) and inhibition of return, so that successive targets visit
// different places; a target is held for `dwell_s` before attention moves on. Tracking a filter's
// object (`track`), the target is that object's largest blob while it is seen, its 3D position
// when the localiser gave one; while it is not seen, exploring goes on.
//
// It is a Sink because inhibition of return is state across frames: the maps are computed in
// prepare() (parallel), the choice is made in write() (frame order).
#pragma once

#include <functional>
#include <icv/pipeline/localisation_stage.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <icv/saliency/attention.hpp>
#include <icv/saliency/itti.hpp>
#include <icv/saliency/maps.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace icv {

// One frame's fixation target.
struct GazeTarget {
  enum class Source { saliency, object } source = Source::saliency;
  std::string name;  // object: the tracked filter's
  std::string eye = "left";
  cv::Point2d pixel;
  float saliency = 0.0f;             // saliency: the map's value at the winner
  std::optional<cv::Point3d> point;  // metres (the localiser's frame, or the root frame), when known
  bool fresh = false;                // not the target held or tracked at the frame before
};

// {"source": "saliency"|"object", "name" (object), "eye", "pixel": [u, v], "saliency" (saliency),
// "point": [x, y, z] or null, "new": fresh}.
nlohmann::json gaze_target_json(const GazeTarget& target);

// Told every frame's target (when there is one) with the frame's index and timestamp.
using GazePublisher = std::function<void(const GazeTarget& target, std::int64_t frame, double time)>;

struct GazeConfig {
  std::string file;  // JSON lines ("-": stdout; "": none)
  std::vector<std::string> filter_names;
  std::string track;     // a filter's name to follow, "" to explore only
  double dwell_s = 1.0;  // seconds a saliency target is held
  saliency::ModelOptions model;
  saliency::AttentionOptions attention;
  double centre_prior = 0.0;  // weight of the centre prior, 0..1
  bool mask_known = true;     // the filters' blobs are left out of the saliency map
  // The left camera's pose at a frame (root frame), for inhibition in the robot's frame; may be
  // empty, or return nullopt (no encoder reading near the frame).
  std::function<std::optional<saliency::ViewPose>(const FrameData&)> pose;
  // Called with every target (e.g. a YARP port in the gaze controller's format).
  GazePublisher publish;
};

// One line a frame: {"time", "frame", "target": gaze_target_json(...)} or {"time", "frame",
// "target": null, "reason": "..."}. Throws std::invalid_argument for options
// out of range, icv::InputError for a `track` name that is not a filter.
std::unique_ptr<Sink> make_gaze_sink(GazeConfig config);

// The left camera, scaled to `image_size`, and its pose in the root frame at `joints`.
saliency::ViewPose left_eye_view(const geometry::StereoCalibration& cameras,
                                 const geometry::EyeKinematics& kinematics, const Joints& joints,
                                 cv::Size image_size);

// GazeConfig::pose from the cameras and the encoder recordings the localiser uses: the left eye's
// camera (scaled to the frame) and pose at the readings nearest the frame's time.
std::function<std::optional<saliency::ViewPose>(const FrameData&)> left_eye_pose(
    geometry::StereoCalibration cameras, LocalisationConfig config);

}  // namespace icv
