// icv-run on a live YARP camera: the frames of the YARP dataDumper sample (recorded from
// /icub/cam/left) are sent by a camera port with their recorded stamps; icv-run reads them with
// --source yarp:/icub/cam/left and publishes its detections on --publish yarp:/icv/detections:o,
// which a reader attached like `yarp read` (an admin [add]) receives, one Bottle a frame with an
// envelope. The name server is the tests' own (../yarp/yarp_peer.hpp).
#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <icv/geometry/calibration.hpp>
#include <icv/geometry/stereo.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../yarp/yarp_peer.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/port.hpp"
#include "run_support.hpp"

namespace {

namespace y = icv::hw::yarp;
using namespace icv_run_test;
using namespace std::chrono_literals;
using E = y::StreamDecoder::Event;

struct Recorded {
  std::int64_t seq;
  double tx;
  cv::Mat image;
};

std::vector<Recorded> read_sample(const fs::path& dir) {
  std::vector<Recorded> frames;
  std::ifstream log(dir / "data.log");
  std::int64_t seq = 0;
  double tx = 0, rx = 0;
  std::string file, code;
  while (log >> seq >> tx >> rx >> file >> code)
    frames.push_back({seq, tx, cv::imread((dir / file).string())});
  return frames;
}

TEST(IcvRunYarp, ReadsALiveCameraPortAndPublishesABottleAFrame) {
  const yarp_test::Watchdog watchdog(std::chrono::seconds{400});
  ICV_REQUIRE_DATASET(sample, "yarp-datadumper-sample/icub_cam_left");
  const auto frames = read_sample(sample);
  ASSERT_EQ(frames.size(), 6u);
  icv_test::TempDir dir;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  yarp_test::FakeNameServer ns;
  y::PortOptions camera_options;
  camera_options.name = "/icub/cam/left";
  camera_options.server = {"127.0.0.1", ns.port()};
  y::Port camera(camera_options);

  auto run = std::async(std::launch::async, [&] {
    return icv_test::run_program(
        "/usr/bin/timeout",
        "300 " + q((icv_test::bin_dir() / "icv-run").string()) + " --filter ball=" + q(dir / "GreenBall.cpp") +
            " --cache " + q(dir / "cache") + " --source yarp:/icub/cam/left --yarp-server " + ns.address() +
            " --publish yarp:/icv/detections:o --detections - --max-frames 6 --stats " +
            q(dir / "stats.json"),
        dir);
  });
  // icv-run compiles the filter, connects to the camera and registers its output port.
  ASSERT_TRUE(
      eventually([&] { return camera.output_count() == 1 && ns.port_of("/icv/detections:o") > 0; }, 240s))
      << run.get().err;
  EXPECT_GT(ns.port_of("/icv/icub/cam/left:i"), 0);

  // A reader, attached as `yarp read /reader /icv/detections:o` attaches.
  yarp_test::RawListener listener;
  ns.add("/reader", listener.port());
  yarp_test::RawSocket reader;
  y::StreamDecoder d(y::StreamDecoder::Start::handshake);
  yarp_test::Bytes pending;
  {
    // The port connects to the reader before it answers the [add].
    yarp_test::PeerThread accept([&] {
      reader = listener.accept();
      EXPECT_EQ(yarp_test::next_event(reader, d, pending), E::handshake);
      EXPECT_EQ(d.sender(), "/icv/detections:o");
      reader.send(yarp_test::yarp_number(listener.port()));
    });
    EXPECT_EQ(yarp_test::admin(ns.port_of("/icv/detections:o"), "[add] \"tcp://reader\""),
              "0 \"Added connection from /icv/detections:o to tcp://reader\\r\\n\"\r\n");
  }

  // One frame at a time, each sent once the previous one's detections came out.
  std::vector<std::pair<y::Envelope, y::Bottle>> published;
  for (const Recorded& f : frames) {
    camera.write(y::encode_image_message(f.image, y::Envelope{f.seq, f.tx}));
    ASSERT_EQ(yarp_test::next_event(reader, d, pending), E::message);
    const y::Payload p = y::parse_payload(d.payload());
    ASSERT_TRUE(p.envelope);
    published.emplace_back(*p.envelope, y::decode_bottle(p.body));
    reader.send(yarp_test::yarp_number(0));
  }
  const auto r = run.get();
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.err;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    // The frame's stamp and sequence are the sender's envelope.
    EXPECT_EQ(lines[i]["eyes"]["left"]["sequence"], frames[i].seq);
    EXPECT_DOUBLE_EQ(lines[i]["timestamp"].get<double>(), frames[i].tx);
    // The published Bottle: ((name ball) (left (cx cy w h area)) (stamp t)), envelope = frame.
    const auto& [envelope, bottle] = published[i];
    EXPECT_EQ(envelope.sequence, static_cast<std::int64_t>(i));
    EXPECT_NEAR(envelope.seconds, frames[i].tx, 1e-4);  // 15 significant digits on the wire
    ASSERT_EQ(bottle.size(), 1u);
    const y::Bottle& ball = bottle[0].as_list();
    ASSERT_EQ(ball.size(), 3u) << y::to_text(bottle);
    EXPECT_EQ(ball[0].as_list(), (y::Bottle{"name", "ball"}));
    EXPECT_EQ(ball[1].as_list()[0].as_string(), "left");
    const y::Bottle& box = ball[1].as_list()[1].as_list();
    const auto& blob = lines[i]["filters"]["ball"]["left"]["blobs"].at(0);
    ASSERT_EQ(box.size(), 5u);
    EXPECT_NEAR(box[0].to_number(), blob["cx"].get<double>(), 1e-3);
    EXPECT_NEAR(box[1].to_number(), blob["cy"].get<double>(), 1e-3);
    EXPECT_EQ(box[2].to_integer(), blob["w"].get<int>());
    EXPECT_EQ(box[3].to_integer(), blob["h"].get<int>());
    EXPECT_EQ(box[4].to_integer(), blob["area"].get<int>());
    EXPECT_NEAR(ball[2].as_list()[1].to_number(), frames[i].tx, 1e-5);
  }
  EXPECT_TRUE(reader.closed_by_peer());  // icv-run closed its port at exit
  EXPECT_EQ(ns.port_of("/icv/detections:o"), 0);
  EXPECT_EQ(ns.port_of("/icv/icub/cam/left:i"), 0);

  // The live source's own counters reach --stats: every frame, one connection, and as dropped
  // exactly the gaps in the recorded sequence numbers.
  std::int64_t gaps = 0;
  for (std::size_t i = 1; i < frames.size(); ++i)
    gaps += std::max<std::int64_t>(0, frames[i].seq - frames[i - 1].seq - 1);
  const auto stats = nlohmann::json::parse(std::ifstream(dir / "stats.json"));
  const auto& source = stats["input"]["source"];
  EXPECT_EQ(source["frames"], 6) << stats.dump();
  EXPECT_EQ(source["messages"], 6);
  EXPECT_EQ(source["connections"], 1);
  EXPECT_EQ(source["dropped"], gaps);
  EXPECT_EQ(source["malformed"], 0);
}

y::Port make_port(const yarp_test::FakeNameServer& ns, const std::string& name) {
  y::PortOptions o;
  o.name = name;
  o.server = {"127.0.0.1", ns.port()};
  return y::Port(o);
}

y::Bottle numbers(const std::vector<double>& values) {
  y::Bottle b;
  for (const double v : values) b.push_back(v);
  return b;
}

// Writes one message to `port`'s single reader and waits for its acknowledgement.
void write_acked(y::Port& port, const y::Bytes& message) {
  const auto before = port.stats().messages_out;
  port.write(message);
  if (!eventually([&] { return port.stats().messages_out > before; }, 240s)) {
    throw std::runtime_error(port.name() + ": not acknowledged");
  }
}

TEST(IcvRunYarp, LiveEncoderPortsPairEachStereoFrameWithTheNearestReading) {
  // The head turns a little every frame; each frame's true pose is the reading stamped with the
  // frame's time, and a decoy reading 15 ms later holds another pose: localising with the decoy
  // would put the ball centimetres away.
  const yarp_test::Watchdog watchdog(std::chrono::seconds{400});
  namespace geo = icv::geometry;
  icv_test::TempDir dir;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  std::ofstream(dir / "icubEyes.ini") << kTestCamerasIni;
  const auto cameras = geo::read_icub_eyes_ini(dir / "icubEyes.ini").scaled_to(640, 480);
  const geo::EyeKinematics kinematics(geo::HeadVersion::v2);
  const std::vector<double> torso{5.0, 0.0, 10.0};
  const int n = 5;
  const double t0 = 1797187600.0;
  std::vector<double> times;
  std::vector<std::vector<double>> heads;
  std::vector<Eigen::Vector3d> truth;
  std::vector<std::pair<cv::Mat, cv::Mat>> images;
  for (int i = 0; i < n; ++i) {
    times.push_back(t0 + i / 30.0);
    heads.push_back({-20.0, 0.0, 5.0 + 2.0 * i, -10.0, 3.0, 8.0});
    const geo::StereoView view(kinematics, cameras, torso, heads.back());
    const Eigen::Vector3d p =
        view.pose(geo::Eye::left).translation() + Eigen::Vector3d(-0.42, -0.06 + 0.02 * i, -0.18);
    truth.push_back(p);
    std::pair<cv::Mat, cv::Mat> pair;
    for (const auto eye : {geo::Eye::left, geo::Eye::right}) {
      cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(30, 30, 30));
      const auto px = view.project(eye, p);
      ASSERT_TRUE(px && cameras.left.contains(*px));
      cv::circle(frame, cv::Point(cvRound(px->x() * 16), cvRound(px->y() * 16)), 7 * 16,
                 cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_8, 4);
      (eye == geo::Eye::left ? pair.first : pair.second) = frame;
    }
    images.push_back(pair);
  }
  yarp_test::FakeNameServer ns;
  y::Port left = make_port(ns, "/icub/cam/left"), right = make_port(ns, "/icub/cam/right");
  y::Port head = make_port(ns, "/icub/head/state:o"), torso_port = make_port(ns, "/icub/torso/state:o");
  auto run = std::async(std::launch::async, [&] {
    return icv_test::run_program(
        "/usr/bin/timeout",
        "300 " + q((icv_test::bin_dir() / "icv-run").string()) + " --filter ball=" + q(dir / "GreenBall.cpp") +
            " --cache " + q(dir / "cache") + " --yarp-server " + ns.address() +
            " --left yarp:/icub/cam/left --right yarp:/icub/cam/right --localiser geometric --calibration " +
            q(dir / "icubEyes.ini") +
            " --encoders yarp:/icub/head/state:o,yarp:/icub/torso/state:o --publish yarp:/icv/detections:o"
            " --detections - --max-frames " +
            std::to_string(n),
        dir);
  });
  // icv-run opens the cameras, then each encoder port (waiting for its first reading), then
  // the published port.
  for (auto [port, readings] : {std::pair{&head, 0}, std::pair{&torso_port, 1}}) {
    ASSERT_TRUE(eventually([&] { return port->output_count() == 1; }, 240s)) << run.get().err;
    for (int i = 0; i < n; ++i) {
      const auto& values = readings == 0 ? heads[static_cast<std::size_t>(i)] : torso;
      std::vector<double> decoy = values;
      decoy[readings == 0 ? 2 : 0] += 10.0;  // neck yaw, or torso yaw
      write_acked(*port, y::encode_bottle_message(numbers(values),
                                                  y::Envelope{2 * i, times[static_cast<std::size_t>(i)]}));
      write_acked(*port,
                  y::encode_bottle_message(
                      numbers(decoy), y::Envelope{2 * i + 1, times[static_cast<std::size_t>(i)] + 0.015}));
    }
  }
  ASSERT_TRUE(eventually([&] { return ns.port_of("/icv/detections:o") > 0; }, 240s)) << run.get().err;
  ASSERT_EQ(left.output_count(), 1u);
  ASSERT_EQ(right.output_count(), 1u);
  yarp_test::RawListener listener;
  ns.add("/reader", listener.port());
  yarp_test::RawSocket reader;
  y::StreamDecoder d(y::StreamDecoder::Start::handshake);
  yarp_test::Bytes pending;
  {
    yarp_test::PeerThread accept([&] {
      reader = listener.accept();
      EXPECT_EQ(yarp_test::next_event(reader, d, pending), E::handshake);
      reader.send(yarp_test::yarp_number(listener.port()));
    });
    yarp_test::admin(ns.port_of("/icv/detections:o"), "[add] \"tcp://reader\"");
  }
  for (int i = 0; i < n; ++i) {
    const y::Envelope stamp{i, times[static_cast<std::size_t>(i)]};
    write_acked(left, y::encode_image_message(images[static_cast<std::size_t>(i)].first, stamp));
    write_acked(right, y::encode_image_message(images[static_cast<std::size_t>(i)].second, stamp));
    // This frame's detections; when they do not come, icv-run's own account says why.
    E event = E::none;
    try {
      event = yarp_test::next_event(reader, d, pending);
    } catch (const std::exception& e) {
      FAIL() << "frame " << i << ": " << e.what() << "\nicv-run: " << run.get().err;
    }
    ASSERT_EQ(event, E::message);
    reader.send(yarp_test::yarp_number(0));
  }
  const auto r = run.get();
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(n)) << r.err;
  for (int i = 0; i < n; ++i) {
    const auto& loc = lines[static_cast<std::size_t>(i)]["localisation"]["ball"];
    ASSERT_TRUE(loc.contains("x")) << loc.dump();
    const Eigen::Vector3d got(loc["x"].get<double>(), loc["y"].get<double>(), loc["z"].get<double>());
    EXPECT_LT((got - truth[static_cast<std::size_t>(i)]).norm(), 0.01) << "frame " << i << ": " << loc.dump();
  }
}

TEST(IcvRunYarp, BadYarpFlagsAreInputErrors) {
  icv_test::TempDir dir;
  std::ofstream(dir / "GreenBall.cpp") << kGreenBallCpp;
  yarp_test::FakeNameServer ns;
  const std::string filter = " --filter ball=" + q(dir / "GreenBall.cpp") + " --cache " + q(dir / "cache");
  auto r = icv_test::run_tool("icv-run", filter + " --source yarp:icub --quiet", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--source source 'yarp:icub': yarp needs a port name, yarp:/PORT"), std::string::npos)
      << r.err;
  r = icv_test::run_tool("icv-run", filter + " --source yarp:/icub/cam/left --yarp-server nowhere --quiet",
                         dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'nowhere': no port"), std::string::npos) << r.err;
  // No camera registered: the lookups are retried, then given up.
  r = icv_test::run_tool(
      "icv-run",
      filter + " --source yarp:/icub/cam/left --yarp-server " + ns.address() + " --reconnect 1 --quiet", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/icub/cam/left is not registered with the name server"), std::string::npos) << r.err;
  fs::create_directories(dir.path() / "frames");
  cv::imwrite(dir / "frames/0.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 200, 0)));
  r = icv_test::run_tool("icv-run",
                         filter + " --source dir:" + q(dir / "frames") + " --publish /icv/out --quiet", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--publish '/icv/out': expected yarp:/PORT"), std::string::npos) << r.err;
}

}  // namespace
