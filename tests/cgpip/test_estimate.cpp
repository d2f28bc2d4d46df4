// The generalisation estimate: the leave-one-image-out budget, the runs, and the bracket of the
// held-out tiles and the images left out.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "cgpip/estimate.hpp"
#include "test_support.hpp"

namespace {

// A disk of `colour` (the object) on a noisy grey table with a grey square beside it and, when
// given, a disk of `distractor` colour that is not the object.
cgpip::LabelledImage disk_scene(cv::Scalar colour, int shift, std::uint64_t seed,
                                std::optional<cv::Scalar> distractor = std::nullopt) {
  cv::RNG rng(seed);
  cv::Mat image(48, 64, CV_8UC3);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(70), cv::Scalar::all(150));
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
  const cv::Point centre(18 + shift, 22);
  cv::circle(image, centre, 9, colour, cv::FILLED);
  cv::circle(mask, centre, 9, cv::Scalar(255), cv::FILLED);
  cv::rectangle(image, cv::Rect(44 - shift / 2, 8, 12, 12), cv::Scalar(120, 120, 120), cv::FILLED);
  if (distractor) cv::circle(image, cv::Point(50, 36), 8, *distractor, cv::FILLED);
  cv::Mat noise(image.size(), CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(30));
  image += noise;
  return {image, mask, "disk" + std::to_string(seed)};
}

cgpip::EvolveConfig small_run(std::int64_t max_evals, int threads = 1) {
  cgpip::EvolveConfig c;
  c.nodes = 20;
  c.threads = threads;
  c.max_evals = max_evals;
  c.seed = 5;
  return c;
}

cgpip::TrainingRecipe recipe() {
  cgpip::TrainingRecipe r;
  r.holdout = cgpip::kDefaultHoldout;
  r.committee.shape = cgpip::ShapeMode::kAuto;
  return r;
}

TEST(LeaveOneOutPlan, TheSharesOfTheBudget) {
  const auto images = std::vector{disk_scene({40, 40, 200}, 0, 1), disk_scene({40, 40, 200}, 8, 2)};
  const cgpip::LeaveOneOutPlan plan = cgpip::plan_leave_one_out(images, 0.25);
  ASSERT_TRUE(plan.active());
  cgpip::EvolveConfig run = small_run(20000);
  run.time_budget = 20.0;
  EXPECT_EQ(plan.main_config(run).max_evals, 15000);
  EXPECT_DOUBLE_EQ(plan.main_config(run).time_budget, 15.0);
  EXPECT_EQ(plan.main_config(run).seed, run.seed);  // the main search is the run's own
  // Two runs of one image each: half the pixels an evaluation, so the share's work is 5000 each.
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(plan.left_out_config(run, k).max_evals, 5000);
    EXPECT_DOUBLE_EQ(plan.left_out_config(run, k).time_budget, 2.5);
  }
  EXPECT_NE(plan.left_out_config(run, 0).seed, run.seed);
  EXPECT_NE(plan.left_out_config(run, 0).seed, plan.left_out_config(run, 1).seed);
  // Three images: runs of two images, 2500 evaluations each, a third of the seconds each.
  auto three = images;
  three.push_back(disk_scene({40, 40, 200}, 4, 3));
  const cgpip::LeaveOneOutPlan plan3 = cgpip::plan_leave_one_out(three, 0.25);
  EXPECT_EQ(plan3.left_out_config(run, 2).max_evals, 2500);
  EXPECT_NEAR(plan3.left_out_config(run, 2).time_budget, 20.0 * 0.25 / 3, 1e-12);
}

TEST(LeaveOneOutPlan, InactiveWithoutAShareTwoImagesOrAnObjectInEach) {
  const auto one = std::vector{disk_scene({40, 40, 200}, 0, 1)};
  const cgpip::EvolveConfig run = small_run(20000);
  EXPECT_FALSE(cgpip::plan_leave_one_out(one, 0.25).active());
  EXPECT_EQ(cgpip::plan_leave_one_out(one, 0.25).main_config(run).max_evals, 20000);  // nothing taken
  auto two = std::vector{disk_scene({40, 40, 200}, 0, 1), disk_scene({40, 40, 200}, 8, 2)};
  EXPECT_FALSE(cgpip::plan_leave_one_out(two, 0.0).active());
  two[1].mask.setTo(0);  // an image without the object says nothing about finding it
  EXPECT_FALSE(cgpip::plan_leave_one_out(two, 0.25).active());
  EXPECT_TRUE(cgpip::leave_one_image_out(two, recipe(), cgpip::plan_leave_one_out(two, 0.25), run).empty());
}

TEST(LeaveOneOutPlan, AShareOutOfRangeIsAnInputErrorNamingIt) {
  for (const double bad : {-0.1, 0.8, std::nan("")}) {
    try {
      cgpip::validate_leave_one_out_share(bad);
      FAIL() << bad;
    } catch (const cgpip::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("leave-one-out share"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(cgpip::validate_leave_one_out_share(0.0));
  EXPECT_NO_THROW(cgpip::validate_leave_one_out_share(cgpip::kMaxLeaveOneOutShare));
}

TEST(LeaveOneImageOut, HighWhereTheImagesAgreeLowWhereTheyShowDifferentObjects) {
  const cgpip::EvolveConfig run = small_run(8000);
  // The same red disk in both images: a filter from either finds it in the other.
  const auto alike = std::vector{disk_scene({40, 40, 200}, 0, 1), disk_scene({40, 40, 200}, 10, 2)};
  const auto same = cgpip::leave_one_image_out(alike, recipe(), cgpip::plan_leave_one_out(alike, 0.25), run);
  ASSERT_EQ(same.size(), 2u);
  for (const auto& l : same) {
    EXPECT_GT(l.mcc, 0.8) << "image " << l.image;
    EXPECT_GT(l.evaluations, 0);
    EXPECT_LE(l.evaluations, 2000);  // the share: 8000 x 0.25 / (2 - 1); a perfect filter stops sooner
  }
  // The red disk is the object in one image and a distractor in the other, where the object is
  // blue: what one image teaches does not hold on the other, which no held-out tile can tell.
  const cv::Scalar red(40, 40, 200), blue(200, 60, 40);
  const auto unlike = std::vector{disk_scene(red, 0, 1, blue), disk_scene(blue, 0, 2, red)};
  const auto differ =
      cgpip::leave_one_image_out(unlike, recipe(), cgpip::plan_leave_one_out(unlike, 0.25), run);
  ASSERT_EQ(differ.size(), 2u);
  cgpip::GeneralisationEstimate e{.tiles_mcc = std::nullopt, .left_out = differ};
  EXPECT_LT(*e.left_out_mcc(), 0.5);
}

TEST(LeaveOneImageOut, TheSameSeedGivesTheSameEstimateForAnyThreadCount) {
  const auto images = std::vector{disk_scene({40, 40, 200}, 0, 1), disk_scene({60, 60, 180}, 10, 2)};
  const auto plan = cgpip::plan_leave_one_out(images, 0.5);
  const auto one = cgpip::leave_one_image_out(images, recipe(), plan, small_run(1200, 1));
  const auto two = cgpip::leave_one_image_out(images, recipe(), plan, small_run(1200, 2));
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].mcc, two[k].mcc);
    EXPECT_EQ(one[k].evaluations, two[k].evaluations);
  }
}

TEST(LeaveOneImageOut, AnInterruptLeavesNoPartialBracket) {
  const auto images = std::vector{disk_scene({40, 40, 200}, 0, 1), disk_scene({40, 40, 200}, 10, 2)};
  const std::atomic<bool> interrupted{true};
  EXPECT_TRUE(cgpip::leave_one_image_out(images, recipe(), cgpip::plan_leave_one_out(images, 0.25),
                                         small_run(4000), {}, &interrupted)
                  .empty());
}

TEST(GeneralisationEstimate, TheMeanOfTheMeasuresThereAre) {
  cgpip::GeneralisationEstimate none;
  EXPECT_FALSE(none.mcc());
  EXPECT_EQ(none.method(), "none");
  EXPECT_EQ(none.to_json({}), nlohmann::json({{"method", "none"}}));

  cgpip::GeneralisationEstimate tiles{.tiles_mcc = 0.9, .left_out = {}};
  EXPECT_DOUBLE_EQ(*tiles.mcc(), 0.9);
  EXPECT_EQ(tiles.method(), "held-out tiles");
  EXPECT_FALSE(tiles.to_json({}).contains("left_out_mcc"));

  const std::vector<cgpip::LabelledImage> images{{cv::Mat(), cv::Mat(), "a.png"},
                                                 {cv::Mat(), cv::Mat(), "b.png"}};
  cgpip::GeneralisationEstimate both{.tiles_mcc = 0.9, .left_out = {{0, 0.5, 100, {}}, {1, 0.1, 100, {}}}};
  EXPECT_DOUBLE_EQ(*both.left_out_mcc(), 0.3);
  EXPECT_DOUBLE_EQ(*both.mcc(), 0.6);
  EXPECT_EQ(both.method(), "held-out tiles and leave-one-image-out");
  const nlohmann::json j = both.to_json(images);
  EXPECT_DOUBLE_EQ(j["estimate_mcc"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["heldout_mcc"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(j["left_out_mcc"].get<double>(), 0.3);
  EXPECT_EQ(j["left_out"][1]["name"], "b.png");
  EXPECT_EQ(j["poor"], false);

  cgpip::GeneralisationEstimate loo{.tiles_mcc = std::nullopt,
                                    .left_out = {{0, 0.2, 10, {}}, {1, 0.4, 10, {}}}};
  EXPECT_EQ(loo.method(), "leave-one-image-out");
  EXPECT_EQ(loo.to_json(images)["poor"], true);  // under kPoorEstimate
}

TEST(HeldOutTiles, AnImageWhoseObjectTheTilesWouldHideIsFittedWhole) {
  // A 40x30 image is one 32-pixel tile and a part: a quarter held out can hide all of a small disk.
  cgpip::LabelledImage li = disk_scene({40, 40, 200}, 0, 1);
  li.image = li.image(cv::Rect(0, 0, 40, 30)).clone();
  li.mask = li.mask(cv::Rect(0, 0, 40, 30)).clone();
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    const cgpip::TrainingSet set = cgpip::make_training_set({li}, {}, seed, cgpip::kDefaultHoldout);
    EXPECT_GT(cv::countNonZero(set.masks[0] == 255), 0) << "seed " << seed;
    EXPECT_GT(cv::countNonZero(set.masks[0] == 0), 0) << "seed " << seed;
  }
}

}  // namespace
