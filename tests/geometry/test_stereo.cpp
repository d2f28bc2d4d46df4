// The gaze controller's queries: the facts page's projection check value, round trips at random
// poses, the Z^2/(f B) law of stereo depth error, and rays meeting planes.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>

#include "geometry_test_util.hpp"
#include "icv/geometry/stereo.hpp"
#include "test_support.hpp"

namespace {

namespace g = icv::geometry;
using g::Eye;
using g::HeadVersion;

g::StereoCalibration pinhole(double f, int w = 320, int h = 240) {
  const g::PinholeCamera cam(w, h, f, f, w / 2.0, h / 2.0);
  return {cam, cam, std::nullopt, "pinhole"};
}

g::Encoders head(double neck_pitch, double tilt, double version, double vergence) {
  g::Encoders e;
  e.head_deg << neck_pitch, 0, 0, tilt, version, vergence;
  return e;
}

// Check value: head v1, fx=fy=220, cx=160, cy=120; neck pitch -20, eye tilt -10, version 5,
// vergence 10: the root point (-0.35, 0.05, 0) projects to left (170.1, 204.4), right (169.4, 206.5).
TEST(Projection, CheckValueOfTheFactsPage) {
  const g::StereoView view(g::EyeKinematics(HeadVersion::v1), pinhole(220), head(-20, -10, 5, 10));
  EXPECT_TRUE(view.violations().empty());
  const Eigen::Vector3d point(-0.35, 0.05, 0.0);
  const auto left = view.project(Eye::left, point);
  const auto right = view.project(Eye::right, point);
  ASSERT_TRUE(left && right);
  constexpr double kTol = 0.05 + 1e-9;  // half a unit of the stated 0.1 px
  EXPECT_NEAR(left->x(), 170.1, kTol);
  EXPECT_NEAR(left->y(), 204.4, kTol);
  EXPECT_NEAR(right->x(), 169.4, kTol);
  EXPECT_NEAR(right->y(), 206.5, kTol);
  // And back: the pixel pair triangulates to the point.
  const auto t = view.triangulate(*left, *right);
  ASSERT_TRUE(t);
  EXPECT_LT((t->point - point).norm(), 1e-9);
}

TEST(Projection, PointBehindTheEyesHasNoPixel) {
  const g::StereoView view(g::EyeKinematics(HeadVersion::v1), pinhole(220), g::Encoders{});
  EXPECT_FALSE(view.project(Eye::left, {0.5, 0.0, 0.34}));  // behind the robot (x backward)
  EXPECT_TRUE(view.project(Eye::left, {-0.5, 0.0, 0.34}));
}

// A random point 0.3-1.0 m in front of the eyes that both eyes see inside their images.
std::optional<Eigen::Vector3d> visible_point(std::mt19937& rng, const g::StereoView& view) {
  const Eigen::Vector3d centre =
      (view.pose(Eye::left).translation() + view.pose(Eye::right).translation()) / 2;
  const Eigen::Vector3d forward =
      (view.pose(Eye::left).linear().col(2) + view.pose(Eye::right).linear().col(2)).normalized();
  for (int attempt = 0; attempt < 50; ++attempt) {
    const double depth = geo_test::uniform(rng, 0.3, 1.0);
    const Eigen::Vector3d p = centre + depth * forward + Eigen::Vector3d::Random() * 0.3 * depth;
    const auto l = view.project(Eye::left, p), r = view.project(Eye::right, p);
    if (l && r && view.camera(Eye::left).contains(*l) && view.camera(Eye::right).contains(*r)) return p;
  }
  return std::nullopt;
}

// 3D -> pixels (both eyes) -> 3D under 1 mm (in fact to rounding) without noise, at many random
// poses within the joint limits, with distorted cameras, both head versions.
TEST(RoundTrip, PointToPixelsToPoint) {
  std::mt19937 rng(11);
  std::srand(11);  // Eigen's Random
  int points = 0;
  double worst = 0.0, worst_residual = 0.0;
  for (const HeadVersion version : {HeadVersion::v1, HeadVersion::v2}) {
    for (const g::StereoCalibration& cal :
         {geo_test::typical_calibration(), geo_test::typical_calibration().scaled_to(640, 480)}) {
      const g::EyeKinematics k(version, g::LimitPolicy::reject);
      for (int pose = 0; pose < 150; ++pose) {
        const g::StereoView view(k, cal, geo_test::random_encoders(rng, version));
        const auto p = visible_point(rng, view);
        if (!p) continue;
        const auto t = view.triangulate(*view.project(Eye::left, *p), *view.project(Eye::right, *p));
        ASSERT_TRUE(t);
        worst = std::max(worst, (t->point - *p).norm());
        worst_residual = std::max(worst_residual, t->residual);
        ++points;
      }
    }
  }
  EXPECT_GT(points, 400);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst, 1e-7);  // exact up to the undistortion's tolerance
  EXPECT_LT(worst_residual, 1e-7);
  std::cout << "round trip: " << points << " points, worst error " << worst << " m\n";
}

TEST(RoundTrip, PixelAndDepthToPointToPixel) {
  std::mt19937 rng(5);
  const g::EyeKinematics k(HeadVersion::v2);
  const g::StereoCalibration cal = geo_test::typical_calibration().scaled_to(640, 480);
  double worst_px = 0.0, worst_depth = 0.0;
  for (int i = 0; i < 500; ++i) {
    const g::StereoView view(k, cal, geo_test::random_encoders(rng, HeadVersion::v2));
    const Eye eye = i % 2 ? Eye::left : Eye::right;
    const Eigen::Vector2d px(geo_test::uniform(rng, 0, 640), geo_test::uniform(rng, 0, 480));
    const double depth = geo_test::uniform(rng, 0.3, 1.0);
    const Eigen::Vector3d p = view.point_at_depth(eye, px, depth);
    worst_depth = std::max(worst_depth, std::abs((view.pose(eye).inverse() * p).z() - depth));
    worst_px = std::max(worst_px, (*view.project(eye, p) - px).norm());
    // The point lies on the pixel's ray.
    const g::Ray ray = view.ray(eye, px);
    EXPECT_LT((ray.at((p - ray.origin).norm()) - p).norm(), 1e-9);
  }
  EXPECT_LT(worst_px, 1e-6);
  EXPECT_LT(worst_depth, 1e-12);
}

TEST(Triangulation, ResidualIsTheDistanceBetweenTheRays) {
  const g::StereoView view(g::EyeKinematics(HeadVersion::v1), pinhole(220), head(0, 0, 0, 8));
  const Eigen::Vector3d p(-0.5, 0.0, 0.34);
  const Eigen::Vector2d l = *view.project(Eye::left, p);
  const Eigen::Vector2d r = *view.project(Eye::right, p);
  const auto exact = view.triangulate(l, r);
  ASSERT_TRUE(exact);
  EXPECT_LT(exact->residual, 1e-12);
  EXPECT_NEAR(exact->range_left, (p - view.pose(Eye::left).translation()).norm(), 1e-9);
  // A vertical disparity of 2 px: the rays miss each other by about 2 px at that range.
  const auto skew = view.triangulate(l + Eigen::Vector2d(0, 2), r);
  ASSERT_TRUE(skew);
  const double expected = exact->range_left * 2.0 / 220.0;  // 2 px of angle at that range
  EXPECT_NEAR(skew->residual, expected, 0.2 * expected);
  // Parallel rays (infinitely far) and rays that cross behind the eyes give nothing.
  const g::StereoView parallel(g::EyeKinematics(HeadVersion::v1), pinhole(220), g::Encoders{});
  EXPECT_FALSE(parallel.triangulate({160, 120}, {160, 120}));
  EXPECT_FALSE(parallel.triangulate({150, 120}, {170, 120}));  // diverging
}

// Every pair of rays gets a position within the working range: the meeting point when it is in
// range, else the clamped range along the rays' mean direction.
TEST(Triangulation, LocateWithinAWorkingRangeGivesEveryPairAPosition) {
  const g::Ray left{{0, 0.034, 0}, Eigen::Vector3d(1, -0.068, 0).normalized()};
  const g::Ray right{{0, -0.034, 0}, Eigen::Vector3d(1, 0.068, 0).normalized()};  // meet at x = 0.5
  const auto met = g::locate_within(left, right, 0.2, 2.0);
  EXPECT_FALSE(met.clamped);
  EXPECT_LT((met.point - Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-12);
  // Too far for the range, and too near: its nearest end, along the mean direction (+x).
  const auto near = g::locate_within(left, right, 0.2, 0.3);
  EXPECT_TRUE(near.clamped);
  EXPECT_LT((near.point - Eigen::Vector3d(0.3, 0, 0)).norm(), 1e-12);
  const auto far = g::locate_within(left, right, 0.8, 2.0);
  EXPECT_TRUE(far.clamped);
  EXPECT_LT((far.point - Eigen::Vector3d(0.8, 0, 0)).norm(), 1e-12);
  // Parallel and diverging rays: the far end.
  const g::Ray ahead_l{{0, 0.034, 0}, {1, 0, 0}}, ahead_r{{0, -0.034, 0}, {1, 0, 0}};
  const auto parallel = g::locate_within(ahead_l, ahead_r, 0.2, 2.0);
  EXPECT_TRUE(parallel.clamped);
  EXPECT_LT((parallel.point - Eigen::Vector3d(2.0, 0, 0)).norm(), 1e-12);
  const g::Ray out_l{{0, 0.034, 0}, Eigen::Vector3d(1, 0.01, 0).normalized()};
  const g::Ray out_r{{0, -0.034, 0}, Eigen::Vector3d(1, -0.01, 0).normalized()};
  const auto diverging = g::locate_within(out_l, out_r, 0.2, 2.0);
  EXPECT_TRUE(diverging.clamped);
  EXPECT_LT((diverging.point - Eigen::Vector3d(2.0, 0, 0)).norm(), 1e-12);
  // Rays whose lines cross behind the eyes (the first pair turned round): the far end along
  // their mean direction; turned round and mirrored, they meet in front again.
  const g::Ray turned_l{left.origin, -left.direction}, turned_r{right.origin, -right.direction};
  EXPECT_FALSE(g::triangulate(turned_l, turned_r));
  const auto behind = g::locate_within(turned_l, turned_r, 0.2, 2.0);
  EXPECT_TRUE(behind.clamped);
  EXPECT_LT((behind.point - Eigen::Vector3d(-2.0, 0, 0)).norm(), 1e-12);
  const g::Ray back_l{{0, 0.034, 0}, Eigen::Vector3d(-1, -0.068, 0).normalized()};
  const g::Ray back_r{{0, -0.034, 0}, Eigen::Vector3d(-1, 0.068, 0).normalized()};
  const auto back = g::locate_within(back_l, back_r, 0.2, 2.0);
  EXPECT_FALSE(back.clamped);
  EXPECT_LT((back.point - Eigen::Vector3d(-0.5, 0, 0)).norm(), 1e-12);
  EXPECT_THROW(g::locate_within(left, right, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(g::locate_within(left, right, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(g::locate_within(left, right, 0.1, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

// The facts page: one pixel of disparity error is about Z^2/(f B) of depth: 0.8 cm at 35 cm, 1.7 cm
// at 50 cm, 6.7 cm at 1 m (f = 220 px, B = 0.068 m). Measured by shifting one eye's pixel by +-1 px
// (parallel eyes), to the stated 0.1 cm.
TEST(DepthError, OnePixelOfDisparity) {
  const g::StereoView view(g::EyeKinematics(HeadVersion::v1), pinhole(220), g::Encoders{});
  const Eigen::Vector3d centre =
      (view.pose(Eye::left).translation() + view.pose(Eye::right).translation()) / 2;
  const Eigen::Vector3d forward = view.pose(Eye::left).linear().col(2);
  for (const auto& [z, cm] : {std::pair{0.35, 0.8}, std::pair{0.5, 1.7}, std::pair{1.0, 6.7}}) {
    const Eigen::Vector3d p = centre + z * forward;
    const Eigen::Vector2d l = *view.project(Eye::left, p), r = *view.project(Eye::right, p);
    const auto near = view.triangulate(l + Eigen::Vector2d(1, 0), r);
    const auto far = view.triangulate(l - Eigen::Vector2d(1, 0), r);
    ASSERT_TRUE(near && far);
    const double dz = (far->point - near->point).dot(forward) / 2.0;
    EXPECT_NEAR(dz * 100.0, cm, 0.05 + 1e-9) << "at " << z << " m";
    EXPECT_NEAR(dz, z * z / (220 * 0.068), 0.01 * dz);
  }
}

// The facts page: one degree of vergence encoder error is about 3 cm at 35 cm.
TEST(DepthError, OneDegreeOfVergence) {
  const g::EyeKinematics k(HeadVersion::v1);
  const g::StereoView truth(k, pinhole(220), head(0, 0, 0, 0));
  const Eigen::Vector3d centre =
      (truth.pose(Eye::left).translation() + truth.pose(Eye::right).translation()) / 2;
  const Eigen::Vector3d p = centre + 0.35 * truth.pose(Eye::left).linear().col(2);
  const double vergence = 2.0 * std::atan(0.034 / 0.35) * 180.0 / std::numbers::pi;  // fixating p
  const g::StereoView fixating(k, pinhole(220), head(0, 0, 0, vergence));
  const g::StereoView wrong(k, pinhole(220), head(0, 0, 0, vergence + 1.0));
  const Eigen::Vector2d l = *fixating.project(Eye::left, p), r = *fixating.project(Eye::right, p);
  EXPECT_NEAR(l.x(), 160, 1e-9);  // fixated: the image centre
  const auto t = wrong.triangulate(l, r);
  ASSERT_TRUE(t);
  const double error = (t->point - p).norm();
  EXPECT_GT(error, 0.025);
  EXPECT_LT(error, 0.035);
}

// Depth error with pixel noise follows Z^2/(f B): Gaussian noise of sigma px on both coordinates of
// both pixels gives a disparity noise of sqrt(2) sigma, so a depth std of sqrt(2) sigma Z^2/(f B).
// Within a factor 1.5 (in fact within about 10%), fixed seed, parallel and fixating eyes.
TEST(DepthError, GrowsAsZSquaredOverFB) {
  const double f = 220.0, b = 0.068, sigma = 0.5;
  const g::EyeKinematics k(HeadVersion::v1);
  std::mt19937 rng(2024);
  std::normal_distribution<double> noise(0.0, sigma);
  for (const bool fixate : {false, true}) {
    for (const double z : {0.35, 0.5, 0.75, 1.0}) {
      const double vergence = fixate ? 2.0 * std::atan(b / 2 / z) * 180.0 / std::numbers::pi : 0.0;
      const g::StereoView view(k, pinhole(f), head(-10, -5, 3, vergence));
      const Eigen::Vector3d centre =
          (view.pose(Eye::left).translation() + view.pose(Eye::right).translation()) / 2;
      const Eigen::Vector3d forward =
          (view.pose(Eye::left).linear().col(2) + view.pose(Eye::right).linear().col(2)).normalized();
      const Eigen::Vector3d p = centre + z * forward;
      const Eigen::Vector2d l = *view.project(Eye::left, p), r = *view.project(Eye::right, p);
      constexpr int kSamples = 4000;
      double sum = 0.0, sum2 = 0.0;
      for (int i = 0; i < kSamples; ++i) {
        const auto t = view.triangulate(l + Eigen::Vector2d(noise(rng), noise(rng)),
                                        r + Eigen::Vector2d(noise(rng), noise(rng)));
        ASSERT_TRUE(t);
        const double dz = (t->point - p).dot(forward);
        sum += dz;
        sum2 += dz * dz;
      }
      const double mean = sum / kSamples;
      const double std = std::sqrt(sum2 / kSamples - mean * mean);
      const double predicted = std::sqrt(2.0) * sigma * z * z / (f * b);
      EXPECT_GT(std / predicted, 1.0 / 1.5) << "z " << z << (fixate ? " fixating" : " parallel");
      EXPECT_LT(std / predicted, 1.5) << "z " << z << (fixate ? " fixating" : " parallel");
      std::cout << (fixate ? "fixating" : "parallel") << " z=" << z << " m: depth std " << std * 100
                << " cm, sqrt(2) sigma Z^2/(fB) " << predicted * 100 << " cm\n";
    }
  }
}

TEST(RayPlane, TablePointsAreRecovered) {
  std::mt19937 rng(9);
  const g::EyeKinematics k(HeadVersion::v1);
  const g::StereoCalibration cal = geo_test::typical_calibration();
  const double table = -0.05;  // a table 5 cm below the root frame's origin
  const g::Plane plane = g::Plane::horizontal(table);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    // Looking down at the table.
    const g::StereoView view(k, cal,
                             head(geo_test::uniform(rng, -40, -20), geo_test::uniform(rng, -35, -10),
                                  geo_test::uniform(rng, -20, 20), 5));
    const Eigen::Vector3d p(geo_test::uniform(rng, -0.6, -0.25), geo_test::uniform(rng, -0.3, 0.3), table);
    for (const Eye eye : {Eye::left, Eye::right}) {
      const auto px = view.project(eye, p);
      if (!px || !view.camera(eye).contains(*px)) continue;
      const auto q = view.intersect(eye, *px, plane);
      ASSERT_TRUE(q);
      EXPECT_LT((*q - p).norm(), 1e-7);
      ++hits;
    }
  }
  EXPECT_GT(hits, 50);
}

TEST(RayPlane, ParallelOrBehindGivesNothing) {
  const g::Ray ray{{0, 0, 0.3}, {-1, 0, 0}};
  EXPECT_FALSE(g::intersect(ray, g::Plane::horizontal(0.0)));  // parallel
  const g::Ray up{{0, 0, 0.3}, Eigen::Vector3d(-1, 0, 1).normalized()};
  EXPECT_FALSE(g::intersect(up, g::Plane::horizontal(0.0)));  // the plane is behind
  const auto hit = g::intersect(up, g::Plane::horizontal(0.5));
  ASSERT_TRUE(hit);
  EXPECT_TRUE(hit->isApprox(Eigen::Vector3d(-0.2, 0, 0.5), 1e-12));
  // Any plane: x = -0.4 (a wall in front).
  const auto wall = g::intersect(ray, g::Plane{Eigen::Vector3d(2, 0, 0), -0.8});
  ASSERT_TRUE(wall);
  EXPECT_TRUE(wall->isApprox(Eigen::Vector3d(-0.4, 0, 0.3), 1e-12));
}

// With the real calibration of the data's robot at the data's 640x480, round trips still hold.
TEST(RoundTrip, RealCalibrationAt640x480) {
  ICV_REQUIRE_DATASET(file,
                      "icub-localisation-leitner/calibration/robots-configuration/"
                      "2015-10-14_robots-icebox__iCubLugano01__icubEyes.ini");
  const g::StereoCalibration cal = g::read_icub_eyes_ini(file).scaled_to(640, 480);
  std::mt19937 rng(21);
  std::srand(21);
  const g::EyeKinematics k(HeadVersion::v1);
  int points = 0;
  for (int i = 0; i < 200; ++i) {
    const g::StereoView view(k, cal, geo_test::random_encoders(rng));
    const auto p = visible_point(rng, view);
    if (!p) continue;
    const auto t = view.triangulate(*view.project(Eye::left, *p), *view.project(Eye::right, *p));
    ASSERT_TRUE(t);
    EXPECT_LT((t->point - *p).norm(), 1e-6);
    ++points;
  }
  EXPECT_GT(points, 100);
}

}  // namespace
