#include "icv/demo/sample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "icv/base/rng.hpp"
#include "icv/demo/noise.hpp"
#include "icv/demo/render.hpp"

namespace icv_demo {

namespace {

// Painter's algorithm: far objects first (footprints do not overlap, so centres order them).
// Object i gets id i + 1, so the target (objects[0]) is id 1.
void draw_objects(Renderer& r, const Scene& scene) {
  std::vector<std::size_t> order(scene.objects.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scene.cam.depth(scene.objects[a].base) > scene.cam.depth(scene.objects[b].base);
  });
  for (std::size_t i : order) r.draw(scene.objects[i], static_cast<std::uint8_t>(i + 1));
}

// The fraction of the target's silhouette (convex hull) that no object in front hides.
double target_visibility(const Scene& scene, cv::Size big) {
  Renderer r(big, scene.cam, Lighting{}, 0);
  draw_objects(r, scene);
  std::vector<cv::Point2f> pts;
  for (const V3& p : scene.objects[0].hull_points()) pts.emplace_back(scene.cam.project(p));
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  return cv::countNonZero(r.ids() == 1) / std::max(1.0, cv::contourArea(hull));
}

// Target coverage at the output size: full pixels 255, partial (and 4-adjacent to background)
// 128, so the don't-care band is exactly one pixel wide.
cv::Mat1b coverage_mask(const cv::Mat1b& ids, cv::Size out_size) {
  const cv::Mat target8 = ids == 1;
  cv::Mat1f coverage;
  target8.convertTo(coverage, CV_32F, 1.0 / 255.0);
  cv::resize(coverage, coverage, out_size, 0, 0, cv::INTER_AREA);  // exact multiples of 1/4
  cv::Mat1b mask(out_size, 0);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      const float c = coverage(y, x);
      mask(y, x) = c >= 1.0f ? 255 : c > 0.0f ? 128 : 0;
    }
  }
  // A full pixel that touches background directly is on the border too.
  cv::Mat1b band = mask.clone();
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask(y, x) != 255) continue;
      static constexpr std::array<std::array<int, 2>, 4> kNeighbours = {{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& [dx, dy] : kNeighbours) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= 0 && ny >= 0 && nx < mask.cols && ny < mask.rows && mask(ny, nx) == 0) {
          band(y, x) = 128;
        }
      }
    }
  }
  return band;
}

// Camera and lighting effects at the output resolution: exposure, colour cast, brightness ramp,
// vignetting and signal-dependent sensor noise (per channel plus a shared luma part).
cv::Mat3b expose(const cv::Mat3f& linear, const Lighting& light, cv::Size out_size, icv::Rng& rng) {
  cv::Mat3f small;
  cv::resize(linear, small, out_size, 0, 0, cv::INTER_AREA);
  const double ga = light.gradient_angle * kPi / 180;
  const double half_diag = 0.5 * std::hypot(out_size.width, out_size.height);
  const double vx = (0.5 + light.vignette_centre.x) * out_size.width;
  const double vy = (0.5 + light.vignette_centre.y) * out_size.height;
  cv::Mat3b image(out_size);
  for (int y = 0; y < out_size.height; ++y) {
    for (int x = 0; x < out_size.width; ++x) {
      const double px = x + 0.5 - out_size.width / 2.0, py = y + 0.5 - out_size.height / 2.0;
      const double ramp = 1 + light.gradient * (px * std::cos(ga) + py * std::sin(ga)) / half_diag;
      const double rr = std::hypot(x + 0.5 - vx, y + 0.5 - vy) / half_diag;
      const double gain = light.brightness * ramp * std::max(0.0, 1 - light.vignette * rr * rr);
      const double luma_noise = 0.5 * rng.normal();
      cv::Vec3b& o = image(y, x);
      for (int c = 0; c < 3; ++c) {
        const double v = 255.0 * small(y, x)[c] * gain * light.cast[c];
        const double sigma = light.noise * (0.6 + 0.4 * std::sqrt(std::max(0.0, v) / 255.0));
        o[c] = cv::saturate_cast<unsigned char>(v + sigma * (rng.normal() + luma_noise));
      }
    }
  }
  return image;
}

}  // namespace

Room random_room(std::uint64_t seed) {
  static const std::array<V3, 3> kWoods = {bgr(196, 150, 102), bgr(150, 100, 62), bgr(205, 170, 125)};
  static const std::array<V3, 3> kWalls = {bgr(222, 218, 205), bgr(196, 205, 214), bgr(214, 200, 186)};
  icv::Rng rng(mix64(seed));  // its own stream, apart from every image's
  Room room;
  room.texture_seed = rng.next();
  room.wood = kWoods[static_cast<std::size_t>(rng.uniform_int(0, 2))];
  room.wall = kWalls[static_cast<std::size_t>(rng.uniform_int(0, 2))];
  room.plank = rng.uniform(0.1, 0.17);
  return room;
}

Sample make_sample(std::uint64_t seed, const Room& room, int index, cv::Size size) {
  icv::Rng rng(mix64(seed ^ mix64(static_cast<std::uint64_t>(index) + 1)));
  Sample out;
  out.train = index < 2;
  const Lighting light = index == 0   ? daylight_lighting()
                         : index == 1 ? office_lighting()
                                      : test_lighting(index - 2, rng);
  out.lighting = light.name;
  const cv::Size big = size * kSuper;
  Scene scene = random_scene(rng, out.train, big);
  for (int attempt = 0; attempt < 50 && target_visibility(scene, big) < 0.8; ++attempt) {
    scene = random_scene(rng, out.train, big);  // re-pose: the box was hidden
  }
  Renderer r(big, scene.cam, light, room.texture_seed);
  r.background(room.wood, room.wall, room.plank);
  r.shadows(scene.objects);
  draw_objects(r, scene);
  out.mask = coverage_mask(r.ids(), size);
  out.image = expose(r.colour(), light, size, rng);
  return out;
}

}  // namespace icv_demo
