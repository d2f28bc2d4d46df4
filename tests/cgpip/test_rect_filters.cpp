// The rectangular min / max filters (cgpip/src/rect_filters.cpp) against their own previous
// implementation (c66bf4b, kept in rect_filters_c66bf4b.cpp), bit for bit: the fourth round of
// issue 19 changed how the windows are bracketed (two vertical windows share their common rows;
// the horizontal passes read a padded row), and a search must give the same genome, so even the
// zero a window holding both +0 and -0 returns must stay the one it was. Every window size 1..17
// each way, through the function table's LOCAL_MIN / LOCAL_MAX (and DILATE / ERODE, the squares),
// on every small size, odd sizes, 320x240 and views into larger images, with values that are mostly
// zeros of both signs as well as uniform, few-valued, huge and subnormal ones.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "cgpip/functions.hpp"
#include "rect_filters_c66bf4b.hpp"

namespace {

using cgpip::Params;

cv::Mat run(std::string_view name, const cv::Mat& a, const Params& p) {
  const int i = cgpip::function_index(name);
  EXPECT_GE(i, 0) << name;
  return cgpip::function_table()[static_cast<std::size_t>(i)].eval(a, a, p);
}

int side(int p) { return 2 * std::min(std::abs(p), 8) + 1; }

enum class Values { zeros, uniform, few, extreme };

// A random image of the given kind: `zeros` is +0 and -0 with a few +-1 and +-1e-40 (subnormal)
// among them, so that most windows hold both zeros as their extreme.
cv::Mat random_image(int rows, int cols, Values kind, std::mt19937& rng) {
  cv::Mat m(rows, cols, CV_32FC1);
  std::uniform_real_distribution<float> uniform(-1000.0f, 1000.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  const float specials[] = {0.0f,
                            -0.0f,
                            1e-40f,
                            -1e-40f,
                            FLT_MAX,
                            -FLT_MAX,
                            1e9f,
                            -1e9f,
                            FLT_MIN,
                            -FLT_MIN,
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity()};
  std::uniform_int_distribution<int> special(0, static_cast<int>(std::size(specials)) - 1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      float v = 0;
      const int r = pick(rng);
      switch (kind) {
        case Values::zeros:
          v = r < 4
                  ? 0.0f
                  : (r < 8 ? -0.0f : (r == 8 ? (rng() % 2 ? 1.0f : -1.0f) : (rng() % 2 ? 1e-40f : -1e-40f)));
          break;
        case Values::uniform:
          v = uniform(rng);
          break;
        case Values::few:
          v = static_cast<float>(static_cast<int>(rng() % 3) - 1) * (r < 5 ? 0.0f : 1.0f);  // -1, +-0, 1
          if (v == 0 && rng() % 2) v = -0.0f;
          break;
        case Values::extreme:
          v = r < 6 ? specials[static_cast<std::size_t>(special(rng))] : uniform(rng) * 1e6f;
          break;
      }
      m.at<float>(y, x) = v;
    }
  return m;
}

bool bit_equal(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// LOCAL_MIN / LOCAL_MAX at w = side(p1), h = side(p2) against the reference; and DILATE / ERODE on
// the squares. Returns how many differ (0 expected).
int compare(const cv::Mat& a, int p1, int p2, const std::string& what) {
  int bad = 0;
  const Params p{0.0f, p1, p2};
  const int w = side(p1), h = side(p2);
  const cv::Mat mn = run("LOCAL_MIN", a, p), mx = run("LOCAL_MAX", a, p);
  if (!bit_equal(mn, rect_reference::local_min(a, w, h))) {
    ADD_FAILURE() << "LOCAL_MIN " << w << "x" << h << " on " << what;
    ++bad;
  }
  if (!bit_equal(mx, rect_reference::local_max(a, w, h))) {
    ADD_FAILURE() << "LOCAL_MAX " << w << "x" << h << " on " << what;
    ++bad;
  }
  if (p1 == p2 && p1 > 0) {
    if (!bit_equal(run("ERODE", a, p), rect_reference::local_min(a, w, w))) {
      ADD_FAILURE() << "ERODE " << w << " on " << what;
      ++bad;
    }
    if (!bit_equal(run("DILATE", a, p), rect_reference::local_max(a, w, w))) {
      ADD_FAILURE() << "DILATE " << w << " on " << what;
      ++bad;
    }
  }
  return bad;
}

std::string describe(const cv::Mat& a, Values kind) {
  return std::to_string(a.cols) + "x" + std::to_string(a.rows) + " kind " +
         std::to_string(static_cast<int>(kind)) + (a.isContinuous() ? "" : " (view)");
}

constexpr Values kKinds[] = {Values::zeros, Values::uniform, Values::few, Values::extreme};

}  // namespace

TEST(RectFilters, SmallImagesEqualThePreviousImplementationForEveryWindow) {
  std::mt19937 rng(19);
  int bad = 0;
  for (int rows = 1; rows <= 9; ++rows)
    for (int cols = 1; cols <= 19; ++cols)
      for (const Values kind : {Values::zeros, Values::extreme}) {
        const cv::Mat a = random_image(rows, cols, kind, rng);
        for (int p1 = 0; p1 <= 8; ++p1)
          for (int p2 = 0; p2 <= 8; ++p2) bad += compare(a, p1, p2, describe(a, kind));
        if (bad > 20) return;
      }
}

TEST(RectFilters, FrameSizedImagesAndViewsEqualThePreviousImplementation) {
  std::mt19937 rng(1919);
  int bad = 0;
  const cv::Size sizes[] = {{320, 240}, {321, 241}, {67, 31}, {1, 300}, {300, 1}, {33, 2}, {2, 33}};
  for (const cv::Size s : sizes)
    for (const Values kind : kKinds) {
      const cv::Mat a = random_image(s.height, s.width, kind, rng);
      // The squares (every morphology size) and a few rectangles each way.
      for (int p = 0; p <= 8; ++p) bad += compare(a, p, p, describe(a, kind));
      for (const auto& [p1, p2] : {std::pair{0, 8}, {8, 0}, {1, 2}, {2, 1}, {3, 7}, {7, 3}, {5, 1}, {2, 6}})
        bad += compare(a, p1, p2, describe(a, kind));
      if (bad > 20) return;
    }
  // Views (rows not contiguous) into a larger image, at odd offsets.
  for (const Values kind : kKinds) {
    const cv::Mat big = random_image(250, 340, kind, rng);
    const cv::Mat view = big(cv::Rect(7, 5, 320, 240));
    for (int p = 0; p <= 8; p += 2) bad += compare(view, p, p, describe(view, kind));
    bad += compare(view, 1, 4, describe(view, kind));
  }
}

// The test above can fail: a zero-heavy image has windows whose +0 / -0 answer depends on the
// order of the ops, so the previous implementation does return both zeros, and the sign matters.
TEST(RectFilters, ZeroHeavyImagesReturnBothZeros) {
  std::mt19937 rng(7);
  const cv::Mat a = random_image(240, 320, Values::zeros, rng);
  const cv::Mat m = rect_reference::local_min(a, 5, 5);
  int negative = 0, positive = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const float v = m.at<float>(y, x);
      if (v == 0) (std::signbit(v) ? negative : positive) += 1;
    }
  EXPECT_GT(negative, 0);
  EXPECT_GT(positive, 0);
}
