// Dense segmentation at a fixation (icv/autolearn/region.hpp, issue 20) on a random icv-sim scene:
// plain-coloured objects, which carry no stereo feature inside their outline, get a region that
// matches their exact mask; the table is recognised as such; the same input gives the same masks.
#include <gtest/gtest.h>

#include <fstream>
#include <icv/autolearn/region.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autolearn_score.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
namespace fs = std::filesystem;
using icv::autolearn::RegionCandidate;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

// The usable candidate whose eyes agree best (what autolearn chooses from), or nullptr.
const RegionCandidate* best(const std::vector<RegionCandidate>& cs) {
  const RegionCandidate* b = nullptr;
  for (const auto& c : cs)
    if (c.usable() && (!b || c.eye_agreement > b->eye_agreement)) b = &c;
  return b;
}

struct Scene {
  cv::Mat left, right;
  nlohmann::json frame;  // truth.jsonl's first line
  nlohmann::json scene;  // scene.json
};

// Seed 101: three plain balls, a striped ball and a noise-textured cylinder on the wooden table.
Scene simulate(const TempDir& dir) {
  const auto r = run_tool(
      "icv-sim",
      "--objects 5 --frames 1 --seed 101 --image-size 640x480 --out " + q(dir / "sim") + " --quiet", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  Scene s;
  s.left = cv::imread((dir.path() / "sim/left/00000000.ppm").string(), cv::IMREAD_COLOR);
  s.right = cv::imread((dir.path() / "sim/right/00000000.ppm").string(), cv::IMREAD_COLOR);
  std::ifstream truth(dir.path() / "sim/truth.jsonl");
  std::string line;
  std::getline(truth, line);
  s.frame = nlohmann::json::parse(line);
  s.scene = cgpip::read_json_file(dir.path() / "sim/scene.json", "scene");
  return s;
}

std::string texture_of(const Scene& s, const std::string& name) {
  for (const auto& o : s.scene.at("objects"))
    if (o.at("name") == name) return o.value("texture", "");
  return "";
}

TEST(RegionSegmentation, PlainObjectsOfARandomSceneGetTheirExactMaskAtTheirCentre) {
  TempDir dir;
  const Scene s = simulate(dir);
  ASSERT_FALSE(s.left.empty());
  int plain = 0;
  for (const auto& o : s.frame.at("objects")) {
    const std::string name = o.at("name");
    const auto& l = o.at("left");
    if (texture_of(s, name) != "plain" || l.at("visible_px").get<int>() < 1000 ||
        l.at("truncated").get<bool>() || o.at("right").at("visible_px").get<int>() < 1000 ||
        o.at("right").at("truncated").get<bool>())
      continue;
    ++plain;
    const auto centroid = l.at("centroid");
    const cv::Point at(static_cast<int>(centroid[0].get<double>()),
                       static_cast<int>(centroid[1].get<double>()));
    const auto candidates = icv::autolearn::region_candidates(s.left, s.right, at);
    const RegionCandidate* b = best(candidates);
    ASSERT_NE(b, nullptr) << name;
    const cv::Mat truth =
        cv::imread((dir.path() / "sim/masks" / name / "left/00000000.png").string(), cv::IMREAD_GRAYSCALE);
    EXPECT_GT(iou(b->left, truth > 127), 0.75) << name << " by " << b->method;
    EXPECT_GE(b->eye_agreement, 0.6) << name;
    // The right eye's region is the object there too, where the left one moved by the match lies.
    const cv::Mat right_truth =
        cv::imread((dir.path() / "sim/masks" / name / "right/00000000.png").string(), cv::IMREAD_GRAYSCALE);
    EXPECT_GT(iou(b->right, right_truth > 127), 0.7) << name;
    EXPECT_GT(iou(icv::autolearn::shift_mask(b->left, b->shift), right_truth > 127), 0.6) << name;
  }
  EXPECT_GE(plain, 2) << "the scene has plain objects in view";
}

TEST(RegionSegmentation, TheTableAndTheWallAreRecognisedNotSegmented) {
  TempDir dir;
  const Scene s = simulate(dir);
  ASSERT_FALSE(s.left.empty());
  // The wall at the top middle and the table in the top-left region, away from every object.
  for (const cv::Point at : {cv::Point(320, 20), cv::Point(60, 150)}) {
    const auto candidates = icv::autolearn::region_candidates(s.left, s.right, at);
    for (const auto& c : candidates) {
      EXPECT_FALSE(c.usable() && c.eye_agreement >= 0.6 && c.area > 0.02)
          << c.method << " at (" << at.x << ", " << at.y << ") covers " << c.area << " of the image";
    }
    int named = 0;
    for (const auto& c : candidates) named += c.background.empty() ? 0 : 1;
    EXPECT_GE(named, 1) << "a reason is given at (" << at.x << ", " << at.y << ")";
  }
}

TEST(RegionSegmentation, TheSameInputGivesTheSameMasks) {
  TempDir dir;
  const Scene s = simulate(dir);
  ASSERT_FALSE(s.left.empty());
  const cv::Point at(424, 304);  // the yellow ball
  const auto a = icv::autolearn::region_candidates(s.left, s.right, at);
  const auto b = icv::autolearn::region_candidates(s.left, s.right, at);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].method, b[i].method);
    EXPECT_EQ(cv::countNonZero(a[i].left != b[i].left), 0) << a[i].method;
    EXPECT_EQ(a[i].eye_agreement, b[i].eye_agreement) << a[i].method;
  }
}

TEST(RegionSegmentation, TheTrainingMaskKeepsADontCareBorder) {
  cv::Mat1b object(100, 100, uchar{0});
  cv::circle(object, {50, 50}, 20, cv::Scalar(255), cv::FILLED);
  const cv::Mat1b m = icv::autolearn::region_training_mask(object, 6);
  EXPECT_EQ(m(50, 50), 255);
  EXPECT_EQ(m(50, 70), 128);  // the outline itself is not trusted
  EXPECT_EQ(m(50, 74), 128);
  EXPECT_EQ(m(50, 80), 0);
  EXPECT_EQ(m(5, 5), 0);
  EXPECT_EQ(cv::countNonZero((m == 255) & (object == 0)), 0) << "object only inside the region";
}

TEST(RegionSegmentation, BadInputThrows) {
  const cv::Mat a(60, 80, CV_8UC3, cv::Scalar(1, 2, 3)), b(60, 81, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(icv::autolearn::region_candidates(a, b, {10, 10}), cgpip::InputError);
  EXPECT_THROW(icv::autolearn::region_candidates(a, a, {90, 10}), cgpip::InputError);
  EXPECT_THROW(icv::autolearn::region_candidates(cv::Mat(), a, {1, 1}), cgpip::InputError);
}

}  // namespace
