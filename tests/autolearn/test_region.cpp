// Dense segmentation at a fixation (icv/autolearn/region.hpp, issue 20) on a random icv-sim scene:
// plain-coloured objects, which carry no stereo feature inside their outline, get a region that
// matches their exact mask; the table is recognised as such; the same input gives the same masks.
#include <gtest/gtest.h>

#include <fstream>
#include <icv/autolearn/region.hpp>
#include <icv/stereo/disparity.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autolearn_score.hpp"
#include "random_scene.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
using icv::autolearn::RegionCandidate;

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
Scene simulate(const TempDir& dir, int seed = 101) {
  const auto r = icv_test::simulate_random_scene(dir, seed, 1);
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

cv::Mat1b truth_of(const TempDir& dir, const std::string& name) {
  const cv::Mat truth =
      cv::imread((dir.path() / "sim/masks" / name / "left/00000000.png").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat1b mask;
  if (!truth.empty()) cv::compare(truth, 127, mask, cv::CMP_GT);
  return mask;
}

// Issue 20: a cylinder's lit lid is a region of its own colour. Joined with the region that meets it
// at its depth (the body below its front edge), the region is the whole cylinder; a ball that meets
// nothing at its depth stays as it is. Random scene 507: a white cylinder, a yellow ball.
TEST(RegionSegmentation, ALidIsJoinedWithItsBodyAndALoneBallStaysAsItIs) {
  TempDir dir;
  const Scene s = simulate(dir, 507);
  ASSERT_FALSE(s.left.empty());
  const cv::Mat1b cylinder = truth_of(dir, "white_cylinder"), ball = truth_of(dir, "yellow_ball");
  ASSERT_FALSE(cylinder.empty());
  ASSERT_FALSE(ball.empty());
  // The lid: the middle of the top tenth of the cylinder's rows.
  const cv::Rect box = cv::boundingRect(cylinder);
  const cv::Point lid(box.x + box.width / 2, box.y + box.height / 10);
  ASSERT_TRUE(cylinder(lid));
  const auto part = icv::autolearn::region_candidate(s.left, s.right, lid, "grabcut-disparity");
  const auto whole = icv::autolearn::region_candidate(s.left, s.right, lid, "grabcut-disparity+join");
  ASSERT_FALSE(part.method.empty());
  ASSERT_FALSE(whole.method.empty());
  EXPECT_LT(iou(part.left, cylinder), 0.6) << "the lid alone";
  EXPECT_GT(iou(whole.left, cylinder), 0.8) << "the lid and the body";
  EXPECT_GE(whole.eye_agreement, 0.6);
  // The right eye's region is joined too.
  EXPECT_GT(iou(icv::autolearn::shift_mask(whole.left, whole.shift), whole.right), 0.7);

  const cv::Rect ball_box = cv::boundingRect(ball);
  const cv::Point centre(ball_box.x + ball_box.width / 2, ball_box.y + ball_box.height / 2);
  const auto lone = icv::autolearn::region_candidate(s.left, s.right, centre, "colour-10");
  const auto lone_joined = icv::autolearn::region_candidate(s.left, s.right, centre, "colour-10+join");
  EXPECT_EQ(cv::countNonZero(lone.left != lone_joined.left), 0);
  EXPECT_GT(iou(lone_joined.left, ball), 0.5);
}

// Issue 20: a patch of table that passes the colour checks is still no object: it lies on the
// surface around it in depth, where an object stands nearer to the eyes than its surround.
TEST(RegionRelief, AnObjectStandsOffItsSurroundInDepthAPatchOfTableDoesNot) {
  TempDir dir;
  const Scene s = simulate(dir);
  ASSERT_FALSE(s.left.empty());
  cv::Mat1b objects(s.left.size(), uchar{0});
  int stood = 0;
  for (const auto& o : s.frame.at("objects")) {
    const std::string name = o.at("name");
    const cv::Mat truth =
        cv::imread((dir.path() / "sim/masks" / name / "left/00000000.png").string(), cv::IMREAD_GRAYSCALE);
    if (truth.empty()) continue;
    cv::Mat1b mask;
    cv::compare(truth, 127, mask, cv::CMP_GT);
    objects |= mask;
    const auto& l = o.at("left");
    if (l.at("visible_px").get<int>() < 1000 || l.at("truncated").get<bool>()) continue;
    const auto r = icv::autolearn::relief_of(s.left, s.right, mask);
    EXPECT_TRUE(r.decided) << name << ": known " << r.region_known << ", ring " << r.ring_known;
    EXPECT_GE(r.nearer, 0.7) << name << ": median " << r.median_off << " px off the plane around it";
    EXPECT_EQ(icv::autolearn::flat_of(s.left, s.right, mask), "") << name;
    ++stood;
  }
  EXPECT_GE(stood, 3) << "objects in view";
  // Disks of the table in the lower half, 30 px or more from every object. SGBM leaves much of the
  // image's sides without disparity (matches outside the other image) and mismatches some of the
  // wood's repeated grain: a patch may be not told, and a few may seem raised; most that are told
  // lie on the table.
  cv::Mat1b near;
  cv::dilate(objects, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {61, 61}));
  int patches = 0, told = 0, flat = 0;
  for (int y = 270; y < 460; y += 40) {
    for (int x = 40; x < 620; x += 40) {
      if (near(y, x)) continue;
      cv::Mat1b disk(s.left.size(), uchar{0});
      cv::circle(disk, {x, y}, 20, cv::Scalar(255), cv::FILLED);
      if (cv::countNonZero(disk & near) > 0) continue;
      ++patches;
      const auto r = icv::autolearn::relief_of(s.left, s.right, disk);
      if (!r.decided) continue;
      ++told;
      const std::string why = icv::autolearn::flat_of(s.left, s.right, disk);
      EXPECT_EQ(why.empty(), r.nearer >= icv::autolearn::RegionOptions{}.min_relief) << why;
      if (why.find("the table or the wall") != std::string::npos) ++flat;
    }
  }
  RecordProperty("patches", patches);
  RecordProperty("told", told);
  RecordProperty("flat", flat);
  EXPECT_GE(told, 8) << "of " << patches << " patches of table";
  EXPECT_GE(flat, told * 2 / 3) << "of " << told << " patches of table told";  // 12 of 15
}

// The scene's dominant surface in depth is the table: much of the table's lower half lies on it,
// little of the objects (their bases only). So too over the full width, whose sides would hold
// wrong matches but for the left-right check (without it, none of the table lay on the plane).
TEST(RegionRelief, TheDominantSurfaceIsTheTableNotTheObjects) {
  TempDir dir;
  const Scene s = simulate(dir);
  ASSERT_FALSE(s.left.empty());
  cv::Mat1b objects(s.left.size(), uchar{0});
  for (const auto& o : s.frame.at("objects")) {
    const cv::Mat truth = cv::imread(
        (dir.path() / "sim/masks" / o.at("name").get<std::string>() / "left/00000000.png").string(),
        cv::IMREAD_GRAYSCALE);
    if (!truth.empty()) objects.setTo(255, truth > 127);
  }
  cv::Mat1b near, table(s.left.size(), uchar{0});
  cv::dilate(objects, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {41, 41}));
  table(cv::Rect(160, 300, 320, 180)).setTo(255);  // the middle of the lower part, within SGBM's range
  table.setTo(0, near);
  for (bool full_width : {false, true}) {
    icv::autolearn::RegionOptions options;
    options.full_width_disparity = full_width;
    const cv::Mat1b surface = icv::autolearn::surface_pixels(s.left, s.right, options);
    ASSERT_EQ(surface.size(), s.left.size());
    const double on_table = static_cast<double>(cv::countNonZero(surface & table)) / cv::countNonZero(table);
    const double on_objects =
        static_cast<double>(cv::countNonZero(surface & objects)) / cv::countNonZero(objects);
    const std::string tag = full_width ? "_full_width" : "";
    RecordProperty("on_table" + tag, std::to_string(on_table));
    RecordProperty("on_objects" + tag, std::to_string(on_objects));
    EXPECT_GT(on_table, 0.4) << tag;
    EXPECT_LT(on_objects, 0.2) << tag;
    EXPECT_EQ(cv::countNonZero(surface != icv::autolearn::surface_pixels(s.left, s.right, options)), 0)
        << "deterministic" << tag;
  }
}

// The same on a disparity made up: a tilted plane (the table), a block raised 4 px on it (an
// object), SGBM-like noise of 0.3 px, a fifth of the pixels unknown.
TEST(RegionRelief, ARaisedBlockStandsOffAPatchOfThePlaneDoesNotAndTooLittleIsNotTold) {
  cv::Mat1f d(240, 320);
  cv::RNG rng(5);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      d(y, x) = static_cast<float>(0.05 * y - 0.01 * x + 3.0 + rng.gaussian(0.3));
  const cv::Rect block(150, 100, 40, 50);
  d(block) += 4.0f;
  for (int i = 0; i < d.rows * d.cols / 5; ++i)
    d(rng.uniform(0, d.rows), rng.uniform(0, d.cols)) = icv::stereo::kUnknown;
  cv::Mat1b object(d.size(), uchar{0}), patch(d.size(), uchar{0});
  object(block).setTo(255);
  cv::circle(patch, {60, 180}, 20, cv::Scalar(255), cv::FILLED);
  const auto a = icv::autolearn::region_relief(d, object);
  EXPECT_TRUE(a.decided);
  EXPECT_GT(a.nearer, 0.95);
  EXPECT_NEAR(a.median_off, 4.0, 0.3);
  EXPECT_GT(a.ring_inliers, 0.9);
  const auto b = icv::autolearn::region_relief(d, patch);
  EXPECT_TRUE(b.decided);
  EXPECT_LT(b.nearer, 0.02);
  EXPECT_NEAR(b.median_off, 0.0, 0.2);
  // The same patch half raised: half of it stands off.
  d(cv::Rect(40, 160, 40, 20)) += 4.0f;
  EXPECT_NEAR(icv::autolearn::region_relief(d, patch).nearer, 0.5, 0.1);
  // A region without known disparities (a plain surface SGBM cannot match) is not told.
  d(cv::Rect(250, 20, 40, 40)).setTo(icv::stereo::kUnknown);
  cv::Mat1b blank(d.size(), uchar{0});
  blank(cv::Rect(255, 25, 30, 30)).setTo(255);
  EXPECT_FALSE(icv::autolearn::region_relief(d, blank).decided);
  EXPECT_THROW(icv::autolearn::region_relief(d, cv::Mat1b(10, 10, uchar{255})), cgpip::InputError);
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
