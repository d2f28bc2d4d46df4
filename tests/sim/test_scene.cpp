// Scenes: the JSON round trip, the random scene (distinct names and colours, objects apart on the
// table), motion within the joint limits, scripted interpolation, reported encoders, light keys,
// and every kind of bad scene as a icv::InputError naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "icv/base/error.hpp"
#include "icv/sim/motion.hpp"
#include "icv/sim/raycast.hpp"
#include "sim_test_util.hpp"
#include "test_support.hpp"

namespace {

using namespace sim_test;
using nlohmann::json;

const char* kScene = R"({
  "format": "icv-sim scene", "version": 1, "head_version": 2,
  "cameras": {"left": {"w": 320, "h": 240, "fx": 230, "fy": 231, "cx": 161, "cy": 119, "k1": -0.3},
              "right": {"w": 320, "h": 240, "fx": 228, "fy": 229, "cx": 158, "cy": 122}},
  "fps": 15, "start_time": 1000, "antialias": 2,
  "table": {"height": -0.08, "colour": "#a08060", "texture": "checker"},
  "light": {"keys": [{"t": 0, "intensity": 1, "kelvin": 6500}, {"t": 2, "intensity": 0.5, "kelvin": 3000}]},
  "objects": [
    {"name": "ball", "kind": "ball", "radius": 0.03, "position": [-0.4, 0.05], "colour": [200, 20, 20]},
    {"name": "can", "kind": "cylinder", "radius": 0.03, "height": 0.1, "position": [-0.45, -0.1],
     "texture": "stripes", "accent": [255, 255, 255], "path": [{"frame": 0, "position": [-0.45, -0.1]},
                                                              {"frame": 10, "position": [-0.35, -0.1, 0.2]}]},
    {"name": "box", "kind": "box", "size": [0.05, 0.06, 0.07], "position": [-0.5, 0.1, 0.2], "yaw_deg": 30}
  ],
  "motion": {"mode": "scripted", "keys": [{"frame": 0, "head": [-20, 0, 0, -10, 0, 10], "torso": [0, 0, 5]},
                                          {"frame": 4, "head": [-30, 0, 10, -10, 4, 6]}]},
  "noise": {"pixel_sigma": 1.5, "head_offset_deg": [0, 0, 0, 0, 0, 1.5]}
})";

sim::Scene parse(const std::string& text) { return sim::scene_from_json(json::parse(text), "scene.json"); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(SimScene, ReadsEveryFieldAndRoundTrips) {
  const sim::Scene s = parse(kScene);
  EXPECT_EQ(s.head_version, geo::HeadVersion::v2);
  EXPECT_EQ(s.width(), 320);
  EXPECT_DOUBLE_EQ(s.cameras.left.distortion().k1, -0.3);
  EXPECT_DOUBLE_EQ(s.fps, 15);
  EXPECT_EQ(s.antialias, 2);
  EXPECT_EQ(s.table.texture, sim::Texture::checker);
  EXPECT_DOUBLE_EQ(s.table.colour.r, 160);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_DOUBLE_EQ(s.objects[0].centre.z(), -0.08 + 0.03) << "[x, y] stands on the table";
  EXPECT_DOUBLE_EQ(s.objects[1].centre.z(), -0.08 + 0.05);
  EXPECT_DOUBLE_EQ(s.objects[2].centre.z(), 0.2) << "[x, y, z] is the centre";
  EXPECT_TRUE(s.objects[1].centre_at(5).isApprox(sim::Vec3(-0.40, -0.1, (-0.03 + 0.2) / 2)));
  EXPECT_TRUE(s.objects[1].centre_at(50).isApprox(sim::Vec3(-0.35, -0.1, 0.2)));
  EXPECT_DOUBLE_EQ(s.noise.head_offset_deg[5], 1.5);
  const json once = sim::scene_to_json(s);
  const json twice = sim::scene_to_json(sim::scene_from_json(once, "again"));
  EXPECT_EQ(once, twice);
}

TEST(SimScene, ScriptedMotionInterpolatesAndHolds) {
  const sim::Scene s = parse(kScene);
  const auto j = sim::plan_motion(s.motion, s.head_version, 8, 1);
  ASSERT_EQ(j.size(), 8u);
  EXPECT_DOUBLE_EQ(j[0].head[0], -20);
  EXPECT_DOUBLE_EQ(j[2].head[0], -25);
  EXPECT_DOUBLE_EQ(j[2].head[2], 5);
  EXPECT_DOUBLE_EQ(j[2].torso[2], 2.5) << "a key without torso has the torso at 0";
  EXPECT_DOUBLE_EQ(j[7].head[0], -30);
}

TEST(SimScene, RandomMotionStaysWithinTheRangesAndTheJointLimits) {
  for (const auto version : {geo::HeadVersion::v1, geo::HeadVersion::v2}) {
    sim::Motion m;
    m.head = {{{-40, 30}, {-20, 20}, {-55, 55}, {-35, 15}, {-50, 50}, {0, 50}}};  // the whole range
    m.keyframe_every = 3;
    const auto poses = sim::plan_motion(m, version, 600, 7);
    double max_pan = 0;
    for (const auto& p : poses) {
      EXPECT_NO_THROW(sim::check_joints(p, version, "pose"));
      max_pan = std::max(max_pan, std::abs(p.head[4]) + p.head[5] / 2);
    }
    EXPECT_GT(max_pan, 40.0) << "the ranges are used";
    // Keyframes every third frame: frame 1 lies between frames 0 and 3.
    EXPECT_NEAR(poses[1].head[0], poses[0].head[0] + (poses[3].head[0] - poses[0].head[0]) / 3, 1e-12);
  }
  EXPECT_EQ(sim::plan_motion(sim::Motion{}, geo::HeadVersion::v1, 5, 3)[4].head,
            sim::plan_motion(sim::Motion{}, geo::HeadVersion::v1, 5, 3)[4].head);
}

TEST(SimScene, ReportedJointsCarryTheOffsetsAndTheNoise) {
  sim::Joints truth = joints({-20, 1, 2, -10, 3, 10}, {4, 5, 6});
  sim::Noise noise;
  noise.head_offset_deg[5] = 1.5;
  noise.torso_offset_deg[0] = -2;
  const sim::Joints r = sim::reported_joints(truth, noise, 1, 0);
  EXPECT_DOUBLE_EQ(r.head[5], 11.5);
  EXPECT_DOUBLE_EQ(r.torso[0], 2);
  EXPECT_DOUBLE_EQ(r.head[0], -20);
  noise.encoder_sigma_deg = 0.5;
  double sum = 0, sum2 = 0;
  const int n = 2000;
  for (int f = 0; f < n; ++f) {
    const double d = sim::reported_joints(truth, noise, 1, f).head[0] + 20;
    sum += d, sum2 += d * d;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.5, 0.03);
}

TEST(SimScene, TheLightChangesBetweenItsKeys) {
  const sim::Scene s = parse(kScene);
  EXPECT_DOUBLE_EQ(s.light.at(1.0).intensity, 0.75);
  EXPECT_DOUBLE_EQ(s.light.at(1.0).kelvin, 4750);
  EXPECT_DOUBLE_EQ(s.light.at(9.0).intensity, 0.5);
  EXPECT_TRUE(sim::light_colour(6500).isApprox(sim::Vec3(1, 1, 1)));
  const sim::Vec3 warm = sim::light_colour(3000), cold = sim::light_colour(9000);
  EXPECT_GT(warm.x(), warm.z());
  EXPECT_LT(cold.x(), cold.z());
}

TEST(SimScene, RandomScenesHaveDistinctNamesAndColoursApartOnTheTable) {
  for (int n : {1, 4, 12}) {
    const sim::Scene s = sim::random_scene(n, 5);
    ASSERT_EQ(static_cast<int>(s.objects.size()), n);
    EXPECT_NO_THROW(sim::validate(s, "random"));
    std::set<std::string> names;
    std::set<std::array<double, 3>> colours;
    for (std::size_t a = 0; a < s.objects.size(); ++a) {
      const sim::Object& o = s.objects[a];
      names.insert(o.name);
      colours.insert({o.colour.r, o.colour.g, o.colour.b});
      EXPECT_NEAR(o.centre.z() - o.half_height(), s.table.height, 1e-12) << o.name << " stands on the table";
      for (std::size_t b = 0; b < a; ++b) {
        const sim::Object& p = s.objects[b];
        EXPECT_GT(std::hypot(o.centre.x() - p.centre.x(), o.centre.y() - p.centre.y()),
                  o.footprint_radius() + p.footprint_radius())
            << o.name << " and " << p.name << " overlap";
      }
    }
    EXPECT_EQ(static_cast<int>(names.size()), n);
    EXPECT_EQ(static_cast<int>(colours.size()), n);
    EXPECT_GT(s.light.keys.size(), 1u) << "the light changes";
  }
  EXPECT_EQ(sim::scene_to_json(sim::random_scene(6, 9)), sim::scene_to_json(sim::random_scene(6, 9)));
  EXPECT_NE(sim::scene_to_json(sim::random_scene(6, 9)), sim::scene_to_json(sim::random_scene(6, 10)));
  EXPECT_THROW(sim::random_scene(0, 1), icv::InputError);
  EXPECT_THROW(sim::random_scene(13, 1), icv::InputError);
}

TEST(SimScene, BadScenesAreInputErrorsNamingTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with(kScene, R"("kind": "box")", R"("kind": "pyramid")"), "objects[2] (box): unknown kind 'pyramid'"},
      {with(kScene, R"("name": "can")", R"("name": "ball")"), "the name 'ball' is used twice"},
      {with(kScene, R"("antialias": 2)", R"("antialias": 2, "objcts": [])"), "unknown field 'objcts'"},
      {with(kScene, R"("radius": 0.03, "position": [-0.4, 0.05])",
            R"("radius": -1, "position": [-0.4, 0.05])"),
       "objects[0] (ball): its size must be positive"},
      {with(kScene, R"("radius": 0.03, "position": [-0.4, 0.05])", R"("radius": 0.03)"),
       "objects[0] (ball): no 'position'"},
      {with(kScene, R"("size": [0.05, 0.06, 0.07])", R"("size": [0.05, 0.06])"),
       "objects[2] (box).size: expected an array of 3 elements, got 2"},
      {with(kScene, R"("colour": [200, 20, 20])", R"("colour": [300, 20, 20])"),
       "colour values must be in 0..255"},
      {with(kScene, R"("colour": "#a08060")", R"("colour": "#a0806")"), "is not #rrggbb"},
      {with(kScene, R"("texture": "checker")", R"("texture": "tartan")"), "unknown texture 'tartan'"},
      {with(kScene, R"("head": [-20, 0, 0, -10, 0, 10])", R"("head": [-45, 0, 0, -10, 0, 10])"),
       "motion.keys[0]: neck pitch -45 deg outside [-40, 30]"},
      {with(kScene, R"("head": [-20, 0, 0, -10, 0, 10])", R"("head": [-20, 0, 0, -10, 45, 20])"),
       "eye pan of the left eye"},
      {with(kScene, R"("frame": 4,)", R"("frame": 0,)"), "frames must increase"},
      {with(kScene, R"("mode": "scripted")", R"("mode": "wander")"), "unknown mode 'wander'"},
      {with(kScene, R"("head_version": 2)", R"("head_version": 3)"), "head_version: must be 1 or 2"},
      {with(kScene, R"("fps": 15)", R"("fps": "fast")"), "fps: expected a number"},
      {with(kScene, R"("fx": 230)", R"("fx": -230)"), "cameras.left"},
      {with(kScene, R"("cy": 119, "k1": -0.3)", R"("cy": 119, "k1": -0.3, "k9": 1)"),
       "cameras.left: unknown field 'k9'"},
      {with(kScene, R"("w": 320, "h": 240, "fx": 228)", R"("w": 640, "h": 480, "fx": 228)"),
       "different image sizes"},
      {with(kScene, R"("kelvin": 3000)", R"("kelvin": 300)"), "light.keys[1]: kelvin must be in"},
      {with(kScene, R"({"t": 2,)", R"({"t": 0,)"), "light.keys[1]: times must increase"},
      {with(kScene, R"("pixel_sigma": 1.5)", R"("pixel_sigma": -1)"), "noise.pixel_sigma"},
      {with(kScene, R"("head_offset_deg": [0, 0, 0, 0, 0, 1.5])", R"("head_offset_deg": [0, 1.5])"),
       "noise.head_offset_deg: expected an array of 6 elements, got 2"},
      {with(kScene, R"({"name": "box",)", R"({"name": "a/b",)"), "must not contain spaces or slashes"},
      {R"({"objects": []})", "the scene has no objects"},
      {R"({"objects": [{"name": "b", "kind": "ball", "radius": 0.1, "position": [0, 0]}],
          "motion": {"head": [[-60, 0], [0, 0], [0, 0], [0, 0], [0, 0], [0, 0]]}})",
       "motion: the range of neck pitch must lie within its limits"},
      {R"({"objects": {}})", "objects: expected a list"},
      {R"([1, 2])", "expected an object"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(expected), std::string::npos) << "expected '" << expected << "', got '" << e << "'";
    EXPECT_EQ(e.rfind("scene.json: ", 0), 0u) << e;
  }
}

TEST(SimScene, ACalibrationFileIsReadRelativeToTheScene) {
  const std::string text = R"({"cameras": {"calibration": "nosuch.ini"},
    "objects": [{"name": "b", "kind": "ball", "radius": 0.1, "position": [0, 0]}]})";
  try {
    sim::scene_from_json(json::parse(text), "scene.json", "/tmp/icv-sim-nowhere");
    FAIL() << "no error";
  } catch (const icv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp/icv-sim-nowhere/nosuch.ini"), std::string::npos) << e.what();
  }
}

TEST(SimScene, TheProjectsScenesAreValid) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(icv_test::source_dir() / "datasets/sim/scenes")) {
    if (e.path().extension() != ".json") continue;
    const sim::Scene s = sim::read_scene(e.path());
    EXPECT_GE(s.objects.size(), 3u) << e.path();
    ++scenes;
  }
  EXPECT_GE(scenes, 2);
}

TEST(SimRaycast, PrimitivesAreHitWhereTheyAre) {
  const sim::Vec3 o(0, 0, -1), d(0, 0, 1);
  const auto s = sim::intersect_sphere(o, d, 0.5, 1e-9, 100);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->t, 0.5);
  EXPECT_TRUE(s->normal.isApprox(sim::Vec3(0, 0, -1)));
  const auto b =
      sim::intersect_box(sim::Vec3(-2, 0.1, 0.2), sim::Vec3(1, 0, 0), sim::Vec3(0.5, 0.3, 0.4), 1e-9, 100);
  ASSERT_TRUE(b);
  EXPECT_DOUBLE_EQ(b->t, 1.5);
  EXPECT_TRUE(b->normal.isApprox(sim::Vec3(-1, 0, 0)));
  EXPECT_FALSE(
      sim::intersect_box(sim::Vec3(-2, 0.4, 0), sim::Vec3(1, 0, 0), sim::Vec3(0.5, 0.3, 0.4), 1e-9, 100));
  // A cylinder from the side, and from above through its cap.
  const auto side = sim::intersect_cylinder(sim::Vec3(-1, 0, 0), sim::Vec3(1, 0, 0), 0.2, 0.5, 1e-9, 100);
  ASSERT_TRUE(side);
  EXPECT_DOUBLE_EQ(side->t, 0.8);
  const auto cap = sim::intersect_cylinder(sim::Vec3(0.1, 0, 2), sim::Vec3(0, 0, -1), 0.2, 0.5, 1e-9, 100);
  ASSERT_TRUE(cap);
  EXPECT_DOUBLE_EQ(cap->t, 1.5);
  EXPECT_TRUE(cap->normal.isApprox(sim::Vec3(0, 0, 1)));
  EXPECT_FALSE(sim::intersect_cylinder(sim::Vec3(0.3, 0, 2), sim::Vec3(0, 0, -1), 0.2, 0.5, 1e-9, 100));
  EXPECT_FALSE(sim::intersect_sphere(o, d, 0.5, 1e-9, 0.4)) << "beyond t_max";
  // A yawed box: 45 degrees turns its 1 m side's corner towards the ray.
  sim::Object cube = box("cube", sim::Vec3(0, 0, 0), sim::Vec3(1, 1, 1));
  cube.yaw_deg = 45;
  const auto corner =
      sim::Solid(cube, cube.centre).intersect(sim::Vec3(-2, 0, 0), sim::Vec3(1, 0, 0), 1e-9, 100);
  ASSERT_TRUE(corner);
  EXPECT_NEAR(corner->t, 2 - std::sqrt(0.5), 1e-12);
}

}  // namespace
