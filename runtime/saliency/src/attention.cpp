#include "icv/saliency/attention.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "icv/base/error.hpp"

namespace icv::saliency {
namespace {

void check_inputs(const cv::Mat1f& map, cv::Size image_size) {
  if (map.empty()) throw icv::InputError("attention: the saliency map is empty");
  if (image_size.width <= 0 || image_size.height <= 0)
    throw icv::InputError("attention: the image size must be positive");
  if (!cv::checkRange(map)) throw icv::InputError("attention: the saliency map is not finite");
}

// Map cell <-> image pixel (pixel centres at integer coordinates, as cv::resize maps them).
struct CellScale {
  double sx;
  double sy;
  cv::Point2d to_pixel(double cx, double cy) const { return {(cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5}; }
};

CellScale scale_of(const cv::Mat1f& map, cv::Size image_size) {
  return {static_cast<double>(image_size.width) / map.cols,
          static_cast<double>(image_size.height) / map.rows};
}

// Offset of the vertex of the parabola through (-1, a), (0, b), (1, c) when b is a maximum along
// this axis (then it lies within half a cell); 0 otherwise, e.g. on a slope that climbs into an
// inhibited disk.
double parabola_offset(float a, float b, float c) {
  if (!(b >= a && b >= c)) return 0.0;
  const double denominator = static_cast<double>(a) - 2.0 * b + c;
  if (!(denominator < 0.0)) return 0.0;  // flat
  return std::clamp(0.5 * (static_cast<double>(a) - c) / denominator, -0.5, 0.5);
}

}  // namespace

Attention::Attention(AttentionOptions options) : options_(options) {
  if (!(options_.ior_radius_fraction > 0.0 && options_.ior_radius_fraction <= 1.0))
    throw std::invalid_argument("attention: ior_radius_fraction must be in (0, 1]");
  if (!(options_.ior_decay_s > 0.0)) throw std::invalid_argument("attention: ior_decay_s must be positive");
  if (!(options_.min_saliency >= 0.0) || !std::isfinite(options_.min_saliency))
    throw std::invalid_argument("attention: min_saliency must be finite and not negative");
  if (!(options_.default_depth_m > 0.0) || !std::isfinite(options_.default_depth_m))
    throw std::invalid_argument("attention: default_depth_m must be positive");
}

double Attention::strength(const Inhibition& entry, double time_s) const {
  const double age = time_s - entry.time_s;
  if (age <= 0.0) return 1.0;  // set now (or the clock went back): fully inhibited
  if (!std::isfinite(options_.ior_decay_s)) return 1.0;
  return std::max(0.0, 1.0 - age / options_.ior_decay_s);
}

cv::Mat1f Attention::inhibited(const cv::Mat1f& map, cv::Size image_size, double time_s,
                               const std::optional<ViewPose>& pose) const {
  check_inputs(map, image_size);
  cv::Mat1f out = map.clone();
  const CellScale scale = scale_of(map, image_size);
  const double radius = options_.ior_radius_fraction * std::min(image_size.width, image_size.height);
  for (const auto& entry : memory_) {
    const double s = strength(entry, time_s);
    if (s <= 0.0) continue;
    std::optional<cv::Point2d> centre;
    if (entry.point && pose) {
      // The remembered object where it is now: project it into the current view.
      const auto px = pose->camera.project(pose->root_from_camera.inverse() * *entry.point);
      if (px) centre = cv::Point2d(px->x(), px->y());
    } else if (entry.image_fraction) {
      centre = cv::Point2d(entry.image_fraction->x * image_size.width,
                           entry.image_fraction->y * image_size.height);
    }
    if (!centre) continue;  // behind the camera, or a point with no pose to project it
    // A disk wholly outside the view (or a point that projects to infinity) inhibits nothing.
    if (!(centre->x > -radius && centre->x < image_size.width + radius && centre->y > -radius &&
          centre->y < image_size.height + radius))
      continue;
    const float keep = static_cast<float>(1.0 - s);
    // Only the cells whose centres can fall in the disk.
    const int x0 = std::max(0, static_cast<int>(std::floor((centre->x - radius + 0.5) / scale.sx - 0.5)));
    const int x1 =
        std::min(out.cols - 1, static_cast<int>(std::ceil((centre->x + radius + 0.5) / scale.sx - 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::floor((centre->y - radius + 0.5) / scale.sy - 0.5)));
    const int y1 =
        std::min(out.rows - 1, static_cast<int>(std::ceil((centre->y + radius + 0.5) / scale.sy - 0.5)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const cv::Point2d p = scale.to_pixel(x, y);
        const double dx = p.x - centre->x, dy = p.y - centre->y;
        if (dx * dx + dy * dy <= radius * radius) out(y, x) *= keep;
      }
    }
  }
  return out;
}

std::optional<Winner> Attention::peek(const cv::Mat1f& map, cv::Size image_size, double time_s,
                                      const std::optional<ViewPose>& pose, const Locator& locate) const {
  const cv::Mat1f seen = inhibited(map, image_size, time_s, pose);
  double best = 0.0;
  cv::Point cell;
  cv::minMaxLoc(seen, nullptr, &best, nullptr, &cell);  // ties: the first in raster order
  if (!(best > options_.min_saliency)) return std::nullopt;
  Winner w;
  w.cell = cell;
  w.saliency = map(cell);
  w.time_s = time_s;
  // Sub-cell position from the uninhibited map around the winner.
  const int x = cell.x, y = cell.y;
  const double ox =
      (x > 0 && x + 1 < map.cols) ? parabola_offset(map(y, x - 1), map(y, x), map(y, x + 1)) : 0.0;
  const double oy =
      (y > 0 && y + 1 < map.rows) ? parabola_offset(map(y - 1, x), map(y, x), map(y + 1, x)) : 0.0;
  w.pixel = scale_of(map, image_size).to_pixel(x + ox, y + oy);
  if (pose) {
    std::optional<Eigen::Vector3d> located = locate ? locate(w.pixel) : std::nullopt;
    if (located && located->allFinite()) {
      w.point = *located;
    } else {
      // back_project gives (x, y, 1): scaling by the depth puts the point at that z.
      const Eigen::Vector3d ray = pose->camera.back_project({w.pixel.x, w.pixel.y});
      w.point = pose->root_from_camera * (ray * options_.default_depth_m);
    }
  }
  return w;
}

std::optional<Winner> Attention::next_winner(const cv::Mat1f& map, cv::Size image_size, double time_s,
                                             const std::optional<ViewPose>& pose, const Locator& locate) {
  forget_expired(time_s);
  auto w = peek(map, image_size, time_s, pose, locate);
  if (w) inhibit(*w, image_size);
  return w;
}

void Attention::inhibit(const Winner& winner, cv::Size image_size) {
  if (image_size.width <= 0 || image_size.height <= 0)
    throw icv::InputError("attention: the image size must be positive");
  Inhibition entry;
  entry.image_fraction = cv::Point2d(winner.pixel.x / image_size.width, winner.pixel.y / image_size.height);
  entry.point = winner.point;
  entry.time_s = winner.time_s;
  memory_.push_back(entry);
}

void Attention::inhibit_point(const Eigen::Vector3d& point_root, double time_s) {
  if (!point_root.allFinite()) throw icv::InputError("attention: the point to inhibit is not finite");
  memory_.push_back({std::nullopt, point_root, time_s});
}

void Attention::forget_expired(double time_s) {
  std::erase_if(memory_, [&](const Inhibition& e) { return strength(e, time_s) <= 0.0; });
}

}  // namespace icv::saliency
