// Planes fitted to disparities (x, y, d) for the depth checks of region.cpp (issue 20). Private.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace icv::autolearn {

// A plane d = a x + b y + c.
struct Plane {
  double a = 0, b = 0, c = 0;
  double at(double x, double y) const { return a * x + b * y + c; }
};

// The plane most of `pts` (x, y, disparity) lie on within `tol`: RANSAC over triples drawn by a
// generator of a fixed seed (the same points give the same plane), then least squares;
// `best_inliers` receives how many lie on it.
Plane fit_plane(const std::vector<cv::Point3f>& pts, double tol, int& best_inliers);

// The known disparities of `disparity` under `m`, every `step`-th in each direction.
std::vector<cv::Point3f> known_points(const cv::Mat1f& disparity, const cv::Mat1b& m, int step);

}  // namespace icv::autolearn
