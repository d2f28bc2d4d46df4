// The iCub eye chains: the DH tables and check values of the facts page, the encoder mapping
// (torso reversal, version/vergence), and the joint limits.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry_test_util.hpp"
#include "icv/geometry/kinematics.hpp"

namespace {

namespace g = icv::geometry;
using g::Eye;
using g::HeadVersion;

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Row {
  double a, d, alpha, offset, min_deg, max_deg;
};

// The table of icub-facts.md, "Eye kinematics", typed in again independently of the library.
void expect_chain(HeadVersion version, Eye eye, const std::array<Row, 8>& rows) {
  const auto& chain = g::eye_chain(version, eye);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE("link " + std::to_string(i));
    EXPECT_DOUBLE_EQ(chain[i].a, rows[i].a);
    EXPECT_DOUBLE_EQ(chain[i].d, rows[i].d);
    EXPECT_DOUBLE_EQ(chain[i].alpha, rows[i].alpha);
    EXPECT_DOUBLE_EQ(chain[i].offset, rows[i].offset);
    EXPECT_DOUBLE_EQ(chain[i].min_deg, rows[i].min_deg);
    EXPECT_DOUBLE_EQ(chain[i].max_deg, rows[i].max_deg);
  }
}

TEST(EyeChain, DhTablesAreThoseOfTheFactsPage) {
  for (const Eye eye : {Eye::left, Eye::right}) {
    const double d6 = eye == Eye::right ? 0.034 : -0.034;
    expect_chain(HeadVersion::v1, eye,
                 {{{0.032, 0, kHalfPi, 0, -22, 84},
                   {0, -0.0055, kHalfPi, -kHalfPi, -39, 39},
                   {0.00231, -0.1933, -kHalfPi, -kHalfPi, -59, 59},
                   {0.033, 0, kHalfPi, kHalfPi, -40, 30},
                   {0, 0.001, -kHalfPi, -kHalfPi, -70, 60},
                   {-0.054, 0.0825, -kHalfPi, kHalfPi, -55, 55},
                   {0, d6, -kHalfPi, 0, -35, 15},
                   {0, 0, kHalfPi, -kHalfPi, -50, 50}}});
    expect_chain(HeadVersion::v2, eye,
                 {{{0.032, 0, kHalfPi, 0, -22, 84},
                   {0, -0.0055, kHalfPi, -kHalfPi, -39, 39},
                   {0, -0.2233, -kHalfPi, -kHalfPi, -59, 59},
                   {0.0095, 0, kHalfPi, kHalfPi, -40, 30},
                   {0, 0, -kHalfPi, -kHalfPi, -70, 60},
                   {-0.0509, 0.08205, -kHalfPi, kHalfPi, -55, 55},
                   {0, d6, -kHalfPi, 0, -35, 15},
                   {0, 0, kHalfPi, -kHalfPi, -50, 50}}});
  }
}

TEST(EyeChain, BaseTransformIsH0) {
  Eigen::Matrix4d h0;
  h0 << 0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1;
  EXPECT_TRUE(g::eye_chain_base().matrix().isApprox(h0, 0.0));
}

TEST(EyeChain, DhTransformIsRzTzTxRx) {
  const g::DhLink link{"test", 0.03, -0.02, 0.7, 0.2, -90, 90};
  const double q = 0.4;
  const Eigen::Isometry3d expected = Eigen::Isometry3d(Eigen::AngleAxisd(q + 0.2, Eigen::Vector3d::UnitZ())) *
                                     Eigen::Translation3d(0, 0, -0.02) * Eigen::Translation3d(0.03, 0, 0) *
                                     Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX());
  EXPECT_TRUE(g::dh_transform(link, q).matrix().isApprox(expected.matrix(), 1e-15));
}

// Check value: head v1, all joints 0: eyes at (-0.0628, +-0.034, 0.3408); v2 at (-0.0564, +-0.034,
// 0.3469). Half a unit of the last stated digit (v2's z is 0.34685 exactly, which the page rounds up).
TEST(EyeChain, EyePositionsAtZeroPose) {
  constexpr double kTol = 0.5e-4 + 1e-12;
  for (const auto& [version, x, z] :
       {std::tuple{HeadVersion::v1, -0.0628, 0.3408}, std::tuple{HeadVersion::v2, -0.0564, 0.3469}}) {
    const g::EyePoses poses = g::EyeKinematics(version).eye_poses(g::Encoders{});
    EXPECT_TRUE(poses.violations.empty());
    for (const auto& [pose, y] : {std::pair{poses.left, -0.034}, std::pair{poses.right, 0.034}}) {
      EXPECT_NEAR(pose.translation().x(), x, kTol);
      EXPECT_NEAR(pose.translation().y(), y, kTol);
      EXPECT_NEAR(pose.translation().z(), z, kTol);
      // Root frame x backward, y right, z up: the eyes look forward (-x), image x is the robot's
      // right (+y), image y down (-z).
      EXPECT_TRUE(pose.linear().col(2).isApprox(-Eigen::Vector3d::UnitX(), 1e-12));
      EXPECT_TRUE(pose.linear().col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
      EXPECT_TRUE(pose.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
    }
  }
}

TEST(EyeChain, BaselineIs68mm) {
  std::mt19937 rng(7);
  for (int i = 0; i < 100; ++i) {
    const g::EyePoses p = g::EyeKinematics(HeadVersion::v2).eye_poses(geo_test::random_encoders(rng));
    EXPECT_NEAR((p.left.translation() - p.right.translation()).norm(), 0.068, 1e-12);
  }
}

TEST(Encoders, VersionAndVergenceGiveTheEyePans) {
  EXPECT_DOUBLE_EQ(g::eye_pan_deg(Eye::left, 5, 10), 10);
  EXPECT_DOUBLE_EQ(g::eye_pan_deg(Eye::right, 5, 10), 0);
  g::Encoders e;
  e.head_deg << 1, 2, 3, 4, -6, 8;
  const g::EyeJoints l = g::eye_joint_angles(e, Eye::left);
  const g::EyeJoints r = g::eye_joint_angles(e, Eye::right);
  for (int i = 3; i < 7; ++i) EXPECT_NEAR(l[i], (i - 2) * kDeg, 1e-15);
  EXPECT_NEAR(l[7], -2 * kDeg, 1e-15);
  EXPECT_NEAR(r[7], -10 * kDeg, 1e-15);
}

TEST(Encoders, TorsoPortOrderIsReversedIntoTheChain) {
  g::Encoders e;
  e.torso_deg << 10, 20, 30;  // yaw, roll, pitch as the torso port gives them
  const g::EyeJoints q = g::eye_joint_angles(e, Eye::left);
  EXPECT_NEAR(q[0], 30 * kDeg, 1e-15);  // pitch
  EXPECT_NEAR(q[1], 20 * kDeg, 1e-15);  // roll
  EXPECT_NEAR(q[2], 10 * kDeg, 1e-15);  // yaw
  // Torso yaw turns the head about the vertical axis: the eyes' height does not change.
  g::Encoders yaw;
  yaw.torso_deg << 30, 0, 0;
  const g::EyeKinematics k(HeadVersion::v1);
  EXPECT_NEAR(k.eye_poses(yaw).left.translation().z(), 0.3408, 1e-4);
  // Torso pitch leans forward: the eyes move forward (-x) and down.
  g::Encoders pitch;
  pitch.torso_deg << 0, 0, 30;
  EXPECT_LT(k.eye_poses(pitch).left.translation().x(), -0.1);
  EXPECT_LT(k.eye_poses(pitch).left.translation().z(), 0.3408 - 0.03);
}

TEST(Encoders, FromSpansChecksAndCopies) {
  const std::vector<double> torso{1, 2, 3}, head{4, 5, 6, 7, 8, 9};
  const g::Encoders e = g::Encoders::from(torso, head);
  EXPECT_EQ(e.torso_deg, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(e.head_deg[5], 9);
}

TEST(Limits, ClampReportsAndUsesTheLimit) {
  g::Encoders e;
  e.head_deg << 45, 0, 0, 0, 30, 50;  // neck pitch above 30; left pan 55 above 50
  const g::EyeKinematics k(HeadVersion::v1, g::LimitPolicy::clamp);
  const g::EyePoses p = k.eye_poses(e);
  ASSERT_EQ(p.violations.size(), 3u);  // neck pitch for both eyes, the left pan
  EXPECT_EQ(p.violations[0].eye, Eye::left);
  EXPECT_EQ(p.violations[0].link, 3);
  EXPECT_DOUBLE_EQ(p.violations[0].value_deg, 45);
  EXPECT_EQ(p.violations[1].link, 7);
  EXPECT_NEAR(p.violations[1].value_deg, 55, 1e-12);
  EXPECT_EQ(p.violations[2].eye, Eye::right);
  EXPECT_EQ(g::describe(p.violations[1]), "eye pan of the left eye: 55 deg outside [-50, 50]");
  g::Encoders at_limit = e;
  at_limit.head_deg << 30, 0, 0, 0, 25, 50;  // left pan exactly 50, right 0
  const g::EyePoses q = k.eye_poses(at_limit);
  EXPECT_TRUE(p.left.isApprox(q.left, 1e-12));
}

TEST(Limits, IgnoreReportsButKeepsTheAngle) {
  g::Encoders e;
  e.head_deg << 45, 0, 0, 0, 0, 0;
  const g::EyePoses ignored = g::EyeKinematics(HeadVersion::v1, g::LimitPolicy::ignore).eye_poses(e);
  const g::EyePoses clamped = g::EyeKinematics(HeadVersion::v1).eye_poses(e);
  EXPECT_EQ(ignored.violations.size(), 2u);
  EXPECT_FALSE(ignored.left.isApprox(clamped.left, 1e-6));
  const g::EyeKinematics k(HeadVersion::v1);
  EXPECT_TRUE(ignored.left.isApprox(k.forward(Eye::left, g::eye_joint_angles(e, Eye::left)), 1e-15));
}

TEST(Limits, WithinLimitsNothingIsReported) {
  std::mt19937 rng(3);
  const g::EyeKinematics k(HeadVersion::v1, g::LimitPolicy::reject);
  for (int i = 0; i < 200; ++i) EXPECT_TRUE(k.eye_poses(geo_test::random_encoders(rng)).violations.empty());
}

}  // namespace
