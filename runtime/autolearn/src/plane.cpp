#include "plane.hpp"

#include <cmath>

#include "icv/stereo/disparity.hpp"

namespace icv::autolearn {

namespace {

// Least squares over the points within `tol` of `p` (p itself when fewer than 3).
Plane refit(const std::vector<cv::Point3f>& pts, const Plane& p, double tol) {
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atb(0, 0, 0);
  int n = 0;
  for (const auto& q : pts) {
    if (std::abs(q.z - p.at(q.x, q.y)) > tol) continue;
    const cv::Vec3d r(q.x, q.y, 1.0);
    ata += r * r.t();
    atb += r * static_cast<double>(q.z);
    ++n;
  }
  cv::Vec3d s;
  if (n < 3 || !cv::solve(ata, atb, s, cv::DECOMP_CHOLESKY)) return p;
  return {s[0], s[1], s[2]};
}

int inliers(const std::vector<cv::Point3f>& pts, const Plane& p, double tol) {
  int n = 0;
  for (const auto& q : pts) n += std::abs(q.z - p.at(q.x, q.y)) <= tol ? 1 : 0;
  return n;
}

}  // namespace

// The plane most of `pts` (x, y, disparity) lie on within `tol`: RANSAC over triples drawn by a
// generator of a fixed seed (the same points give the same plane), then least squares.
Plane fit_plane(const std::vector<cv::Point3f>& pts, double tol, int& best_inliers) {
  cv::RNG rng(0x7ab1e);
  Plane best;
  best_inliers = -1;
  const int n = static_cast<int>(pts.size());
  for (int it = 0; it < 200 && n >= 3; ++it) {
    const cv::Point3f &p = pts[rng.uniform(0, n)], &q = pts[rng.uniform(0, n)], &r = pts[rng.uniform(0, n)];
    const cv::Matx33d m(p.x, p.y, 1, q.x, q.y, 1, r.x, r.y, 1);
    cv::Vec3d s;
    if (std::abs(cv::determinant(m)) < 1e-6 || !cv::solve(m, cv::Vec3d(p.z, q.z, r.z), s)) continue;
    const Plane candidate{s[0], s[1], s[2]};
    const int k = inliers(pts, candidate, tol);
    if (k > best_inliers) {
      best_inliers = k;
      best = candidate;
    }
  }
  if (best_inliers < 3) return best;
  best = refit(pts, refit(pts, best, tol), tol);
  best_inliers = inliers(pts, best, tol);
  return best;
}

// The known disparities of `disparity` under `m`, every `step`-th in each direction.
std::vector<cv::Point3f> known_points(const cv::Mat1f& disparity, const cv::Mat1b& m, int step) {
  std::vector<cv::Point3f> pts;
  for (int y = 0; y < m.rows; y += step)
    for (int x = 0; x < m.cols; x += step)
      if (m(y, x) && stereo::known(disparity(y, x)))
        pts.emplace_back(static_cast<float>(x), static_cast<float>(y), disparity(y, x));
  return pts;
}

}  // namespace icv::autolearn
