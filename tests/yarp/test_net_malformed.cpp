// Malformed input through real sockets: oversized lengths, garbage and broken images close the
// connection they came on with a logged reason, the process goes on, and the source is
// reconnected with back-off; a camera that goes away and comes back on another port is found
// again, and the frames it numbered meanwhile are counted as dropped.
#include <gtest/gtest.h>

#include <cstring>

#include "icv/hw/yarp/image_source.hpp"
#include "icv/hw/yarp/port.hpp"
#include "yarp_peer.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using yarp_test::FakeNameServer;
using yarp_test::PeerThread;
using yarp_test::RawListener;
using yarp_test::RawSocket;
using Kind = icv::hw::ReadResult::Kind;
using namespace std::chrono_literals;

struct Log {
  std::mutex mutex;
  std::vector<std::string> lines;
  std::function<void(const std::string&)> sink() {
    return [this](const std::string& l) {
      std::lock_guard lock(mutex);
      lines.push_back(l);
    };
  }
  int count(const std::string& part) {
    std::lock_guard lock(mutex);
    int n = 0;
    for (const auto& l : lines) n += l.find(part) != std::string::npos ? 1 : 0;
    return n;
  }
  std::string all() {
    std::lock_guard lock(mutex);
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    return out;
  }
};

// A 4x2 test frame whose pixel (0,0) holds `tag`.
cv::Mat frame_tagged(std::uint8_t tag) {
  cv::Mat m(2, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  m.at<cv::Vec3b>(0, 0) = cv::Vec3b(tag, tag, tag);
  return m;
}

// Accepts the reversed connection of the client: header, reply, 'r', ack.
RawSocket accept_reversed(RawListener& camera) {
  RawSocket c = camera.accept();
  c.receive(8);  // YA e4 1e .. RP
  const Bytes len = c.receive(4);
  c.receive(yarp_test::le32u(len.data()));
  c.send(yarp_test::yarp_number(camera.port()));
  EXPECT_EQ(c.receive(34), y::encode_command_message('r'));
  c.send(yarp_test::yarp_number(0));
  return c;
}

y::ImageSourceOptions reversed_options(const FakeNameServer& ns, Log& log) {
  y::ImageSourceOptions o;
  o.input.source = "/icub/cam/left";
  o.input.local_name = "/icv/left:i";
  o.input.server = {"127.0.0.1", ns.port()};
  o.input.connect = y::InputOptions::Connect::reverse;
  o.input.initial_backoff = 10ms;
  o.input.max_backoff = 40ms;
  o.input.timeout = 1000ms;
  o.input.log = log.sink();
  return o;
}

TEST(YarpMalformedNet, EachMalformedMessageClosesItsConnectionAndTheSourceReconnects) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  RawListener camera;
  ns.add("/icub/cam/left", camera.port());
  Log log;
  const Bytes good = y::encode_image_message(frame_tagged(7), y::Envelope{10, 1797187600.5});
  // The image Bottle starts after the index (34 bytes) and the command block.
  const std::size_t body_at = 34 + yarp_test::le32u(good.data() + 18);
  PeerThread peer([&] {
    {
      // 1. A block length of 2^31-1: refused before anything is allocated for it.
      RawSocket c = accept_reversed(camera);
      Bytes huge = good;
      const std::int32_t big = 0x7fffffff;
      std::memcpy(huge.data() + 18, &big, 4);
      c.send(huge);
      EXPECT_TRUE(c.closed_by_peer());
    }
    {
      // 2. Garbage where a message index should be.
      RawSocket c = accept_reversed(camera);
      c.send(std::string("GARBAGE! not a YARP message at all"));
      EXPECT_TRUE(c.closed_by_peer());
    }
    {
      // 3. A well-framed image whose header says more pixels than it carries.
      RawSocket c = accept_reversed(camera);
      Bytes broken = good;
      const std::size_t img_size_at = body_at + 36;
      const std::int32_t wrong = 9999;
      std::memcpy(broken.data() + img_size_at, &wrong, 4);
      c.send(broken);
      EXPECT_EQ(c.receive(8), yarp_test::yarp_number(0));  // acknowledged, then closed
      EXPECT_TRUE(c.closed_by_peer());
    }
    {
      // 4. Well-formed, but not usable as frames: a Bottle, then an unsupported pixel code; the
      // connection stays, and the good frame after them arrives.
      RawSocket c = accept_reversed(camera);
      c.send(y::encode_bottle_message(y::Bottle{"not", "an", "image"}));
      EXPECT_EQ(c.receive(8), yarp_test::yarp_number(0));
      Bytes yuv = good;
      std::memcpy(yuv.data() + body_at + 20, "yuvc", 4);
      c.send(yuv);
      EXPECT_EQ(c.receive(8), yarp_test::yarp_number(0));
      c.send(good);
      EXPECT_EQ(c.receive(8), yarp_test::yarp_number(0));
      EXPECT_TRUE(c.closed_by_peer());  // when the client goes
    }
  });
  {
    y::ImageSource source("yarp:/icub/cam/left", reversed_options(ns, log));
    std::vector<std::string> skipped;
    icv::hw::ReadResult r;
    for (int i = 0; i < 5 && (r = source.next()).kind == Kind::Skipped; ++i) skipped.push_back(r.reason);
    ASSERT_EQ(r.kind, Kind::Frame) << log.all();
    EXPECT_EQ(r.frame.image.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 7, 7));
    EXPECT_EQ(r.frame.sequence, 10);
    ASSERT_EQ(skipped.size(), 2u);
    EXPECT_NE(skipped[0].find("is not an image"), std::string::npos) << skipped[0];
    EXPECT_NE(skipped[1].find("unsupported pixel code 'yuvc'"), std::string::npos) << skipped[1];
    const auto stats = source.stats();
    EXPECT_EQ(stats.input.malformed, 3);
    EXPECT_EQ(stats.input.connections, 4);
    EXPECT_EQ(stats.skipped, 2);
  }
  peer.join();
  EXPECT_EQ(log.count("malformed message"), 3) << log.all();
  EXPECT_EQ(log.count("bytes over the limit 67108864"), 1) << log.all();
  EXPECT_EQ(log.count("expected a message index or an ack"), 1) << log.all();
  EXPECT_EQ(log.count("imgSize says 9999"), 1) << log.all();
  // A connection that delivered nothing counts as a failed attempt: 1, 2, then 1 again.
  EXPECT_EQ(log.count("reconnect attempt"), 3) << log.all();
  EXPECT_EQ(log.count("reconnect attempt 2 of 10"), 1) << log.all();
}

TEST(YarpMalformedNet, GarbageAndOversizedHeadersAreRefusedAndThePortGoesOn) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  Log log;
  std::atomic<int> received{0};
  y::PortOptions o;
  o.name = "/icv/port";
  o.server = {"127.0.0.1", ns.port()};
  o.log = log.sink();
  y::Port port(o, [&](const y::Payload&, const std::string&) { ++received; });
  const int p = port.address().port;
  {
    RawSocket c = RawSocket::connect(p);
    c.send(std::string("GET / HTTP/1.0\r\n\r\n"));
    EXPECT_TRUE(c.closed_by_peer());
  }
  {
    RawSocket c = RawSocket::connect(p);
    Bytes header = {'Y', 'A', 0xe4, 0x1e, 0, 0, 'R', 'P', 0xff, 0xff, 0xff, 0x7f};  // a 2 GiB sender name
    c.send(header);
    EXPECT_TRUE(c.closed_by_peer());
  }
  {
    RawSocket c = RawSocket::connect(p);
    c.send(std::string("CONNACK admin\r\na\r\n[add] (unbalanced\r\n"));
    EXPECT_EQ(c.receive_until("\r\n"), "Welcome admin\r\n");
    EXPECT_TRUE(c.closed_by_peer());
  }
  // Still a working port.
  RawSocket w = RawSocket::connect(p);
  w.send(yarp_test::tcp_header("/writer"));
  EXPECT_EQ(w.receive(8), yarp_test::yarp_number(p));
  w.send(y::encode_bottle_message(y::Bottle{1}));
  EXPECT_EQ(w.receive(8), yarp_test::yarp_number(0));
  EXPECT_TRUE(yarp_test::eventually([&] { return received.load() == 1; }));  // acked, then handled
  EXPECT_EQ(received.load(), 1);
  // (A connection is closed before the reason is logged: the log may come a little later.)
  yarp_test::eventually(
      [&] { return log.count("refused a connection") >= 2 && log.count("closing the admin") >= 1; });
  EXPECT_EQ(log.count("refused a connection"), 2) << log.all();
  EXPECT_EQ(log.count("sender name length 2147483647"), 1) << log.all();
  EXPECT_EQ(log.count("closing the admin connection from admin: malformed"), 1) << log.all();
}

TEST(YarpMalformedNet, ACameraThatGoesAwayIsFoundAgainAndItsMissedFramesAreCounted) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  Log log;
  y::PortOptions camera_options;
  camera_options.name = "/icub/cam/left";
  camera_options.server = {"127.0.0.1", ns.port()};
  auto camera = std::make_unique<y::Port>(camera_options);
  y::ImageSourceOptions o;
  o.input.source = "/icub/cam/left";
  o.input.local_name = "/icv/icub/cam/left:i";
  o.input.server = {"127.0.0.1", ns.port()};
  o.input.initial_backoff = 10ms;
  o.input.max_backoff = 40ms;
  o.input.log = log.sink();
  y::ImageSource source("yarp:/icub/cam/left", o);
  const auto send = [&](y::Port& cam, std::int64_t seq) {
    ASSERT_EQ(cam.output_count(), 1u);  // connected once the source's [add] answer came back
    const std::int64_t before = cam.stats().messages_out;
    cam.write(y::encode_image_message(frame_tagged(static_cast<std::uint8_t>(seq)),
                                      y::Envelope{seq, 100.0 + static_cast<double>(seq)}));
    ASSERT_TRUE(yarp_test::eventually([&] { return cam.stats().messages_out > before; }));
  };
  for (std::int64_t seq : {0, 1}) {
    send(*camera, seq);
    const auto r = source.next();
    ASSERT_EQ(r.kind, Kind::Frame);
    EXPECT_EQ(r.frame.sequence, seq);
  }
  camera.reset();  // the camera process is gone (its name unregistered)
  ASSERT_TRUE(yarp_test::eventually([&] { return source.stats().input.failed_attempts >= 2; })) << log.all();
  // It comes back, on another port, having numbered frames 2..6 while we were apart.
  camera = std::make_unique<y::Port>(camera_options);
  ASSERT_TRUE(yarp_test::eventually([&] { return camera->output_count() == 1; })) << log.all();
  ASSERT_EQ(camera->output_count(), 1u) << log.all();
  for (std::int64_t seq : {7, 8}) {
    send(*camera, seq);
    const auto r = source.next();
    ASSERT_EQ(r.kind, Kind::Frame);
    EXPECT_EQ(r.frame.sequence, seq);
    EXPECT_EQ(r.frame.image.at<cv::Vec3b>(0, 0)[0], seq);
  }
  const auto s = source.stats();
  EXPECT_EQ(s.input.dropped, 5);
  EXPECT_EQ(s.input.connections, 2);
  EXPECT_GE(s.input.failed_attempts, 2);
  EXPECT_GE(log.count("stream lost, reconnect attempt 1 of 10"), 1) << log.all();
  EXPECT_GE(log.count("is not registered with the name server"), 1) << log.all();
}

TEST(YarpMalformedNet, NoNameServerIsAnErrorNamingIt) {
  const yarp_test::Watchdog watchdog;
  int dead = 0;  // a port nobody listens on any more
  {
    RawListener closed;
    dead = closed.port();
  }
  y::ImageSourceOptions o;
  o.input.source = "/icub/cam/left";
  o.input.local_name = "/icv/left:i";
  o.input.server = {"127.0.0.1", dead};
  o.input.timeout = 300ms;
  try {
    // add: registering our port needs the name server at once
    y::ImageSource source("yarp:/icub/cam/left", o);
    ADD_FAILURE() << "opened without a name server";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_NE(
        std::string(e.what()).find("yarp:/icub/cam/left: name server 127.0.0.1:" + std::to_string(dead)),
        std::string::npos)
        << e.what();
  }
  // reverse: the lookups are retried with back-off, then given up
  o.input.connect = y::InputOptions::Connect::reverse;
  o.input.max_reconnects = 2;
  o.input.initial_backoff = 10ms;
  try {
    y::ImageSource source("yarp:/icub/cam/left", o);
    ADD_FAILURE() << "opened without a name server";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect: name server 127.0.0.1:"), std::string::npos)
        << e.what();
  }
}

}  // namespace
