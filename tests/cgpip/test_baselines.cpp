#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cgpip/baselines.hpp"
#include "test_support.hpp"

namespace {

// A bright square on a dark, slightly textured background, with a don't-care ring.
cgpip::LabelledImage square_image(int offset) {
  cgpip::LabelledImage li;
  li.image = cv::Mat(64, 80, CV_8UC3, cv::Scalar(30, 40, 35));
  cv::RNG rng(static_cast<std::uint64_t>(7 + offset));
  cv::Mat noise(li.image.size(), CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 10);
  li.image += noise;
  li.mask = cv::Mat::zeros(li.image.size(), CV_8U);
  const cv::Rect square(10 + offset, 12, 24, 20);
  li.image(square).setTo(cv::Scalar(200, 210, 220));
  li.mask(square).setTo(255);
  cv::rectangle(li.mask, square, cv::Scalar(128), 1);  // border: don't care, never counted
  li.name = "square" + std::to_string(offset);
  return li;
}

std::vector<cgpip::LabelledImage> load_object(const std::filesystem::path& root, const std::string& object,
                                              const std::vector<std::string>& frames) {
  std::vector<cgpip::PairPath> pairs;
  for (const auto& f : frames) {
    pairs.push_back({root / object / "images" / f, root / object / "masks_640x480" / f});
  }
  return cgpip::load_pairs(pairs, 320);
}

}  // namespace

TEST(Baselines, OtsuSolvesABrightSquare) {
  const std::vector<cgpip::LabelledImage> train = {square_image(0), square_image(5)};
  const std::vector<cgpip::LabelledImage> test = {square_image(30)};
  cgpip::OtsuBaseline otsu;
  otsu.fit(train);
  EXPECT_TRUE(otsu.object_above) << otsu.describe();
  const cv::Mat pred = otsu.predict(test[0].image);
  ASSERT_EQ(pred.type(), CV_8UC1);
  EXPECT_DOUBLE_EQ(cgpip::mcc(cgpip::count_binary(pred, test[0].mask)), 1.0);
}

TEST(Baselines, AllBaselinesSolveABrightSquare) {
  const std::vector<cgpip::LabelledImage> train = {square_image(0), square_image(5)};
  const std::vector<cgpip::LabelledImage> test = {square_image(30), square_image(40)};
  cgpip::BaselineOptions options;
  options.forest.trees = 10;
  options.forest.samples_per_class = 500;
  const auto results = cgpip::run_baselines(train, test, options);
  ASSERT_EQ(results.size(), 3u);
  for (const auto& r : results) {
    EXPECT_DOUBLE_EQ(r.train_mcc, 1.0) << r.name << ": " << r.detail;
    EXPECT_DOUBLE_EQ(r.test_mcc, 1.0) << r.name << ": " << r.detail;
    EXPECT_EQ(r.test.total(), 2 * (64 * 80 - 2 * (24 + 20) + 4)) << "don't-care pixels counted";
  }
}

TEST(Baselines, FeaturesHaveTheDocumentedShape) {
  const auto li = square_image(0);
  const cv::Mat f = cgpip::pixel_features(li.image);
  EXPECT_EQ(f.rows, 64 * 80);
  EXPECT_EQ(f.cols, cgpip::kNumPixelFeatures);
  EXPECT_EQ(f.type(), CV_32F);
  EXPECT_EQ(cgpip::pixel_feature_names().size(), static_cast<std::size_t>(f.cols));
  // Column 2 is G: pixel (row 20, col 20) lies in the square, whose G is 210.
  EXPECT_FLOAT_EQ(f.at<float>(20 * 80 + 20, 2), 210.0f);
}

TEST(Baselines, ForestIsDeterministicForASeed) {
  const std::vector<cgpip::LabelledImage> train = {square_image(0), square_image(5)};
  cgpip::RandomForestBaseline a, b;
  a.trees = b.trees = 5;
  a.samples_per_class = b.samples_per_class = 300;
  a.fit(train);
  b.fit(train);
  const auto img = square_image(17).image;
  EXPECT_EQ(cv::countNonZero(a.predict(img) != b.predict(img)), 0);
}

TEST(Baselines, RejectsATrainingSetWithoutObject) {
  auto li = square_image(0);
  li.mask.setTo(0);
  cgpip::OtsuBaseline otsu;
  EXPECT_THROW(otsu.fit({li}), cgpip::InputError);
}

// On real frames a texture-and-colour forest must beat a single threshold (the benchmark's
// premise). Split as in cgpip-baselines: ranks 1 and 3 by foreground fraction train.
TEST(Baselines, ForestBeatsOtsuOnGelatinBox) {
  ICV_REQUIRE_DATASET(index, "vosvs-ycb-robot/index.tsv");
  const auto root = index.parent_path();
  const auto train = load_object(root, "gl_gelatin_box", {"00017.png", "00007.png"});
  const auto test = load_object(root, "gl_gelatin_box",
                                {"00016.png", "00006.png", "00011.png", "00008.png", "00002.png", "00000.png",
                                 "00001.png", "00005.png"});
  cgpip::BaselineOptions options;  // smaller forest: keeps the test around a second
  options.forest.trees = 20;
  options.forest.samples_per_class = 3000;
  const auto results = cgpip::run_baselines(train, test, options);
  ASSERT_EQ(results.size(), 3u);
  ASSERT_EQ(results[0].name, "otsu");
  ASSERT_EQ(results[2].name, "random-forest");
  EXPECT_GT(results[2].test_mcc, results[0].test_mcc)
      << "forest " << results[2].test_mcc << " vs otsu " << results[0].test_mcc;
  EXPECT_GT(results[0].test_mcc, 0.1);
}
