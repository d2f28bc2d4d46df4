// icv/autolearn/negatives.hpp: what a detector marks in a view its object was not segmented in, in
// blobs far larger than the object, becomes background; nothing else is labelled.
#include <gtest/gtest.h>

#include <cgpip/functions.hpp>
#include <icv/autolearn/negatives.hpp>
#include <opencv2/imgproc.hpp>

namespace {

namespace al = icv::autolearn;

// Object where the brightest channel is above 127.
cgpip::LoadedGenome bright() {
  cgpip::LoadedGenome g;
  g.genome.nodes = {{cgpip::function_index("MAX"), 0, 0, {}}};
  g.genome.output = 0;
  g.genome.threshold = 127.0f;
  g.mcc = 0.9;
  g.max_side = 0;
  return g;
}

cv::Mat dark() { return cv::Mat(60, 80, CV_8UC3, cv::Scalar(30, 30, 30)); }

// The first view: a 10x10 bright object and its training mask.
al::LearnedObject object_in_first_view() {
  al::LearnedObject o;
  o.name = "object-01";
  cv::Mat image = dark();
  image(cv::Rect(5, 5, 10, 10)).setTo(cv::Scalar(250, 250, 250));
  cv::Mat1b mask(image.size(), uchar{0});
  mask(cv::Rect(5, 5, 10, 10)).setTo(255);
  o.training = {{image, mask, "object-01/left"}, {image.clone(), mask.clone(), "object-01/right"}};
  o.views = {0};
  o.detector = bright();
  return o;
}

TEST(AutolearnNegatives, OversizedBlobsAreBackgroundAndEverythingElseDontCare) {
  cv::Mat image = dark();
  image(cv::Rect(0, 0, 80, 20)).setTo(cv::Scalar(250, 250, 250));    // a bright wall: 1600 px
  image(cv::Rect(50, 40, 10, 10)).setTo(cv::Scalar(250, 250, 250));  // the object again: 100 px
  const cv::Mat1b mask = al::oversized_detections(bright(), image, 400.0);
  ASSERT_FALSE(mask.empty());
  EXPECT_EQ(cv::countNonZero(mask == 0), 1600);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 80, 20)) == 0), 1600);
  EXPECT_EQ(cv::countNonZero(mask == 128), 60 * 80 - 1600) << "the object-sized blob stays don't care";
  EXPECT_EQ(cv::countNonZero(mask == 255), 0) << "never object";
  EXPECT_TRUE(al::oversized_detections(bright(), image, 1600.0).empty()) << "not larger than the bound";
}

TEST(AutolearnNegatives, OnlyViewsWithoutATrainingPairAndWithOversizedBlobsAreAdded) {
  al::LearnedObject o = object_in_first_view();
  cv::Mat wall = dark();
  wall(cv::Rect(0, 0, 80, 20)).setTo(cv::Scalar(250, 250, 250));  // 16 times the object
  cv::Mat small = dark();
  small(cv::Rect(30, 30, 15, 15)).setTo(cv::Scalar(250, 250, 250));  // 2.25 times: could be it, closer
  std::vector<al::View> views(4);
  views[0] = {o.training[0].image, o.training[1].image, 0.0, std::nullopt};
  views[1] = {wall, wall.clone(), 1.0, std::nullopt};
  views[2] = {small, small.clone(), 2.0, std::nullopt};
  views[3] = {wall.clone(), wall.clone(), 3.0, std::nullopt};
  o.views = {0, 3};  // view 3 is segmented: it has its pair already
  o.training.push_back({wall.clone(), cv::Mat1b(wall.size(), uchar{0}), "object-01/view3/left"});
  o.training.push_back({wall.clone(), cv::Mat1b(wall.size(), uchar{0}), "object-01/view3/right"});
  EXPECT_EQ(al::add_oversized_negatives(o, views), 1);
  EXPECT_EQ(o.negative_views, std::vector<int>{1});
  ASSERT_EQ(o.training.size(), 6u);
  EXPECT_EQ(o.training[4].name, "object-01/view1-negatives/left");
  EXPECT_EQ(cv::countNonZero(o.training[4].mask == 0), 1600);
  EXPECT_EQ(cv::countNonZero(o.training[5].mask == 0), 1600);
  EXPECT_EQ(o.views, (std::vector<int>{0, 3})) << "the segmented views are unchanged";
}

}  // namespace
