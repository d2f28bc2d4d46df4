// find_again (icv/autolearn/region.hpp): an object of one view found in another where the head has
// moved, without a pose. On random icv-sim scenes the head moves far between frames 0 and 10
// (scene 1100: a ball from x 316 to 0, a cylinder from 511 to 154), so autolearn searches the whole
// image; a window of a quarter of the width around the object finds fewer of them (scenes 1100-1105:
// 11 objects in view in both frames, 11 found over the whole image, 9 within a quarter).
#include <gtest/gtest.h>

#include <fstream>
#include <icv/autolearn/region.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autolearn_score.hpp"
#include "random_scene.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::TempDir;

struct Found {
  int objects = 0, whole_image = 0, quarter = 0;
};

cv::Mat1b mask_of(const TempDir& dir, const std::string& name, int frame) {
  const cv::Mat m = cv::imread(
      (dir.path() / "sim/masks" / name / "left" / icv_autolearn_score::frame_name(frame, "png")).string(),
      cv::IMREAD_GRAYSCALE);
  cv::Mat1b out;
  if (!m.empty()) cv::compare(m, 127, out, cv::CMP_GT);
  return out;
}

// Of the objects wholly in view in frames 0 and 10 of scene `seed`, how many find_again places inside
// the object's frame-10 mask, from its frame-0 mask and centroid, over the whole image and within a
// quarter of the width.
Found find_in(int seed) {
  TempDir dir;
  const auto r = icv_test::simulate_random_scene(dir, seed, 11);
  EXPECT_EQ(r.status, 0) << r.err;
  std::ifstream truth(dir.path() / "sim/truth.jsonl");
  std::vector<nlohmann::json> frames;
  for (std::string line; std::getline(truth, line);) frames.push_back(nlohmann::json::parse(line));
  const auto image = [&](int k) {
    return cv::imread((dir.path() / "sim/left" / icv_autolearn_score::frame_name(k, "ppm")).string(),
                      cv::IMREAD_COLOR);
  };
  const cv::Mat first = image(0), other = image(10);
  Found f;
  for (std::size_t i = 0; i < frames.at(0).at("objects").size(); ++i) {
    const auto& a = frames.at(0).at("objects").at(i).at("left");
    const auto& b = frames.at(10).at("objects").at(i).at("left");
    const auto in_view = [](const nlohmann::json& e) {
      return e.at("visible_px").get<int>() >= 1500 && !e.at("truncated").get<bool>();
    };
    if (!in_view(a) || !in_view(b)) continue;
    const std::string name = frames.at(0).at("objects").at(i).at("name");
    const cv::Mat1b m0 = mask_of(dir, name, 0), m10 = mask_of(dir, name, 10);
    if (m0.empty() || m10.empty()) continue;
    ++f.objects;
    const cv::Moments mo = cv::moments(m0, true);
    const cv::Point at(static_cast<int>(mo.m10 / mo.m00), static_cast<int>(mo.m01 / mo.m00));
    const auto inside = [&](const std::optional<cv::Point>& p) { return p && m10(*p) > 0; };
    f.whole_image += inside(icv::autolearn::find_again(first, m0, at, other, first.cols, 0.5));
    f.quarter += inside(icv::autolearn::find_again(first, m0, at, other, first.cols / 4, 0.5));
  }
  return f;
}

TEST(FindAgain, AnObjectIsFoundAgainWhereverTheHeadMoved) {
  Found all;
  for (int seed : {1100, 1101, 1102, 1103, 1104, 1105}) {
    const Found f = find_in(seed);
    all.objects += f.objects;
    all.whole_image += f.whole_image;
    all.quarter += f.quarter;
  }
  RecordProperty("objects", all.objects);
  RecordProperty("whole_image", all.whole_image);
  RecordProperty("quarter", all.quarter);
  std::cout << all.objects << " objects in view in both frames: found over the whole image "
            << all.whole_image << ", within a quarter of the width " << all.quarter << "\n";
  ASSERT_GE(all.objects, 8);
  EXPECT_GE(all.whole_image, all.objects * 3 / 4);
  EXPECT_GT(all.whole_image, all.quarter);
}

}  // namespace
