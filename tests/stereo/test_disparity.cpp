// Dense disparity: the scaling rule of the iCub defaults, SGBM and SGBM+WLS on both real pairs
// against their ground truth (floors a broken matcher fails, checked by breaking it), a synthetic
// pair with exact disparities, and bad input.
#include <gtest/gtest.h>

#include <iostream>

#include "icv/base/error.hpp"
#include "icv/stereo/disparity.hpp"
#include "icv/stereo/metrics.hpp"
#include "stereo_test_util.hpp"

namespace {

namespace st = icv::stereo;

TEST(SgbmParams, DefaultsAreTheICubOnesAt320) {
  const st::SgbmParams p;
  EXPECT_EQ(p.num_disparities, 96);
  EXPECT_EQ(p.block_size, 7);
  EXPECT_EQ(p.pre_filter_cap, 63);
  EXPECT_EQ(p.uniqueness_ratio, 15);
  EXPECT_EQ(p.speckle_window, 50);
  EXPECT_EQ(p.speckle_range, 16);
  const st::SgbmParams same = st::effective_params({}, 320);
  EXPECT_EQ(same.num_disparities, 96);
  EXPECT_EQ(same.block_size, 7);
  EXPECT_EQ(same.speckle_window, 50);
}

TEST(SgbmParams, ScaleWithTheWidth) {
  const st::SgbmParams p640 = st::effective_params({}, 640);
  EXPECT_EQ(p640.num_disparities, 192);
  EXPECT_EQ(p640.block_size, 9);  // 14 capped at 9: SGBM's 16-bit costs
  EXPECT_EQ(p640.speckle_window, 200);
  EXPECT_EQ(p640.speckle_range, 32);
  const st::SgbmParams p741 = st::effective_params({}, 741);
  EXPECT_EQ(p741.num_disparities, 224);  // 222.3 rounded up to a multiple of 16
  const st::SgbmParams p160 = st::effective_params({}, 160);
  EXPECT_EQ(p160.num_disparities, 48);
  EXPECT_EQ(p160.block_size, 3);  // 3.5 -> the odd side nearest, 3
  EXPECT_EQ(p160.speckle_window, 13);
  EXPECT_EQ(p160.speckle_range, 8);
  // Unscaled when asked.
  st::DisparityOptions raw;
  raw.reference_width = 0;
  EXPECT_EQ(st::effective_params(raw, 1282).num_disparities, 96);
  EXPECT_THROW(st::SgbmParams{}.scaled(0, 320), std::invalid_argument);
}

struct Scores {
  st::ErrorStats sgbm, wls;
  double sgbm_density = 0, wls_density = 0;
};

Scores score(const stereo_test::RealPair& pair) {
  Scores s;
  st::DisparityOptions options;
  const cv::Mat1f d = st::compute_disparity(pair.left, pair.right, options);
  options.wls = true;
  const cv::Mat1f w = st::compute_disparity(pair.left, pair.right, options);
  s.sgbm = st::error_stats(d, pair.truth);
  s.wls = st::error_stats(w, pair.truth);
  s.sgbm_density = st::density(d);
  s.wls_density = st::density(w);
  std::cout << "SGBM: bad-2.0 " << s.sgbm.bad_percent << "%, avg " << s.sgbm.average_error << " px, coverage "
            << s.sgbm.coverage << "%; WLS: bad-2.0 " << s.wls.bad_percent << "%, avg " << s.wls.average_error
            << " px, coverage " << s.wls.coverage << "%\n";
  return s;
}

// Measured (docs/stereo.md): aloe 4.9% bad-2.0 over 57% of the pixels, motorcycle 6.5% over 64%.
// The floors leave room for other OpenCV builds; a matcher with the wrong sign, the wrong pair
// order or fixed-point disparities left unscaled scores over 50%.
void expect_sgbm_floors(const Scores& s) {
  EXPECT_LT(s.sgbm.bad_percent, 10.0);
  EXPECT_LT(s.sgbm.average_error, 8.0);
  EXPECT_GT(s.sgbm.coverage, 50.0);
  // WLS fills the holes SGBM leaves (in the band it can match) and so scores more pixels; it is
  // worse on bad-2.0 over those (it also fills occlusions and smooths edges) but no worse on bad or
  // missing, the share that counts a hole as an error.
  EXPECT_GT(s.wls.coverage, s.sgbm.coverage + 3.0);
  EXPECT_LT(s.wls.bad_or_missing_percent, s.sgbm.bad_or_missing_percent + 3.0);
  EXPECT_LT(s.wls.bad_percent, 25.0);
}

TEST(Disparity, AloeUnderTheFloor) {
  ICV_REQUIRE_DATASET(dir, stereo_test::kAloe);
  expect_sgbm_floors(score(stereo_test::load_aloe(dir)));
}

TEST(Disparity, MotorcycleUnderTheFloor) {
  ICV_REQUIRE_DATASET(dir, stereo_test::kMotorcycle);
  expect_sgbm_floors(score(stereo_test::load_motorcycle(dir)));
}

TEST(Disparity, TheFloorCatchesABrokenMatcher) {
  ICV_REQUIRE_DATASET(dir, stereo_test::kMotorcycle);
  const auto pair = stereo_test::load_motorcycle(dir);
  // The pair swapped (a disparity of the wrong sign) ...
  const cv::Mat1f swapped = st::compute_disparity(pair.right, pair.left);
  EXPECT_GT(st::error_stats(swapped, pair.truth).bad_percent, 50.0);
  // ... or SGBM's sixteenths taken for pixels.
  const cv::Mat1f unscaled = cv::Mat(st::compute_disparity(pair.left, pair.right) * 16.0f);
  EXPECT_GT(st::error_stats(unscaled, pair.truth).bad_percent, 50.0);
}

TEST(Disparity, ExactOnASyntheticPair) {
  const auto pair = stereo_test::box_pair();
  for (bool wls : {false, true}) {
    st::DisparityOptions options;
    options.wls = wls;
    const cv::Mat1f d = st::compute_disparity(pair.left, pair.right, options);
    ASSERT_EQ(d.size(), pair.left.size());
    // SGBM cannot match the left band as wide as its disparity range: nothing there.
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < 90; ++x) ASSERT_FALSE(st::known(d(y, x))) << x << "," << y;
    }
    const cv::Mat1b nonocc = st::nonoccluded_from_truth(pair.truth);
    const st::DisparityErrors e = st::evaluate(d, pair.truth, 1.0, nonocc);
    ASSERT_TRUE(e.nonoccluded);
    EXPECT_LT(e.nonoccluded->bad_percent, 3.0) << (wls ? "WLS" : "SGBM");
    EXPECT_GT(e.nonoccluded->coverage, 60.0) << (wls ? "WLS" : "SGBM");
  }
}

// The band SGBM leaves unmatched, matched with full_width: wherever the right image holds the
// pixel's match (x - d inside it), within 1 px of the exact disparity; elsewhere as before.
TEST(Disparity, FullWidthMatchesTheBands) {
  const auto pair = stereo_test::box_pair();
  const cv::Mat1b nonocc = st::nonoccluded_from_truth(pair.truth);
  for (bool wls : {false, true}) {
    st::DisparityOptions options;
    options.wls = wls;
    options.full_width = true;
    const cv::Mat1f d = st::compute_disparity(pair.left, pair.right, options);
    ASSERT_EQ(d.size(), pair.left.size());
    int band = 0, right = 0;
    const int from = 6 + 4;  // the background's disparity and the block's half: its match is inside
    for (int y = 4; y < d.rows - 4; ++y) {
      for (int x = from; x < 90; ++x) {
        ++band;
        right += st::known(d(y, x)) && std::abs(d(y, x) - pair.truth(y, x)) <= 1.0f;
      }
    }
    EXPECT_GT(right, band * 9 / 10) << (wls ? "WLS" : "SGBM") << ": " << right << " of " << band;
    const st::DisparityErrors e = st::evaluate(d, pair.truth, 1.0, nonocc);
    ASSERT_TRUE(e.nonoccluded);
    EXPECT_LT(e.nonoccluded->bad_percent, 3.0) << (wls ? "WLS" : "SGBM");
    EXPECT_GT(e.nonoccluded->coverage, 85.0) << (wls ? "WLS" : "SGBM");
  }
}

// On both real pairs the bands add pixels at no worse an error rate (a few points above SGBM's
// own: the band holds the pixels nearest the image's side).
TEST(Disparity, FullWidthOnTheRealPairs) {
  ICV_REQUIRE_DATASET(aloe, stereo_test::kAloe);
  ICV_REQUIRE_DATASET(motorcycle, stereo_test::kMotorcycle);
  for (const auto& pair : {stereo_test::load_aloe(aloe), stereo_test::load_motorcycle(motorcycle)}) {
    st::DisparityOptions options;
    const st::ErrorStats plain =
        st::error_stats(st::compute_disparity(pair.left, pair.right, options), pair.truth);
    options.full_width = true;
    const st::ErrorStats full =
        st::error_stats(st::compute_disparity(pair.left, pair.right, options), pair.truth);
    std::cout << "bad-2.0 " << plain.bad_percent << "% over " << plain.coverage << "%; full width "
              << full.bad_percent << "% over " << full.coverage << "%\n";
    EXPECT_GT(full.coverage, plain.coverage + 5.0);
    EXPECT_LT(full.bad_percent, plain.bad_percent + 3.0);
  }
}

TEST(Disparity, GreyImagesWork) {
  const auto pair = stereo_test::box_pair();
  cv::Mat l, r;
  cv::cvtColor(pair.left, l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(pair.right, r, cv::COLOR_BGR2GRAY);
  const cv::Mat1f d = st::compute_disparity(l, r);
  EXPECT_LT(st::error_stats(d, pair.truth, 1.0, st::nonoccluded_from_truth(pair.truth)).bad_percent, 3.0);
}

std::string disparity_error(const cv::Mat& l, const cv::Mat& r, const st::DisparityOptions& o = {}) {
  try {
    st::compute_disparity(l, r, o);
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Disparity, BadInputIsReported) {
  const cv::Mat a(240, 320, CV_8UC3, cv::Scalar::all(100));
  EXPECT_NE(disparity_error(a, cv::Mat(240, 300, CV_8UC3)).find("320x240 but the right is 300x240"),
            std::string::npos);
  EXPECT_NE(disparity_error(a, cv::Mat()).find("empty"), std::string::npos);
  EXPECT_NE(disparity_error(a, cv::Mat(240, 320, CV_8UC1)).find("of one type"), std::string::npos);
  const cv::Mat f(240, 320, CV_32FC3);
  EXPECT_NE(disparity_error(f, f).find("8-bit"), std::string::npos);
  const cv::Mat narrow(10, 20, CV_8UC1, cv::Scalar(1));
  st::DisparityOptions raw;
  raw.reference_width = 0;
  EXPECT_NE(disparity_error(narrow, narrow, raw).find("too narrow"), std::string::npos);
  raw.sgbm.num_disparities = 100;
  EXPECT_NE(disparity_error(a, a, raw).find("multiple of 16"), std::string::npos);
  raw.sgbm.num_disparities = 96;
  raw.sgbm.block_size = 4;
  EXPECT_NE(disparity_error(a, a, raw).find("block_size must be odd"), std::string::npos);
  // A featureless pair is not an error. (SGBM's uniqueness test passes on perfectly flat costs, so
  // such a map is not empty; the segmentation does not use it.)
  EXPECT_EQ(st::compute_disparity(a, a).size(), a.size());
}

}  // namespace
