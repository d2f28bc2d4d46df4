// Winner-take-all with inhibition of return (IOR) over saliency maps, in image coordinates and,
// when the camera's pose is known, in the robot's root frame.
//
// Each winner inhibits a disk (radius 1/6 of the smaller image side, Itti et al. 1998) whose
// strength falls linearly from 1 to 0 over `ior_decay_s`, after which the location can win again.
// With a pose, the winner is also remembered as a 3D point (on its pixel's ray, at the depth a
// locator gives, e.g. stereo or a table plane, else at a default depth) and later views are
// inhibited where that point projects, so a head that has turned does not come back to the same
// object. Not thread-safe: one Attention per stream (e.g. per runtime stage).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "icv/geometry/camera.hpp"

namespace icv::saliency {

struct AttentionOptions {
  double ior_radius_fraction = 1.0 / 6.0;  // disk radius / min(image width, height)
  // Seconds until an inhibited location is fully eligible again (infinity: never).
  double ior_decay_s = 5.0;
  // No winner unless the inhibited map's maximum exceeds this (S of the Itti model is in [0, 1]; a
  // uniform image gives 0).
  double min_saliency = 0.0;
  // Depth (metres along the optical axis) of a winner's 3D point when no locator gives one.
  double default_depth_m = 0.6;
};

// Where the camera that took the image was: its model (at the image's resolution) and its pose in
// the root frame (root <- camera, e.g. icv::geometry::StereoView::pose(eye)).
struct ViewPose {
  geometry::PinholeCamera camera;
  Eigen::Isometry3d root_from_camera = Eigen::Isometry3d::Identity();
};

struct Winner {
  cv::Point2d pixel;      // in the image the map was computed from (sub-cell, by a parabola fit)
  cv::Point cell;         // the winning cell of the map
  float saliency = 0.0f;  // the map's value there (before inhibition)
  double time_s = 0.0;
  std::optional<Eigen::Vector3d> point;  // root frame, metres, when a pose was given
};

// One remembered inhibition.
struct Inhibition {
  std::optional<cv::Point2d> image_fraction;  // pixel / image size, when set from an image
  std::optional<Eigen::Vector3d> point;       // root frame, when set with a pose or as a point
  double time_s = 0.0;                        // when it was set
};

class Attention {
 public:
  // A winner's 3D point from its pixel (nullopt: use the default depth).
  using Locator = std::function<std::optional<Eigen::Vector3d>(const cv::Point2d& pixel)>;

  // Throws std::invalid_argument for a radius fraction outside (0, 1], a decay that is not
  // positive, a negative or non-finite floor or a depth that is not positive.
  explicit Attention(AttentionOptions options = {});

  const AttentionOptions& options() const { return options_; }

  // The most salient location of `map` (a saliency map of an image of `image_size`, any map size)
  // outside the current inhibition, which is then inhibited from `time_s` on. nullopt when nothing
  // exceeds min_saliency. Throws icv::InputError for an empty map, an empty image size or a map
  // that is not finite.
  std::optional<Winner> next_winner(const cv::Mat1f& map, cv::Size image_size, double time_s,
                                    const std::optional<ViewPose>& pose = std::nullopt,
                                    const Locator& locate = {});
  // The same without inhibiting it (e.g. to keep fixating while the target stays the best).
  std::optional<Winner> peek(const cv::Mat1f& map, cv::Size image_size, double time_s,
                             const std::optional<ViewPose>& pose = std::nullopt,
                             const Locator& locate = {}) const;

  // Inhibits a location from `time_s` on (a fixation chosen elsewhere, an object already learnt).
  void inhibit(const Winner& winner, cv::Size image_size);
  void inhibit_point(const Eigen::Vector3d& point_root, double time_s);

  // The map as the winner-take-all sees it at `time_s`: each cell multiplied by 1 - strength of
  // every disk covering it.
  cv::Mat1f inhibited(const cv::Mat1f& map, cv::Size image_size, double time_s,
                      const std::optional<ViewPose>& pose = std::nullopt) const;
  // The inhibition strength (0..1) of one entry at `time_s`.
  double strength(const Inhibition& entry, double time_s) const;

  const std::vector<Inhibition>& memory() const { return memory_; }
  void clear() { memory_.clear(); }

 private:
  void forget_expired(double time_s);

  AttentionOptions options_;
  std::vector<Inhibition> memory_;
};

}  // namespace icv::saliency
