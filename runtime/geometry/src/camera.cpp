#include "icv/geometry/camera.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace icv::geometry {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("camera: " + message);
}

void require_finite(const Eigen::Vector2d& v, const char* what) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(what) + " is not finite");
}

}  // namespace

PinholeCamera::PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                             Distortion distortion)
    : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy), distortion_(distortion) {
  require(width > 0 && height > 0,
          "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  require(std::isfinite(fx) && std::isfinite(fy) && fx > 0.0 && fy > 0.0,
          "focal lengths must be positive and finite");
  require(std::isfinite(cx) && std::isfinite(cy), "principal point must be finite");
  require(std::isfinite(distortion.k1) && std::isfinite(distortion.k2) && std::isfinite(distortion.p1) &&
              std::isfinite(distortion.p2),
          "distortion coefficients must be finite");
}

PinholeCamera PinholeCamera::scaled_to(int width, int height) const {
  require(width > 0 && height > 0,
          "target size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  const double sx = static_cast<double>(width) / width_;
  const double sy = static_cast<double>(height) / height_;
  return {width, height, fx_ * sx, fy_ * sy, cx_ * sx, cy_ * sy, distortion_};
}

PinholeCamera PinholeCamera::without_distortion() const { return {width_, height_, fx_, fy_, cx_, cy_}; }

Eigen::Vector2d PinholeCamera::distort_normalised(const Eigen::Vector2d& xn) const {
  const auto& [k1, k2, p1, p2] = distortion_;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Vector2d PinholeCamera::undistort_normalised(const Eigen::Vector2d& xd) const {
  require_finite(xd, "distorted point");
  if (distortion_.is_zero()) return xd;
  const auto& [k1, k2, p1, p2] = distortion_;
  // Newton on f(x) = distort(x) - xd: the plain fixed-point iteration (OpenCV's) converges slowly
  // near the image corners with iCub's strong barrel distortion (k1 about -0.4).
  Eigen::Vector2d x = xd;
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-12;  // normalised units: about 1e-9 px at f = 440
  for (int it = 0; it < kMaxIterations; ++it) {
    const double u = x.x(), v = x.y();
    const double r2 = u * u + v * v;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    const double dradial = 2.0 * k1 + 4.0 * k2 * r2;  // d(radial)/d(r2) * 2 (d r2/du = 2u)
    Eigen::Matrix2d j;
    j(0, 0) = radial + u * dradial * u + 2.0 * p1 * v + 6.0 * p2 * u;
    j(0, 1) = u * dradial * v + 2.0 * p1 * u + 2.0 * p2 * v;
    j(1, 0) = v * dradial * u + 2.0 * p1 * u + 2.0 * p2 * v;
    j(1, 1) = radial + v * dradial * v + 6.0 * p1 * v + 2.0 * p2 * u;
    const Eigen::Vector2d f = distort_normalised(x) - xd;
    const double det = j.determinant();
    if (!(det > 0.0)) break;  // folded or singular: no physical inverse here
    x -= j.inverse() * f;
    if (!x.allFinite()) break;
    if ((distort_normalised(x) - xd).norm() < kTolerance) return x;
  }
  std::ostringstream os;
  os << "undistortion did not converge for normalised point (" << xd.x() << ", " << xd.y()
     << "): outside the region where the distortion model can be inverted";
  throw std::domain_error(os.str());
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_cam) const {
  if (!p_cam.allFinite()) throw std::invalid_argument("point to project is not finite");
  if (!(p_cam.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d xd = distort_normalised(p_cam.head<2>() / p_cam.z());
  return Eigen::Vector2d(fx_ * xd.x() + cx_, fy_ * xd.y() + cy_);
}

Eigen::Vector3d PinholeCamera::back_project(const Eigen::Vector2d& pixel) const {
  require_finite(pixel, "pixel");
  const Eigen::Vector2d xn = undistort_normalised({(pixel.x() - cx_) / fx_, (pixel.y() - cy_) / fy_});
  return {xn.x(), xn.y(), 1.0};
}

Eigen::Vector2d PinholeCamera::undistort_pixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d ray = back_project(pixel);
  return {fx_ * ray.x() + cx_, fy_ * ray.y() + cy_};
}

Eigen::Vector2d PinholeCamera::distort_pixel(const Eigen::Vector2d& ideal_pixel) const {
  require_finite(ideal_pixel, "pixel");
  const Eigen::Vector2d xd =
      distort_normalised({(ideal_pixel.x() - cx_) / fx_, (ideal_pixel.y() - cy_) / fy_});
  return {fx_ * xd.x() + cx_, fy_ * xd.y() + cy_};
}

bool PinholeCamera::contains(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= 0.0 && pixel.y() >= 0.0 && pixel.x() < width_ && pixel.y() < height_;
}

}  // namespace icv::geometry
