// icv-run --world-port: the world model of a stereo recording (a ball rendered through the iCub's
// kinematics at known positions, its encoders as dataDumper recordings) mirrored into stand-ins of
// MoBeE and an objectsPropertiesCollector (the project's own Port answering RPC, registered on the
// tests' name server): the commands they receive are the world model's records. A remote that
// refuses mid-run is logged once and counted; one that is missing or refuses at start is an input
// error.
#include <gtest/gtest.h>

#include <fstream>
#include <icv/geometry/stereo.hpp>
#include <icv/hw/source.hpp>
#include <opencv2/imgproc.hpp>

#include "../yarp/fake_world_servers.hpp"
#include "../yarp/yarp_peer.hpp"
#include "run_support.hpp"

namespace {

namespace y = icv::hw::yarp;
namespace geo = icv::geometry;
using namespace icv_run_test;
using icv_test::run_tool;
using icv_test::TempDir;

// n frames at t = i/30 s: a green ball at the projection of a point moving 2 cm a frame across
// the table; head and torso encoders recorded by dataDumper writers.
void render(const TempDir& dir, int n) {
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  std::ofstream(dir / "icubEyes.ini") << kTestCamerasIni;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  const auto cameras = geo::read_icub_eyes_ini(dir / "icubEyes.ini").scaled_to(640, 480);
  const std::vector<double> torso{5.0, 0.0, 10.0}, head{-20.0, 0.0, 5.0, -10.0, 3.0, 8.0};
  const geo::StereoView view(geo::EyeKinematics(geo::HeadVersion::v2), cameras, torso, head);
  icv::hw::DataDumperWriter head_log(dir / "head", icv::hw::DataDumperWriter::Type::Bottle,
                                     "/icub/head/state:o");
  icv::hw::DataDumperWriter torso_log(dir / "torso", icv::hw::DataDumperWriter::Type::Bottle,
                                      "/icub/torso/state:o");
  const auto text = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : " ") + std::to_string(x);
    return s;
  };
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    head_log.write_bottle(i, t, t + 0.001, text(head));
    torso_log.write_bottle(i, t, t + 0.001, text(torso));
    const Eigen::Vector3d p =
        view.pose(geo::Eye::left).translation() + Eigen::Vector3d(-0.42, -0.06 + 0.02 * i, -0.18);
    for (const auto eye : {geo::Eye::left, geo::Eye::right}) {
      cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(30, 30, 30));
      const auto px = view.project(eye, p);
      if (!px) throw std::runtime_error("the ball is out of view");
      cv::circle(frame, cv::Point(cvRound(px->x() * 16), cvRound(px->y() * 16)), 7 * 16,
                 cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_8, 4);
      cv::imwrite(dir / cv::format("%s/%03d.png", eye == geo::Eye::left ? "left" : "right", i), frame);
    }
  }
}

// A plugin cache shared by the tests of this file (content-hashed, written atomically).
std::string shared_cache() {
  return (icv_test::bin_dir().parent_path() / "test-fixtures" / "plugin-cache").string();
}

std::string args(const TempDir& dir, const yarp_test::FakeNameServer& ns) {
  return "--filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(shared_cache()) +
         " --left dir:" + q(dir / "left") + " --right dir:" + q(dir / "right") +
         " --pair index --localiser geometric --calibration " + q(dir / "icubEyes.ini") +
         " --head-version 2 --encoders datadumper:" + q(dir / "head") + ",datadumper:" + q(dir / "torso") +
         " --yarp-server " + ns.address() + " --world-smoothing 0.001 --world-gate 0.2";
}

std::vector<nlohmann::json> read_lines(const std::string& file) {
  std::ifstream in(file);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

y::Bottle xyz(const nlohmann::json& p) {
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}
y::Bottle box(const nlohmann::json& b) {
  return {b[0].get<double>(), b[1].get<double>(), b[2].get<double>(), b[3].get<double>()};
}

TEST(IcvRunWorldPort, EveryWorldModelUpdateReachesMoBeEAndTheCollector) {
  const yarp_test::Watchdog watchdog(std::chrono::seconds{400});
  TempDir dir;
  render(dir, 5);
  yarp_test::FakeNameServer ns;
  yarp_test::FakeMobee mobee(ns.port());
  yarp_test::FakeOpc opc(ns.port());
  const auto r = run_tool("icv-run",
                          args(dir, ns) + " --world " + q(dir / "world.jsonl") +
                              " --world-port mobee:/MoBeE/world --world-port opc:/memory/rpc --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = read_lines(dir / "world.jsonl");
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0]["event"], "created");
  EXPECT_EQ(lines[5]["remote_failures"], nlohmann::json({{"mobee:/MoBeE/world", 0}, {"opc:/memory/rpc", 0}}));

  // MoBeE: the probe, then the sphere made where the ball was first, its role, and a set for every
  // update (the ball moves 2 cm a frame), by the name MoBeE gave it.
  std::vector<y::Bottle> expected{{"ls"}};
  y::Bottle mk{"mk", "sph", 0.04};
  for (const auto& v : xyz(lines[0]["object"]["position"])) mk.push_back(v);
  expected.push_back(mk);
  expected.push_back({"def", "sph1", "tgt"});
  for (std::size_t i = 1; i < 5; ++i) {
    EXPECT_EQ(lines[i]["event"], "updated");
    y::Bottle set{"set", "sph1"};
    for (const auto& v : xyz(lines[i]["object"]["position"])) set.push_back(v);
    expected.push_back(set);
  }
  EXPECT_EQ(mobee.bottles(), expected);
  EXPECT_EQ(mobee.commands().at(1).rfind("mk sph 0.04 ", 0), 0u);

  // The collector: [add] with the name, the position and both boxes, then [set] by the id it gave.
  const auto properties = [&](const nlohmann::json& o, y::Value first) {
    return y::Bottle{std::move(first), y::Bottle{"position_3d", xyz(o["position"])},
                     y::Bottle{"position_2d_left", box(o["left_box"])},
                     y::Bottle{"position_2d_right", box(o["right_box"])}};
  };
  std::vector<y::Bottle> collector{{y::Value::vocab32("ask"), y::Bottle{"all"}}};
  collector.push_back({y::Value::vocab32("add"), properties(lines[0]["object"], y::Bottle{"name", "ball"})});
  for (std::size_t i = 1; i < 5; ++i)
    collector.push_back({y::Value::vocab32("set"), properties(lines[i]["object"], y::Bottle{"id", 7})});
  EXPECT_EQ(opc.bottles(), collector);
  EXPECT_EQ(opc.commands().at(2).rfind("[set] ((id 7) (position_3d (", 0), 0u) << opc.commands().at(2);
}

TEST(IcvRunWorldPort, ARemoteThatRefusesMidRunIsLoggedOnceAndCountedNeverFatal) {
  const yarp_test::Watchdog watchdog(std::chrono::seconds{400});
  TempDir dir;
  render(dir, 5);
  yarp_test::FakeNameServer ns;
  yarp_test::FakeOpc opc(ns.port());
  opc.refuse_after(2);  // the probe and the [add]; every [set] is refused
  const auto r = run_tool(
      "icv-run", args(dir, ns) + " --world " + q(dir / "world.jsonl") + " --world-port opc:/memory/rpc", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = read_lines(dir / "world.jsonl");
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[5]["remote_failures"], nlohmann::json({{"opc:/memory/rpc", 4}}));
  EXPECT_EQ(opc.commands().size(), 6u);
  std::size_t told = 0, from = 0;
  const std::string line = "icv-run: opc:/memory/rpc: ball: objectsPropertiesCollector: \"[set] ((id 7)";
  while ((from = r.err.find(line, from)) != std::string::npos) ++told, ++from;
  EXPECT_EQ(told, 1u) << r.err;
  EXPECT_NE(r.err.find("was answered \"[nack]\" (told once a minute at most)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("icv-run: opc:/memory/rpc: 4 updates failed"), std::string::npos) << r.err;
}

// Bad --world-port input: exit status 2, one line naming the flag and the port, no output.
void expect_input_error(const TempDir& dir, const std::string& arguments, const std::string& message) {
  const auto r = run_tool("icv-run", arguments + " --world " + q(dir / "w.jsonl") + " --quiet", dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err, "icv-run: " + message + "\n");
  EXPECT_FALSE(fs::exists(dir / "w.jsonl"));
}

TEST(IcvRunWorldPort, ABadPrefixIsAnInputError) {
  TempDir dir;
  render(dir, 1);
  yarp_test::FakeNameServer ns;
  expect_input_error(
      dir, args(dir, ns) + " --world-port gazebo:/world",
      "--world-port 'gazebo:/world': expected mobee:/PORT or opc:/PORT, e.g. mobee:/MoBeE/world");
}

TEST(IcvRunWorldPort, AMissingPortNameIsAnInputError) {
  TempDir dir;
  render(dir, 1);
  yarp_test::FakeNameServer ns;
  expect_input_error(dir, args(dir, ns) + " --world-port mobee:",
                     "--world-port 'mobee:': needs a port name after mobee:, e.g. mobee:/MoBeE/world");
}

TEST(IcvRunWorldPort, AnUnreachablePortIsAnInputError) {
  TempDir dir;
  render(dir, 1);
  yarp_test::FakeNameServer ns;
  expect_input_error(
      dir, args(dir, ns) + " --world-port mobee:/MoBeE/world",
      "--world-port 'mobee:/MoBeE/world': /MoBeE/world is not registered with the name server");
}

TEST(IcvRunWorldPort, ARemoteThatRefusesAtStartIsAnInputError) {
  TempDir dir;
  render(dir, 1);
  yarp_test::FakeNameServer ns;
  yarp_test::FakeOpc opc(ns.port());
  opc.refuse(true);
  expect_input_error(dir, args(dir, ns) + " --world-port opc:/memory/rpc",
                     "--world-port 'opc:/memory/rpc': \"[ask] (all)\" was answered \"[nack]\"");
}

TEST(IcvRunWorldPort, NeedsTheLocaliser) {
  TempDir dir;
  render(dir, 1);
  yarp_test::FakeNameServer ns;
  yarp_test::FakeMobee mobee(ns.port());
  const auto r = run_tool("icv-run",
                          "--filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(shared_cache()) +
                              " --source dir:" + q(dir / "left") + " --yarp-server " + ns.address() +
                              " --world-port mobee:/MoBeE/world --quiet",
                          dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "icv-run: --world-port needs --localiser (positions to model)\n");
  EXPECT_TRUE(mobee.commands().empty());
}

}  // namespace
