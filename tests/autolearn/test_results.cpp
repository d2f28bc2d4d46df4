// icv::autolearn::write_results: the results folder and summary.json of a report, written whole
// or not at all.
#include <gtest/gtest.h>

#include <cgpip/apply.hpp>
#include <cgpip/functions.hpp>
#include <cgpip/genome.hpp>
#include <cmath>
#include <icv/autolearn/results.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "icv/base/files.hpp"
#include "tool_runner.hpp"

namespace {

namespace al = icv::autolearn;
namespace fs = std::filesystem;

al::Report one_failed_attempt() {
  al::Report report;
  al::Attempt a;
  a.index = 1;
  a.fixation.pixel = {20.5, 10.0};
  a.fixation.saliency = 0.75f;
  a.reason = "no stereo matches near the fixation";
  a.tried = {"features: 0 matches"};
  report.attempts.push_back(a);
  report.saliency = cv::Mat1f(6, 8, 0.5f);
  report.stopped = "nothing salient left";
  return report;
}

std::vector<al::View> one_view() {
  al::View v;
  v.left = cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 90, 160));
  v.right = v.left.clone();
  return {v};
}

TEST(AutolearnResults, SummaryListsEveryAttemptAndWhatTheRunWasGiven) {
  al::Options options;
  options.objects = 2;
  const nlohmann::json s =
      al::summary_json(one_failed_attempt(), options, {"dir:l", "dir:r", {0, 5}}, "2026-01-01T00:00:00Z");
  EXPECT_EQ(s["left"], "dir:l");
  EXPECT_EQ(s["right"], "dir:r");
  EXPECT_EQ(s["frames"], nlohmann::json({0, 5}));
  EXPECT_EQ(s["objects_asked"], 2);
  EXPECT_EQ(s["written"], "2026-01-01T00:00:00Z");
  EXPECT_EQ(s["stopped"], "nothing salient left");
  ASSERT_EQ(s["objects"].size(), 0u);
  ASSERT_EQ(s["attempts"].size(), 1u);
  const auto& a = s["attempts"][0];
  EXPECT_EQ(a["index"], 1);
  EXPECT_EQ(a["learned"], false);
  EXPECT_EQ(a["reason"], "no stereo matches near the fixation");
  EXPECT_EQ(a["fixation"], nlohmann::json({20.5, 10.0}));
  EXPECT_FALSE(a.contains("object_box"));  // no segmentation
}

TEST(AutolearnResults, WritesTheFolderWholeAndLeavesNoTemporaryFolder) {
  icv_test::TempDir dir;
  const fs::path out = dir / "learned";
  const nlohmann::json summary =
      al::write_results(out, one_failed_attempt(), one_view(), al::Options{}, {"l", "r", {0}});
  for (const char* file : {"saliency.png", "attention.png", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  EXPECT_EQ(icv::read_json_file(out / "summary.json"), summary);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1) << "only the results folder, no temporary one beside it";
}

TEST(AutolearnResults, AnEmptyFolderIsReplacedByTheResults) {
  icv_test::TempDir dir;
  const fs::path out = dir / "learned";
  fs::create_directory(out);
  al::write_results(out, one_failed_attempt(), one_view(), al::Options{}, {"l", "r", {0}});
  EXPECT_TRUE(fs::is_regular_file(out / "summary.json"));
}

// The report's results for a still view of `image` (both eyes), its detectors at the image's size.
nlohmann::json write_at_native_size(const fs::path& out, const al::Report& report, const cv::Mat& image) {
  al::View view;
  view.left = image;
  view.right = image.clone();
  al::Options options;
  options.max_side = 0;
  return al::write_results(out, report, {view}, options, {"l", "r", {0}});
}

// One node, MAX(grey, grey), thresholded: the pixels whose grey is above `threshold` (inverted:
// at most it), at the image's own size.
cgpip::LoadedGenome grey_above(float threshold, double mcc) {
  cgpip::LoadedGenome g;
  g.genome.nodes = {{cgpip::function_index("MAX"), 0, 0, {}}};
  g.genome.output = 0;
  g.genome.threshold = threshold;
  g.mcc = mcc;
  g.fitness = 1.0 - std::abs(mcc);
  g.max_side = 0;
  return g;
}

// A detector with a shape step: its genome.json carries the step, and the filter read back from
// it keeps only the blobs of the object's size, as the emitted code and icv-run do.
TEST(AutolearnResults, ADetectorsShapeStepIsWrittenWithItsGenome) {
  icv_test::TempDir dir;
  // Two white squares on black: 10x10 (1% of the 160x100 image) and 40x40 (10%).
  cv::Mat image(100, 160, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(image, cv::Rect(10, 10, 10, 10), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, cv::Rect(80, 30, 40, 40), cv::Scalar(255, 255, 255), cv::FILLED);
  al::Report report = one_failed_attempt();
  al::Attempt& a = report.attempts.front();
  a.learned = true;
  a.segmentation = "colour-10";
  al::LearnedObject object;
  object.attempt = a.index;
  object.name = "object-01";
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 10, 10, 10)).setTo(255);
  object.training = {{image, mask, "left"}, {image, mask, "right"}};
  object.views = {0};
  // White is object.
  object.detector = grey_above(127.0f, 0.5);
  object.evaluation.mcc = 0.5;
  object.evaluation.fitness = 0.5;
  object.detector.shape = cgpip::ShapeStep{0.002, 0.05};
  object.detector.shaped_mcc = 1.0;
  report.objects.push_back(object);
  const nlohmann::json summary = write_at_native_size(dir / "learned", report, image);
  EXPECT_EQ(summary["objects"][0]["shape"], true);
  const nlohmann::json genome = icv::read_json_file(dir / "learned/object-01/genome.json");
  const cgpip::LoadedGenome loaded = cgpip::genome_from_json(genome, "genome.json");
  ASSERT_TRUE(loaded.shape.has_value());
  EXPECT_EQ(*loaded.shape, *object.detector.shape);
  const cv::Mat found = cgpip::apply_filter(loaded, image);
  EXPECT_EQ(cv::countNonZero(found), 100) << "the small square only";
  EXPECT_EQ(cv::countNonZero(found(cv::Rect(10, 10, 10, 10))), 100);
  // Without the step the same genome finds both squares.
  object.detector.shape.reset();
  EXPECT_EQ(cv::countNonZero(cgpip::apply_filter(object.detector, image)), 1700);
}

// A 40x40 white square on a black 160x100 image.
cv::Mat white_square() {
  cv::Mat image(100, 160, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(image, cv::Rect(80, 30, 40, 40), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

// The report's attempt, now learnt, and the object it gave (training set and detector to fill in).
al::LearnedObject learnt_from(al::Report& report) {
  report.attempts.front().learned = true;
  al::LearnedObject object;
  object.attempt = report.attempts.front().index;
  object.name = "object-01";
  return object;
}

// A committee's further members and its votes are written with its genome too.
TEST(AutolearnResults, ADetectorsCommitteeIsWrittenWithItsGenome) {
  icv_test::TempDir dir;
  const cv::Mat image = white_square();
  al::Report report = one_failed_attempt();
  al::LearnedObject object = learnt_from(report);
  object.training = {{image, cv::Mat(image.size(), CV_8UC1, cv::Scalar(0)), "left"}};
  object.views = {0};
  // Member 1 finds the white square, member 2 everything, member 3 nothing.
  object.detector = grey_above(127.0f, 0.9);
  object.evaluation.mcc = 0.9;
  // An inverted member (negative MCC) marks grey <= 255: every pixel.
  object.detector.committee = {{grey_above(255.0f, -0.1).genome, -0.1},
                               {grey_above(255.0f, 0.1).genome, 0.1}};
  object.detector.votes = 2;
  report.objects.push_back(object);
  const nlohmann::json summary = write_at_native_size(dir / "learned", report, image);
  EXPECT_EQ(summary["objects"][0]["members"], 3);
  cgpip::LoadedGenome loaded =
      cgpip::genome_from_json(icv::read_json_file(dir / "learned/object-01/genome.json"), "genome.json");
  ASSERT_EQ(loaded.members(), 3);
  EXPECT_EQ(loaded.votes, 2);
  EXPECT_EQ(cv::countNonZero(cgpip::apply_filter(loaded, image)), 1600) << "two of three: the square";
  loaded.votes = 1;
  EXPECT_EQ(cv::countNonZero(cgpip::apply_filter(loaded, image)), 16000) << "one of three: everything";
}

// A view added for its oversized detections is written after the segmented ones, named as such,
// with its mask, in the manifest the genome's provenance points to.
TEST(AutolearnResults, AViewAddedAsBackgroundIsWrittenWithItsMask) {
  icv_test::TempDir dir;
  const cv::Mat image = white_square();
  al::Report report = one_failed_attempt();
  al::LearnedObject object = learnt_from(report);
  cv::Mat1b mask(image.size(), uchar{0});
  mask(cv::Rect(80, 30, 40, 40)).setTo(255);
  cv::Mat1b background(image.size(), uchar{128});
  background(cv::Rect(0, 0, 160, 20)).setTo(0);
  object.training = {{image, mask, "left"},
                     {image, mask, "right"},
                     {image, background, "view2-negatives/left"},
                     {image, background, "view2-negatives/right"}};
  object.views = {0};
  object.negative_views = {2};
  object.detector = grey_above(127.0f, 0.9);
  report.objects.push_back(object);
  const nlohmann::json summary = write_at_native_size(dir / "learned", report, image);
  EXPECT_EQ(summary["objects"][0]["negative_views"], nlohmann::json({2}));
  EXPECT_EQ(summary["objects"][0]["views"], nlohmann::json({0}));
  const nlohmann::json manifest = icv::read_json_file(dir / "learned/object-01/manifest.json");
  ASSERT_EQ(manifest["train"].size(), 4u);
  EXPECT_EQ(manifest["train"][2]["image"], "train/view2-negatives-left.png");
  EXPECT_EQ(manifest["train"][3]["mask"], "train/view2-negatives-right-mask.png");
  const cv::Mat written = cv::imread(
      (dir.path() / "learned/object-01/train/view2-negatives-left-mask.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(written.empty());
  EXPECT_EQ(cv::countNonZero(written != background), 0) << "the mask as learnt from, don't care included";
}

}  // namespace
