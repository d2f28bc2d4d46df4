// The renderer against the kinematics: a small ball's mask is centred on the projection of its
// centre (icv_geometry's StereoView, an independent path) in both eyes, with plain and distorted
// cameras, at random poses; nothing is drawn for an object behind the eyes or outside the view; a
// box in front of a ball hides part of it, and each pixel belongs to the nearer object.
#include <gtest/gtest.h>

#include <cmath>

#include "icv/base/rng.hpp"
#include "icv/sim/motion.hpp"
#include "sim_test_util.hpp"

namespace {

using namespace sim_test;

geo::StereoCalibration distorted_cameras() {
  // Typical iCub values at 320x240 (icub-facts.md), different in each eye.
  return {geo::PinholeCamera(320, 240, 226.0, 227.5, 163.2, 124.1, {-0.38, 0.16, 0.0012, -0.0008}),
          geo::PinholeCamera(320, 240, 219.1, 219.0, 158.7, 121.3, {-0.37, 0.14, -0.0006, 0.0009}),
          std::nullopt, "distorted"};
}

// Renders `scene` at frame 0 and returns its truth.
sim::FrameTruth render_truth(sim::Scene scene) {
  const sim::Simulator s(std::move(scene), 1, 1);
  return s.render(0, false).truth;
}

void expect_centred(const sim::Scene& base, int poses, std::uint64_t seed) {
  icv::Rng rng(seed);
  int checked = 0;
  for (int i = 0; i < poses; ++i) {
    const sim::Joints pose = sim::sample_joints(base.motion, base.head_version, rng);
    sim::Scene scene = still_scene(pose, base.head_version);
    scene.cameras = base.cameras;
    scene.table.x = {5.0, 6.0};  // out of the way: the ball may be anywhere, even below the table's height
    // Anywhere in the inner part of the left image, 0.3-0.8 m away; a 1 cm ball.
    const Eigen::Vector2d px(rng.uniform(50, 270), rng.uniform(40, 200));
    scene.objects = {ball("dot", in_front(scene, px, rng.uniform(0.3, 0.8)), 0.01)};
    const sim::FrameTruth t = render_truth(scene);
    for (int e = 0; e < 2; ++e) {
      const sim::EyeTruth& eye = t.objects[0].eyes[static_cast<std::size_t>(e)];
      ASSERT_TRUE(eye.projected.has_value());
      if (!eye.centre_in_image || eye.truncated) continue;  // the right eye may see it cut off
      ASSERT_GE(eye.area, 8) << "pose " << i;
      EXPECT_EQ(eye.area, eye.full_area);
      EXPECT_LT((eye.centroid - *eye.projected).norm(), 1.0)
          << "pose " << i << " eye " << e << ": centroid " << eye.centroid.transpose() << ", projection "
          << eye.projected->transpose();
      EXPECT_TRUE(eye.box.contains(cv::Point(static_cast<int>(std::lround(eye.projected->x())),
                                             static_cast<int>(std::lround(eye.projected->y())))));
      ++checked;
    }
  }
  EXPECT_GT(checked, poses) << "most views must have been checked in both eyes";
}

TEST(SimRender, SmallBallMaskIsCentredOnTheProjectionOfItsCentre) {
  sim::Scene scene;
  expect_centred(scene, 40, 11);
  scene.head_version = geo::HeadVersion::v2;
  expect_centred(scene, 20, 12);
}

TEST(SimRender, SmallBallMaskIsCentredOnTheProjectionWithDistortedCameras) {
  sim::Scene scene;
  scene.cameras = distorted_cameras();
  expect_centred(scene, 40, 13);
  scene.cameras = distorted_cameras().scaled_to(640, 480);
  expect_centred(scene, 10, 14);
}

TEST(SimRender, TheMaskIsEmptyBehindTheEyesAndOutsideTheView) {
  sim::Scene scene = still_scene(joints({-25, 0, 0, -10, 0, 10}, {0, 0, 0}));
  const geo::EyePoses poses = eye_poses(scene);
  const sim::Vec3 eye = poses.left.translation();
  const sim::Vec3 axis = poses.left.linear().col(2);
  const sim::Vec3 side = poses.left.linear().col(0);
  scene.objects = {ball("behind", eye - 0.3 * axis, 0.03),                // behind both eyes
                   ball("outside", eye + 0.3 * axis + 0.6 * side, 0.03),  // far to the side of the view
                   ball("seen", eye + 0.5 * axis, 0.03)};
  const sim::FrameTruth t = render_truth(scene);
  for (int e = 0; e < 2; ++e) {
    const auto& behind = t.objects[0].eyes[static_cast<std::size_t>(e)];
    EXPECT_FALSE(behind.projected.has_value());
    EXPECT_EQ(behind.area, 0);
    EXPECT_EQ(behind.full_area, 0);
    const auto& outside = t.objects[1].eyes[static_cast<std::size_t>(e)];
    ASSERT_TRUE(outside.projected.has_value());
    EXPECT_FALSE(outside.centre_in_image);
    EXPECT_EQ(outside.area, 0);
    EXPECT_GT(t.objects[2].eyes[static_cast<std::size_t>(e)].area, 100) << "the third ball is in view";
  }
}

TEST(SimRender, ABoxInFrontHidesPartOfTheBall) {
  sim::Scene scene = still_scene(joints({-20, 0, 0, -5, 0, 8}, {0, 0, 5}));
  const geo::EyePoses poses = eye_poses(scene);
  const sim::Vec3 eye = (poses.left.translation() + poses.right.translation()) / 2;
  const sim::Vec3 axis = poses.left.linear().col(2), side = poses.left.linear().col(0);
  // A 4 cm ball at 0.5 m; a thin box at 0.35 m covering its left half.
  scene.objects = {ball("ball", eye + 0.5 * axis, 0.04),
                   box("box", eye + 0.35 * axis - 0.03 * side, sim::Vec3(0.05, 0.05, 0.1))};
  scene.objects[1].yaw_deg = 0;
  const sim::Simulator s(scene, 1, 1);
  const sim::SimFrame frame = s.render(0);
  for (int e = 0; e < 2; ++e) {
    const auto& ball_truth = frame.truth.objects[0].eyes[static_cast<std::size_t>(e)];
    const auto& box_truth = frame.truth.objects[1].eyes[static_cast<std::size_t>(e)];
    EXPECT_GT(ball_truth.occluded(), 0.1) << "eye " << e;
    EXPECT_LT(ball_truth.occluded(), 0.9) << "eye " << e;
    EXPECT_EQ(box_truth.area, box_truth.full_area) << "nothing hides the box";
    const sim::EyeRender& r = frame.eyes[static_cast<std::size_t>(e)];
    const cv::Mat ball_mask = r.ids == 1, box_mask = r.ids == 2;
    EXPECT_EQ(cv::countNonZero(ball_mask & box_mask), 0) << "the masks are disjoint";
    EXPECT_EQ(cv::countNonZero(ball_mask), ball_truth.area);
    // Where both silhouettes overlap, the pixel is the box's: it is nearer.
    cv::Mat both = (r.cover == 3);
    EXPECT_GT(cv::countNonZero(both), 50);
    EXPECT_EQ(cv::countNonZero(both & ~box_mask), 0);
    EXPECT_EQ(ball_truth.full_area, cv::countNonZero(ball_mask) + cv::countNonZero(both));
  }
}

TEST(SimRender, TheTableHidesWhatIsUnderIt) {
  sim::Scene scene = still_scene(joints({-30, 0, 0, -10, 0, 10}, {0, 0, 10}));
  scene.objects = {ball("under", sim::Vec3(-0.4, 0.0, scene.table.height - 0.05), 0.03),
                   ball("on", sim::Vec3(-0.4, 0.1, scene.table.height + 0.03), 0.03)};
  const sim::FrameTruth t = render_truth(scene);
  for (int e = 0; e < 2; ++e) {
    EXPECT_GT(t.objects[0].eyes[static_cast<std::size_t>(e)].full_area, 0);
    EXPECT_EQ(t.objects[0].eyes[static_cast<std::size_t>(e)].area, 0);
    EXPECT_GT(t.objects[1].eyes[static_cast<std::size_t>(e)].area, 0);
  }
}

TEST(SimRender, ImagesCarryTheObjectsColourUnderWhiteLight) {
  sim::Scene scene = still_scene(joints({-20, 0, 0, -5, 0, 8}, {0, 0, 0}));
  scene.light.shadows = false;
  scene.light.ambient = 1.0;  // every surface lit as the table top: the colour exactly as given
  scene.objects = {ball("ball", in_front(scene, {160, 120}, 0.5), 0.03)};
  scene.objects[0].colour = {180, 60, 20};
  const sim::Simulator s(scene, 1, 1);
  const sim::SimFrame frame = s.render(0);
  const cv::Vec3b centre = frame.eyes[0].image.at<cv::Vec3b>(120, 160);
  EXPECT_EQ(centre, cv::Vec3b(20, 60, 180));  // BGR
  // Warmer light: more red than blue, same object.
  scene.light.keys = {{0.0, 1.0, 3000.0}};
  const sim::Simulator warm(scene, 1, 1);
  const cv::Vec3b w = warm.render(0).eyes[0].image.at<cv::Vec3b>(120, 160);
  EXPECT_EQ(w[2], 180);
  EXPECT_LT(w[0], 20);
}

TEST(SimRender, PixelNoiseHasTheRequestedSpread) {
  sim::Scene scene = still_scene(joints({-20, 0, 0, -5, 0, 8}, {0, 0, 0}));
  scene.objects = {ball("ball", in_front(scene, {160, 120}, 0.5), 0.03)};
  const sim::Simulator clean(scene, 1, 1);
  scene.noise.pixel_sigma = 4.0;
  const sim::Simulator noisy(scene, 1, 1);
  cv::Mat a, b;
  clean.render(0).eyes[0].image.convertTo(a, CV_32F);
  noisy.render(0).eyes[0].image.convertTo(b, CV_32F);
  cv::Scalar mean, stddev;
  const cv::Mat diff = b - a;
  cv::meanStdDev(diff.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
  EXPECT_NEAR(stddev[0], 4.0, 0.2);
}

}  // namespace
