// The checks of icv/autolearn/checks.hpp (issue 20) on a random icv-sim scene (seed 101): a region
// inside an object learnt already is that object again, by its rough mask or by what its detector
// finds; a region holding an earlier object as its part replaces it, unless it holds two.
#include <gtest/gtest.h>

#include <icv/autolearn/checks.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "random_scene.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;

// Seed 101: three plain balls, a striped ball and a noise-textured cylinder on the wooden table.
struct Scene {
  TempDir dir;
  Scene() {
    const auto r = icv_test::simulate_random_scene(dir, 101, 11);
    EXPECT_EQ(r.status, 0) << r.err;
  }
  cv::Mat frame(int n) const {
    return cv::imread((dir.path() / cv::format("sim/left/%08d.ppm", n)).string(), cv::IMREAD_COLOR);
  }
  cv::Mat1b mask(const std::string& object, int n) const {
    const cv::Mat m =
        cv::imread((dir.path() / cv::format("sim/masks/%s/left/%08d.png", object.c_str(), n)).string(),
                   cv::IMREAD_GRAYSCALE);
    cv::Mat1b out;
    cv::compare(m, 127, out, cv::CMP_GT);
    return out;
  }
};

const Scene& scene() {
  static const Scene s;  // made once for the tests of this file
  return s;
}

constexpr int kMaxSide = 320;

// A detector of `object` learnt from frame 0 with `mask` as its rough mask (255 object, 0 not).
icv::autolearn::LearnedObject learn(const cv::Mat1b& mask, const cv::Mat1b& rough) {
  icv::autolearn::LearnedObject o;
  o.name = "object-01";
  o.training.push_back({scene().frame(0), rough, "left"});
  const std::vector<cgpip::LabelledImage> scaled{{cgpip::to_working_scale(scene().frame(0), kMaxSide),
                                                  cgpip::mask_to_working_scale(mask, kMaxSide), "left"}};
  cgpip::EvolveConfig config;
  config.max_evals = 1500;
  config.seed = 3;
  config.threads = 1;
  const cgpip::TrainingSet set = cgpip::make_training_set(scaled, {}, config.seed);  // outlives the run
  cgpip::Evolution evolution(set, config);
  evolution.run({}, nullptr);
  o.evaluation = evolution.best_evaluation();
  o.detector.genome = evolution.best();
  o.detector.mcc = o.evaluation.mcc;
  o.detector.max_side = kMaxSide;
  return o;
}

cv::Mat1b top_half(const cv::Mat1b& m) {
  const cv::Rect box = cv::boundingRect(m);
  cv::Mat1b out = m.clone();
  out(cv::Rect(0, box.y + box.height / 2, m.cols, m.rows - box.y - box.height / 2)) = 0;
  return out;
}

using icv::autolearn::compare_with_learnt;

TEST(AutolearnChecks, ARegionInsideAnObjectLearntAlreadyIsThatObjectAgain) {
  const cv::Mat1b ball = scene().mask("yellow_ball", 0), other = scene().mask("purple_ball", 0);
  ASSERT_GT(cv::countNonZero(ball), 1000);
  ASSERT_GT(cv::countNonZero(other), 1000);
  // The whole ball was learnt, now a part of it (its top half) is fixated; then the ball again.
  const std::vector<icv::autolearn::LearnedObject> learnt{learn(ball, ball)};
  for (const cv::Mat1b& region : {top_half(ball), ball}) {
    const auto known = compare_with_learnt(region, scene().frame(0), learnt, 0.5);
    EXPECT_NE(known.again.find("% of it lies in object-01's rough mask: learnt already"), std::string::npos)
        << known.again;
    EXPECT_EQ(known.whole_of, -1);
  }
  // Another object is new; and 1 turns the check off.
  EXPECT_EQ(compare_with_learnt(other, scene().frame(0), learnt, 0.5).again, "");
  EXPECT_EQ(compare_with_learnt(top_half(ball), scene().frame(0), learnt, 1.0).again, "");
}

TEST(AutolearnChecks, ARegionHoldingAnObjectLearntAsItsPartReplacesIt) {
  const cv::Mat1b ball = scene().mask("yellow_ball", 0), other = scene().mask("purple_ball", 0);
  // First a part of the ball was learnt (its top half), now the whole ball is fixated.
  const std::vector<icv::autolearn::LearnedObject> learnt{learn(top_half(ball), top_half(ball))};
  const auto whole = compare_with_learnt(ball, scene().frame(0), learnt, 0.5);
  EXPECT_EQ(whole.again, "");
  EXPECT_EQ(whole.whole_of, 0);
  EXPECT_NE(whole.why_whole.find("100% of object-01's rough mask lies in it"), std::string::npos)
      << whole.why_whole;
  const auto new_one = compare_with_learnt(other, scene().frame(0), learnt, 0.5);
  EXPECT_EQ(new_one.again, "");
  EXPECT_EQ(new_one.whole_of, -1);
  EXPECT_EQ(compare_with_learnt(ball, scene().frame(0), learnt, 1.0).whole_of, -1);
}

TEST(AutolearnChecks, ARegionHoldingTwoObjectsLearntIsSkipped) {
  const cv::Mat1b ball = scene().mask("yellow_ball", 0), other = scene().mask("purple_ball", 0);
  std::vector<icv::autolearn::LearnedObject> learnt{learn(ball, ball), learn(other, other)};
  learnt[1].name = "object-02";
  cv::Mat1b both;
  cv::bitwise_or(ball, other, both);
  cv::dilate(both, both, cv::Mat());  // a region grown over both, larger than either
  const auto known = compare_with_learnt(both, scene().frame(0), learnt, 0.5);
  EXPECT_EQ(known.again, "it holds the rough masks of object-01 and object-02: more than one object");
  EXPECT_EQ(known.whole_of, -1);
}

TEST(AutolearnChecks, WhatAnEarlierDetectorFindsAroundItsRoughMaskCountsAsThatObject) {
  const cv::Mat1b ball = scene().mask("yellow_ball", 0), other = scene().mask("purple_ball", 0);
  // The top half of the ball was learnt, by a detector that finds the whole ball; the bottom half
  // shares nothing with that rough mask, but lies in the detector's blob around it.
  const std::vector<icv::autolearn::LearnedObject> learnt{learn(ball, top_half(ball))};
  ASSERT_GT(std::abs(learnt[0].evaluation.mcc), 0.7) << "a detector of the ball";
  cv::Mat1b bottom;
  cv::subtract(ball, top_half(ball), bottom);
  const std::string again = compare_with_learnt(bottom, scene().frame(0), learnt, 0.5).again;
  EXPECT_NE(again.find("what object-01's detector finds: learnt already"), std::string::npos) << again;
  EXPECT_EQ(compare_with_learnt(other, scene().frame(0), learnt, 0.5).again, "");
}

TEST(AutolearnChecks, AnotherObjectAnEarlierDetectorAlsoFiresOnIsNew) {
  const cv::Mat1b ball = scene().mask("yellow_ball", 0), other = scene().mask("purple_ball", 0);
  // A detector that finds both balls, learnt from the yellow one's rough mask: the purple ball is a
  // blob of its own, away from that mask, and is learnt as an object of its own.
  cv::Mat1b both;
  cv::bitwise_or(ball, other, both);
  const std::vector<icv::autolearn::LearnedObject> learnt{learn(both, ball)};
  ASSERT_GT(std::abs(learnt[0].evaluation.mcc), 0.7) << "a detector of both balls";
  EXPECT_EQ(compare_with_learnt(other, scene().frame(0), learnt, 0.5).again, "");
  EXPECT_NE(compare_with_learnt(ball, scene().frame(0), learnt, 0.5).again, "");
}

}  // namespace
