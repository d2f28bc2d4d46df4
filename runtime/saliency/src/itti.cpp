// The Itti-Koch-Niebur model: channels, pyramids, centre-surround, conspicuity and saliency maps.
#include "icv/saliency/itti.hpp"

#include <tbb/parallel_invoke.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "icv/base/error.hpp"

namespace icv::saliency {
namespace {

using Pyramid = std::vector<cv::Mat1f>;

// Intensity and the two opponent colour signals at full resolution, in one pass over the pixels.
// The pyramids of R-G and B-Y equal the differences of the R, G, B, Y pyramids (the pyramid is linear),
// so two pyramids do the work of four.
struct Channels {
  cv::Mat1f intensity;
  cv::Mat1f rg;
  cv::Mat1f by;
};

Channels split_channels(const cv::Mat& image, double floor_fraction) {
  cv::Mat bgr;
  switch (image.type()) {
    case CV_8UC3:
      bgr = image;
      break;
    case CV_8UC1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      break;
    case CV_8UC4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw icv::InputError("saliency: expected an 8-bit grey, BGR or BGRA image, got type " +
                            std::to_string(image.type()) + " with " + std::to_string(image.channels()) +
                            " channels");
  }
  Channels c{cv::Mat1f(bgr.size()), cv::Mat1f(bgr.size()), cv::Mat1f(bgr.size())};
  float max_i = 0.0f;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* px = bgr.ptr<cv::Vec3b>(y);
    float* in = c.intensity[y];
    for (int x = 0; x < bgr.cols; ++x) {
      in[x] = (static_cast<float>(px[x][0]) + px[x][1] + px[x][2]) / (3.0f * 255.0f);
      max_i = std::max(max_i, in[x]);
    }
  }
  const float floor = static_cast<float>(floor_fraction) * max_i;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* px = bgr.ptr<cv::Vec3b>(y);
    const float* in = c.intensity[y];
    float* rg = c.rg[y];
    float* by = c.by[y];
    for (int x = 0; x < bgr.cols; ++x) {
      if (!(in[x] > floor) || in[x] <= 0.0f) {  // hue is not perceived at low luminance
        rg[x] = by[x] = 0.0f;
        continue;
      }
      const float k = 1.0f / (255.0f * in[x]);
      const float b = px[x][0] * k, g = px[x][1] * k, r = px[x][2] * k;
      const float big_r = std::max(0.0f, r - (g + b) / 2.0f);
      const float big_g = std::max(0.0f, g - (r + b) / 2.0f);
      const float big_b = std::max(0.0f, b - (r + g) / 2.0f);
      const float big_y = std::max(0.0f, (r + g) / 2.0f - std::abs(r - g) / 2.0f - b);
      rg[x] = big_r - big_g;
      by[x] = big_b - big_y;
    }
  }
  return c;
}

// |X(c) - X(s)|, X(s) interpolated bilinearly to level c.
cv::Mat1f centre_surround(const Pyramid& p, int c, int s) {
  cv::Mat1f surround;
  cv::resize(p[static_cast<std::size_t>(s)], surround, p[static_cast<std::size_t>(c)].size(), 0, 0,
             cv::INTER_LINEAR);
  cv::Mat1f out;
  cv::absdiff(p[static_cast<std::size_t>(c)], surround, out);
  return out;
}

// A map of level `level` reduced to level 4 by the pyramid's own reduction.
cv::Mat1f to_map_level(const cv::Mat1f& map, int level) {
  cv::Mat1f m = map;
  for (int k = level; k < kMapLevel; ++k) m = pyramid_down(m);
  return m;
}

// The 6 feature maps of one feature (c in {2,3,4}, delta in {3,4}).
void add_features(const Pyramid& p, Channel channel, const std::string& name, std::vector<FeatureMap>& out) {
  for (int c : kCentreLevels) {
    for (int d : kSurroundDeltas) out.push_back({channel, name, c, c + d, centre_surround(p, c, c + d)});
  }
}

using Normaliser = std::function<cv::Mat1f(const cv::Mat1f&)>;

// The across-scale sum at level 4 of N(.) of the given feature maps.
cv::Mat1f sum_normalised(const std::vector<FeatureMap>& maps, std::size_t first, std::size_t count,
                         cv::Size map_size, const Normaliser& n) {
  cv::Mat1f sum(map_size, 0.0f);
  for (std::size_t i = first; i < first + count; ++i) sum += to_map_level(n(maps[i].map), maps[i].centre);
  return sum;
}

// Builds the even and odd filters of one angle: the carrier runs across bars at `angle_deg`
// (counter-clockwise on screen, 0 = horizontal bars). The even filter has its mean removed so that
// flat regions give no response, and both have unit L2 norm.
void make_gabor(const GaborOptions& g, int angle_deg, cv::Mat1f& even, cv::Mat1f& odd) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  // Image axes: x right, y down. Along the bars: (cos a, -sin a); across them: (sin a, cos a).
  const double nx = std::sin(a), ny = std::cos(a);
  const double dx = std::cos(a), dy = -std::sin(a);
  const int half = g.size / 2;
  even.create(g.size, g.size);
  odd.create(g.size, g.size);
  for (int y = -half; y <= half; ++y) {
    for (int x = -half; x <= half; ++x) {
      const double across = x * nx + y * ny;
      const double along = x * dx + y * dy;
      const double envelope =
          std::exp(-(across * across + g.aspect * g.aspect * along * along) / (2.0 * g.sigma * g.sigma));
      const double phase = 2.0 * std::numbers::pi * across / g.wavelength;
      even(y + half, x + half) = static_cast<float>(envelope * std::cos(phase));
      odd(y + half, x + half) = static_cast<float>(envelope * std::sin(phase));
    }
  }
  even -= cv::mean(even)[0];
  even /= cv::norm(even);
  odd /= cv::norm(odd);
}

// Gabor energy of one pyramid level.
cv::Mat1f gabor_energy(const cv::Mat1f& level, const cv::Mat1f& even, const cv::Mat1f& odd) {
  cv::Mat1f e, o, energy;
  cv::filter2D(level, e, CV_32F, even, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
  cv::filter2D(level, o, CV_32F, odd, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
  cv::magnitude(e, o, energy);
  return energy;
}

void run(bool parallel, const std::vector<std::function<void()>>& tasks) {
  if (!parallel) {
    for (const auto& t : tasks) t();
    return;
  }
  // parallel_invoke takes a fixed number of callables; the model has at most six tasks.
  switch (tasks.size()) {
    case 2:
      tbb::parallel_invoke(tasks[0], tasks[1]);
      break;
    case 6:
      tbb::parallel_invoke(tasks[0], tasks[1], tasks[2], tasks[3], tasks[4], tasks[5]);
      break;
    default:
      for (const auto& t : tasks) t();
  }
}

}  // namespace

const char* to_string(Channel channel) {
  switch (channel) {
    case Channel::intensity:
      return "intensity";
    case Channel::colour:
      return "colour";
    case Channel::orientation:
      return "orientation";
  }
  return "?";
}

Model::Model(ModelOptions options) : options_(options) {
  const auto& g = options_.gabor;
  if (!(options_.local_max_threshold >= 0.0 && options_.local_max_threshold < 1.0))
    throw std::invalid_argument("saliency: local_max_threshold must be in [0, 1)");
  if (!(options_.colour_intensity_floor >= 0.0 && options_.colour_intensity_floor < 1.0))
    throw std::invalid_argument("saliency: colour_intensity_floor must be in [0, 1)");
  if (options_.iterations < 1) throw std::invalid_argument("saliency: iterations must be at least 1");
  if (g.size < 1 || g.size % 2 == 0)
    throw std::invalid_argument("saliency: the Gabor size must be odd and positive");
  if (!(g.sigma > 0.0) || !(g.wavelength > 0.0) || !(g.aspect > 0.0))
    throw std::invalid_argument("saliency: Gabor sigma, wavelength and aspect must be positive");
  for (std::size_t i = 0; i < kOrientationsDeg.size(); ++i) {
    make_gabor(g, kOrientationsDeg[i], gabor_even_[i], gabor_odd_[i]);
  }
}

cv::Mat1f Model::compute(const cv::Mat& image) const { return compute_all(image).saliency; }

ModelMaps Model::compute_all(const cv::Mat& image) const {
  if (image.empty()) throw icv::InputError("saliency: the image is empty");
  const Normaliser n = [this](const cv::Mat1f& m) {
    return options_.normalisation == Normalisation::iterative
               ? normalise_iterative(m, options_.iterations, kFlatMapRange)
               : normalise(m, options_.local_max_threshold, kFlatMapRange);
  };
  const Channels ch = split_channels(image, options_.colour_intensity_floor);
  const cv::Size map_size = Model::map_size(image.size());

  Pyramid intensity, rg, by;
  run(options_.parallel, {[&] { intensity = gaussian_pyramid(ch.intensity); },
                          [&] {
                            rg = gaussian_pyramid(ch.rg);
                            by = gaussian_pyramid(ch.by);
                          }});

  // Each task fills its own slots; the sums below run in a fixed order, so the result does not
  // depend on the scheduling.
  std::vector<FeatureMap> i_maps, c_maps;
  std::array<std::vector<FeatureMap>, 4> o_maps;
  cv::Mat1f i_bar, c_bar;
  std::array<cv::Mat1f, 4> o_bar;
  std::vector<std::function<void()>> tasks;
  tasks.emplace_back([&] {
    add_features(intensity, Channel::intensity, "I", i_maps);
    i_bar = sum_normalised(i_maps, 0, i_maps.size(), map_size, n);
  });
  tasks.emplace_back([&] {
    add_features(rg, Channel::colour, "RG", c_maps);
    add_features(by, Channel::colour, "BY", c_maps);
    // C = sum over (c,s) of N(RG(c,s)) + N(BY(c,s)).
    cv::add(sum_normalised(c_maps, 0, 6, map_size, n), sum_normalised(c_maps, 6, 6, map_size, n), c_bar);
  });
  for (std::size_t a = 0; a < kOrientationsDeg.size(); ++a) {
    tasks.emplace_back([&, a] {
      Pyramid o(kPyramidLevels);
      for (int level = kCentreLevels.front(); level < kPyramidLevels; ++level) {
        const auto l = static_cast<std::size_t>(level);
        o[l] = gabor_energy(intensity[l], gabor_even_[a], gabor_odd_[a]);
      }
      add_features(o, Channel::orientation, "O" + std::to_string(kOrientationsDeg[a]), o_maps[a]);
      o_bar[a] = n(sum_normalised(o_maps[a], 0, o_maps[a].size(), map_size, n));
    });
  }
  run(options_.parallel, tasks);

  ModelMaps out;
  for (int level = 0; level < kPyramidLevels; ++level)
    out.level_sizes.push_back(level_size(image.size(), level));
  out.features = std::move(i_maps);
  out.features.insert(out.features.end(), c_maps.begin(), c_maps.end());
  out.orientation = cv::Mat1f(map_size, 0.0f);
  for (std::size_t a = 0; a < o_maps.size(); ++a) {
    out.features.insert(out.features.end(), o_maps[a].begin(), o_maps[a].end());
    out.orientation += o_bar[a];
  }
  out.intensity = i_bar;
  out.colour = c_bar;
  cv::Mat1f sum;
  cv::add(n(out.intensity), n(out.colour), sum);
  cv::add(sum, n(out.orientation), sum);
  sum.convertTo(out.saliency, CV_32F, 1.0 / 3.0);
  return out;
}

}  // namespace icv::saliency
