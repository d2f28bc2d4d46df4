// Grouped folds and hold-outs keep groups whole; error figures; Kabsch/Umeyama recover known
// transforms.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <random>
#include <set>

#include "icv/base/error.hpp"
#include "icv/localisation/folds.hpp"
#include "icv/localisation/rigid.hpp"

namespace loc = icv::localisation;

namespace {

std::vector<long> uneven_groups() {
  std::vector<long> g;
  std::mt19937 rng(3);
  for (long id = 0; id < 37; ++id) {
    const int n = 1 + static_cast<int>(rng() % 30);
    for (int i = 0; i < n; ++i) g.push_back(id * 7 + 3);  // ids need not be dense
  }
  std::shuffle(g.begin(), g.end(), rng);  // rows of a group need not be adjacent
  return g;
}

}  // namespace

TEST(GroupedFolds, NeverSplitAGroup) {
  const auto groups = uneven_groups();
  for (int k : {2, 5, 10}) {
    const auto folds = loc::grouped_folds(groups, k, 11);
    ASSERT_EQ(folds.size(), groups.size());
    std::map<long, std::set<int>> seen;
    std::vector<int> sizes(static_cast<std::size_t>(k), 0);
    for (std::size_t i = 0; i < groups.size(); ++i) {
      seen[groups[i]].insert(folds[i]);
      ++sizes[static_cast<std::size_t>(folds[i])];
    }
    for (const auto& [g, f] : seen) EXPECT_EQ(f.size(), 1u) << "group " << g << " split, k = " << k;
    for (int s : sizes) EXPECT_GT(s, 0);
  }
  EXPECT_EQ(loc::grouped_folds(groups, 5, 11), loc::grouped_folds(groups, 5, 11));
  EXPECT_THROW(loc::grouped_folds({1, 1, 2}, 3, 1), icv::InputError);
}

TEST(GroupedHoldout, WholeGroupsAboutTheShare) {
  const auto groups = uneven_groups();
  const auto held = loc::grouped_holdout(groups, 0.2, 5);
  std::map<long, std::set<bool>> seen;
  long n = 0;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    seen[groups[i]].insert(held[i]);
    n += held[i] ? 1 : 0;
  }
  for (const auto& [g, s] : seen) EXPECT_EQ(s.size(), 1u);
  const double share = static_cast<double>(n) / static_cast<double>(groups.size());
  EXPECT_GT(share, 0.1);
  EXPECT_LT(share, 0.35);
}

TEST(GroupIds, EqualValuesEqualIds) {
  Eigen::VectorXd c(5);
  c << 3.5, 1.0, 3.5, 2.0, 1.0;
  EXPECT_EQ(loc::group_ids(c), (std::vector<long>{0, 1, 0, 2, 1}));
  Eigen::MatrixXd cells(4, 2);  // a table grid: both cells make the group
  cells << 1, 2, 1, 3, 1, 2, 2, 2;
  EXPECT_EQ(loc::group_ids(cells), (std::vector<long>{0, 1, 0, 2}));
}

TEST(ErrorReport, MeanMedianP90And3d) {
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(11, 3), pred = Eigen::MatrixXd::Zero(11, 3);
  for (int i = 0; i < 10; ++i) pred(i, 0) = i + 1;  // 1..10 on x
  pred(10, 0) = std::nan("");
  const auto r = loc::error_report(pred, truth, {"x", "y", "z"});
  ASSERT_EQ(r.axes.size(), 4u);
  EXPECT_EQ(r.rows, 10);
  EXPECT_EQ(r.missing, 1);
  EXPECT_DOUBLE_EQ(r.axes[0].mean, 5.5);
  EXPECT_DOUBLE_EQ(r.axes[0].median, 5.5);
  EXPECT_NEAR(r.axes[0].p90, 9.1, 1e-12);
  EXPECT_EQ(r.axes[3].name, "3d");
  EXPECT_DOUBLE_EQ(r.axes[3].mean, 5.5);
  EXPECT_DOUBLE_EQ(r.axes[1].p90, 0.0);
}

TEST(Rigid, KabschRecoversAKnownTransformExactly) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd src(50, 3);
  for (Eigen::Index i = 0; i < src.size(); ++i) src.data()[i] = u(rng);
  loc::RigidTransform truth;
  truth.rotation = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  truth.translation = Eigen::Vector3d(300, -20, 150);
  const Eigen::MatrixXd dst = truth.apply_rows(src);
  const auto fit = loc::fit_rigid(src, dst, false);
  EXPECT_LT((fit.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((fit.translation - truth.translation).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_DOUBLE_EQ(fit.scale, 1.0);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);

  truth.scale = 1000.0;  // metres -> millimetres
  const auto scaled = loc::fit_rigid(src, truth.apply_rows(src), true);
  EXPECT_NEAR(scaled.scale, 1000.0, 1e-8);
  EXPECT_LT((scaled.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((scaled.translation - truth.translation).cwiseAbs().maxCoeff(), 1e-7);
  const auto back = loc::RigidTransform::from_json(scaled.to_json(), "t");
  EXPECT_LT((back.apply_rows(src) - scaled.apply_rows(src)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Rigid, AMirroredSetStillGivesARotation) {
  Eigen::MatrixXd src(4, 3);
  src << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXd dst = src;
  dst.col(2) *= -1.0;  // a reflection
  const auto fit = loc::fit_rigid(src, dst, false);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
  EXPECT_THROW(loc::fit_rigid(src.topRows(2), dst.topRows(2), false), icv::InputError);
}

TEST(Rigid, TrimmedFitIgnoresWildPoints) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  Eigen::MatrixXd src(100, 3);
  for (Eigen::Index i = 0; i < src.size(); ++i) src.data()[i] = 100.0 * noise(rng);
  loc::RigidTransform truth;
  truth.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation = Eigen::Vector3d(10, 20, 30);
  Eigen::MatrixXd dst = truth.apply_rows(src);
  for (int i = 0; i < 5; ++i) dst.row(i) += Eigen::RowVector3d(5000, -3000, 4000);
  const auto fit = loc::fit_rigid_trimmed(src, dst, false);
  EXPECT_LT((fit.translation - truth.translation).norm(), 1e-6);
}
