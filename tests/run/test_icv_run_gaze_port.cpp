// icv-run --gaze-port yarp:/BASE: the gaze targets on BASE/mono:o ("left u v z", for
// /iKinGazeCtrl/mono:i) and BASE/xd:o ("x y z", for /iKinGazeCtrl/xd:i), read by the project's own
// input port as a reader added like `yarp read`. The frames come from a live camera port, one at a
// time, so that every target is seen; the name server is the tests' own.
#include <gtest/gtest.h>

#include <future>
#include <icv/hw/yarp/image.hpp>
#include <icv/hw/yarp/input_port.hpp>
#include <icv/hw/yarp/port.hpp>
#include <opencv2/imgproc.hpp>

#include "../yarp/yarp_peer.hpp"
#include "run_support.hpp"

namespace {

namespace y = icv::hw::yarp;
using namespace icv_run_test;
using namespace std::chrono_literals;

std::string shared_cache() {
  return (icv_test::bin_dir().parent_path() / "test-fixtures" / "plugin-cache").string();
}

// What a reader port received, in order.
struct Received {
  std::mutex m;
  std::vector<std::pair<y::Envelope, y::Bytes>> messages;
  std::size_t size() {
    std::lock_guard lock(m);
    return messages.size();
  }
};

std::unique_ptr<y::InputPort> reader(const yarp_test::FakeNameServer& ns, const std::string& source,
                                     Received& into) {
  y::InputOptions o;
  o.source = source;
  o.local_name = "/reader" + source;
  o.server = {"127.0.0.1", ns.port()};
  return std::make_unique<y::InputPort>(o, [&into](const y::Payload& p, const std::string&) {
    std::lock_guard lock(into.m);
    into.messages.emplace_back(p.envelope.value_or(y::Envelope{-1, 0}),
                               y::Bytes(p.body.begin(), p.body.end()));
  });
}

// A green ball (what GreenBall finds) moving across grey, a red and a blue disc standing still.
cv::Mat scene(int i) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::circle(img, cv::Point(60 + 20 * i, 60 + 5 * i), 14, cv::Scalar(0, 255, 0), cv::FILLED);
  cv::circle(img, cv::Point(260, 60), 14, cv::Scalar(0, 0, 255), cv::FILLED);
  cv::circle(img, cv::Point(160, 185), 14, cv::Scalar(255, 0, 0), cv::FILLED);
  return img;
}

TEST(IcvRunGazePort, TrackedPixelTargetsReachTheMonoPortAsLeftUVZ) {
  const yarp_test::Watchdog watchdog(std::chrono::seconds{400});
  icv_test::TempDir dir;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  yarp_test::FakeNameServer ns;
  y::PortOptions co;
  co.name = "/icub/cam/left";
  co.server = {"127.0.0.1", ns.port()};
  y::Port camera(co);
  const int n = 4;
  auto run = std::async(std::launch::async, [&] {
    return icv_test::run_program("/usr/bin/timeout",
                                 "300 " + q((icv_test::bin_dir() / "icv-run").string()) +
                                     " --filter ball=" + q(dir / "GreenBall.cpp") + " --cache " +
                                     q(shared_cache()) + " --source yarp:/icub/cam/left --yarp-server " +
                                     ns.address() + " --gaze " + q(dir / "gaze.jsonl") +
                                     " --gaze-track ball --gaze-port yarp:/icv/gaze:o --gaze-depth 0.6"
                                     " --max-frames " +
                                     std::to_string(n) + " --quiet",
                                 dir);
  });
  ASSERT_TRUE(eventually(
      [&] {
        return camera.output_count() == 1 && ns.port_of("/icv/gaze/mono:o") > 0 &&
               ns.port_of("/icv/gaze/xd:o") > 0;
      },
      240s))
      << run.get().err;
  Received mono, xd;
  auto mono_reader = reader(ns, "/icv/gaze/mono:o", mono);
  auto xd_reader = reader(ns, "/icv/gaze/xd:o", xd);
  ASSERT_TRUE(mono_reader->wait_connected(y::deadline_in(60s))) << mono_reader->last_error();
  ASSERT_TRUE(xd_reader->wait_connected(y::deadline_in(60s))) << xd_reader->last_error();
  for (int i = 0; i < n; ++i) {
    camera.write(y::encode_image_message(scene(i), y::Envelope{i, 100.0 + i}));
    // Tracking: a target every frame.
    ASSERT_TRUE(eventually([&] { return mono.size() == static_cast<std::size_t>(i + 1); }, 240s))
        << "frame " << i;
  }
  const auto r = run.get();
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "gaze.jsonl");
  const auto lines = json_lines(std::string(std::istreambuf_iterator<char>(in), {}));
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(xd.size(), 0u) << "no 3D point without a localiser";
  for (int i = 0; i < n; ++i) {
    const auto& t = lines[static_cast<std::size_t>(i)]["target"];
    ASSERT_EQ(t["source"], "object") << t.dump();
    const double u = t["pixel"][0].get<double>(), v = t["pixel"][1].get<double>();
    EXPECT_NEAR(u, 60 + 20 * i, 0.5);
    EXPECT_NEAR(v, 60 + 5 * i, 0.5);
    // Byte for byte: a list of 4 (tag 256): the string "left", then u, v and z as float64.
    y::Bytes expected;
    const auto put32 = [&](std::uint32_t x) {
      for (int k = 0; k < 4; ++k) expected.push_back(static_cast<std::uint8_t>(x >> (8 * k)));
    };
    const auto put64 = [&](double d) {
      put32(10);
      std::uint64_t bits = 0;
      std::memcpy(&bits, &d, 8);
      for (int k = 0; k < 8; ++k) expected.push_back(static_cast<std::uint8_t>(bits >> (8 * k)));
    };
    put32(256);
    put32(4);
    put32(4);
    put32(4);
    for (char c : std::string("left")) expected.push_back(static_cast<std::uint8_t>(c));
    put64(u);
    put64(v);
    put64(0.6);
    const auto& [envelope, body] = mono.messages[static_cast<std::size_t>(i)];
    EXPECT_EQ(body, expected) << "frame " << i << ": " << y::to_text(y::decode_bottle(body));
    EXPECT_EQ(envelope.sequence, i);
    EXPECT_NEAR(envelope.seconds, 100.0 + i, 1e-6);
  }
}

// Bad --gaze-port input: exit status 2, one line starting with `message`, no output.
void expect_input_error(const std::string& flags, const std::string& message) {
  icv_test::TempDir dir;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  fs::create_directories(dir.path() / "frames");
  cv::imwrite(dir / "frames/0.png", scene(0));
  const std::string base = "--filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(shared_cache()) +
                           " --source dir:" + q(dir / "frames") + " --gaze " + q(dir / "g.jsonl") +
                           " --quiet";
  const auto r = icv_test::run_tool("icv-run", base + flags, dir);
  EXPECT_EQ(r.status, 2) << flags << "\n" << r.err;
  EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind(message, 0), 0u) << flags << "\n" << r.err;
  EXPECT_FALSE(fs::exists(dir / "g.jsonl"));
}

TEST(IcvRunGazePort, ABadPrefixIsAnInputError) {
  expect_input_error(" --gaze-port /icv/gaze",
                     "icv-run: --gaze-port '/icv/gaze': expected yarp:/PORT, e.g. yarp:/icv/gaze\n");
}

TEST(IcvRunGazePort, AMissingPortNameIsAnInputError) {
  expect_input_error(" --gaze-port yarp:/",
                     "icv-run: --gaze-port 'yarp:/': expected yarp:/PORT, e.g. yarp:/icv/gaze\n");
}

TEST(IcvRunGazePort, AnUnreachableNameServerIsAnInputError) {
  const int dead = yarp_test::RawListener().port();  // nobody listens there any more
  expect_input_error(" --gaze-port yarp:/icv/gaze --yarp-server 127.0.0.1:" + std::to_string(dead),
                     "icv-run: --gaze-port yarp:/icv/gaze: ");
}

}  // namespace
