// A pinhole camera with radial (k1, k2) and tangential (p1, p2) distortion, the model of iCub's
// icubEyes.ini files (the same as OpenCV's with k3 = 0).
//
// Pixels: u to the right, v down, in the raw (distorted) image unless a name says "ideal". Camera
// frame: z is the optical axis, x to the right, y down.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace icv::geometry {

struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;

  bool is_zero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0; }
};

class PinholeCamera {
 public:
  // Throws std::invalid_argument when a size or focal length is not positive or a value is not
  // finite.
  PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                Distortion distortion = {});

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const Distortion& distortion() const { return distortion_; }

  // The same camera for a stream of another resolution: fx, cx scale with width / width(), fy, cy
  // with height / height() (plain multiplication, as iCub's 640x480 files relate to the 320x240
  // ones); the distortion coefficients, defined on normalised coordinates, stay as they are.
  PinholeCamera scaled_to(int width, int height) const;
  // The same intrinsics with no distortion (for pixels that are already undistorted).
  PinholeCamera without_distortion() const;

  // Normalised coordinates (x/z, y/z) -> distorted normalised coordinates.
  Eigen::Vector2d distort_normalised(const Eigen::Vector2d& xn) const;
  // The inverse, by Newton's method. Throws std::domain_error when it does not converge or lands
  // on the folded branch of the polynomial (far outside any real image).
  Eigen::Vector2d undistort_normalised(const Eigen::Vector2d& xd) const;

  // Camera-frame point -> raw pixel; nullopt when the point is not in front (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  // Raw pixel -> the direction (x, y, 1) in the camera frame of the points that image there.
  Eigen::Vector3d back_project(const Eigen::Vector2d& pixel) const;

  // Raw pixel -> the pixel a distortion-free camera with the same fx, fy, cx, cy would see, and back.
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d distort_pixel(const Eigen::Vector2d& ideal_pixel) const;

  // Whether a pixel lies in the image, [0, width) x [0, height).
  bool contains(const Eigen::Vector2d& pixel) const;

 private:
  int width_;
  int height_;
  double fx_;
  double fy_;
  double cx_;
  double cy_;
  Distortion distortion_;
};

}  // namespace icv::geometry
