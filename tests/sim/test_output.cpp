// The written recording: the same seed gives the same bytes on 1 and 2 threads; the folders read
// back through icv_hardware (open_source("datadumper:..."), EncoderLog) with the right frames,
// stamps and values; truth.jsonl, the masks, icubEyes.ini and scene.json agree with the simulator;
// teacher rows triangulate to their targets; a non-empty --out is refused with nothing written.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <fstream>
#include <icv/hw/encoders.hpp>
#include <icv/hw/source.hpp>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "icv/base/error.hpp"
#include "icv/geometry/calibration.hpp"
#include "icv/sim/output.hpp"
#include "sim_test_util.hpp"
#include "tool_runner.hpp"

namespace {

using namespace sim_test;
namespace fs = std::filesystem;
using icv_test::TempDir;
using nlohmann::json;

// Every file under `dir` (relative path -> bytes).
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = icv_test::slurp(e.path());
  }
  return out;
}

sim::Scene test_scene() {
  sim::Scene s = sim::random_scene(3, 4);
  s.noise.pixel_sigma = 2.0;
  s.noise.encoder_sigma_deg = 0.1;
  s.noise.head_offset_deg[5] = 1.0;
  return s;
}

fs::path write(const TempDir& dir, const std::string& name, std::uint64_t seed, int threads, int frames = 6) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const sim::Simulator s(test_scene(), frames, seed);
  sim::OutputOptions o;
  o.out = dir / name;
  sim::write_output(s, o);
  return o.out;
}

std::vector<json> truth_lines(const fs::path& dir) {
  std::vector<json> lines;
  std::ifstream in(dir / "truth.jsonl");
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

TEST(SimOutput, TheSameSeedGivesTheSameBytesOnAnyNumberOfThreads) {
  TempDir dir;
  const auto one = files_of(write(dir, "one", 5, 1));
  const auto two = files_of(write(dir, "two", 5, 2));
  const auto again = files_of(write(dir, "again", 5, 2));
  EXPECT_GT(one.size(), 6u * 2 + 6u * 6);  // frames, masks, logs, truth
  EXPECT_TRUE(one == two) << "1 thread vs 2";
  EXPECT_TRUE(two == again);
  const auto other = files_of(write(dir, "other", 6, 2));
  EXPECT_NE(one.at("left/00000000.ppm"), other.at("left/00000000.ppm"));
}

// --encoder-rate: readings on their own clock, with the joints of their instant (the motion is
// linear between frames): at 60 Hz and 30 frames/s, reading k lies at frame (k + 0.5) / 2.
TEST(SimOutput, EncoderReadingsBetweenFramesCarryTheJointsOfTheirInstant) {
  TempDir dir;
  sim::Scene scene = sim::random_scene(2, 4);  // no encoder noise or offsets
  const sim::Simulator s(scene, 6, 3);
  const auto stream = s.encoder_stream(60.0);
  ASSERT_EQ(stream.size(), 12u) << "0.2 s at 60 Hz, the first half a period after frame 0";
  EXPECT_NEAR(stream[0].stamp - s.stamp(0), 1.0 / 120, 1e-6);
  for (std::size_t k = 0; k < 10; ++k) {  // those before the last frame
    const double at = (static_cast<double>(k) + 0.5) / 2;
    const int frame = static_cast<int>(at);
    const double w = at - frame;
    const auto a = s.render(frame, false).truth.joints, b = s.render(frame + 1, false).truth.joints;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(stream[k].reported.head[j], a.head[j] + (b.head[j] - a.head[j]) * w, 2e-6)
          << "reading " << k << ", head joint " << j;
    }
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(stream[k].reported.torso[j], a.torso[j] + (b.torso[j] - a.torso[j]) * w, 2e-6);
  }
  sim::OutputOptions o;
  o.out = dir / "rec";
  o.encoder_rate_hz = 60.0;
  sim::write_output(s, o);
  const auto head = icv::hw::EncoderLog::read(o.out / "head");
  EXPECT_EQ(head.size(), 12u);
  EXPECT_EQ(icv::hw::EncoderLog::read(o.out / "torso").size(), 12u);
  EXPECT_EQ(truth_lines(o.out).size(), 6u);
  const sim::Simulator teacher(scene, 6, 3, sim::TeacherOptions{});
  EXPECT_THROW(teacher.encoder_stream(60.0), icv::InputError);
}

TEST(SimOutput, TheRecordingReadsBackThroughTheHardwareLayer) {
  TempDir dir;
  const int frames = 7;
  const fs::path out = write(dir, "rec", 3, 2, frames);
  const sim::Simulator s(test_scene(), frames, 3);
  const auto truth = truth_lines(out);
  ASSERT_EQ(static_cast<int>(truth.size()), frames);
  for (const char* eye : {"left", "right"}) {
    auto source = icv::hw::open_source(std::string("datadumper:") + (out / eye).string());
    EXPECT_EQ(source->info().frame_count, frames);
    for (int f = 0; f < frames; ++f) {
      const auto r = source->next();
      ASSERT_EQ(r.kind, icv::hw::ReadResult::Kind::Frame) << r.reason;
      EXPECT_EQ(r.frame.sequence, f);
      EXPECT_DOUBLE_EQ(r.frame.timestamp, truth[static_cast<std::size_t>(f)]["stamp"].get<double>());
      EXPECT_NEAR(r.frame.timestamp, 1700000000.0 + f / 30.0, 1e-6);
      const sim::SimFrame again = s.render(f);
      const cv::Mat expected = again.eyes[std::string(eye) == "left" ? 0 : 1].image;
      EXPECT_EQ(cv::norm(r.frame.image, expected, cv::NORM_INF), 0.0) << eye << " frame " << f;
    }
    EXPECT_EQ(source->next().kind, icv::hw::ReadResult::Kind::End);
  }
  const auto head = icv::hw::EncoderLog::read(out / "head");
  const auto torso = icv::hw::EncoderLog::read(out / "torso");
  EXPECT_EQ(head.size(), static_cast<std::size_t>(frames));
  EXPECT_EQ(head.width(), 6u);
  EXPECT_EQ(torso.width(), 3u);
  for (int f = 0; f < frames; ++f) {
    const json& t = truth[static_cast<std::size_t>(f)];
    const auto* h = head.nearest(t["stamp"].get<double>(), 1e-6);
    const auto* q = torso.nearest(t["stamp"].get<double>(), 1e-6);
    ASSERT_TRUE(h && q);
    for (int k = 0; k < 6; ++k)
      EXPECT_DOUBLE_EQ(h->values[static_cast<std::size_t>(k)], t["reported"]["head"][k].get<double>());
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(q->values[static_cast<std::size_t>(k)], t["reported"]["torso"][k].get<double>());
    // The vergence offset: reported = true + 1 deg (+ 0.1 deg noise).
    EXPECT_NEAR(h->values[5] - t["joints"]["head"][5].get<double>(), 1.0, 0.5);
  }
}

TEST(SimOutput, TruthMasksCalibrationAndSceneAgreeWithTheSimulator) {
  TempDir dir;
  const fs::path out = write(dir, "rec", 8, 2, 4);
  const auto truth = truth_lines(out);
  const sim::Scene scene = test_scene();
  int seen = 0;
  for (const json& t : truth) {
    ASSERT_EQ(t["objects"].size(), scene.objects.size());
    for (const json& o : t["objects"]) {
      for (const char* eye : {"left", "right"}) {
        char name[32];
        std::snprintf(name, sizeof name, "%08d.png", t["frame"].get<int>());
        const cv::Mat mask = cv::imread((out / "masks" / o["name"].get<std::string>() / eye / name).string(),
                                        cv::IMREAD_UNCHANGED);
        ASSERT_EQ(mask.type(), CV_8UC1);
        ASSERT_EQ(mask.size(), cv::Size(320, 240));
        EXPECT_EQ(cv::countNonZero(mask), o[eye]["visible_px"].get<int>());
        if (o[eye]["visible_px"].get<int>() == 0) {
          EXPECT_TRUE(o[eye]["centroid"].is_null());
          continue;
        }
        ++seen;
        const cv::Rect box = cv::boundingRect(mask);
        EXPECT_EQ(json({box.x, box.y, box.width, box.height}), o[eye]["bbox"]);
        const cv::Moments m = cv::moments(mask, true);
        EXPECT_NEAR(m.m10 / m.m00, o[eye]["centroid"][0].get<double>(), 1e-6);
        EXPECT_NEAR(m.m01 / m.m00, o[eye]["centroid"][1].get<double>(), 1e-6);
      }
    }
  }
  EXPECT_GT(seen, 4);
  const auto cams = icv::geometry::read_icub_eyes_ini(out / "icubEyes.ini");
  EXPECT_EQ(cams.left.fx(), 257.34);
  EXPECT_EQ(cams.right.cy(), 120.0);
  EXPECT_EQ(cams.left.width(), 320);
  // scene.json reproduces the recording.
  const sim::Scene back = sim::read_scene(out / "scene.json");
  EXPECT_EQ(sim::scene_to_json(back), sim::scene_to_json(scene));
  const sim::Simulator again(back, 4, 8);
  sim::OutputOptions o;
  o.out = dir / "again";
  sim::write_output(again, o);
  EXPECT_TRUE(files_of(out) == files_of(dir / "again"));
}

// The teacher's ball (1.5 cm) seen from 24 poses; `centres` picks the rows' blob centres.
struct TeacherRun {
  std::vector<std::vector<double>> rows;
  std::vector<json> truth;
  int teacher = -1;
};

TeacherRun teacher_run(const TempDir& dir, const std::string& name, sim::OutputOptions::Centres centres) {
  sim::Scene scene = sim::random_scene(3, 2);
  scene.objects[0] = ball("teacher_ball", scene.objects[0].centre, 0.015);
  const sim::Simulator s(scene, 24, 2, sim::TeacherOptions{"teacher_ball", 6, 0.4, 0.6});
  sim::OutputOptions o;
  o.out = dir.path() / name;
  o.teacher_csv = dir.path() / (name + ".csv");
  o.teacher_centres = centres;
  const auto summary = sim::write_output(s, o);
  EXPECT_EQ(summary.teacher_rows, 24);
  TeacherRun run;
  run.teacher = s.teacher_object();
  std::ifstream in(*o.teacher_csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line + "\n", sim::teacher_header());
  EXPECT_EQ(line.rfind("img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg", 0), 0u);
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
    EXPECT_EQ(v.size(), 18u);
    run.rows.push_back(v);
  }
  run.truth = truth_lines(o.out);
  return run;
}

// The rows triangulated through the reported joints: the 3D errors (metres).
std::vector<double> triangulation_errors(const TeacherRun& run) {
  const sim::Scene scene;
  const geo::EyeKinematics kin(scene.head_version);
  std::vector<double> errors;
  for (const auto& v : run.rows) {
    const std::vector<double> head(v.begin() + 4, v.begin() + 10), torso(v.begin() + 10, v.begin() + 13);
    const geo::StereoView view(kin, scene.cameras, torso, head);
    const auto t = view.triangulate({v[0], v[1]}, {v[2], v[3]});
    EXPECT_TRUE(t);
    if (!t) continue;
    const sim::Vec3 target(v[13] / 1000, v[14] / 1000, v[15] / 1000);
    errors.push_back((t->point - target).norm());
    const double d =
        (target - (view.pose(geo::Eye::left).translation() + view.pose(geo::Eye::right).translation()) / 2)
            .norm();
    EXPECT_GE(d, 0.4);
    EXPECT_LE(d, 0.6);
  }
  return errors;
}

TEST(SimOutput, TeacherRowsTriangulateToTheirTargets) {
  TempDir dir;
  const TeacherRun projected = teacher_run(dir, "projected", sim::OutputOptions::Centres::projected);
  ASSERT_EQ(projected.rows.size(), 24u);
  for (double e : triangulation_errors(projected)) EXPECT_LT(e, 1e-5) << "exact up to the 6 printed decimals";
  // Mask centroids: a ball's silhouette centroid lies a little off its centre's projection.
  const TeacherRun centroid = teacher_run(dir, "centroid", sim::OutputOptions::Centres::centroid);
  for (double e : triangulation_errors(centroid)) EXPECT_LT(e, 0.005);
  // Six poses a target (fewer only when a position is hard to see), targets in order.
  std::map<int, int> per_target;
  for (std::size_t k = 0; k < centroid.rows.size(); ++k) {
    const int id = static_cast<int>(centroid.rows[k][16]);
    if (k > 0) {
      EXPECT_LE(id - static_cast<int>(centroid.rows[k - 1][16]), 1);
    }
    ++per_target[id];
    EXPECT_EQ(centroid.truth[k]["target"].get<int>(), id);
    EXPECT_EQ(static_cast<int>(centroid.rows[k][17]), static_cast<int>(k)) << "the frame column";
    const json& ball_truth = centroid.truth[k]["objects"][static_cast<std::size_t>(centroid.teacher)];
    EXPECT_EQ(ball_truth["name"], "teacher_ball");
    EXPECT_EQ(ball_truth["left"]["occluded"], 0.0);
    EXPECT_FALSE(ball_truth["right"]["truncated"].get<bool>());
    EXPECT_NEAR(ball_truth["left"]["centroid"][0].get<double>(), centroid.rows[k][0], 1e-6);
    EXPECT_NEAR(ball_truth["centre"][2].get<double>() * 1000, centroid.rows[k][15], 1e-5);
  }
  int full = 0;
  for (const auto& [id, n] : per_target) {
    EXPECT_LE(n, 6);
    full += n == 6;
  }
  EXPECT_GE(full, 3) << "most targets get their six poses";
}

TEST(SimOutput, ANonEmptyOutputFolderIsRefusedAndNothingIsWritten) {
  TempDir dir;
  fs::create_directories(dir / "full");
  std::ofstream(dir.path() / "full" / "keep.txt") << "x";
  const sim::Simulator s(test_scene(), 2, 1);
  sim::OutputOptions o;
  o.out = dir / "full";
  EXPECT_THROW(sim::write_output(s, o), icv::InputError);
  o.out = dir.path() / "nosuch" / "rec";
  EXPECT_THROW(sim::write_output(s, o), icv::InputError);
  o.out = dir / "rec";
  o.teacher_csv = dir.path() / "nosuch" / "rows.csv";
  EXPECT_THROW(sim::write_output(s, o), icv::InputError);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir.path())) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"full"});
  // An empty folder is fine: it is replaced.
  fs::create_directories(dir / "empty");
  o.out = dir / "empty";
  o.teacher_csv.reset();
  sim::write_output(s, o);
  EXPECT_TRUE(fs::exists(dir.path() / "empty" / "truth.jsonl"));
  // "DIR/" names DIR.
  o.out = (dir.path() / "slash").string() + "/";
  sim::write_output(s, o);
  EXPECT_TRUE(fs::exists(dir.path() / "slash" / "truth.jsonl"));
}

}  // namespace
