// The whole recorded session (loopback-session.decoded.txt): each TCP stream reassembled from the
// hex dump and fed to the incremental decoder in random-sized chunks finds the handshakes, the 'r'
// command, the acks and every image and Bottle message, in order, with the right contents.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/stream.hpp"
#include "icv/hw/yarp/wire.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using yarp_test::Event;
using yarp_test::Stream;
using E = y::StreamDecoder::Event;
using Start = y::StreamDecoder::Start;

class YarpSession : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = icv_test::dataset_path(yarp_test::kWireSample);
    if (dir.empty()) GTEST_SKIP() << "dataset ../shared/datasets/yarp-wire-sample is absent";
    streams_ = yarp_test::parse_session(dir / "loopback-session.decoded.txt");
    sample_5x2_ = yarp_test::read_bytes(dir / "image-msg-5x2-rgb.bin");
    sample_detections_ = yarp_test::read_bytes(dir / "bottle-msg-detections.bin");
  }

  // The stream from `from` to `to` (ports) of the connection that carries `first` bytes first.
  const Stream& find(const std::string& from, const std::string& to) const {
    for (const Stream& s : streams_) {
      if (s.from == from && s.to == to && !s.bytes.empty()) return s;
    }
    ADD_FAILURE() << "no stream " << from << " -> " << to;
    return streams_.front();
  }

  // Decodes both directions of a connection, with several chunkings that must all agree.
  std::pair<std::vector<Event>, std::vector<Event>> decode(const std::string& initiator,
                                                           const std::string& receiver) {
    const Stream& out = find(initiator, receiver);
    const Stream& back = find(receiver, initiator);
    EXPECT_EQ(out.connection, back.connection);
    std::vector<Event> first_out, first_back;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      y::StreamDecoder a(Start::handshake), b(Start::reply);
      const std::size_t max_chunk = seed == 1 ? 1 : seed * 23;  // byte by byte, then larger chunks
      auto ea = yarp_test::decode_chunked(a, out.bytes, seed, max_chunk);
      auto eb = yarp_test::decode_chunked(b, back.bytes, seed + 100, max_chunk);
      EXPECT_TRUE(a.at_boundary());
      EXPECT_TRUE(b.at_boundary());
      EXPECT_EQ(a.total_consumed(), out.bytes.size());
      if (seed == 1) {
        first_out = std::move(ea);
        first_back = std::move(eb);
        continue;
      }
      EXPECT_EQ(ea.size(), first_out.size());
      for (std::size_t i = 0; i < std::min(ea.size(), first_out.size()); ++i) {
        EXPECT_EQ(ea[i].kind, first_out[i].kind);
        EXPECT_EQ(ea[i].payload, first_out[i].payload);
      }
      EXPECT_EQ(eb.size(), first_back.size());
    }
    return {first_out, first_back};
  }

  // A 5x2 rgb frame of the fakeFrameGrabber: one row red, the other black.
  static void expect_tiny_frame(const Event& e, std::int64_t sequence) {
    ASSERT_EQ(e.kind, E::message);
    const y::Payload p = y::parse_payload(e.payload);
    ASSERT_TRUE(p.envelope);
    EXPECT_EQ(p.envelope->sequence, sequence);
    cv::Mat bgr;
    y::decode_image(p.body, bgr);
    ASSERT_EQ(bgr.size(), cv::Size(5, 2));
    const int red_rows = (cv::countNonZero(bgr.row(0).reshape(1)) == 5 ? 1 : 0) +
                         (cv::countNonZero(bgr.row(1).reshape(1)) == 5 ? 1 : 0);
    EXPECT_EQ(red_rows, 1);
    for (int yy = 0; yy < 2; ++yy) {
      for (int x = 0; x < 5; ++x) {
        const auto px = bgr.at<cv::Vec3b>(yy, x);
        EXPECT_TRUE(px == cv::Vec3b(0, 0, 255) || px == cv::Vec3b(0, 0, 0));
      }
    }
  }

  std::vector<Stream> streams_;
  Bytes sample_5x2_, sample_detections_;
};

TEST_F(YarpSession, TheDumpReassemblesIntoStreams) {
  std::set<int> connections;
  for (const Stream& s : streams_) connections.insert(s.connection);
  EXPECT_GT(connections.size(), 40u);
  int truncated = 0;
  for (const Stream& s : streams_) truncated += s.truncated ? 1 : 0;
  EXPECT_EQ(truncated, 1);  // only the name server's long "list" answer was cut in the dump
}

TEST_F(YarpSession, YarpReadGetsFourImagesFromTheCameraConnectingBack) {
  // Step B: /icub/cam/tiny (after the [add]) connects to /r (10010) and streams; /r acks each.
  const auto [out, back] = decode("40748", "10010");
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[0].kind, E::handshake);
  EXPECT_EQ(out[0].text, "/icub/cam/tiny");
  for (int i = 0; i < 4; ++i) expect_tiny_frame(out[1 + static_cast<std::size_t>(i)], i);
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[0].kind, E::reply);
  EXPECT_EQ(back[0].number, 10010);
  for (std::size_t i = 1; i < 5; ++i) {
    EXPECT_EQ(back[i].kind, E::ack);
    EXPECT_EQ(back[i].number, 0);
  }
}

TEST_F(YarpSession, TheIndependentClientTurnsTheConnectionAroundWithR) {
  // Step C: the client connects to the camera (10007), sends 'r', then reads and acks images.
  const auto [out, back] = decode("53784", "10007");
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].kind, E::handshake);
  EXPECT_EQ(out[0].text, "/icvpy/reader");
  ASSERT_EQ(out[1].kind, E::message);
  const y::Payload r = y::parse_payload(out[1].payload);
  EXPECT_EQ(r.command.wire_ch, 'r');
  EXPECT_EQ(r.command.kind(), y::PortCommand::Kind::turnaround);
  EXPECT_TRUE(r.body.empty());
  EXPECT_EQ(out[2].kind, E::ack);
  EXPECT_EQ(out[3].kind, E::ack);

  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[0].kind, E::reply);
  EXPECT_EQ(back[0].number, 10007);
  EXPECT_EQ(back[1].kind, E::ack);  // for the 'r'
  for (int i = 0; i < 3; ++i) expect_tiny_frame(back[2 + static_cast<std::size_t>(i)], 4 + i);
  // The first of them is image-msg-5x2-rgb.bin (after the 8-byte reply and the 8-byte ack).
  const Bytes& camera = find("10007", "53784").bytes;
  EXPECT_EQ(Bytes(camera.begin() + 16, camera.begin() + 16 + 155), sample_5x2_);
  EXPECT_EQ(back[2].payload, Bytes(sample_5x2_.begin() + 34, sample_5x2_.end()));
  // And the 'r' message is what encode_command_message builds.
  const Bytes& client = find("53784", "10007").bytes;
  EXPECT_EQ(y::encode_command_message('r'), Bytes(client.begin() + 26, client.begin() + 60));
}

TEST_F(YarpSession, YarpWriteSendsANestedBottleThenQuits) {
  // Step D: yarp write /w /det: the typed line as a Bottle, then 'q'.
  const auto [out, back] = decode("58732", "10011");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].text, "/w");
  const y::Payload p = y::parse_payload(out[1].payload);
  EXPECT_EQ(p.command.wire_ch, 'D');
  const y::Bottle b = y::decode_bottle(p.body);
  EXPECT_EQ(b, (y::Bottle{y::Bottle{y::Bottle{"cup", 0.93, 10, 20, 50, 80},
                                    y::Bottle{"ball", 0.5, 100, 60, 32, 32}}}));
  const y::Payload q = y::parse_payload(out[2].payload);
  EXPECT_EQ(q.command.wire_ch, '\0');
  EXPECT_EQ(q.command.text, "q");
  EXPECT_EQ(q.command.kind(), y::PortCommand::Kind::quit);
  EXPECT_EQ(y::encode_text_command_message("q"),
            Bytes(find("58732", "10011").bytes.end() - 36, find("58732", "10011").bytes.end()));
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].number, 10011);
  EXPECT_EQ(back[1].kind, E::ack);
  EXPECT_EQ(back[2].kind, E::ack);
}

TEST_F(YarpSession, TheIndependentClientSendsTheDetectionsSample) {
  // Step E: the 173 bytes of bottle-msg-detections.bin, acked.
  const auto [out, back] = decode("58742", "10011");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].text, "/icvpy/detections");
  const Bytes& stream = find("58742", "10011").bytes;
  EXPECT_EQ(Bytes(stream.end() - 173, stream.end()), sample_detections_);
  const y::Payload p = y::parse_payload(out[1].payload);
  EXPECT_EQ(y::to_text(y::decode_bottle(p.body), {.floats = y::TextOptions::Floats::shortest}),
            "(cup 0.93 10 20 50 80) (ball 0.5 100 60 32 32)");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].kind, E::ack);
}

TEST_F(YarpSession, AdminConnectionsAreTextAckLines) {
  // yarp read's [add] to the camera over a CONNACK admin connection.
  const auto [out, back] = decode("53756", "10007");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].kind, E::handshake);
  EXPECT_EQ(out[0].text, "admin");
  EXPECT_EQ(out[1].kind, E::line);
  EXPECT_EQ(out[1].text, "a");
  EXPECT_EQ(out[2].kind, E::line);
  EXPECT_EQ(out[2].text, "[add] \"tcp://r\"");
  const y::Bottle add = y::parse_text(out[2].text);
  EXPECT_EQ(add, (y::Bottle{y::Value::vocab32("add"), "tcp://r"}));
  EXPECT_EQ(y::to_text(add), out[2].text);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].kind, E::reply);
  EXPECT_EQ(back[0].text, "Welcome admin");
  EXPECT_EQ(y::parse_text(back[1].text)[1].as_string(),
            "Added connection from /icub/cam/tiny to tcp://r\r\n");
  EXPECT_EQ(back[2].text, "<ACK>");
}

TEST_F(YarpSession, EveryCarrierStreamDecodesAndNameServerStreamsAreRefused) {
  int carrier = 0, refused = 0;
  std::set<int> seen;
  for (const Stream& s : streams_) {
    if (!seen.insert(s.connection).second) continue;  // the first stream of a connection is its initiator's
    if (s.bytes.empty()) continue;
    y::StreamDecoder d(Start::handshake);
    try {
      yarp_test::decode_chunked(d, s.bytes, 7);
      EXPECT_TRUE(d.at_boundary()) << s.from << " -> " << s.to;
      ++carrier;
    } catch (const y::ProtocolError& e) {
      EXPECT_EQ(s.to, "10000") << e.what();  // "NAME_SERVER ..." is the name server's own text protocol
      EXPECT_NE(std::string(e.what()).find("unknown carrier header"), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_EQ(carrier, 10);  // 4 tcp data connections and 6 CONNACK admin ones
  EXPECT_GT(refused, 20);
}

}  // namespace
