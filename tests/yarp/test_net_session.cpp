// The client through real sockets against peers that replay the recorded session
// (loopback-session.pcap, YARP 3.12 programs): the bytes the client sends are compared with what
// the YARP programs sent, and the peers answer with what YARP answered. Ports differ (the peers
// listen on ephemeral ports); where a reply carries a port number, the structure is checked.
#include <gtest/gtest.h>

#include <atomic>
#include <charconv>

#include "icv/hw/yarp/image_source.hpp"
#include "icv/hw/yarp/name_server.hpp"
#include "icv/hw/yarp/port.hpp"
#include "yarp_peer.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using yarp_test::FakeNameServer;
using yarp_test::PeerThread;
using yarp_test::RawListener;
using yarp_test::RawSocket;
using yarp_test::slice;
using namespace std::chrono_literals;

class YarpReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = icv_test::dataset_path(yarp_test::kWireSample);
    if (dir.empty()) GTEST_SKIP() << "dataset ../shared/datasets/yarp-wire-sample is absent";
    dir_ = dir;
    streams_ = yarp_test::read_pcap(dir / "loopback-session.pcap");
  }
  const Bytes& s(const std::string& from, const std::string& to) const {
    return yarp_test::stream_bytes(streams_, from, to);
  }
  std::string first_line(const std::string& from, const std::string& to) const {
    const std::string t = yarp_test::text_of(s(from, to));
    return t.substr(0, t.find('\n') + 1);
  }
  // Waits until `counter` reaches `n` (the test thread took a frame).
  static void await(const std::atomic<int>& counter, int n) {
    if (!yarp_test::eventually([&] { return counter.load() >= n; }))
      throw std::runtime_error("the client did not take frame " + std::to_string(n));
  }
  // The frame a recorded 5x2 image message carries, in BGR, and its envelope.
  static void expect_recorded_frame(const icv::hw::ReadResult& r, const Bytes& message) {
    ASSERT_EQ(r.kind, icv::hw::ReadResult::Kind::Frame) << r.reason;
    ASSERT_EQ(r.frame.image.size(), cv::Size(5, 2));
    ASSERT_EQ(r.frame.image.type(), CV_8UC3);
    const std::size_t pixels = 34 + 29 + 60;  // index, command + envelope, image header
    for (int row = 0; row < 2; ++row) {
      for (int x = 0; x < 5; ++x) {
        const std::uint8_t* p = message.data() + pixels + 16 * row + 3 * x;  // rows padded to 16
        EXPECT_EQ(r.frame.image.at<cv::Vec3b>(row, x), cv::Vec3b(p[2], p[1], p[0])) << row << "," << x;
      }
    }
    const std::string envelope(message.begin() + 34 + 10, message.begin() + 34 + 28);  // "0 1797187543.71042"
    const auto space = envelope.find(' ');
    std::int64_t seq = -1;
    double t = 0;
    std::from_chars(envelope.data(), envelope.data() + space, seq);
    std::from_chars(envelope.data() + space + 1, envelope.data() + envelope.size(), t);
    EXPECT_EQ(r.frame.sequence, seq);
    EXPECT_EQ(r.frame.timestamp, t);
  }

  std::filesystem::path dir_;
  std::vector<yarp_test::Stream> streams_;
};

TEST_F(YarpReplay, ThePcapHoldsTheDumpedStreams) {
  const yarp_test::Watchdog watchdog;
  const auto dumped = yarp_test::parse_session(dir_ / "loopback-session.decoded.txt");
  ASSERT_EQ(dumped.size(), streams_.size());
  for (std::size_t i = 0; i < dumped.size(); ++i) {
    EXPECT_EQ(dumped[i].from, streams_[i].from);
    EXPECT_EQ(dumped[i].connection, streams_[i].connection);
    if (!dumped[i].truncated) {
      EXPECT_EQ(dumped[i].bytes, streams_[i].bytes) << dumped[i].from << " -> " << dumped[i].to;
    }
  }
  // The one the dump cut: yarpserver's answer to "list", whole in the pcap.
  const auto all = y::parse_registrations(yarp_test::text_of(s("10000", "56864")));
  EXPECT_GE(all.size(), 9u);
  EXPECT_EQ(all.front().name, "/icub/cam/left");
  EXPECT_EQ(all.front().address, (y::Endpoint{"127.0.0.1", 10003}));
}

TEST_F(YarpReplay, TheFakeNameServerAnswersAsYarpserverDid) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  const auto check = [&](const std::string& client, const std::string& register_port_of) {
    const std::string request = yarp_test::text_of(s(client, "10000"));
    std::string command = request.substr(12);  // after "NAME_SERVER "
    command = command.substr(0, command.find_first_of("\r\n"));
    const auto space = command.find(' ');
    const std::string name = command.substr(space + 1);
    if (!register_port_of.empty()) ns.add(name, std::stoi(register_port_of));
    EXPECT_EQ(ns.answer(command), yarp_test::text_of(s("10000", client))) << request;
  };
  check("45458", "10003");  // query /icub/cam/left
  check("45468", "");       // query /r, not registered yet
  check("45516", "");       // announce /r
  check("45580", "");       // unregister /r
}

TEST_F(YarpReplay, NameClientRequestsAreTheRecordedBytes) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  ns.add("/icub/cam/left", 10003);
  y::NameClient names({"127.0.0.1", ns.port()}, 2000ms);
  const auto left = names.query("/icub/cam/left");
  ASSERT_TRUE(left);
  EXPECT_EQ(left->address, (y::Endpoint{"127.0.0.1", 10003}));
  EXPECT_EQ(left->carrier, "tcp");
  EXPECT_FALSE(names.query("/r"));
  names.announce("/r", "127.0.0.1");
  names.unregister("/r");
  EXPECT_TRUE(ns.got(first_line("45458", "10000")));  // NAME_SERVER query /icub/cam/left
  EXPECT_TRUE(ns.got(first_line("45468", "10000")));  // NAME_SERVER query /r
  EXPECT_TRUE(ns.got(first_line("45516", "10000")));  // NAME_SERVER announce /r
  EXPECT_TRUE(ns.got(first_line("45580", "10000")));  // NAME_SERVER unregister /r
  EXPECT_EQ(names.local_host(), "127.0.0.1");
}

TEST_F(YarpReplay, ReversedConnectionReplaysTheIndependentClient) {
  const yarp_test::Watchdog watchdog;
  // Step C: connect to the camera as /icvpy/reader, 'r', then three images, each acknowledged.
  const Bytes& up = s("53784", "10007");
  const Bytes& down = s("10007", "53784");
  FakeNameServer ns;
  RawListener camera;
  ns.add("/icub/cam/tiny", camera.port());
  std::atomic<int> taken{0};
  PeerThread peer([&] {
    RawSocket c = camera.accept();
    EXPECT_EQ(c.receive(26), slice(up, 0, 26));   // the header, byte for byte
    c.send(slice(down, 0, 8));                    // the camera's port number
    EXPECT_EQ(c.receive(34), slice(up, 26, 34));  // the 'r' message
    c.send(slice(down, 8, 8));                    // its ack
    for (int k = 0; k < 3; ++k) {
      await(taken, k);
      c.send(slice(down, 16 + 155 * static_cast<std::size_t>(k), 155));
      // The capture has the first two acks (the client left before the third).
      EXPECT_EQ(c.receive(8),
                k < 2 ? slice(up, 60 + 8 * static_cast<std::size_t>(k), 8) : yarp_test::yarp_number(0));
    }
    EXPECT_TRUE(c.closed_by_peer());
  });
  {
    y::ImageSourceOptions o;
    o.input.source = "/icub/cam/tiny";
    o.input.local_name = "/icvpy/reader";
    o.input.server = {"127.0.0.1", ns.port()};
    o.input.connect = y::InputOptions::Connect::reverse;
    y::ImageSource source("yarp:/icub/cam/tiny", o);
    for (int k = 0; k < 3; ++k) {
      const auto r = source.next();
      expect_recorded_frame(r, slice(down, 16 + 155 * static_cast<std::size_t>(k), 155));
      ++taken;
    }
    EXPECT_EQ(source.stats().input.dropped, 0);  // sequences 4, 5, 6
    EXPECT_EQ(source.stats().input.connections, 1);
  }
  peer.join();
  EXPECT_TRUE(ns.got(first_line("45588", "10000")));  // NAME_SERVER query /icub/cam/tiny
  EXPECT_FALSE(ns.got("NAME_SERVER register /icvpy/reader tcp 127.0.0.1"));  // not registered in this mode
}

TEST_F(YarpReplay, AddedConnectionReplaysYarpRead) {
  const yarp_test::Watchdog watchdog;
  // Step B: register /r, [add] "tcp://r" to the camera's admin, the camera connects back and
  // streams four images; at exit [del] "/r" and unregister.
  const Bytes& add_req = s("53756", "10007");
  const Bytes& add_rep = s("10007", "53756");
  const Bytes& del_req = s("53766", "10007");
  const Bytes& del_rep = s("10007", "53766");
  const Bytes& data = s("40748", "10010");
  const Bytes& acks = s("10010", "40748");
  FakeNameServer ns;
  RawListener camera;
  ns.add("/icub/cam/tiny", camera.port());
  std::atomic<int> taken{0};
  PeerThread peer([&] {
    RawSocket a = camera.accept();
    EXPECT_EQ(a.receive(15), slice(add_req, 0, 15));                                     // CONNACK admin
    a.send(slice(add_rep, 0, 15));                                                       // Welcome admin
    EXPECT_EQ(a.receive(add_req.size() - 15), slice(add_req, 15, add_req.size() - 15));  // a, [add] "tcp://r"
    // As the camera did: look /r up, connect, then answer the [add].
    RawSocket q = RawSocket::connect(ns.port());
    q.send(std::string("NAME_SERVER query /r\n"));
    const std::string reply = q.receive_until(FakeNameServer::kEnd);
    const auto r = y::parse_registrations(reply);
    if (r.size() != 1) throw std::runtime_error("/r is not registered: " + reply);
    RawSocket d = RawSocket::connect(r[0].address.port);
    d.send(slice(data, 0, 27));  // the camera's header
    EXPECT_EQ(d.receive(8), yarp_test::yarp_number(r[0].address.port));
    a.send(slice(add_rep, 15, add_rep.size() - 15));  // 0 "Added connection ..." <ACK>
    for (int k = 0; k < 4; ++k) {
      await(taken, k);
      d.send(slice(data, 27 + 155 * static_cast<std::size_t>(k), 155));
      EXPECT_EQ(d.receive(8), slice(acks, 8 + 8 * static_cast<std::size_t>(k), 8));
    }
    RawSocket del = camera.accept();
    EXPECT_EQ(del.receive(15), slice(del_req, 0, 15));
    del.send(slice(del_rep, 0, 15));
    EXPECT_EQ(del.receive(del_req.size() - 15), slice(del_req, 15, del_req.size() - 15));  // [del] "/r"
    del.send(slice(del_rep, 15, del_rep.size() - 15));
    EXPECT_TRUE(d.closed_by_peer());
  });
  {
    y::ImageSourceOptions o;
    o.input.source = "/icub/cam/tiny";
    o.input.local_name = "/r";
    o.input.server = {"127.0.0.1", ns.port()};
    y::ImageSource source("yarp:/icub/cam/tiny", o);
    EXPECT_GT(ns.port_of("/r"), 0);
    for (int k = 0; k < 4; ++k) {
      expect_recorded_frame(source.next(), slice(data, 27 + 155 * static_cast<std::size_t>(k), 155));
      ++taken;
    }
    EXPECT_EQ(source.stats().input.messages, 4);
    EXPECT_EQ(source.stats().buffers_allocated, 1);  // each frame was released before the next came
  }
  peer.join();
  EXPECT_TRUE(ns.got(first_line("45530", "10000")));  // NAME_SERVER query /icub/cam/tiny
  EXPECT_TRUE(ns.got(first_line("45580", "10000")));  // NAME_SERVER unregister /r
  EXPECT_EQ(ns.port_of("/r"), 0);
}

TEST_F(YarpReplay, OutputPortReplaysYarpWrite) {
  const yarp_test::Watchdog watchdog;
  // Step D/E from the writer's side: our port is /w; the admin commands are yarp's, the reader
  // /det answers as it did, and the message written is bottle-msg-detections.bin.
  const Bytes& list_req = s("43820", "10012");
  const Bytes& list_rep = s("10012", "43820");
  const Bytes& add_req = s("43824", "10012");
  const Bytes& add_rep = s("10012", "43824");
  const Bytes& back = s("10011", "58742");
  const Bytes sample = yarp_test::read_bytes(dir_ / "bottle-msg-detections.bin");
  const auto admin = [&](int port, const Bytes& request, const Bytes& reply) {
    RawSocket a = RawSocket::connect(port);
    a.send(slice(request, 0, 15));
    EXPECT_EQ(a.receive(15), slice(reply, 0, 15));  // Welcome admin
    a.send(slice(request, 15, request.size() - 15));
    return a;
  };
  FakeNameServer ns;
  RawListener det;
  ns.add("/det", det.port());
  y::PortOptions po;
  po.name = "/w";
  po.server = {"127.0.0.1", ns.port()};
  y::Port w(po);
  const int port = w.address().port;
  EXPECT_EQ(ns.port_of("/w"), port);
  {
    RawSocket a = admin(port, list_req, list_rep);  // [list] [out] "/det": nothing yet
    EXPECT_EQ(a.receive(list_rep.size() - 15), slice(list_rep, 15, list_rep.size() - 15));
  }
  RawSocket reader;
  PeerThread accept_reader([&] {
    reader = det.accept();
    EXPECT_EQ(reader.receive(15), slice(s("58732", "10011"), 0, 15));  // YA e4 1e .. "/w"
    reader.send(slice(back, 0, 8));
  });
  {
    RawSocket a = admin(port, add_req, add_rep);  // [add] "tcp://det"
    EXPECT_EQ(a.receive(add_rep.size() - 15), slice(add_rep, 15, add_rep.size() - 15));
  }
  accept_reader.join();
  EXPECT_TRUE(ns.got(first_line("39942", "10000")));  // NAME_SERVER query /det
  ASSERT_EQ(w.output_count(), 1u);
  const Bytes payload = slice(sample, 30, sample.size() - 30);
  const y::Payload p = y::parse_payload(payload);
  w.write(y::decode_bottle(p.body));
  EXPECT_EQ(reader.receive(sample.size()), sample);  // byte for byte what yarp read accepted
  reader.send(slice(back, 8, 8));
  // Counted once the writer has read the ack: before the [del] below closes the connection.
  EXPECT_TRUE(yarp_test::eventually([&] { return w.stats().messages_out == 1; }));
  {
    RawSocket a = admin(port, list_req, list_rep);
    EXPECT_EQ(a.receive_until("<ACK>\r\n"), "(from \"/w\") (to \"/det\") (carrier tcp)\r\n<ACK>\r\n");
  }
  {
    RawSocket a = RawSocket::connect(port);
    a.send(std::string("CONNACK admin\r\na\r\n[del] \"/det\"\r\n"));
    EXPECT_EQ(a.receive_until("<ACK>\r\n"),
              "Welcome admin\r\n0 \"Removed connection from /w to /det\\r\\n\"\r\n<ACK>\r\n");
  }
  EXPECT_TRUE(reader.closed_by_peer());
  EXPECT_TRUE(yarp_test::eventually([&] { return w.output_count() == 0; }));
  EXPECT_EQ(w.stats().messages_out, 1);
}

}  // namespace
