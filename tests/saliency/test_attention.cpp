// Winner-take-all with inhibition of return, in the image and in the robot's frame; both eyes'
// maps; the centre prior; CC.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "icv/base/error.hpp"
#include "icv/geometry/kinematics.hpp"
#include "icv/saliency/attention.hpp"
#include "icv/saliency/itti.hpp"
#include "icv/saliency/maps.hpp"
#include "saliency_test_util.hpp"

namespace sal = icv::saliency;
namespace geo = icv::geometry;
using icv_test::Disk;

namespace {

const cv::Size kFrame(320, 240);

// Four disks far apart (more than two IOR radii, 2 x 40 px); the first is the largest.
const std::vector<Disk> kBlobs{{{70, 60}, 16, {40, 40, 220}},
                               {{250, 60}, 11, {40, 200, 40}},
                               {{80, 190}, 11, {220, 70, 40}},
                               {{250, 185}, 11, {30, 210, 220}}};

cv::Mat1f blob_map() { return sal::Model().compute(icv_test::disks_image(kBlobs)); }

int nearest_blob(const cv::Point2d& p) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(kBlobs.size()); ++i) {
    if (icv_test::distance(p, kBlobs[i].centre) < icv_test::distance(p, kBlobs[best].centre)) best = i;
  }
  return best;
}

}  // namespace

TEST(SaliencyAttention, VisitsEveryBlobOnceThenNothingNew) {
  const cv::Mat1f map = blob_map();
  sal::AttentionOptions o;
  o.ior_decay_s = std::numeric_limits<double>::infinity();
  sal::Attention attention(o);
  std::vector<int> visited;
  for (int k = 0; k < 4; ++k) {
    const auto w = attention.next_winner(map, kFrame, k);
    ASSERT_TRUE(w) << "winner " << k;
    const int blob = nearest_blob(w->pixel);
    EXPECT_LT(icv_test::distance(w->pixel, kBlobs[blob].centre), 12.0) << "winner " << k;
    EXPECT_EQ(std::count(visited.begin(), visited.end(), blob), 0) << "blob " << blob << " revisited";
    visited.push_back(blob);
    EXPECT_FALSE(w->point);  // no pose, no 3D point
  }
  EXPECT_EQ(visited.front(), 0);  // the largest blob first
  EXPECT_EQ(attention.memory().size(), 4u);
  // peek does not inhibit.
  const auto a = attention.peek(map, kFrame, 10);
  const auto b = attention.peek(map, kFrame, 10);
  ASSERT_EQ(a.has_value(), b.has_value());
  if (a) {
    EXPECT_EQ(a->cell, b->cell);
  }
}

TEST(SaliencyAttention, InhibitionDecaysAndTheLocationWinsAgain) {
  const cv::Mat1f map = blob_map();
  sal::AttentionOptions o;
  o.ior_decay_s = 2.0;
  sal::Attention attention(o);
  const auto first = attention.next_winner(map, kFrame, 0.0);
  ASSERT_TRUE(first);
  EXPECT_EQ(nearest_blob(first->pixel), 0);
  EXPECT_DOUBLE_EQ(attention.strength(attention.memory()[0], 1.0), 0.5);
  EXPECT_DOUBLE_EQ(attention.strength(attention.memory()[0], 2.0), 0.0);
  const auto second = attention.next_winner(map, kFrame, 1.0);  // still inhibited at half strength
  ASSERT_TRUE(second);
  EXPECT_NE(nearest_blob(second->pixel), 0);
  const auto third = attention.next_winner(map, kFrame, 2.5);  // 0's disk has expired
  ASSERT_TRUE(third);
  EXPECT_EQ(nearest_blob(third->pixel), 0);
  EXPECT_EQ(attention.memory().size(), 2u);  // the expired entry was forgotten
}

TEST(SaliencyAttention, NothingSalientNoWinner) {
  sal::Attention attention;
  const cv::Mat1f flat = sal::Model().compute(cv::Mat(kFrame, CV_8UC3, cv::Scalar::all(128)));
  EXPECT_FALSE(attention.next_winner(flat, kFrame, 0.0));
  sal::AttentionOptions o;
  o.min_saliency = 0.99;  // S of a real scene stays below this
  EXPECT_FALSE(sal::Attention(o).next_winner(blob_map(), kFrame, 0.0));
  EXPECT_TRUE(attention.memory().empty());
}

TEST(SaliencyAttention, BadInputsAreReported) {
  sal::AttentionOptions permanent;
  permanent.ior_decay_s = std::numeric_limits<double>::infinity();
  sal::Attention attention(permanent);
  EXPECT_THROW(attention.next_winner(cv::Mat1f(), kFrame, 0.0), icv::InputError);
  EXPECT_THROW(attention.next_winner(cv::Mat1f(15, 20, 0.5f), cv::Size(0, 240), 0.0), icv::InputError);
  cv::Mat1f nan_map(15, 20, 0.5f);
  nan_map(3, 4) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(attention.next_winner(nan_map, kFrame, 0.0), icv::InputError);
  EXPECT_THROW(attention.inhibit_point(Eigen::Vector3d(0, std::nan(""), 0), 0.0), icv::InputError);
  sal::AttentionOptions bad;
  bad.ior_radius_fraction = 0.0;
  EXPECT_THROW(sal::Attention{bad}, std::invalid_argument);
  bad = {};
  bad.ior_decay_s = -1.0;
  EXPECT_THROW(sal::Attention{bad}, std::invalid_argument);
  // A 1x1 map: the one cell wins, then nothing is left.
  const auto w = attention.next_winner(cv::Mat1f(1, 1, 0.4f), kFrame, 0.0);
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->pixel.x, 159.5, 1e-9);
  EXPECT_FALSE(attention.next_winner(cv::Mat1f(1, 1, 0.4f), kFrame, 0.1));
}

namespace {

// The robot's left eye looking at three balls on a table, before and after a turn of the neck.
struct Scene {
  geo::EyeKinematics kinematics{geo::HeadVersion::v1};
  geo::PinholeCamera camera{320, 240, 257.34, 257.34, 160, 120};  // the simulator's eyes
  struct Ball {
    Eigen::Vector3d centre;
    double radius;
    cv::Scalar bgr;
  };
  std::vector<Ball> balls;

  sal::ViewPose pose(double neck_yaw_deg) const {
    geo::Encoders e;
    e.head_deg << -10.0, 0.0, neck_yaw_deg, 0.0, 0.0, 5.0;
    return {camera, kinematics.eye_poses(e).left};
  }
  cv::Point2d pixel_of(const sal::ViewPose& p, const Eigen::Vector3d& x) const {
    const auto px = camera.project(p.root_from_camera.inverse() * x);
    return px ? cv::Point2d(px->x(), px->y()) : cv::Point2d(-1e9, -1e9);
  }
  cv::Mat render(const sal::ViewPose& p) const {
    std::vector<Disk> disks;
    for (const auto& b : balls) {
      const double depth = (p.root_from_camera.inverse() * b.centre).z();
      disks.push_back({pixel_of(p, b.centre), camera.fx() * b.radius / depth, b.bgr});
    }
    return icv_test::disks_image(disks, kFrame);
  }
};

Scene table_scene() {
  Scene s;
  const sal::ViewPose start = s.pose(0.0);
  // Placed by their pixels in the first view, 0.5 m in front of the eye.
  const auto at = [&](double u, double v) {
    return Eigen::Vector3d(start.root_from_camera * (s.camera.back_project({u, v}) * 0.5));
  };
  s.balls = {{at(160, 120), 0.04, {40, 40, 220}},  // the red ball: largest and brightest, wins first
             {at(265, 60), 0.02, {110, 150, 110}},
             {at(255, 190), 0.02, {150, 120, 110}}};
  return s;
}

}  // namespace

TEST(SaliencyAttention, RobotFrameInhibitionFollowsTheObjectWhenTheHeadTurns) {
  const Scene scene = table_scene();
  const sal::ViewPose before = scene.pose(0.0), after = scene.pose(-15.0);
  const cv::Point2d red_before = scene.pixel_of(before, scene.balls[0].centre);
  const cv::Point2d red_after = scene.pixel_of(after, scene.balls[0].centre);
  // The turn moves the red ball further than the IOR radius (40 px) in the image.
  ASSERT_GT(icv_test::distance(red_before, red_after), 60.0);
  ASSERT_TRUE(scene.camera.contains({red_after.x, red_after.y}));
  const sal::Model model;
  const cv::Mat1f map_before = model.compute(scene.render(before));
  const cv::Mat1f map_after = model.compute(scene.render(after));

  // With the pose: the winner becomes a 3D point and is inhibited where it is in the next view.
  sal::Attention robot;
  const auto w1 = robot.next_winner(map_before, kFrame, 0.0, before);
  ASSERT_TRUE(w1);
  EXPECT_LT(icv_test::distance(w1->pixel, red_before), 12.0);
  ASSERT_TRUE(w1->point);
  EXPECT_LT((*w1->point - scene.balls[0].centre).norm(), 0.15);  // on the ray, at the default 0.6 m
  const auto w2 = robot.next_winner(map_after, kFrame, 0.5, after);
  ASSERT_TRUE(w2);
  EXPECT_GT(icv_test::distance(w2->pixel, red_after), 40.0) << "the red ball was revisited";

  // The control: inhibition in image coordinates only, the same frames: the red ball wins again.
  sal::Attention image_only;
  ASSERT_TRUE(image_only.next_winner(map_before, kFrame, 0.0));
  const auto again = image_only.next_winner(map_after, kFrame, 0.5);
  ASSERT_TRUE(again);
  EXPECT_LT(icv_test::distance(again->pixel, red_after), 12.0);

  // A locator (here: the true ball centre) gives the winner's 3D point; it is used as given.
  sal::Attention located;
  const Eigen::Vector3d truth = scene.balls[0].centre;
  const auto w3 = located.next_winner(map_before, kFrame, 0.0, before, [&](const cv::Point2d&) {
    return std::optional<Eigen::Vector3d>(truth);
  });
  ASSERT_TRUE(w3 && w3->point);
  EXPECT_EQ(*w3->point, truth);
  const auto w4 = located.next_winner(map_after, kFrame, 0.5, after);
  ASSERT_TRUE(w4);
  EXPECT_GT(icv_test::distance(w4->pixel, red_after), 40.0);

  // Points far outside the view, behind the eye, or grazing its plane inhibit nothing.
  sal::Attention elsewhere;
  const Eigen::Vector3d eye = after.root_from_camera.translation();
  const Eigen::Vector3d forward = after.root_from_camera.linear().col(2),
                        right = after.root_from_camera.linear().col(0);
  elsewhere.inhibit_point(eye - 0.5 * forward, 0.0);
  elsewhere.inhibit_point(eye + 1e-12 * forward + 0.5 * right, 0.0);
  elsewhere.inhibit_point(eye + 0.5 * forward + 5.0 * right, 0.0);
  EXPECT_EQ(cv::norm(elsewhere.inhibited(map_after, kFrame, 0.1, after), map_after, cv::NORM_INF), 0.0);

  // A point inhibited directly (an object already learnt) is honoured from the first view on.
  sal::Attention told;
  told.inhibit_point(scene.balls[0].centre, 0.0);
  const auto w5 = told.next_winner(map_after, kFrame, 0.1, after);
  ASSERT_TRUE(w5);
  EXPECT_GT(icv_test::distance(w5->pixel, red_after), 40.0);
}

TEST(SaliencyStereo, BothEyesMapsCombined) {
  cv::Mat1f left(15, 20, 0.0f), right(15, 20, 0.0f);
  left(7, 10) = 1.0f;
  right(7, 7) = 1.0f;  // the same object, 3 cells to the left in the right eye
  const cv::Mat1f mean = sal::combine_eyes(left, right);
  EXPECT_FLOAT_EQ(mean(7, 10), 0.5f);
  EXPECT_FLOAT_EQ(mean(7, 7), 0.5f);
  const cv::Mat1f aligned = sal::combine_eyes(left, right, sal::EyeCombination::mean, 3.0);
  EXPECT_FLOAT_EQ(aligned(7, 10), 1.0f);
  EXPECT_FLOAT_EQ(right(7, 7), 1.0f);  // the input is left as it was
  const cv::Mat1f max = sal::combine_eyes(left, right, sal::EyeCombination::max);
  EXPECT_FLOAT_EQ(max(7, 10), 1.0f);
  EXPECT_FLOAT_EQ(max(7, 7), 1.0f);
  EXPECT_THROW(sal::combine_eyes(left, cv::Mat1f(16, 20, 0.0f)), icv::InputError);
  EXPECT_THROW(sal::combine_eyes(left, cv::Mat1f()), icv::InputError);
  EXPECT_THROW(sal::combine_eyes(left, right, sal::EyeCombination::mean, std::nan("")), icv::InputError);
}

TEST(SaliencyMaps, CentrePriorAndCorrelation) {
  const cv::Mat1f flat(31, 41, 1.0f);
  const cv::Mat1f prior = sal::apply_centre_prior(flat, 1.0);
  EXPECT_FLOAT_EQ(prior(15, 20), 1.0f);
  EXPECT_LT(prior(0, 0), 0.03f);  // exp(-(20/10.25)^2/2 - (15/7.75)^2/2)
  EXPECT_EQ(cv::norm(sal::apply_centre_prior(flat, 0.0), flat, cv::NORM_INF), 0.0);
  EXPECT_NEAR(sal::apply_centre_prior(flat, 0.5)(0, 0), 0.5, 0.02);
  EXPECT_EQ(cv::norm(sal::apply_centre_prior(cv::Mat1f(31, 41, 0.0f), 1.0), cv::NORM_INF), 0.0);
  EXPECT_THROW(sal::apply_centre_prior(flat, 1.5), std::invalid_argument);
  EXPECT_THROW(sal::centre_gaussian({0, 10}), std::invalid_argument);

  const cv::Mat1f g = sal::centre_gaussian({64, 48});
  cv::Mat1f negated;
  cv::subtract(cv::Scalar(0.0), g, negated);
  EXPECT_NEAR(sal::pearson_cc(g, g), 1.0, 1e-9);
  EXPECT_NEAR(sal::pearson_cc(negated, g), -1.0, 1e-9);
  EXPECT_NEAR(sal::pearson_cc(sal::centre_gaussian({16, 12}), g), 1.0, 0.01);  // resized to 64x48 first
  EXPECT_EQ(sal::pearson_cc(flat, g), 0.0);
  EXPECT_THROW(sal::pearson_cc(g, cv::Mat(4, 4, CV_8UC3)), icv::InputError);
  EXPECT_THROW(sal::pearson_cc(cv::Mat1f(), g), icv::InputError);

  // Spectral residual on degenerate images: no crash, no NaN.
  for (const cv::Mat& m :
       {cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(9)), cv::Mat(40, 30, CV_8UC1, cv::Scalar(77))}) {
    const cv::Mat1f sr = sal::spectral_residual(m);
    EXPECT_EQ(sr.size(), m.size());
    EXPECT_TRUE(cv::checkRange(sr));
  }
  EXPECT_THROW(sal::spectral_residual(cv::Mat()), icv::InputError);
}
