#include "icv/geometry/stereo.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace icv::geometry {
namespace {

// Rays closer to parallel than this (the squared sine of the angle between them) cannot be
// triangulated: an angle of 1e-6 rad, a point some 70 km away for the iCub's 68 mm baseline.
constexpr double kParallel = 1e-12;

void require_finite(const Eigen::Vector2d& pixel) {
  if (!pixel.allFinite()) throw std::invalid_argument("pixel is not finite");
}

}  // namespace

std::optional<Triangulation> triangulate(const Ray& left, const Ray& right) {
  // Closest points left.at(s), right.at(t): the segment between them is perpendicular to both.
  const Eigen::Vector3d w = left.origin - right.origin;
  const double b = left.direction.dot(right.direction);
  const double d = left.direction.dot(w);
  const double e = right.direction.dot(w);
  const double denom = 1.0 - b * b;
  if (denom < kParallel) return std::nullopt;
  const double s = (b * e - d) / denom;
  const double t = (e - b * d) / denom;
  if (!(s > 0.0 && t > 0.0)) return std::nullopt;
  const Eigen::Vector3d pl = left.at(s);
  const Eigen::Vector3d pr = right.at(t);
  return Triangulation{(pl + pr) / 2.0, (pl - pr).norm(), s, t};
}

double closest_approach_along(const Ray& left, const Ray& right) {
  const Eigen::Vector3d w = left.origin - right.origin;
  const double b = left.direction.dot(right.direction);
  const double d = left.direction.dot(w), e = right.direction.dot(w);
  const double denom = 1.0 - b * b;
  return denom > kParallel ? ((b * e - d) + (e - b * d)) / (2.0 * denom) : 0.0;
}

RangedPoint locate_within(const Ray& left, const Ray& right, double min_range, double max_range) {
  if (!(min_range > 0.0 && min_range <= max_range && std::isfinite(max_range))) {
    throw std::invalid_argument("working range: expected 0 < min <= max, finite");
  }
  const Eigen::Vector3d origin = (left.origin + right.origin) / 2.0;
  if (const auto t = triangulate(left, right)) {
    const double range = (t->point - origin).norm();
    if (range >= min_range && range <= max_range) return {t->point, false, t->residual};
  }
  const double along = closest_approach_along(left, right);
  const double inverse = along > 0.0 ? 1.0 / along : 0.0;  // behind or parallel: the far end
  const double range = 1.0 / std::clamp(inverse, 1.0 / max_range, 1.0 / min_range);
  Eigen::Vector3d direction = left.direction + right.direction;
  // Opposite rays have no mean direction: the left one's is as good as any.
  direction = direction.norm() > 1e-9 ? direction.normalized() : left.direction;
  return {origin + range * direction, true, 0.0};
}

std::optional<Eigen::Vector3d> intersect(const Ray& ray, const Plane& plane) {
  if (!plane.normal.allFinite() || !std::isfinite(plane.offset) || plane.normal.norm() == 0.0) {
    throw std::invalid_argument("plane: normal must be finite and non-zero, offset finite");
  }
  const double along = plane.normal.dot(ray.direction);
  if (std::abs(along) < 1e-12 * plane.normal.norm()) return std::nullopt;
  const double t = (plane.offset - plane.normal.dot(ray.origin)) / along;
  if (!(t > 0.0)) return std::nullopt;
  return ray.at(t);
}

StereoView::StereoView(const Eigen::Isometry3d& left_pose, const Eigen::Isometry3d& right_pose,
                       PinholeCamera left, PinholeCamera right)
    : left_pose_(left_pose),
      right_pose_(right_pose),
      left_camera_(std::move(left)),
      right_camera_(std::move(right)) {
  if (!left_pose.matrix().allFinite() || !right_pose.matrix().allFinite()) {
    throw std::invalid_argument("camera pose is not finite");
  }
}

StereoView::StereoView(const EyeKinematics& kinematics, const StereoCalibration& cameras,
                       const Encoders& encoders)
    : StereoView(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), cameras.left, cameras.right) {
  EyePoses poses = kinematics.eye_poses(encoders);
  left_pose_ = poses.left;
  right_pose_ = poses.right;
  violations_ = std::move(poses.violations);
}

StereoView::StereoView(const EyeKinematics& kinematics, const StereoCalibration& cameras,
                       std::span<const double> torso_deg, std::span<const double> head_deg)
    : StereoView(kinematics, cameras, Encoders::from(torso_deg, head_deg)) {}

double StereoView::baseline() const { return (left_pose_.translation() - right_pose_.translation()).norm(); }

std::optional<Eigen::Vector2d> StereoView::project(Eye eye, const Eigen::Vector3d& point) const {
  if (!point.allFinite()) throw std::invalid_argument("point to project is not finite");
  return camera(eye).project(pose(eye).inverse() * point);
}

Eigen::Vector3d StereoView::point_at_depth(Eye eye, const Eigen::Vector2d& pixel, double depth) const {
  require_finite(pixel);
  if (!std::isfinite(depth) || !(depth > 0.0)) {
    throw std::invalid_argument("depth must be positive and finite, got " + std::to_string(depth));
  }
  return pose(eye) * (camera(eye).back_project(pixel) * depth);
}

Ray StereoView::ray(Eye eye, const Eigen::Vector2d& pixel) const {
  require_finite(pixel);
  const Eigen::Isometry3d& p = pose(eye);
  return {p.translation(), (p.linear() * camera(eye).back_project(pixel)).normalized()};
}

std::optional<Triangulation> StereoView::triangulate(const Eigen::Vector2d& left_pixel,
                                                     const Eigen::Vector2d& right_pixel) const {
  return geometry::triangulate(ray(Eye::left, left_pixel), ray(Eye::right, right_pixel));
}

std::optional<Eigen::Vector3d> StereoView::intersect(Eye eye, const Eigen::Vector2d& pixel,
                                                     const Plane& plane) const {
  return geometry::intersect(ray(eye, pixel), plane);
}

}  // namespace icv::geometry
