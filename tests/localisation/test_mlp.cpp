// The network: it learns a known smooth function, is deterministic for a seed, and its
// normalisation and JSON form round-trip.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "icv/base/error.hpp"
#include "icv/localisation/mlp.hpp"

namespace loc = icv::localisation;

namespace {

// y0 = sin(x0) + 0.5 x1^2, y1 = 100 x0 x1 + 1000 (a second target on another scale).
void smooth_rows(int n, unsigned seed, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  x.resize(n, 2);
  y.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
    y(i, 0) = std::sin(x(i, 0)) + 0.5 * x(i, 1) * x(i, 1);
    y(i, 1) = 100.0 * x(i, 0) * x(i, 1) + 1000.0;
  }
}

loc::TrainOptions quick() {
  loc::TrainOptions o;
  o.hidden = {24, 24};
  o.epochs = 600;
  o.l2 = 1e-5;
  o.seed = 7;
  return o;
}

}  // namespace

TEST(Mlp, LearnsASmoothFunction) {
  Eigen::MatrixXd x, y, xt, yt;
  smooth_rows(600, 1, x, y);
  smooth_rows(200, 2, xt, yt);
  loc::Mlp net;
  const loc::TrainReport r = net.train(x, y, {}, quick());
  EXPECT_GT(r.epochs_run, 10);
  const Eigen::MatrixXd p = net.predict(xt);
  const double mae0 = (p.col(0) - yt.col(0)).cwiseAbs().mean();
  const double mae1 = (p.col(1) - yt.col(1)).cwiseAbs().mean();
  // Target ranges: about 3 and 800; both learnt to a few percent of them.
  EXPECT_LT(mae0, 0.08);
  EXPECT_LT(mae1, 20.0);
}

TEST(Mlp, ReluLearnsToo) {
  Eigen::MatrixXd x, y, xt, yt;
  smooth_rows(600, 3, x, y);
  smooth_rows(200, 4, xt, yt);
  auto o = quick();
  o.activation = loc::Activation::relu;
  loc::Mlp net;
  net.train(x, y, {}, o);
  EXPECT_LT((net.predict(xt).col(0) - yt.col(0)).cwiseAbs().mean(), 0.15);
}

TEST(Mlp, DeterministicForASeed) {
  Eigen::MatrixXd x, y;
  smooth_rows(200, 5, x, y);
  auto o = quick();
  o.epochs = 50;
  loc::Mlp a, b, c;
  a.train(x, y, {}, o);
  b.train(x, y, {}, o);
  o.seed = 8;
  c.train(x, y, {}, o);
  EXPECT_EQ(a.predict(x), b.predict(x));  // bit for bit
  EXPECT_NE(a.predict(x), c.predict(x));
}

TEST(Mlp, JsonRoundTrip) {
  Eigen::MatrixXd x, y;
  smooth_rows(100, 6, x, y);
  auto o = quick();
  o.epochs = 20;
  loc::Mlp a;
  a.train(x, y, {}, o);
  const loc::Mlp b = loc::Mlp::from_json(nlohmann::json::parse(a.to_json().dump()), "model");
  EXPECT_LT((a.predict(x) - b.predict(x)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(b.inputs(), 2);
  EXPECT_EQ(b.outputs(), 2);
  nlohmann::json bad = a.to_json();
  bad["layers"][0]["weights"] = nlohmann::json::array({nlohmann::json::array({1.0})});
  EXPECT_THROW(loc::Mlp::from_json(bad, "model"), icv::InputError);
}

TEST(Normaliser, RoundTripAndConstantColumns) {
  Eigen::MatrixXd x(4, 3);
  x << 1, 10, 5, 2, 20, 5, 3, 30, 5, 4, 40, 5;
  const auto n = loc::Normaliser::fit(x);
  const Eigen::MatrixXd z = n.apply(x);
  EXPECT_LT(z.colwise().mean().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR((z.col(0).array().square().mean()), 1.0, 1e-12);
  EXPECT_TRUE(z.col(2).isZero());  // a constant column maps to 0, not to inf
  EXPECT_LT((n.invert(z) - x).cwiseAbs().maxCoeff(), 1e-12);
  const auto m = loc::Normaliser::from_json(n.to_json());
  EXPECT_LT((m.apply(x) - z).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Mlp, RejectsBadOptions) {
  Eigen::MatrixXd x, y;
  smooth_rows(20, 9, x, y);
  auto o = quick();
  o.hidden = {0};
  loc::Mlp net;
  EXPECT_THROW(net.train(x, y, {}, o), icv::InputError);
  o = quick();
  o.validation_share = 1.0;
  EXPECT_THROW(net.train(x, y, {}, o), icv::InputError);
  EXPECT_THROW(loc::activation_from_string("sigmoid"), icv::InputError);
}
