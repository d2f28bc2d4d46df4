// The queries of iCub's gaze controller, for one robot pose: 3D point -> pixel in each eye, pixel +
// depth -> 3D, pixel pair -> 3D (triangulation with a residual), pixel ray with a plane.
//
// Pixels are raw image pixels (the cameras' distortion is applied when projecting and removed
// before any ray is cast); points are in the root frame, metres.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <vector>

#include "icv/geometry/calibration.hpp"
#include "icv/geometry/camera.hpp"
#include "icv/geometry/kinematics.hpp"

namespace icv::geometry {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit length
  Eigen::Vector3d at(double t) const { return origin + t * direction; }
};

// The points x with normal . x = offset.
struct Plane {
  Eigen::Vector3d normal;
  double offset = 0.0;
  // A horizontal plane at height z (root frame: z up), e.g. a table top.
  static Plane horizontal(double z) { return {Eigen::Vector3d::UnitZ(), z}; }
};

struct Triangulation {
  Eigen::Vector3d point;  // midpoint of the shortest segment between the two rays
  double residual;        // length of that segment (the distance between the rays), metres
  double range_left;      // distance along each ray from its camera centre to the segment's end
  double range_right;
};

// Midpoint triangulation of two rays; nullopt when they are (nearly) parallel or the closest
// points lie behind either origin.
std::optional<Triangulation> triangulate(const Ray& left, const Ray& right);
// The mean distance along the two rays of the lines' closest approach, signed: negative when they
// come closest behind the origins (diverging rays), 0 for parallel rays (they meet at infinity).
double closest_approach_along(const Ray& left, const Ray& right);

// A position for every pair of rays, given the distances at which the object can be (metres from
// the midpoint of the two origins): the triangulated point when the rays meet in front of both
// origins within [min_range, max_range]; otherwise (parallel, diverging, meeting behind an eye,
// nearer or farther than the range) the point at the rays' closest-approach range clamped into
// it, along their mean direction: parallel and diverging rays give max_range.
struct RangedPoint {
  Eigen::Vector3d point;
  bool clamped = false;  // not the rays' meeting point
  double residual = 0;   // distance between the rays where they meet (0 when clamped)
};
// Throws std::invalid_argument unless 0 < min_range <= max_range, both finite.
RangedPoint locate_within(const Ray& left, const Ray& right, double min_range, double max_range);

// Where a ray meets a plane; nullopt when it runs parallel to it or meets it behind its origin.
std::optional<Eigen::Vector3d> intersect(const Ray& ray, const Plane& plane);

// Both eyes at one pose: camera poses (root <- camera) and camera models.
class StereoView {
 public:
  StereoView(const Eigen::Isometry3d& left_pose, const Eigen::Isometry3d& right_pose, PinholeCamera left,
             PinholeCamera right);
  // The view of the robot at the given encoders, with the limits handled as the kinematics' policy
  // says (the violations are kept; see violations()).
  StereoView(const EyeKinematics& kinematics, const StereoCalibration& cameras, const Encoders& encoders);
  StereoView(const EyeKinematics& kinematics, const StereoCalibration& cameras,
             std::span<const double> torso_deg, std::span<const double> head_deg);

  const Eigen::Isometry3d& pose(Eye eye) const { return eye == Eye::left ? left_pose_ : right_pose_; }
  const PinholeCamera& camera(Eye eye) const { return eye == Eye::left ? left_camera_ : right_camera_; }
  const std::vector<LimitViolation>& violations() const { return violations_; }
  // Distance between the two camera centres, metres.
  double baseline() const;

  // Root-frame point -> raw pixel; nullopt when the point is behind the eye. (The pixel may lie
  // outside the image: see PinholeCamera::contains.)
  std::optional<Eigen::Vector2d> project(Eye eye, const Eigen::Vector3d& point) const;
  // The root-frame point at `depth` metres along the eye's optical axis (the camera-frame z, as
  // the gaze controller's get3DPoint takes it) that images at `pixel`. Throws std::invalid_argument
  // for a depth that is not positive and finite.
  Eigen::Vector3d point_at_depth(Eye eye, const Eigen::Vector2d& pixel, double depth) const;
  // The ray from the eye's centre through `pixel`, in the root frame.
  Ray ray(Eye eye, const Eigen::Vector2d& pixel) const;
  // Triangulates a blob seen at `left_pixel` and `right_pixel`.
  std::optional<Triangulation> triangulate(const Eigen::Vector2d& left_pixel,
                                           const Eigen::Vector2d& right_pixel) const;
  // Where the ray through `pixel` meets `plane`.
  std::optional<Eigen::Vector3d> intersect(Eye eye, const Eigen::Vector2d& pixel, const Plane& plane) const;

 private:
  Eigen::Isometry3d left_pose_;
  Eigen::Isometry3d right_pose_;
  PinholeCamera left_camera_;
  PinholeCamera right_camera_;
  std::vector<LimitViolation> violations_;
};

}  // namespace icv::geometry
