// The function table: totality, determinism, exact semantics, table integrity, docs in sync.
#include <gtest/gtest.h>

#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cgpip/functions.hpp"
#include "test_support.hpp"

namespace {

using cgpip::FunctionSpec;
using cgpip::Params;

const FunctionSpec& spec(std::string_view name) {
  const int i = cgpip::function_index(name);
  EXPECT_GE(i, 0) << name;
  return cgpip::function_table()[static_cast<std::size_t>(i)];
}

cv::Mat run(std::string_view name, const cv::Mat& a, const cv::Mat& b, const Params& p = {}) {
  return spec(name).eval(a, b, p);
}
cv::Mat run(std::string_view name, const cv::Mat& a, const Params& p = {}) { return run(name, a, a, p); }

cv::Mat filled(int rows, int cols, float v) { return cv::Mat(rows, cols, CV_32FC1, cv::Scalar(v)); }

cv::Mat random_image(std::mt19937& rng, int rows, int cols, float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  cv::Mat m(rows, cols, CV_32FC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m.at<float>(y, x) = d(rng);
  return m;
}

// Random values in 0..255 with some pixels replaced by +-1e30 or +-FLT_MAX.
cv::Mat huge_image(std::mt19937& rng, int rows, int cols) {
  cv::Mat m = random_image(rng, rows, cols, 0.0f, 255.0f);
  const float big[] = {1e30f, -1e30f, FLT_MAX, -FLT_MAX, 1e9f};
  std::uniform_int_distribution<int> pick(0, 9);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      if (int k = pick(rng); k < 5) m.at<float>(y, x) = big[k];
  return m;
}

Params random_params(std::mt19937& rng, bool wild) {
  Params p;
  if (!wild) {
    p.p0 = std::uniform_real_distribution<float>(cgpip::kP0Min, cgpip::kP0Max)(rng);
    p.p1 = std::uniform_int_distribution<int>(cgpip::kP12Min, cgpip::kP12Max)(rng);
    p.p2 = std::uniform_int_distribution<int>(cgpip::kP12Min, cgpip::kP12Max)(rng);
    p.gabor_freq = std::uniform_int_distribution<int>(cgpip::kGaborFreqMin, cgpip::kGaborFreqMax)(rng);
    p.gabor_orient = std::uniform_int_distribution<int>(cgpip::kGaborOrientMin, cgpip::kGaborOrientMax)(rng);
    return p;
  }
  const float reals[] = {1e30f, -1e30f, FLT_MAX, -FLT_MAX, 1e-30f, -0.0f, 1e6f, -4096.0f};
  const int ints[] = {INT_MIN, INT_MAX, -1000, 1000, 17, -17, 64, INT_MIN + 1};
  std::uniform_int_distribution<int> pick(0, 7);
  p.p0 = reals[pick(rng)];
  p.p1 = ints[pick(rng)];
  p.p2 = ints[pick(rng)];
  p.gabor_freq = ints[pick(rng)];
  p.gabor_orient = ints[pick(rng)];
  return p;
}

bool identical(const cv::Mat& x, const cv::Mat& y) {
  if (x.size() != y.size() || x.type() != y.type()) return false;
  for (int r = 0; r < x.rows; ++r)
    if (std::memcmp(x.ptr(r), y.ptr(r), x.elemSize() * static_cast<std::size_t>(x.cols)) != 0) return false;
  return true;
}

// cv::checkRange also rejects FLT_MAX itself, which is finite: check each value instead.
bool all_finite(const cv::Mat& m) {
  for (int r = 0; r < m.rows; ++r) {
    const float* p = m.ptr<float>(r);
    for (int c = 0; c < m.cols; ++c)
      if (!std::isfinite(p[c])) return false;
  }
  return true;
}

// Calls f and checks every property of a kernel's output.
void check_total(const FunctionSpec& f, const cv::Mat& a, const cv::Mat& b, const Params& p) {
  SCOPED_TRACE(::testing::Message() << f.name << " on " << a.cols << "x" << a.rows << " p0=" << p.p0
                                    << " p1=" << p.p1 << " p2=" << p.p2 << " gf=" << p.gabor_freq
                                    << " go=" << p.gabor_orient);
  const cv::Mat a0 = a.clone(), b0 = b.clone();
  cv::Mat out;
  ASSERT_NO_THROW(out = f.eval(a, b, p));
  ASSERT_EQ(out.type(), CV_32FC1);
  ASSERT_EQ(out.size(), a.size());
  ASSERT_TRUE(out.isContinuous());
  ASSERT_TRUE(all_finite(out)) << "NaN or Inf in the output";
  ASSERT_TRUE(identical(a, a0)) << "input a modified";
  ASSERT_TRUE(identical(b, b0)) << "input b modified";
}

std::vector<const FunctionSpec*> kernels() {
  std::vector<const FunctionSpec*> out;
  for (const auto& f : cgpip::function_table())
    if (f.eval != nullptr) out.push_back(&f);
  return out;
}

// ---- (a) totality ----

TEST(Functions, TotalOnSmallAndOddImages) {
  std::mt19937 rng(12345);
  const cv::Size sizes[] = {{1, 1}, {2, 1}, {1, 2}, {3, 2}, {1, 3}, {3, 3}, {17, 13}};
  for (const auto* f : kernels()) {
    for (const auto& s : sizes) {
      const cv::Mat images[] = {random_image(rng, s.height, s.width, 0.0f, 255.0f),
                                filled(s.height, s.width, 0.0f), filled(s.height, s.width, 255.0f),
                                huge_image(rng, s.height, s.width),
                                random_image(rng, s.height, s.width, -1e30f, 1e30f)};
      for (const auto& a : images) {
        const cv::Mat b = random_image(rng, s.height, s.width, -300.0f, 300.0f);
        check_total(*f, a, b, Params{});
        for (int i = 0; i < 3; ++i) check_total(*f, a, b, random_params(rng, false));
        for (int i = 0; i < 3; ++i) check_total(*f, a, b, random_params(rng, true));
        check_total(*f, b, a, random_params(rng, true));
        if (HasFatalFailure()) return;  // one failing case is enough to report
      }
    }
  }
}

TEST(Functions, TotalOnEveryParamExtreme) {
  std::mt19937 rng(7);
  const cv::Mat a = huge_image(rng, 9, 11), b = random_image(rng, 9, 11, 0, 255);
  const int ints[] = {INT_MIN, -17, -16, -1, 0, 1, 16, 17, INT_MAX};
  const float reals[] = {-FLT_MAX, -1e30f, -255.0f, 0.0f, 0.5f, 255.0f, 1e30f, FLT_MAX};
  for (const auto* f : kernels()) {
    for (int i : ints) {
      Params p;
      p.p1 = p.p2 = p.gabor_freq = p.gabor_orient = i;
      for (float r : reals) {
        p.p0 = r;
        check_total(*f, a, b, p);
        if (HasFatalFailure()) return;
      }
    }
  }
}

TEST(Functions, TotalOnLargeImage) {
  std::mt19937 rng(99);
  const cv::Mat a = random_image(rng, 480, 640, 0.0f, 255.0f);
  const cv::Mat b = random_image(rng, 480, 640, 0.0f, 255.0f);
  for (const auto* f : kernels()) {
    check_total(*f, a, b, random_params(rng, false));  // one draw: the large case is slow under ASan
    if (HasFatalFailure()) return;
  }
}

// A view into a larger image (not continuous) gives the same result as a continuous copy.
TEST(Functions, NonContinuousInputs) {
  std::mt19937 rng(3);
  const cv::Mat big_a = random_image(rng, 30, 40, 0, 255), big_b = random_image(rng, 30, 40, 0, 255);
  const cv::Rect roi(5, 3, 21, 17);
  const cv::Mat a = big_a(roi), b = big_b(roi);
  ASSERT_FALSE(a.isContinuous());
  for (const auto* f : kernels()) {
    const Params p = random_params(rng, false);
    SCOPED_TRACE(f->name);
    check_total(*f, a, b, p);
    if (HasFatalFailure()) return;
    EXPECT_TRUE(identical(f->eval(a, b, p), f->eval(a.clone(), b.clone(), p)));
  }
}

// ---- (b) determinism ----

std::vector<cv::Mat> run_all(const cv::Mat& a, const cv::Mat& b, const std::vector<Params>& ps) {
  const auto ks = kernels();
  std::vector<cv::Mat> out;
  for (std::size_t i = 0; i < ks.size(); ++i) out.push_back(ks[i]->eval(a, b, ps[i]));
  return out;
}

TEST(Functions, Deterministic) {
  std::mt19937 rng(2024);
  const cv::Mat a = random_image(rng, 120, 160, 0, 255), b = random_image(rng, 120, 160, 0, 255);
  std::vector<Params> ps;
  for (std::size_t i = 0; i < kernels().size(); ++i) ps.push_back(random_params(rng, false));
  const auto ref = run_all(a, b, ps);
  const auto again = run_all(a, b, ps);
  const auto ks = kernels();
  for (std::size_t i = 0; i < ref.size(); ++i) EXPECT_TRUE(identical(ref[i], again[i])) << ks[i]->name;

  // Concurrent callers (as the engine's TBB workers are) get the same bits.
  std::vector<std::vector<cv::Mat>> results(4);
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back([&] { r = run_all(a, b, ps); });
  for (auto& t : threads) t.join();
  for (const auto& r : results)
    for (std::size_t i = 0; i < ref.size(); ++i)
      EXPECT_TRUE(identical(ref[i], r[i])) << ks[i]->name << " (concurrent)";

  // And OpenCV's own thread count does not matter.
  const int saved = cv::getNumThreads();
  for (int n : {1, 2, 4}) {
    cv::setNumThreads(n);
    const auto r = run_all(a, b, ps);
    for (std::size_t i = 0; i < ref.size(); ++i)
      EXPECT_TRUE(identical(ref[i], r[i])) << ks[i]->name << " with " << n << " OpenCV threads";
  }
  cv::setNumThreads(saved);
}

// ---- (c) exact values ----

float at(const cv::Mat& m, int r = 0, int c = 0) { return m.at<float>(r, c); }

Params p0(float v) {
  Params p;
  p.p0 = v;
  return p;
}
Params p12(int a, int b = 0) {
  Params p;
  p.p1 = a;
  p.p2 = b;
  return p;
}

TEST(Functions, Arithmetic) {
  const cv::Mat one = filled(2, 3, 1), two = filled(2, 3, 2), zero = filled(2, 3, 0);
  EXPECT_EQ(at(run("ADD", one, two)), 3.0f);
  EXPECT_EQ(at(run("SUB", one, two)), -1.0f);
  EXPECT_EQ(at(run("MUL", two, two)), 4.0f);
  EXPECT_EQ(at(run("DIV", one, two)), 0.5f);
  EXPECT_EQ(at(run("DIV", two, zero)), 2.0f);  // protected: a where |b| < 1e-6
  EXPECT_EQ(at(run("DIV", two, filled(2, 3, 1e-7f))), 2.0f);
  EXPECT_EQ(at(run("AVG", one, two)), 1.5f);
  EXPECT_EQ(at(run("ABSDIFF", one, two)), 1.0f);
  EXPECT_EQ(at(run("MIN", one, two)), 1.0f);
  EXPECT_EQ(at(run("MAX", one, two)), 2.0f);
  EXPECT_EQ(at(run("MUL", filled(1, 1, 1e30f), filled(1, 1, 1e30f))), 1e9f);  // clamped
  EXPECT_EQ(at(run("ADDC", one, p0(2.5f))), 3.5f);
  EXPECT_EQ(at(run("SUBC", one, p0(2.5f))), -1.5f);
  EXPECT_EQ(at(run("MULC", two, p0(-3))), -6.0f);
  EXPECT_EQ(at(run("MINC", two, p0(1.5f))), 1.5f);
  EXPECT_EQ(at(run("MAXC", two, p0(7))), 7.0f);
  EXPECT_EQ(at(run("CONST", one, p0(42.5f))), 42.5f);
  EXPECT_EQ(at(run("CONST", one, p0(1e30f))), 1e9f);
  const cv::Mat nop = run("NOP", two);
  EXPECT_EQ(nop.data, two.data);  // documented: the identity shares a continuous input
}

TEST(Functions, PointwiseMaths) {
  const cv::Mat zero = filled(1, 2, 0), m4 = filled(1, 2, -4);
  EXPECT_EQ(at(run("INVERT", zero)), 255.0f);
  EXPECT_EQ(at(run("ABS", m4)), 4.0f);
  EXPECT_EQ(at(run("SQRT", m4)), 2.0f);
  EXPECT_EQ(at(run("SQUARE", m4)), 16.0f);
  EXPECT_EQ(at(run("LOG", zero)), 0.0f);
  EXPECT_NEAR(at(run("LOG", filled(1, 1, -(std::exp(2.0f) - 1)))), 2.0f, 1e-5);
  EXPECT_EQ(at(run("EXP", zero)), 1.0f);
  EXPECT_NEAR(at(run("EXP", filled(1, 1, 1000))), std::exp(20.0f), 1e3);
  EXPECT_NEAR(at(run("POW", filled(1, 1, -3), p0(128))), 9.0f, 1e-4);  // e = 2
  EXPECT_NEAR(at(run("POW", zero, p0(-64))), 1000.0f, 1e-1);           // e = -1, base >= 1e-3
  EXPECT_EQ(at(run("CLAMP", m4)), 0.0f);
  EXPECT_EQ(at(run("CLAMP", filled(1, 1, 300))), 255.0f);
  EXPECT_NEAR(at(run("SIGMOID", filled(1, 1, 100), p0(100))), 127.5f, 1e-3);
}

TEST(Functions, Thresholds) {
  cv::Mat m = (cv::Mat_<float>(1, 3) << 10, 20, 30);
  const cv::Mat t = run("THRESHOLD", m, p0(20));
  EXPECT_EQ(at(t, 0, 0), 0.0f);
  EXPECT_EQ(at(t, 0, 1), 0.0f);  // strictly greater
  EXPECT_EQ(at(t, 0, 2), 255.0f);
  const cv::Mat ti = run("THRESHOLD_INV", m, p0(20));
  EXPECT_EQ(at(ti, 0, 1), 255.0f);
  EXPECT_EQ(at(ti, 0, 2), 0.0f);
  Params p = p0(20);
  p.p1 = 0;  // half-width 8
  const cv::Mat r = run("IN_RANGE", (cv::Mat_<float>(1, 3) << 12, 28, 29), p);
  EXPECT_EQ(at(r, 0, 0), 255.0f);
  EXPECT_EQ(at(r, 0, 1), 255.0f);
  EXPECT_EQ(at(r, 0, 2), 0.0f);
  cv::Mat spot = filled(5, 5, 0);
  spot.at<float>(2, 2) = 100;
  const cv::Mat ad = run("ADAPTIVE_THRESHOLD", spot, p0(0));
  EXPECT_EQ(at(ad, 2, 2), 255.0f);
  EXPECT_EQ(at(ad, 0, 0), 0.0f);
}

TEST(Functions, StatisticsAndNormalisation) {
  const cv::Mat m = (cv::Mat_<float>(2, 2) << 1, 2, 3, 10);
  EXPECT_EQ(cv::countNonZero(run("MIN_VALUE", m) != 1.0f), 0);
  EXPECT_EQ(cv::countNonZero(run("MAX_VALUE", m) != 10.0f), 0);
  EXPECT_EQ(cv::countNonZero(run("AVG_VALUE", m) != 4.0f), 0);
  double lo = 0, hi = 0;
  cv::minMaxLoc(run("NORMALISE", m), &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);
  cv::minMaxLoc(run("NORMALISE", filled(3, 3, 7)), &lo, &hi);
  EXPECT_EQ(hi, 0.0);  // constant image -> 0
  cv::minMaxLoc(run("LOCAL_STD", filled(6, 7, 100), p12(2, 1)), &lo, &hi);
  EXPECT_LE(hi, 1e-3);
  const cv::Mat alt = (cv::Mat_<float>(1, 4) << 0, 10, 0, 10);
  EXPECT_NEAR(at(run("LOCAL_STD", alt, p12(0, 0)), 0, 1), 0.0f, 1e-4);  // 1x1 window
  EXPECT_EQ(at(run("LOCAL_MIN", alt, p12(1, 0)), 0, 1), 0.0f);
  EXPECT_EQ(at(run("LOCAL_MAX", alt, p12(1, 0)), 0, 2), 10.0f);
  EXPECT_NEAR(at(run("LOCAL_AVG", alt, p12(1, 0)), 0, 1), 10.0f / 3, 1e-5);
  EXPECT_EQ(at(run("LOCAL_NORMALISE", alt, p12(1, 0)), 0, 1), 255.0f);
  double elo = 0, ehi = 0;
  std::mt19937 rng(1);
  cv::minMaxLoc(run("EQUALISE_HIST", random_image(rng, 20, 20, 50, 60)), &elo, &ehi);
  EXPECT_GE(elo, 0.0);
  EXPECT_EQ(ehi, 255.0);
}

TEST(Functions, Geometry) {
  const cv::Mat m = (cv::Mat_<float>(2, 3) << 0, 1, 2, 3, 4, 5);
  const cv::Mat r = run("SHIFT", m, p12(1, 0));  // move right by 1, wrapping
  EXPECT_EQ(at(r, 0, 0), 2.0f);
  EXPECT_EQ(at(r, 0, 1), 0.0f);
  EXPECT_EQ(at(r, 1, 0), 5.0f);
  const cv::Mat d = run("SHIFT", m, p12(-4, 3));  // dx = -4 = -1 mod 3, dy = 3 = 1 mod 2
  EXPECT_EQ(at(d, 0, 0), 4.0f);
  EXPECT_EQ(at(run("SHIFT_UP", m, p12(1)), 0, 0), 3.0f);
  EXPECT_EQ(at(run("SHIFT_DOWN", m, p12(1)), 0, 0), 3.0f);
  EXPECT_EQ(at(run("SHIFT_LEFT", m, p12(1)), 0, 0), 1.0f);
  EXPECT_EQ(at(run("SHIFT_RIGHT", m, p12(1)), 0, 0), 2.0f);
  const cv::Mat one = filled(1, 1, 7);
  EXPECT_TRUE(identical(run("RESCALE", one, p0(0)), one));  // smaller than the factor: unchanged
  const cv::Mat ramp = (cv::Mat_<float>(2, 2) << 0, 2, 4, 6);
  EXPECT_EQ(run("RESCALE", ramp, p0(10)).at<float>(0, 0), 3.0f);  // factor 2: the mean, spread back
  EXPECT_EQ(run("RESCALE", filled(8, 8, 9), p0(255)).at<float>(3, 3), 9.0f);
}

TEST(Functions, FiltersAndMorphology) {
  cv::Mat spot = filled(7, 7, 0);
  spot.at<float>(3, 3) = 1;
  const cv::Mat dil = run("DILATE", spot, p12(1));  // 3x3
  EXPECT_EQ(cv::countNonZero(dil), 9);
  EXPECT_EQ(cv::countNonZero(run("ERODE", spot, p12(0))), 0);
  EXPECT_EQ(cv::countNonZero(run("MORPH_GRADIENT", spot, p12(1))), 9);
  EXPECT_EQ(at(run("TOPHAT", spot, p12(1)), 3, 3), 1.0f);
  EXPECT_TRUE(identical(run("GAUSS", spot, p12(0)), spot));  // k = 1
  EXPECT_NEAR(cv::sum(run("GAUSS", spot, p12(1)))[0], 1.0, 1e-5);
  EXPECT_NEAR(cv::sum(run("BLUR", spot, p12(1)))[0], 1.0, 1e-5);
  EXPECT_EQ(at(run("MEDIAN", spot, p12(1)), 3, 3), 0.0f);
  EXPECT_EQ(at(run("LOCAL_MEDIAN", filled(4, 4, 12.4f), p12(3)), 1, 1), 12.0f);  // 8-bit
  EXPECT_EQ(at(run("BILATERAL", filled(5, 5, 3), p12(2, 2)), 2, 2), 3.0f);
  EXPECT_NEAR(at(run("UNSHARPEN", spot, p12(1)), 3, 3), 1.0f + 1.5f * (1.0f - 0.25f), 1e-5);

  cv::Mat ramp(5, 6, CV_32FC1);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(x);
  EXPECT_EQ(at(run("SOBELX", ramp, p12(1)), 2, 2), 8.0f);  // 3x3 Sobel on slope 1
  EXPECT_EQ(at(run("SOBELY", ramp, p12(1)), 2, 2), 0.0f);
  EXPECT_EQ(at(run("SOBEL", ramp, p12(1)), 2, 2), 8.0f);
  EXPECT_EQ(at(run("LAPLACE", ramp, p12(1)), 2, 2), 0.0f);

  cv::Mat step = filled(16, 16, 0);
  step(cv::Rect(8, 0, 8, 16)).setTo(200);
  const cv::Mat canny = run("CANNY", step, p0(50));
  EXPECT_GT(cv::countNonZero(canny), 0);
  EXPECT_EQ(cv::countNonZero((canny != 0) & (canny != 255)), 0);

  cv::Mat bg = filled(5, 5, 100);
  bg.at<float>(2, 2) = 0;
  const cv::Mat dt = run("DISTANCE_TRANSFORM", bg, p0(50));
  EXPECT_EQ(at(dt, 2, 2), 0.0f);
  EXPECT_NEAR(at(dt, 2, 3), 1.0f, 0.05);
  EXPECT_EQ(at(run("DISTANCE_TRANSFORM", bg, p0(-1)), 0, 0), 10.0f);  // no background: rows+cols
}

TEST(Functions, Gabor) {
  Params p;
  p.gabor_freq = 16;
  p.gabor_orient = 2;
  const cv::Mat flat = run("GABOR", filled(12, 12, 100), p);
  double lo = 0, hi = 0;
  cv::minMaxLoc(flat, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 100.0 + 1e-3);  // envelope sums to 1
  // theta and theta + pi give the same magnitude.
  std::mt19937 rng(5);
  const cv::Mat img = random_image(rng, 20, 20, 0, 255);
  Params q = p, r = p;
  q.gabor_orient = -8;
  r.gabor_orient = 8;
  cv::Mat diff;
  cv::absdiff(run("GABOR", img, q), run("GABOR", img, r), diff);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1e-2);
  q.p0 = 200;  // factor 4: an image smaller than that is filtered as it is
  const cv::Mat tiny = random_image(rng, 3, 3, 0, 255);
  EXPECT_TRUE(identical(run("RESIZE_THEN_GABOR", tiny, q), run("GABOR", tiny, q)));
}

// ---- (d) table integrity ----

TEST(FunctionTable, Integrity) {
  const auto table = cgpip::function_table();
  EXPECT_GE(table.size(), 66u);
  std::set<std::string_view> names, methods;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& f = table[i];
    SCOPED_TRACE(f.name);
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate name";
    EXPECT_TRUE(methods.insert(f.method).second) << "duplicate method " << f.method;
    EXPECT_GE(f.arity, 0);
    EXPECT_LE(f.arity, 2);
    EXPECT_EQ(f.eval == nullptr, f.input_move != cgpip::InputMove::kNone);
    if (f.input_move != cgpip::InputMove::kNone) {
      EXPECT_EQ(f.arity, 0);
    }
    EXPECT_FALSE(f.doc.empty());
    EXPECT_FALSE(f.method.empty());
    EXPECT_EQ(cgpip::function_index(f.name), static_cast<int>(i));
    for (char c : f.name) EXPECT_TRUE((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_');
    EXPECT_EQ(f.uses & ~0x1Fu, 0u);
  }
  EXPECT_EQ(cgpip::function_index("NO_SUCH_FUNCTION"), -1);
  const char* required[] = {"INP",
                            "INPP",
                            "SKIP",
                            "CONST",
                            "NOP",
                            "ADD",
                            "SUB",
                            "MUL",
                            "DIV",
                            "AVG",
                            "ABSDIFF",
                            "MIN",
                            "MAX",
                            "ADDC",
                            "SUBC",
                            "MULC",
                            "MINC",
                            "MAXC",
                            "LOG",
                            "EXP",
                            "SQRT",
                            "POW",
                            "ABS",
                            "INVERT",
                            "DILATE",
                            "ERODE",
                            "OPEN",
                            "CLOSE",
                            "MORPH_GRADIENT",
                            "TOPHAT",
                            "BLACKHAT",
                            "GAUSS",
                            "GAUSS2",
                            "BLUR",
                            "MEDIAN",
                            "BILATERAL",
                            "UNSHARPEN",
                            "LAPLACE",
                            "SOBEL",
                            "SOBELX",
                            "SOBELY",
                            "CANNY",
                            "GABOR",
                            "RESIZE_THEN_GABOR",
                            "THRESHOLD",
                            "THRESHOLD_INV",
                            "ADAPTIVE_THRESHOLD",
                            "IN_RANGE",
                            "NORMALISE",
                            "EQUALISE_HIST",
                            "LOCAL_NORMALISE",
                            "SHIFT",
                            "SHIFT_UP",
                            "SHIFT_DOWN",
                            "SHIFT_LEFT",
                            "SHIFT_RIGHT",
                            "RESCALE",
                            "MIN_VALUE",
                            "MAX_VALUE",
                            "AVG_VALUE",
                            "LOCAL_MIN",
                            "LOCAL_MAX",
                            "LOCAL_AVG",
                            "LOCAL_STD",
                            "DISTANCE_TRANSFORM"};
  for (const char* r : required) EXPECT_GE(cgpip::function_index(r), 0) << r;
  EXPECT_EQ(spec("INP").input_move, cgpip::InputMove::kNext);
  EXPECT_EQ(spec("INPP").input_move, cgpip::InputMove::kPrevious);
  EXPECT_EQ(spec("SKIP").input_move, cgpip::InputMove::kSkip);
  EXPECT_EQ(spec("CONST").arity, 0);
  EXPECT_EQ(spec("NOP").arity, 1);
  // The publications' method names.
  EXPECT_EQ(spec("THRESHOLD").method, "threshold");
  EXPECT_EQ(spec("ABSDIFF").method, "absdiff");
  EXPECT_EQ(spec("BILATERAL").method, "SmoothBilateral");
  EXPECT_EQ(spec("SQRT").method, "Sqrt");
  EXPECT_EQ(spec("NORMALISE").method, "Normalize");
}

TEST(FunctionTable, ParameterHelpers) {
  EXPECT_EQ(cgpip::odd_kernel_size(0), 1);
  EXPECT_EQ(cgpip::odd_kernel_size(-3), 7);
  EXPECT_EQ(cgpip::odd_kernel_size(8), 17);
  EXPECT_EQ(cgpip::odd_kernel_size(16), 17);
  EXPECT_EQ(cgpip::odd_kernel_size(INT_MIN), 17);
  EXPECT_EQ(cgpip::odd_kernel_size(INT_MAX), 17);
  EXPECT_EQ(cgpip::iterations_or_half(0), 1);
  EXPECT_EQ(cgpip::iterations_or_half(-5), 5);
  EXPECT_EQ(cgpip::iterations_or_half(INT_MIN), 16);
  EXPECT_EQ(cgpip::iterations_or_half(1000), 16);
}

// ---- (e) docs/functions.md stays in sync with the table ----

std::string escape_pipes(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string genes(std::uint8_t uses) {
  static const std::pair<std::uint8_t, const char*> names[] = {{cgpip::kUsesP0, "p0"},
                                                               {cgpip::kUsesP1, "p1"},
                                                               {cgpip::kUsesP2, "p2"},
                                                               {cgpip::kUsesGaborFreq, "gabor_freq"},
                                                               {cgpip::kUsesGaborOrient, "gabor_orient"}};
  std::string out;
  for (const auto& [bit, n] : names)
    if (uses & bit) out += (out.empty() ? "" : ", ") + std::string(n);
  return out.empty() ? "-" : out;
}

std::string render_row(const FunctionSpec& f) {
  std::ostringstream os;
  os << "| `" << f.name << "` | " << f.arity << " | " << genes(f.uses) << " | `" << f.method << "` | "
     << escape_pipes(f.doc) << " |";
  return os.str();
}

std::string render_doc() {
  std::ostringstream os;
  os << "# CGP-IP function table\n\n"
     << "<!-- Generated from the function table (cgpip/include/cgpip/functions.def); test_functions checks "
        "it. Regenerate with ICV_UPDATE_DOCS=1 build/bin/test_cgpip --gtest_filter='FunctionDocs.*'. -->\n\n"
     << "A new function is one line in cgpip/include/cgpip/functions.def (its name, icImage method, "
        "signature, kernel and mapping) and its kernel in cgpip/src/functions_*.cpp; the table, the "
        "kernels' declarations and the icImage methods are expanded from that list.\n\n"
     << "Notation: k(p) = 2 min(|p|, 8) + 1, in [1, 17]; n(p) = max(1, |p|), at most 16. p0 is read "
        "clamped to [-1e9, 1e9] (NaN as 0), p1 and p2 clamped to [-16, 16]. Results that could "
        "leave the finite range are clamped to [-1e9, 1e9] with NaN as 0. Every neighbourhood "
        "operation uses BORDER_REPLICATE (a view into a larger image is filtered as a whole image). "
        "x is the input image (a, b for two inputs); outputs are "
        "single-channel float of the input's size.\n\n"
     << "| name | arity | genes read | method | mapping |\n"
     << "|---|---|---|---|---|\n";
  for (const auto& f : cgpip::function_table()) os << render_row(f) << "\n";
  os << "\n" << cgpip::function_table().size() << " functions.\n";
  return os.str();
}

TEST(FunctionDocs, ListsExactlyEveryFunction) {
  const auto path = icv_test::source_dir() / "docs" / "functions.md";
  if (std::getenv("ICV_UPDATE_DOCS") != nullptr) {
    std::ofstream(path) << render_doc();
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << path << " is missing";
  std::set<std::string> listed;
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const auto end = line.find('`', 3);
    ASSERT_NE(end, std::string::npos) << line;
    const std::string name = line.substr(3, end - 3);
    EXPECT_TRUE(listed.insert(name).second) << "listed twice: " << name;
    rows.push_back(line);
    const int i = cgpip::function_index(name);
    EXPECT_GE(i, 0) << "docs list an unknown function: " << name;
    if (i >= 0) {
      EXPECT_EQ(line, render_row(cgpip::function_table()[static_cast<std::size_t>(i)]))
          << "stale row (regenerate with ICV_UPDATE_DOCS=1)";
    }
  }
  for (const auto& f : cgpip::function_table())
    EXPECT_TRUE(listed.count(std::string(f.name))) << "docs miss " << f.name;
}

}  // namespace
