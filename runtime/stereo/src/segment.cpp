#include "icv/stereo/segment.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "icv/base/error.hpp"

namespace icv::stereo {
namespace {

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

SegmentResult failed(SegmentResult r, SegmentFailure failure, const std::string& reason) {
  r.ok = false;
  r.failure = failure;
  r.reason = reason;
  r.training_mask.release();
  return r;
}

std::string number(double v) {
  std::ostringstream s;
  s << std::lround(v);
  return s.str();
}

}  // namespace

const char* to_string(SegmentFailure failure) {
  switch (failure) {
    case SegmentFailure::none:
      return "none";
    case SegmentFailure::no_features:
      return "no_features";
    case SegmentFailure::no_matches:
      return "no_matches";
    case SegmentFailure::no_cluster:
      return "no_cluster";
    case SegmentFailure::cluster_too_small:
      return "cluster_too_small";
    case SegmentFailure::no_background:
      return "no_background";
  }
  return "unknown";
}

std::vector<Cluster> cluster_matches(const std::vector<StereoMatch>& matches, const ClusterOptions& options) {
  const int n = static_cast<int>(matches.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return matches[static_cast<std::size_t>(a)].similarity > matches[static_cast<std::size_t>(b)].similarity;
  });
  std::vector<char> assigned(static_cast<std::size_t>(n), 0);
  const double r2 = options.link_radius * options.link_radius;
  std::vector<Cluster> clusters;
  for (int seed : order) {
    if (assigned[static_cast<std::size_t>(seed)]) continue;
    Cluster c;
    double sum = 0.0;
    std::deque<int> queue{seed};
    assigned[static_cast<std::size_t>(seed)] = 1;
    while (!queue.empty()) {
      const int m = queue.front();
      queue.pop_front();
      const StereoMatch& a = matches[static_cast<std::size_t>(m)];
      c.members.push_back(m);
      sum += a.disparity;
      const double mean = sum / static_cast<double>(c.members.size());
      for (int j : order) {
        if (assigned[static_cast<std::size_t>(j)]) continue;
        const StereoMatch& b = matches[static_cast<std::size_t>(j)];
        const double dx = b.left_point.x - a.left_point.x, dy = b.left_point.y - a.left_point.y;
        if (dx * dx + dy * dy > r2) continue;
        if (std::abs(b.disparity - a.disparity) > options.link_disparity) continue;
        if (std::abs(b.disparity - mean) > options.cluster_disparity) continue;
        assigned[static_cast<std::size_t>(j)] = 1;
        queue.push_back(j);
      }
    }
    c.mean_disparity = static_cast<float>(sum / static_cast<double>(c.members.size()));
    clusters.push_back(std::move(c));
  }
  return clusters;
}

cv::Mat1b make_training_mask(cv::Size size, const std::vector<cv::Point>& object_polygon, cv::Rect rough) {
  cv::Mat1b mask(size, static_cast<unsigned char>(0));
  mask(rough & cv::Rect(0, 0, size.width, size.height)).setTo(128);
  if (!object_polygon.empty()) {
    const std::vector<std::vector<cv::Point>> polys{object_polygon};
    cv::fillPoly(mask, polys, cv::Scalar(255));
  }
  return mask;
}

namespace {

void check_pair(const cv::Mat& left, const cv::Mat& right, cv::Point fixation) {
  if (left.empty() || right.empty()) throw icv::InputError("stereo pair: an image is empty");
  if (left.size() != right.size()) {
    throw icv::InputError("stereo pair: the left image is " + size_text(left) + " but the right is " +
                          size_text(right) + "; they must be the same size");
  }
  if (left.type() != right.type()) throw icv::InputError("stereo pair: the two images differ in type");
  if (left.depth() != CV_8U || (left.channels() != 1 && left.channels() != 3)) {
    throw icv::InputError("stereo pair: the images must be 8-bit with 1 or 3 channels");
  }
  if (!cv::Rect(0, 0, left.cols, left.rows).contains(fixation)) {
    throw icv::InputError("fixation (" + std::to_string(fixation.x) + ", " + std::to_string(fixation.y) +
                          ") lies outside the " + size_text(left) + " image");
  }
}

// Shrinks both images to `working_width` when they are wider; returns the scale factor (1: not).
double shrink_to_working_width(cv::Mat& l, cv::Mat& r, int working_width) {
  if (!(working_width > 0 && l.cols > working_width)) return 1.0;
  const double f = static_cast<double>(working_width) / l.cols;
  const cv::Size size(working_width, std::max(1, static_cast<int>(std::lround(l.rows * f))));
  cv::Mat small_l, small_r;
  cv::resize(l, small_l, size, 0, 0, cv::INTER_AREA);
  cv::resize(r, small_r, size, 0, 0, cv::INTER_AREA);
  l = small_l;
  r = small_r;
  return f;
}

// The match whose left point (scaled by `inv` to input pixels) is nearest to `fix`, and its
// distance; -1 when there is none.
int nearest_match(const std::vector<StereoMatch>& matches, float inv, cv::Point2f fix,
                  double& nearest_distance) {
  int nearest = -1;
  for (int i = 0; i < static_cast<int>(matches.size()); ++i) {
    const cv::Point2f p = matches[static_cast<std::size_t>(i)].left_point * inv - fix;
    const double d = std::hypot(static_cast<double>(p.x), static_cast<double>(p.y));
    if (d < nearest_distance) {
      nearest_distance = d;
      nearest = i;
    }
  }
  return nearest;
}

}  // namespace

SegmentResult segment_at(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                         const SegmentOptions& options) {
  check_pair(left, right, fixation);

  // Shrink to the working width: the options' pixels are those, and it bounds the cost.
  cv::Mat l = left, r = right;
  const double f = shrink_to_working_width(l, r, options.working_width);

  SegmentResult res;
  const Features lf = detect_features(l, options.features);
  const Features rf = detect_features(r, options.features);
  res.left_features = static_cast<int>(lf.keypoints.size());
  res.right_features = static_cast<int>(rf.keypoints.size());
  if (lf.keypoints.empty() || rf.keypoints.empty()) {
    return failed(res, SegmentFailure::no_features,
                  std::string("no usable FAST corners in the ") + (lf.keypoints.empty() ? "left" : "right") +
                      " image (an empty or textureless scene)");
  }
  const std::vector<StereoMatch> matches = match_features(lf, rf, options.matching);
  res.matches = static_cast<int>(matches.size());
  if (matches.empty()) {
    return failed(res, SegmentFailure::no_matches,
                  "no feature matched between the eyes (" + std::to_string(res.left_features) + " left, " +
                      std::to_string(res.right_features) + " right corners)");
  }
  const std::vector<Cluster> clusters = cluster_matches(matches, options.clustering);
  res.clusters = static_cast<int>(clusters.size());

  // The cluster at the fixation: that of the match nearest to it. (Not the cluster whose hull holds
  // it: the background's hull surrounds every object in front of it.) A stray mismatch there makes
  // a small cluster, reported as too small: a skipped object, never a wrong one.
  const auto inv = static_cast<float>(1.0 / f);
  const cv::Point2f fix(static_cast<float>(fixation.x), static_cast<float>(fixation.y));
  double nearest_distance = std::numeric_limits<double>::infinity();
  const int nearest = nearest_match(matches, inv, fix, nearest_distance);
  res.fixation_distance = nearest_distance;
  if (nearest_distance > options.max_fixation_distance) {
    return failed(res, SegmentFailure::no_cluster,
                  "no matched feature within " + number(options.max_fixation_distance) +
                      " px of the fixation (the nearest is " + number(nearest_distance) + " px away)");
  }
  std::vector<int> cluster_of(matches.size(), -1);
  for (int c = 0; c < static_cast<int>(clusters.size()); ++c) {
    for (int m : clusters[static_cast<std::size_t>(c)].members) cluster_of[static_cast<std::size_t>(m)] = c;
  }
  const Cluster& chosen = clusters[static_cast<std::size_t>(cluster_of[static_cast<std::size_t>(nearest)])];

  // Report it in input pixels whatever happens next.
  std::vector<cv::Point2f> points;
  std::vector<float> disparities;
  for (int m : chosen.members) {
    StereoMatch s = matches[static_cast<std::size_t>(m)];
    s.left_point *= static_cast<float>(1.0 / f);
    s.right_point *= static_cast<float>(1.0 / f);
    s.disparity = s.left_point.x - s.right_point.x;
    points.push_back(s.left_point);
    disparities.push_back(s.disparity);
    res.cluster.push_back(s);
  }
  std::nth_element(disparities.begin(), disparities.begin() + static_cast<long>(disparities.size() / 2),
                   disparities.end());
  res.disparity = disparities[disparities.size() / 2];
  const cv::Rect image(0, 0, left.cols, left.rows);
  res.object = cv::boundingRect(points) & image;
  res.rough = cv::Rect(res.object.x - options.margin, res.object.y - options.margin,
                       res.object.width + 2 * options.margin, res.object.height + 2 * options.margin) &
              image;
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  const double area = hull.size() >= 3 ? cv::contourArea(hull) : 0.0;
  for (const cv::Point2f& p : hull) {
    res.hull.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  }
  res.fixation_inside = hull.size() >= 3 && cv::pointPolygonTest(hull, fix, false) >= 0;

  const int n = static_cast<int>(chosen.members.size());
  if (n < options.min_cluster_matches || area < options.min_object_area) {
    return failed(res, SegmentFailure::cluster_too_small,
                  "the cluster at the fixation is too small to train on: " + std::to_string(n) +
                      " matches (" + std::to_string(options.min_cluster_matches) + " needed), " +
                      number(area) + " px area (" + number(options.min_object_area) + " needed)");
  }
  std::vector<cv::Point> polygon = res.hull;
  if (options.object_shape == ObjectShape::rectangle) {
    const cv::Rect o = res.object;
    polygon = {o.tl(), {o.x + o.width - 1, o.y}, o.br() - cv::Point(1, 1), {o.x, o.y + o.height - 1}};
  }
  res.training_mask = make_training_mask(left.size(), polygon, res.rough);
  if (cv::countNonZero(res.training_mask == 0) == 0) {
    return failed(res, SegmentFailure::no_background,
                  "the object rectangle and its " + std::to_string(options.margin) +
                      " px margin cover the whole image: no background to train on");
  }
  res.ok = true;
  return res;
}

}  // namespace icv::stereo
