// Kernel ridge regression: it learns a smooth function and predicts it on held-out points, its
// inner cross-validation picks the length scale the data call for, the Huber fit resists wild
// rows, it is deterministic for a seed, its JSON round-trips, and bad input throws.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "icv/base/error.hpp"
#include "icv/localisation/krr.hpp"

namespace loc = icv::localisation;

namespace {

// y0 = sin(x0) + 0.5 x1^2, y1 = 100 x0 x1 + 1000 (a second target on another scale), plus
// Gaussian noise of `noise` (on y0; 100 times it on y1).
void smooth_rows(int n, unsigned seed, double noise, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> e(0.0, 1.0);
  x.resize(n, 2);
  y.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
    y(i, 0) = std::sin(x(i, 0)) + 0.5 * x(i, 1) * x(i, 1) + noise * e(rng);
    y(i, 1) = 100.0 * x(i, 0) * x(i, 1) + 1000.0 + 100.0 * noise * e(rng);
  }
}

double mae(const Eigen::MatrixXd& p, const Eigen::MatrixXd& y, int col) {
  return (p.col(col) - y.col(col)).cwiseAbs().mean();
}

}  // namespace

TEST(KernelRidge, PredictsASmoothFunctionOnHeldOutPoints) {
  Eigen::MatrixXd x, y, xt, yt;
  smooth_rows(400, 1, 0.02, x, y);
  smooth_rows(200, 2, 0.0, xt, yt);
  loc::KernelRidge k;
  const auto choices = k.train(x, y, {}, {});
  ASSERT_EQ(choices.size(), 2u);
  const Eigen::MatrixXd p = k.predict(xt);
  // Target ranges about 3 and 800: held out, both to about 1% of them.
  EXPECT_LT(mae(p, yt, 0), 0.03);
  EXPECT_LT(mae(p, yt, 1), 8.0);
  // Far better than the mean alone (the target's spread).
  EXPECT_LT(mae(p, yt, 0), 0.1 * (yt.col(0).array() - yt.col(0).mean()).abs().mean());
  for (const auto& c : choices) EXPECT_GT(c.inner_mae, 0.0);
}

TEST(KernelRidge, InnerCrossValidationPicksTheLengthScaleTheDataNeed) {
  // A wiggly function wants a short length scale; a linear one under noise a long one (a short
  // one would fit the noise).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> e(0.0, 0.2);
  const int n = 300;
  Eigen::MatrixXd x(n, 1), y(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    y(i, 0) = std::sin(4.0 * x(i, 0)) + e(rng);
    y(i, 1) = 0.3 * x(i, 0) + e(rng);
  }
  loc::KrrOptions o;
  o.length_scales = {0.1, 0.3, 1.0, 3.0};
  o.ridges = {1e-2, 1e-1, 1.0};
  loc::KernelRidge k;
  const auto c = k.train(x, y, {}, o);
  EXPECT_LT(c[0].length_scale, c[1].length_scale);
  EXPECT_LE(c[0].length_scale, 0.3);
  EXPECT_GE(c[1].length_scale, 1.0);
}

TEST(KernelRidge, HuberFitResistsWildRows) {
  Eigen::MatrixXd x, y, xt, yt;
  smooth_rows(300, 4, 0.02, x, y);
  smooth_rows(200, 5, 0.0, xt, yt);
  for (int i = 0; i < 300; i += 20) y(i, 0) += 5.0;  // 5% of the rows off by more than the range
  loc::KrrOptions o;
  o.length_scales = {0.5};  // the same kernel for both fits: only the loss differs
  o.ridges = {0.01};
  loc::KernelRidge huber, squared;
  huber.train(x, y, {}, o);
  o.huber = false;
  squared.train(x, y, {}, o);
  const double h = mae(huber.predict(xt), yt, 0), s = mae(squared.predict(xt), yt, 0);
  EXPECT_LT(h, 0.6 * s) << "huber " << h << ", squared " << s;
  EXPECT_LT(h, 0.08);
}

TEST(KernelRidge, DeterministicForASeedAndGroupsMatter) {
  Eigen::MatrixXd x, y;
  smooth_rows(200, 6, 0.3, x, y);
  std::vector<long> groups;
  for (int i = 0; i < 200; ++i) groups.push_back(i / 8);
  loc::KrrOptions o;
  loc::KernelRidge a, b;
  a.train(x, y, groups, o);
  b.train(x, y, groups, o);
  EXPECT_EQ(a.predict(x), b.predict(x));  // bit for bit
  // Another seed deals other inner folds: other inner errors.
  o.seed = 9;
  loc::KernelRidge c;
  c.train(x, y, groups, o);
  EXPECT_NE(a.choices()[0].inner_mae, c.choices()[0].inner_mae);
}

TEST(KernelRidge, JsonRoundTrip) {
  Eigen::MatrixXd x, y;
  smooth_rows(80, 7, 0.05, x, y);
  loc::KernelRidge a;
  a.train(x, y, {}, {});
  const auto b = loc::KernelRidge::from_json(nlohmann::json::parse(a.to_json().dump()), "model");
  EXPECT_LT((a.predict(x) - b.predict(x)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(b.inputs(), 2);
  EXPECT_EQ(b.outputs(), 2);
  nlohmann::json bad = a.to_json();
  bad["alpha"] = nlohmann::json::array({1.0, 2.0});
  EXPECT_THROW(loc::KernelRidge::from_json(bad, "model"), icv::InputError);
  bad = a.to_json();
  bad["kernel"] = "linear";
  EXPECT_THROW(loc::KernelRidge::from_json(bad, "model"), icv::InputError);
  EXPECT_THROW(loc::KernelRidge::from_json(nlohmann::json::array(), "model"), icv::InputError);
}

TEST(KernelRidge, RejectsBadInput) {
  Eigen::MatrixXd x, y;
  smooth_rows(20, 8, 0.0, x, y);
  loc::KernelRidge k;
  loc::KrrOptions o;
  EXPECT_THROW(k.train(x, y.topRows(10), {}, o), icv::InputError);  // row counts differ
  Eigen::MatrixXd nan = x;
  nan(3, 1) = std::nan("");
  EXPECT_THROW(k.train(nan, y, {}, o), icv::InputError);
  EXPECT_THROW(k.train(x, y, {1, 2, 3}, o), icv::InputError);  // one group id a row
  o.length_scales = {0.5, -1.0};
  EXPECT_THROW(k.train(x, y, {}, o), icv::InputError);
  o = {};
  o.ridges = {};
  EXPECT_THROW(k.train(x, y, {}, o), icv::InputError);
  k.train(x, y, {}, {});
  EXPECT_THROW(k.predict(Eigen::MatrixXd::Zero(2, 3)), icv::InputError);  // 3 inputs, not 2
}

namespace {

// y0 = sin(2 x0) + noise, y1 = x0 x2 + noise; x1 is pure noise for both, x2 irrelevant to y0.
// Rows come in groups of 5 sharing their inputs but for small jitter (like a target position
// seen from several head poses).
void relevance_rows(int groups, unsigned seed, Eigen::MatrixXd& x, Eigen::MatrixXd& y, std::vector<long>& g) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> e(0.0, 0.05);
  const int n = groups * 5;
  x.resize(n, 3);
  y.resize(n, 2);
  g.clear();
  for (int i = 0; i < groups; ++i) {
    const double a = u(rng), c = u(rng);
    for (int r = 0; r < 5; ++r) {
      const int row = i * 5 + r;
      x(row, 0) = a + e(rng);
      x(row, 1) = u(rng);
      x(row, 2) = c + e(rng);
      y(row, 0) = std::sin(2.0 * x(row, 0)) + e(rng);
      y(row, 1) = x(row, 0) * x(row, 2) + e(rng);
      g.push_back(i);
    }
  }
}

}  // namespace

TEST(KernelRidge, ArdGivesAnIrrelevantInputALongLengthScale) {
  Eigen::MatrixXd x, y, xt, yt;
  std::vector<long> g, gt;
  relevance_rows(60, 11, x, y, g);
  relevance_rows(40, 12, xt, yt, gt);
  loc::KrrOptions o;
  o.kernel = loc::KrrKernel::ard;
  loc::KernelRidge ard;
  const auto c = ard.train(x, y, g, o);
  ASSERT_EQ(c.size(), 2u);
  for (const auto& ch : c) ASSERT_EQ(ch.length_scales.size(), 3u);
  // x1 (noise) is switched off for both targets, x2 for y0 only.
  EXPECT_GT(c[0].length_scales[1], 4.0 * c[0].length_scales[0]);
  EXPECT_GT(c[0].length_scales[2], 4.0 * c[0].length_scales[0]);
  EXPECT_GT(c[1].length_scales[1], 4.0 * c[1].length_scales[0]);
  EXPECT_GT(c[1].length_scales[1], 4.0 * c[1].length_scales[2]);
  // ... and predicts held-out positions of y0 (one relevant input of three) better than one length
  // scale for all inputs; y1 (two of three) about as well (both near the noise, 0.04).
  o.kernel = loc::KrrKernel::iso;
  loc::KernelRidge iso;
  iso.train(x, y, g, o);
  const Eigen::MatrixXd pa = ard.predict(xt), pi = iso.predict(xt);
  EXPECT_LT(mae(pa, yt, 0), 0.8 * mae(pi, yt, 0));
  EXPECT_LT(mae(pa, yt, 1), 1.3 * mae(pi, yt, 1));
}

TEST(KernelRidge, ArdRelevanceGroupsShareALengthScaleAndAreChecked) {
  Eigen::MatrixXd x, y;
  std::vector<long> g;
  relevance_rows(30, 13, x, y, g);
  loc::KrrOptions o;
  o.kernel = loc::KrrKernel::ard;
  o.input_groups = {0, 1, 1};
  loc::KernelRidge k;
  const auto c = k.train(x, y, g, o);
  for (const auto& ch : c) EXPECT_EQ(ch.length_scales[1], ch.length_scales[2]);
  o.input_groups = {0, 1};  // one id an input
  EXPECT_THROW(k.train(x, y, g, o), icv::InputError);
  EXPECT_EQ(loc::krr_kernel_from_string("ard"), loc::KrrKernel::ard);
  EXPECT_THROW(loc::krr_kernel_from_string("sum"), icv::InputError);
}

TEST(KernelRidge, ArdIsDeterministicAndRoundTripsThroughJson) {
  Eigen::MatrixXd x, y;
  std::vector<long> g;
  relevance_rows(30, 14, x, y, g);
  loc::KrrOptions o;
  o.kernel = loc::KrrKernel::ard;
  loc::KernelRidge a, b;
  a.train(x, y, g, o);
  b.train(x, y, g, o);
  EXPECT_EQ(a.predict(x), b.predict(x));  // bit for bit
  EXPECT_EQ(a.choices()[0].length_scales, b.choices()[0].length_scales);
  const nlohmann::json j = a.to_json();
  EXPECT_EQ(j["kernel"], "rbf-ard");
  const auto c = loc::KernelRidge::from_json(nlohmann::json::parse(j.dump()), "model");
  EXPECT_LT((a.predict(x) - c.predict(x)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(c.choices()[1].length_scales, a.choices()[1].length_scales);
  nlohmann::json bad = j;
  bad["choices"][0]["length_scales"] = nlohmann::json::array({1.0});
  EXPECT_THROW(loc::KernelRidge::from_json(bad, "model"), icv::InputError);
  bad = j;
  bad["choices"][0]["length_scales"][0] = -1.0;
  EXPECT_THROW(loc::KernelRidge::from_json(bad, "model"), icv::InputError);
  // An isotropic model (as written before ard existed) still loads and has no per-input scales.
  o.kernel = loc::KrrKernel::iso;
  loc::KernelRidge iso;
  iso.train(x, y, g, o);
  EXPECT_EQ(iso.to_json()["kernel"], "rbf");
  EXPECT_FALSE(iso.to_json()["choices"][0].contains("length_scales"));
  EXPECT_TRUE(loc::KernelRidge::from_json(iso.to_json(), "model").choices()[0].length_scales.empty());
}
