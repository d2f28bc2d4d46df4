// A simulated recording: the scene, the robot's joints at every frame (true and as reported), where
// each object is, and for any frame the two rendered eyes with their exact ground truth.
//
// Everything random is drawn when the Simulator is built, in order, from the seed; rendering a frame
// is a pure function of the frame's index, so frames can be rendered in any order, on any number of
// threads, with the same bytes.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "icv/geometry/kinematics.hpp"
#include "icv/geometry/stereo.hpp"
#include "icv/sim/render.hpp"
#include "icv/sim/scene.hpp"

namespace icv::sim {

// What one eye sees of one object.
struct EyeTruth {
  std::optional<Eigen::Vector2d> projected;            // raw pixel of its 3D centre; nullopt behind the eye
  bool centre_in_image = false;                        // `projected` lies inside the image
  int area = 0;                                        // visible pixels (its mask)
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // of the mask, pixels (when area > 0)
  cv::Rect box;                                        // of the mask (when area > 0)
  int full_area = 0;                                   // pixels its silhouette covers, hidden or not
  cv::Rect full_box;
  bool truncated = false;  // the silhouette touches the image border (it may continue outside)
  // The share of its silhouette that other objects or the table hide.
  double occluded() const { return full_area > 0 ? 1.0 - static_cast<double>(area) / full_area : 0.0; }
};

struct ObjectTruth {
  Vec3 centre = Vec3::Zero();    // root frame, metres
  double distance = 0.0;         // from the midpoint of the two eyes
  std::array<EyeTruth, 2> eyes;  // left, right
};

struct FrameTruth {
  int frame = 0;
  double stamp = 0.0;  // seconds, as the recording carries it
  Joints joints;       // true
  Joints reported;     // as the encoder recordings carry them
  LightKey light;
  std::array<Eigen::Isometry3d, 2> eye_poses{Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  std::vector<ObjectTruth> objects;  // in the scene's order
  int target = -1;                   // teacher mode: the target position's id
};

struct SimFrame {
  FrameTruth truth;
  std::array<EyeRender, 2> eyes;  // left, right
};

// Teacher mode: one object is moved to a new position every `poses_per_target` frames, and seen
// from a new random pose at every frame, always whole (no occlusion, not cut by the border) in both
// eyes and at `distance` metres from the eyes.
struct TeacherOptions {
  std::string object;  // its name; empty: the first ball, else the first object
  int poses_per_target = 10;
  double min_distance = 0.4, max_distance = 0.6;
};

class Simulator {
 public:
  // Throws icv::InputError for a scene that fails validate(), a bad teacher object, or when no
  // pose sees the teacher's object.
  Simulator(Scene scene, int frames, std::uint64_t seed,
            std::optional<TeacherOptions> teacher = std::nullopt);
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Scene& scene() const { return scene_; }
  int frames() const { return frames_; }
  std::uint64_t seed() const { return seed_; }
  double stamp(int frame) const;
  int teacher_object() const { return teacher_object_; }  // -1 without teacher mode
  const std::optional<TeacherOptions>& teacher() const { return teacher_; }

  // The truth of a frame without rendering its images (masks: shade = false).
  SimFrame render(int frame, bool shade = true) const;

  // Encoder readings at `rate_hz`, independent of the frames as a robot's state ports are: the
  // first half a period after frame 0, the last before the recording ends; the joints at each
  // reading's instant (the motion between frames is linear), as reported (offsets, noise).
  // Throws icv::InputError in teacher mode, whose poses jump from frame to frame.
  struct EncoderSample {
    double stamp = 0.0;
    Joints reported;
  };
  std::vector<EncoderSample> encoder_stream(double rate_hz) const;

 private:
  std::vector<Solid> solids(int frame) const;
  FrameTruth pose_truth(int frame) const;
  void plan_teacher(const TeacherOptions& options);
  // Whether both eyes see all of `object` (rays cast only within `regions`, which must hold it).
  bool seen_whole(int frame, int object, const std::array<cv::Rect, 2>& regions) const;

  Scene scene_;
  int frames_;
  std::uint64_t seed_;
  geometry::EyeKinematics kinematics_;
  std::unique_ptr<Renderer> renderer_;
  std::vector<Joints> joints_;              // true, per frame
  std::vector<std::vector<Vec3>> centres_;  // per frame, per object
  std::vector<int> targets_;                // teacher: per frame
  int teacher_object_ = -1;
  std::optional<TeacherOptions> teacher_;
};

// Per-object mask truth of an eye's render (areas, centroids, boxes); `projected` is not set.
std::vector<EyeTruth> mask_truth(const EyeRender& render, std::size_t objects);

}  // namespace icv::sim
