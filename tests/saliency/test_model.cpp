// The Itti-Koch-Niebur model: pyramid, feature maps, N(.), channels, determinism, bad input.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <opencv2/imgproc.hpp>

#include "icv/base/error.hpp"
#include "icv/saliency/itti.hpp"
#include "saliency_test_util.hpp"

namespace sal = icv::saliency;
using icv_test::Disk;

namespace {

// A Gaussian bump of height `h` at (x, y) added to `m`.
void add_peak(cv::Mat1f& m, double x, double y, double h, double sigma = 2.0) {
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      m(r, c) +=
          static_cast<float>(h * std::exp(-((c - x) * (c - x) + (r - y) * (r - y)) / (2 * sigma * sigma)));
    }
  }
}

double max_of(const cv::Mat1f& m) {
  double hi = 0.0;
  cv::minMaxLoc(m, nullptr, &hi);
  return hi;
}

// A busy synthetic scene for the structural tests.
cv::Mat busy_scene() {
  return icv_test::disks_image({{{60, 60}, 20, {40, 40, 220}},
                                {{250, 70}, 15, {40, 200, 40}},
                                {{160, 180}, 25, {220, 60, 60}},
                                {{280, 200}, 10, {20, 220, 220}}});
}

}  // namespace

TEST(SaliencyPyramid, NineDyadicLevelsThatKeepAConstantImageConstant) {
  const cv::Mat1f flat(240, 320, 0.7f);
  const auto pyramid = sal::gaussian_pyramid(flat);
  ASSERT_EQ(pyramid.size(), 9u);
  const std::vector<cv::Size> expected{{320, 240}, {160, 120}, {80, 60}, {40, 30}, {20, 15},
                                       {10, 8},    {5, 4},     {3, 2},   {2, 1}};
  for (std::size_t k = 0; k < pyramid.size(); ++k) {
    EXPECT_EQ(pyramid[k].size(), expected[k]) << "level " << k;
    EXPECT_EQ(sal::level_size({320, 240}, static_cast<int>(k)), expected[k]);
    double lo = 0, hi = 0;
    cv::minMaxLoc(pyramid[k], &lo, &hi);
    EXPECT_NEAR(lo, 0.7, 1e-5);
    EXPECT_NEAR(hi, 0.7, 1e-5);
  }
  EXPECT_EQ(sal::Model::map_size({320, 240}), cv::Size(20, 15));
}

TEST(SaliencyPyramid, LevelsStayCentredOnTheImage) {
  // A bright column at the image's horizontal centre must stay at the centre of every level (pyrDown
  // anchors levels at the corner and would drift it left).
  cv::Mat1f m(64, 256, 0.0f);
  m.col(127).setTo(1.0f);
  m.col(128).setTo(1.0f);
  const auto pyramid = sal::gaussian_pyramid(m, 6);
  for (std::size_t k = 1; k < pyramid.size(); ++k) {
    const cv::Mat1f row = pyramid[k].row(pyramid[k].rows / 2);
    double centroid = 0.0, total = 0.0;
    for (int x = 0; x < row.cols; ++x) {
      centroid += x * static_cast<double>(row(0, x));
      total += row(0, x);
    }
    EXPECT_NEAR(centroid / total, (row.cols - 1) / 2.0, 0.05) << "level " << k;
  }
}

TEST(SaliencyModel, FortyTwoFeatureMapsAtTheirCentreLevels) {
  const sal::Model model;
  const auto maps = model.compute_all(busy_scene());
  ASSERT_EQ(maps.features.size(), static_cast<std::size_t>(sal::kFeatureMapCount));
  int intensity = 0, colour = 0, orientation = 0;
  for (const auto& f : maps.features) {
    EXPECT_TRUE(f.centre >= 2 && f.centre <= 4) << f.feature;
    EXPECT_TRUE(f.surround - f.centre == 3 || f.surround - f.centre == 4) << f.feature;
    EXPECT_EQ(f.map.size(), sal::level_size({320, 240}, f.centre)) << f.feature << " " << f.centre;
    intensity += f.channel == sal::Channel::intensity;
    colour += f.channel == sal::Channel::colour;
    orientation += f.channel == sal::Channel::orientation;
  }
  EXPECT_EQ(intensity, 6);
  EXPECT_EQ(colour, 12);
  EXPECT_EQ(orientation, 24);
  EXPECT_EQ(maps.level_sizes.size(), 9u);
  for (const cv::Mat1f* m : {&maps.intensity, &maps.colour, &maps.orientation, &maps.saliency}) {
    EXPECT_EQ(m->size(), cv::Size(20, 15));
  }
  double lo = 0, hi = 0;
  cv::minMaxLoc(maps.saliency, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(hi, 0.0);
}

TEST(SaliencyNormalise, OneStrongPeakKeepsItsWeightManyEqualPeaksAreSuppressed) {
  cv::Mat1f one(64, 64, 0.0f);
  add_peak(one, 32, 32, 1.0);
  EXPECT_NEAR(max_of(sal::normalise(one)), 1.0, 1e-6);  // no other maxima: weight (1 - 0)^2

  cv::Mat1f many(64, 64, 0.0f);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) add_peak(many, 8 + 16 * i, 8 + 16 * j, 1.0);
  }
  EXPECT_EQ(sal::local_maxima(many).size(), 16u);
  EXPECT_LT(max_of(sal::normalise(many)), 1e-3);  // mean of the others ~ M: weight ~ 0

  // One peak of 1 and four of 0.5: weight (1 - 0.5)^2.
  cv::Mat1f mixed(64, 64, 0.0f);
  add_peak(mixed, 32, 32, 1.0);
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{8, 8}, {56, 8}, {8, 56}, {56, 56}})
    add_peak(mixed, x, y, 0.5);
  EXPECT_NEAR(max_of(sal::normalise(mixed)), 0.25, 0.01);
}

TEST(SaliencyNormalise, RipplesBelowATenthDoNotCountAndPlateausCountOnce) {
  cv::Mat1f m(64, 64, 0.0f);
  add_peak(m, 20, 30, 1.0);
  cv::Mat1f ripple(64, 64);
  cv::randu(ripple, 0.0f, 0.05f);  // many tiny maxima, all under 1/10 of the range
  m += ripple;
  EXPECT_EQ(sal::local_maxima(m).size(), 1u);
  EXPECT_GT(max_of(sal::normalise(m)), 0.99);

  cv::Mat1f plateau(32, 32, 0.0f);
  plateau(cv::Rect(10, 10, 4, 3)).setTo(1.0f);
  EXPECT_EQ(sal::local_maxima(plateau).size(), 1u);
  EXPECT_NEAR(max_of(sal::normalise(plateau)), 1.0, 1e-6);

  const cv::Mat1f flat(16, 16, 3.0f);
  EXPECT_EQ(max_of(sal::normalise(flat)), 0.0);
  cv::Mat1f noise(16, 16);
  cv::randu(noise, 0.0f, 1e-7f);  // float rounding on a flat region
  EXPECT_GT(max_of(sal::normalise(noise)), 0.0);
  EXPECT_EQ(max_of(sal::normalise(noise, 0.1, 1e-4)), 0.0);
  EXPECT_TRUE(sal::normalise(cv::Mat1f()).empty());
  EXPECT_THROW(sal::normalise(m, 1.5), std::invalid_argument);
}

TEST(SaliencyNormalise, IterativeKeepsALonePeakAndQuenchesAField) {
  cv::Mat1f one(48, 64, 0.0f);
  add_peak(one, 30, 20, 1.0);
  cv::Mat1f field(48, 64, 0.0f);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 6; ++j) add_peak(field, 4 + 8 * i, 4 + 8 * j, 1.0);
  }
  const double lone = max_of(sal::normalise_iterative(one, 3));
  const double crowd = max_of(sal::normalise_iterative(field, 3));
  EXPECT_GT(lone, 1.0);   // the lone peak grows from 1
  EXPECT_LT(crowd, 0.5);  // 48 equal peaks inhibit each other to under half
  cv::Mat1f faint;
  one.convertTo(faint, CV_32F, 1e-6);
  EXPECT_EQ(max_of(sal::normalise_iterative(faint, 3, 1e-4)), 0.0);  // below the floor: flat
  EXPECT_EQ(max_of(sal::normalise_iterative(cv::Mat1f(8, 8, 2.0f), 3)), 0.0);
  EXPECT_THROW(sal::normalise_iterative(one, 0), std::invalid_argument);
}

TEST(SaliencyModel, TheOneColouredDiskAmongGreyOnesWins) {
  // Six disks of one luminance, one of them red: the intensity maps see six equal peaks, which N(.)
  // suppresses, the colour maps one, which it keeps, so the red disk wins.
  std::vector<Disk> disks;
  for (int i = 0; i < 5; ++i) disks.push_back({{40.0 + 60 * i, 60.0 + (i % 2) * 110}, 12, {100, 100, 100}});
  const cv::Point2d red(160, 120);
  disks.push_back({red, 12, {60, 60, 180}});
  const sal::Model model;
  const auto maps = model.compute_all(icv_test::disks_image(disks));
  cv::Point colour_max, saliency_max;
  cv::minMaxLoc(maps.colour, nullptr, nullptr, nullptr, &colour_max);
  cv::minMaxLoc(maps.saliency, nullptr, nullptr, nullptr, &saliency_max);
  const auto to_pixel = [](cv::Point c) { return cv::Point2d(c.x * 16 + 7.5, c.y * 16 + 7.5); };
  EXPECT_LT(icv_test::distance(to_pixel(colour_max), red), 20.0);
  EXPECT_LT(icv_test::distance(to_pixel(saliency_max), red), 20.0);
  // The intensity conspicuity map has its six peaks; N(.) weighs it far below the colour one.
  EXPECT_LT(max_of(sal::normalise(maps.intensity)), 0.5 * max_of(sal::normalise(maps.colour)));
}

TEST(SaliencyModel, OrientationMapsPreferTheirAngle) {
  // Vertical bars (period 28 px: the Gabor's 7 px at level 2) filling the image's centre: at the
  // centre, the 90-degree maps of level 2 respond, the 0-degree ones hardly (the angle is that of
  // the bars, counter-clockwise on screen).
  cv::Mat image(256, 256, CV_8UC3, cv::Scalar::all(128));
  for (int x = 64; x < 192; ++x) {
    if ((x / 14) % 2 == 0) image(cv::Rect(x, 64, 1, 128)).setTo(cv::Scalar::all(200));
  }
  const sal::Model model;
  const auto maps = model.compute_all(image);
  const auto at_centre = [](const cv::Mat1f& m) { return m(m.rows / 2, m.cols / 2); };
  float o0 = 0.0f, o90 = 0.0f;
  for (const auto& f : maps.features) {
    if (f.centre != 2) continue;
    if (f.feature == "O0") o0 = std::max(o0, at_centre(f.map));
    if (f.feature == "O90") o90 = std::max(o90, at_centre(f.map));
  }
  EXPECT_GT(o90, 3.0f * o0);
  EXPECT_GT(o90, 0.1f);
}

TEST(SaliencyModel, SameMapSerialAndParallelWhateverTheThreadCount) {
  const cv::Mat image = busy_scene();
  sal::ModelOptions serial;
  serial.parallel = false;
  const cv::Mat1f reference = sal::Model(serial).compute(image);
  for (int threads : {1, 2, 4}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    const cv::Mat1f parallel = sal::Model().compute(image);
    EXPECT_EQ(cv::norm(reference, parallel, cv::NORM_INF), 0.0) << threads << " threads";
  }
}

TEST(SaliencyModel, BadAndDegenerateImages) {
  const sal::Model model;
  EXPECT_THROW(model.compute(cv::Mat()), icv::InputError);
  EXPECT_THROW(model.compute(cv::Mat(10, 10, CV_16UC3, cv::Scalar::all(1))), icv::InputError);
  EXPECT_THROW(model.compute(cv::Mat(10, 10, CV_32FC1, cv::Scalar::all(1))), icv::InputError);

  for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 1), cv::Size(1, 7), cv::Size(17, 5)}) {
    cv::Mat tiny(size, CV_8UC3);
    cv::randu(tiny, 0, 255);
    const cv::Mat1f map = model.compute(tiny);
    EXPECT_EQ(map.size(), sal::Model::map_size(size));
    EXPECT_TRUE(cv::checkRange(map)) << size;
  }

  // Uniform: nothing stands out anywhere, whatever the colour, size or normalisation.
  sal::ModelOptions iterative;
  iterative.normalisation = sal::Normalisation::iterative;
  for (const sal::Model& m : {model, sal::Model{iterative}}) {
    for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(161, 97)}) {
      for (const cv::Scalar& colour : {cv::Scalar(90, 140, 200), cv::Scalar::all(90), cv::Scalar::all(0),
                                       cv::Scalar::all(255), cv::Scalar(3, 250, 17)}) {
        EXPECT_EQ(max_of(m.compute(cv::Mat(size, CV_8UC3, colour))), 0.0) << size << " " << colour;
      }
    }
  }

  // One channel (grey): no colour, the rest still works. BGRA: alpha ignored.
  cv::Mat grey;
  cv::cvtColor(busy_scene(), grey, cv::COLOR_BGR2GRAY);
  const auto maps = model.compute_all(grey);
  EXPECT_EQ(max_of(maps.colour), 0.0);
  EXPECT_GT(max_of(maps.saliency), 0.0);
  cv::Mat bgra;
  cv::cvtColor(busy_scene(), bgra, cv::COLOR_BGR2BGRA);
  EXPECT_EQ(cv::norm(model.compute(bgra), model.compute(busy_scene()), cv::NORM_INF), 0.0);

  sal::ModelOptions bad;
  bad.gabor.size = 8;
  EXPECT_THROW(sal::Model{bad}, std::invalid_argument);
  bad = {};
  bad.iterations = 0;
  EXPECT_THROW(sal::Model{bad}, std::invalid_argument);
}
