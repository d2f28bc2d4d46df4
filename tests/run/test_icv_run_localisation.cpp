// icv-run --localiser geometric: a ball rendered through the iCub's kinematics and cameras into both
// eyes at known 3D positions comes back at those positions; a blob in one eye only gives none.
#include <gtest/gtest.h>

#include <fstream>
#include <icv/geometry/stereo.hpp>
#include <icv/hw/source.hpp>
#include <opencv2/imgproc.hpp>

#include "run_support.hpp"

namespace {

using namespace icv_run_test;
using icv_test::run_tool;
using icv_test::TempDir;
namespace geo = icv::geometry;

struct Scene {
  std::vector<Eigen::Vector3d> truth;
  std::vector<bool> in_right;
};

// Frames i = 0..n-1 at t = i/30 s: a green ball (radius 7 px) at the projection of a point moving
// across the table in front of the robot; in frame `hidden` it is drawn only in the left eye.
// The head's recorded encoders are `recorded_head` when given (a miscalibrated reading), else the
// true ones.
Scene render(const TempDir& dir, int n, int hidden, std::vector<double> recorded_head = {}) {
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  std::ofstream(dir / "icubEyes.ini") << kTestCamerasIni;
  const auto cameras = geo::read_icub_eyes_ini(dir / "icubEyes.ini").scaled_to(640, 480);
  const std::vector<double> torso{5.0, 0.0, 10.0}, head{-20.0, 0.0, 5.0, -10.0, 3.0, 8.0};
  const geo::EyeKinematics kinematics(geo::HeadVersion::v2);
  const geo::StereoView view(kinematics, cameras, torso, head);
  icv::hw::DataDumperWriter head_log(dir / "head", icv::hw::DataDumperWriter::Type::Bottle,
                                     "/icub/head/state:o");
  icv::hw::DataDumperWriter torso_log(dir / "torso", icv::hw::DataDumperWriter::Type::Bottle,
                                      "/icub/torso/state:o");
  Scene scene;
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    const auto text = [](const std::vector<double>& v) {
      std::string s;
      for (double x : v) s += (s.empty() ? "" : " ") + std::to_string(x);
      return s;
    };
    head_log.write_bottle(i, t, t + 0.001, text(recorded_head.empty() ? head : recorded_head));
    torso_log.write_bottle(i, t, t + 0.001, text(torso));
    // Ahead of the robot (its -x), on a line across the table.
    const Eigen::Vector3d p =
        view.pose(geo::Eye::left).translation() + Eigen::Vector3d(-0.42, -0.06 + 0.02 * i, -0.18);
    scene.truth.push_back(p);
    scene.in_right.push_back(i != hidden);
    for (const auto eye : {geo::Eye::left, geo::Eye::right}) {
      cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(30, 30, 30));
      const auto px = view.project(eye, p);
      if (!px || !cameras.left.contains(*px)) throw std::runtime_error("the ball is out of view");
      if (eye == geo::Eye::left || i != hidden) {
        // Drawn at 1/16 px precision, so the blob's centroid is the projection itself.
        cv::circle(frame, cv::Point(cvRound(px->x() * 16), cvRound(px->y() * 16)), 7 * 16,
                   cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_8, 4);
      }
      cv::imwrite(dir / cv::format("%s/%03d.png", eye == geo::Eye::left ? "left" : "right", i), frame);
    }
  }
  return scene;
}

std::string localise_args(const TempDir& dir) {
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  return "--filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(dir / "cache") +
         " --left dir:" + q(dir / "left") + " --right dir:" + q(dir / "right") +
         " --pair index --localiser geometric --calibration " + q(dir / "icubEyes.ini") + " --head-version 2";
}

TEST(IcvRunLocalisation, TriangulatesTheBallWhereItWas) {
  TempDir dir;
  const Scene scene = render(dir, 6, 4);
  const auto r = run_tool("icv-run",
                          localise_args(dir) + " --encoders datadumper:" + q(dir / "head") +
                              ",datadumper:" + q(dir / "torso") + " --detections - --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 6u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& loc = lines[i]["localisation"]["ball"];
    if (!scene.in_right[i]) {
      EXPECT_TRUE(loc["position"].is_null()) << loc.dump();
      EXPECT_EQ(loc["reason"], "no blob in the right eye");
      continue;
    }
    ASSERT_TRUE(loc.contains("x")) << loc.dump();
    const Eigen::Vector3d got(loc["x"].get<double>(), loc["y"].get<double>(), loc["z"].get<double>());
    EXPECT_LT((got - scene.truth[i]).norm(), 0.01) << "frame " << i << ": " << loc.dump();
    EXPECT_LT(loc["residual_m"].get<double>(), 0.005);
    EXPECT_EQ(loc["source"], "triangulated");
  }
}

TEST(IcvRunLocalisation, RaysThatDoNotMeetGiveTheClampedRangeAndSaySo) {
  // The eyes verge by 8 degrees, the encoders say -2: each ray turns outwards by 5 degrees and the
  // two diverge, as with a vergence offset on eyes held almost parallel.
  TempDir dir;
  const Scene scene = render(dir, 4, 2, {-20.0, 0.0, 5.0, -10.0, 3.0, -2.0});
  const std::string args = localise_args(dir) + " --encoders datadumper:" + q(dir / "head") +
                           ",datadumper:" + q(dir / "torso") + " --detections - --quiet";
  const auto r = run_tool("icv-run", args + " --working-range 0.2,1.5", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 4u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& loc = lines[i]["localisation"]["ball"];
    if (!scene.in_right[i]) {
      EXPECT_TRUE(loc["position"].is_null()) << "a blob in one eye only still has no position";
      continue;
    }
    ASSERT_TRUE(loc.contains("x")) << "frame " << i << ": " << loc.dump();
    EXPECT_EQ(loc["source"], "clamped") << loc.dump();
    EXPECT_DOUBLE_EQ(loc["range_m"].get<double>(), 1.5) << "diverging rays: the far end";
    // Ahead of the robot, where the ball's direction points.
    const Eigen::Vector3d got(loc["x"].get<double>(), loc["y"].get<double>(), loc["z"].get<double>());
    EXPECT_LT(got.x(), scene.truth[i].x()) << loc.dump();
  }
  // --working-range off: the old answer, no position.
  const auto off = run_tool("icv-run", args + " --working-range off", dir);
  ASSERT_EQ(off.status, 0) << off.err;
  const auto off_lines = json_lines(off.out);
  ASSERT_EQ(off_lines.size(), 4u);
  const auto& none = off_lines[0]["localisation"]["ball"];
  EXPECT_TRUE(none["position"].is_null()) << none.dump();
  EXPECT_EQ(none["reason"], "the two rays do not meet in front of the eyes");
  // Bad ranges: one line naming the flag, exit 2.
  for (const std::string bad : {"1.5,0.2", "0,1", "x,1", "1", "0.2,1.5m"}) {
    const auto e = run_tool("icv-run", args + " --working-range " + bad, dir);
    EXPECT_EQ(e.status, 2) << bad;
    EXPECT_NE(e.err.find("--working-range '" + bad + "'"), std::string::npos) << e.err;
    EXPECT_EQ(icv_test::count_lines(e.err), 1) << e.err;
  }
}

TEST(IcvRunLocalisation, WithoutTheTorsoRecordingTheTorsoIsTakenAsZeroAndThePositionMoves) {
  TempDir dir;
  const Scene scene = render(dir, 2, -1);
  const auto r = run_tool(
      "icv-run", localise_args(dir) + " --encoders datadumper:" + q(dir / "head") + " --detections - --quiet",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 2u);
  const auto& loc = lines[0]["localisation"]["ball"];
  const Eigen::Vector3d got(loc["x"].get<double>(), loc["y"].get<double>(), loc["z"].get<double>());
  EXPECT_GT((got - scene.truth[0]).norm(), 0.03) << "the recorded torso pose matters";
}

TEST(IcvRunLocalisation, FramesFarFromAnyEncoderReadingGetNoPosition) {
  TempDir dir;
  render(dir, 3, -1);
  const auto r = run_tool("icv-run",
                          localise_args(dir) + " --fps 1 --encoders datadumper:" + q(dir / "head") +
                              " --encoder-tolerance 0.01 --detections - --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_TRUE(lines[0]["localisation"]["ball"].contains("x")) << "t = 0 has its reading";
  for (int i = 1; i < 3; ++i) {
    EXPECT_TRUE(lines[i]["localisation"]["ball"]["position"].is_null());
    EXPECT_NE(lines[i]["localisation"]["ball"]["reason"].get<std::string>().find("no head encoder reading"),
              std::string::npos);
  }
}

TEST(IcvRunLocalisation, BadLocaliserInputIsOneLineAndExitStatus2) {
  TempDir dir;
  render(dir, 1, -1);
  icv::hw::DataDumperWriter five(dir / "five", icv::hw::DataDumperWriter::Type::Bottle, "/x");
  five.write_bottle(0, 0.0, 0.0, "1 2 3 4 5");
  five.close();
  std::ofstream(dir / "nocams.ini") << "[SOMETHING]\nw 320\n";
  const std::string base = localise_args(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base, "--encoders"},
      {base + " --encoders datadumper:" + q(dir / "five"), "6 joints"},
      {base + " --encoders datadumper:" + q(dir / "left"), "--encoders"},
      {base + " --encoders datadumper:" + q(dir / "nosuch"), "nosuch"},
      {base + " --encoders datadumper:" + q(dir / "head") + " --encoder-sync cubic",
       "--encoder-sync 'cubic'"},
      {base + " --encoders datadumper:" + q(dir / "head") + " --max-joint-speed -1", "--max-joint-speed"},
      {base + " --encoders datadumper:" + q(dir / "head") + " --camera-latency 5", "--camera-latency"},
      {localise_args(dir).replace(localise_args(dir).find(q(dir / "icubEyes.ini")),
                                  q(dir / "icubEyes.ini").size(), q(dir / "nocams.ini")) +
           " --encoders datadumper:" + q(dir / "head"),
       "nocams.ini"},
      {"--filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(dir / "cache") +
           " --source dir:" + q(dir / "left") + " --localiser geometric --calibration " +
           q(dir / "icubEyes.ini") + " --encoders datadumper:" + q(dir / "head"),
       "both eyes"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r =
        run_tool("icv-run", args + " --detections " + q(dir / "d.jsonl") + " --masks " + q(dir / "m"), dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "d.jsonl"));
    EXPECT_FALSE(fs::exists(dir / "m")) << "no output folder either";
  }
}

// Teacher rows for icv-learn-loc at 320x240 (half the stream's resolution), in a teacher frame
// that is the root frame shifted by `offset` metres, in mm: the ball's centres at many poses.
void write_teacher_rows(const TempDir& dir, const Eigen::Vector3d& offset) {
  const auto cameras = geo::read_icub_eyes_ini(dir / "icubEyes.ini");
  const geo::EyeKinematics kinematics(geo::HeadVersion::v2);
  std::ofstream csv(dir / "teacher.csv");
  csv << "img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head1_neck_roll_deg,"
         "head2_neck_yaw_deg,head3_eyes_tilt_deg,head4_eyes_version_deg,head5_eyes_vergence_deg,"
         "torso0_yaw_deg,torso1_roll_deg,torso2_pitch_deg,x_mm,y_mm,z_mm\n";
  for (int pose = 0; pose < 6; ++pose) {
    const std::vector<double> torso{5.0 - pose, 0.0, 10.0},
        head{-20.0 + pose, 0.0, 5.0, -10.0, 3.0, 8.0 - pose};
    const geo::StereoView view(kinematics, cameras, torso, head);
    for (int k = 0; k < 12; ++k) {
      const Eigen::Vector3d p =
          view.pose(geo::Eye::left).translation() +
          Eigen::Vector3d(-0.38 - 0.01 * (k % 4), -0.05 + 0.02 * (k % 5), -0.2 + 0.01 * (k % 3));
      const auto l = view.project(geo::Eye::left, p), r = view.project(geo::Eye::right, p);
      if (!l || !r) continue;
      const Eigen::Vector3d t = (p + offset) * 1000.0;
      csv << l->x() << "," << l->y() << "," << r->x() << "," << r->y();
      for (double v : head) csv << "," << v;
      for (double v : torso) csv << "," << v;
      csv << "," << t.x() << "," << t.y() << "," << t.z() << "\n";
    }
  }
}

// Trains an icv-learn-loc model (`train_args`: the method and its inputs) on teacher rows offset
// by a known shift, runs it with icv-run on the rendered recording, and checks every localised
// frame against the truth in the teacher's frame.
// `source`: what every position's "source" must say.
void expect_model_localises(const std::string& train_args, const std::string& source) {
  TempDir dir;
  const Scene scene = render(dir, 4, 2);
  const Eigen::Vector3d offset(0.10, -0.25, 0.40);
  write_teacher_rows(dir, offset);
  const auto train = run_tool("icv-learn-loc",
                              "train " + train_args + " --no-scale --calibration " + q(dir / "icubEyes.ini") +
                                  " --head-version 2 --image-size 320x240 --data " + q(dir / "teacher.csv") +
                                  " --targets x_mm,y_mm,z_mm --out " + q(dir / "model.json"),
                              dir);
  ASSERT_EQ(train.status, 0) << train.err;
  std::string args = localise_args(dir);
  args.replace(args.find("--localiser geometric"), 21, "--localiser model:" + q(dir / "model.json"));
  const auto r = run_tool("icv-run",
                          args + " --encoders datadumper:" + q(dir / "head") +
                              ",datadumper:" + q(dir / "torso") + " --detections - --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 4u);
  int localised = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& loc = lines[i]["localisation"]["ball"];
    if (!scene.in_right[i]) {
      EXPECT_TRUE(loc["position"].is_null()) << loc.dump();
      continue;
    }
    ASSERT_TRUE(loc.contains("x")) << loc.dump();
    EXPECT_EQ(loc["frame"], "model");
    EXPECT_EQ(loc["source"], source) << loc.dump();
    ++localised;
    const Eigen::Vector3d got(loc["x"].get<double>(), loc["y"].get<double>(), loc["z"].get<double>());
    EXPECT_LT((got - (scene.truth[i] + offset)).norm(), 0.01) << "frame " << i << ": " << loc.dump();
  }
  EXPECT_GT(localised, 0);
}

TEST(IcvRunLocalisation, AModelFromIcvLearnLocGivesPositionsInItsTeachersFrame) {
  expect_model_localises("--method geometric", "triangulated");
}

// A hybrid whose residual is a kernel ridge: the model carries its training rows and weights, and
// icv-run applies them to live blobs.
TEST(IcvRunLocalisation, AHybridKernelRidgeModelRunsToo) {
  expect_model_localises("--method hybrid+krr --inputs img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px",
                         "hybrid");
}

TEST(IcvRunLocalisation, BadModelsAreOneLineAndExitStatus2) {
  TempDir dir;
  render(dir, 1, -1);
  std::ofstream(dir / "notamodel.json") << R"({"format": "something else"})";
  write_teacher_rows(dir, Eigen::Vector3d::Zero());
  // A network whose inputs include a column icv-run has no value for.
  const auto train = run_tool("icv-learn-loc",
                              "train --method ann --epochs 5 --data " + q(dir / "teacher.csv") +
                                  " --inputs img1_cx_px,z_mm --targets x_mm,y_mm,z_mm --out " +
                                  q(dir / "strange-input.json"),
                              dir);
  ASSERT_EQ(train.status, 0) << train.err;
  std::string base = localise_args(dir);
  base.erase(base.find(" --localiser geometric"), std::string(" --localiser geometric").size());
  base += " --encoders datadumper:" + q(dir / "head");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + " --localiser model:", "needs a file"},
      {base + " --localiser model:" + q(dir / "nosuch.json"), "nosuch.json"},
      {base + " --localiser model:" + q(dir / "notamodel.json"), "not an icv-learn-loc model"},
      {base + " --localiser model:" + q(dir / "strange-input.json"), "input 'z_mm' is neither"},
      {base + " --localiser magic", "expected geometric or model:"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = run_tool("icv-run", args + " --detections " + q(dir / "d.jsonl"), dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "d.jsonl"));
  }
}

TEST(IcvRunLocalisation, TheWorldModelFollowsTheBallAndKeepsItsRecord) {
  TempDir dir;
  const Scene scene = render(dir, 6, 4);
  const auto r = run_tool("icv-run",
                          localise_args(dir) + " --encoders datadumper:" + q(dir / "head") +
                              ",datadumper:" + q(dir / "torso") + " --world " + q(dir / "world.jsonl") +
                              " --world-smoothing 0.001 --world-gate 0.2 --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "world.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 6u) << "5 frames with the ball in both eyes, and the final line";
  EXPECT_EQ(lines[0]["event"], "created");
  for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(lines[i]["event"], "updated") << lines[i].dump();
  const std::vector<int> frames = {0, 1, 2, 3, 5};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(lines[i]["frame"], frames[i]);
    const auto& o = lines[i]["object"];
    EXPECT_EQ(o["name"], "ball");
    EXPECT_EQ(o["frame"], "root");
    const auto p = o["position"];
    const Eigen::Vector3d got(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    EXPECT_LT((got - scene.truth[static_cast<std::size_t>(frames[i])]).norm(), 0.01) << o.dump();
    EXPECT_EQ(o["left_box"].size(), 4u);
    EXPECT_EQ(o["right_box"].size(), 4u);
  }
  EXPECT_EQ(lines[5]["event"], "final");
  ASSERT_EQ(lines[5]["objects"].size(), 1u);
  EXPECT_EQ(lines[5]["objects"][0]["observations"], 5);
}

TEST(IcvRunLocalisation, TheWorldModelNeedsPositionsAndItsOwnOutput) {
  TempDir dir;
  render(dir, 1, -1);
  std::string no_localiser = localise_args(dir);
  no_localiser.erase(no_localiser.find(" --localiser geometric"),
                     std::string(" --localiser geometric").size());
  const std::string with = localise_args(dir) + " --encoders datadumper:" + q(dir / "head");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {no_localiser + " --world " + q(dir / "w.jsonl"), "--world needs --localiser"},
      {with + " --world - --detections -", "stdout"},
      {with + " --world " + q(dir / "w.jsonl") + " --world-smoothing 0", "--world-smoothing"},
      {with + " --world " + q(dir / "nosuchdir/w.jsonl"), "--world"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = run_tool("icv-run", args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "w.jsonl"));
  }
}

}  // namespace
