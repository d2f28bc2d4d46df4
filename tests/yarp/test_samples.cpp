// Byte-exact: the real messages of ../shared/datasets/yarp-wire-sample decode to the right values,
// and encoding those values gives the same bytes.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/stream.hpp"
#include "icv/hw/yarp/wire.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using E = y::StreamDecoder::Event;

// The one message a complete .bin holds, decoded the way the socket layer will.
struct Decoded {
  Bytes payload;
  std::vector<std::int32_t> blocks;
};
Decoded decode_message(const Bytes& wire) {
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  EXPECT_EQ(d.feed(wire), wire.size());
  EXPECT_EQ(d.event(), E::message);
  EXPECT_TRUE(d.at_boundary());
  return {Bytes(d.payload().begin(), d.payload().end()),
          {d.block_lengths().begin(), d.block_lengths().end()}};
}

// Pixel (x, y) of a decoded rgb image is the sample's bytes at its padded offset, reordered to BGR.
void expect_pixels_match_bytes(const cv::Mat& bgr, const Bytes& wire, std::size_t pixels_at,
                               std::size_t stride) {
  ASSERT_EQ(bgr.type(), CV_8UC3);
  for (int yy = 0; yy < bgr.rows; ++yy) {
    for (int x = 0; x < bgr.cols; ++x) {
      const std::size_t p =
          pixels_at + static_cast<std::size_t>(yy) * stride + 3 * static_cast<std::size_t>(x);
      const auto px = bgr.at<cv::Vec3b>(yy, x);
      ASSERT_EQ(px[0], wire[p + 2]) << x << "," << yy;
      ASSERT_EQ(px[1], wire[p + 1]) << x << "," << yy;
      ASSERT_EQ(px[2], wire[p]) << x << "," << yy;
    }
  }
}

TEST(YarpSamples, Image5x2RgbDecodesToItsPixelsAndReencodesToThe155Bytes) {
  ICV_REQUIRE_DATASET(dir, yarp_test::kWireSample);
  const Bytes wire = yarp_test::read_bytes(dir / "image-msg-5x2-rgb.bin");
  ASSERT_EQ(wire.size(), 155u);
  const Decoded m = decode_message(wire);
  EXPECT_EQ(m.blocks, (std::vector<std::int32_t>{29, 60, 32}));
  ASSERT_EQ(m.payload.size(), 121u);

  const y::Payload p = y::parse_payload(m.payload);
  EXPECT_EQ(p.command.wire_ch, '\0');
  EXPECT_EQ(p.command.text, "D 4 1797187547.21042");
  EXPECT_EQ(p.command.kind(), y::PortCommand::Kind::data);
  ASSERT_TRUE(p.envelope);
  EXPECT_EQ(p.envelope->sequence, 4);
  EXPECT_DOUBLE_EQ(p.envelope->seconds, 1797187547.21042);
  EXPECT_EQ(y::format_envelope(*p.envelope), "4 1797187547.21042");
  EXPECT_EQ(p.body_offset, 29u);

  const y::ImageView view = y::parse_image(p.body);
  EXPECT_EQ(view.header.pixel_code, y::pixel::rgb);
  EXPECT_EQ(view.header.depth, 3);
  EXPECT_EQ(view.header.image_size, 32);
  EXPECT_EQ(view.header.quantum, 8);
  EXPECT_EQ(view.header.top_is_low, 1);
  EXPECT_EQ(view.header.width, 5);
  EXPECT_EQ(view.header.height, 2);
  EXPECT_EQ(view.header.stride(), 16u);  // 15 bytes of pixels + 1 pad byte a row

  cv::Mat bgr;
  y::decode_image(p.body, bgr);
  ASSERT_EQ(bgr.size(), cv::Size(5, 2));
  const std::size_t pixels_at = wire.size() - 32;
  EXPECT_EQ(wire[pixels_at + 15], 0);  // the pad bytes
  EXPECT_EQ(wire[pixels_at + 31], 0);
  expect_pixels_match_bytes(bgr, wire, pixels_at, 16);
  for (int x = 0; x < 5; ++x) {  // fakeFrameGrabber's line: row 1 red, row 0 black
    EXPECT_EQ(bgr.at<cv::Vec3b>(0, x), cv::Vec3b(0, 0, 0));
    EXPECT_EQ(bgr.at<cv::Vec3b>(1, x), cv::Vec3b(0, 0, 255));
  }

  // rgb needs its channels swapped: never shared.
  cv::Mat fallback;
  bool shared = true;
  const cv::Mat m2 = y::decode_image_shared(p.body, fallback, {}, &shared);
  EXPECT_FALSE(shared);
  EXPECT_EQ(cv::norm(m2, bgr, cv::NORM_INF), 0.0);

  EXPECT_EQ(y::encode_image_message(bgr, p.envelope, {.pixel_code = y::pixel::rgb}), wire);

  // The generic Bottle codec reads the same body, and writes it back (01 01 00 00: an int32 list).
  const y::Bottle b = y::decode_bottle(p.body);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(y::vocab_text(b[0].as_vocab32()), "mat");
  EXPECT_EQ(y::vocab_text(b[1].as_vocab32()), "rgb");
  EXPECT_EQ(b[2].as_list(), (y::Bottle{3, 32, 8 | 1 << 16, 5, 2}));
  EXPECT_EQ(b[3].as_blob().size(), 32u);
  EXPECT_EQ(y::encode_bottle(b), Bytes(p.body.begin(), p.body.end()));
  EXPECT_EQ(y::to_text(b),
            "[mat] [rgb] (3 32 65544 5 2) {0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 255 0 0 255 0 0 255 0 0 "
            "255 0 0 255 0 0 0}");
}

TEST(YarpSamples, Image320x240RgbRoundTripsIts230523Bytes) {
  ICV_REQUIRE_DATASET(dir, yarp_test::kWireSample);
  const Bytes wire = yarp_test::read_bytes(dir / "image-msg-320x240-rgb.bin");
  ASSERT_EQ(wire.size(), 230523u);
  const Decoded m = decode_message(wire);
  EXPECT_EQ(m.blocks, (std::vector<std::int32_t>{29, 60, 230400}));
  const y::Payload p = y::parse_payload(m.payload);
  EXPECT_EQ(p.command.text, "D 0 1797187516.92242");
  ASSERT_TRUE(p.envelope);
  EXPECT_EQ(p.envelope->sequence, 0);

  cv::Mat bgr;
  const y::ImageHeader h = y::decode_image(p.body, bgr);
  EXPECT_EQ(h.width, 320);
  EXPECT_EQ(h.height, 240);
  EXPECT_EQ(h.image_size, 230400);
  EXPECT_EQ(h.stride(), 960u);  // no padding
  expect_pixels_match_bytes(bgr, wire, wire.size() - 230400, 960);
  EXPECT_GT(cv::countNonZero(bgr.reshape(1)), 0);

  EXPECT_EQ(y::encode_image_message(bgr, p.envelope), wire);  // CV_8UC3 defaults to rgb, quantum 8

  // Sent as bgr instead, the same image decodes without a copy: a Mat over the payload's bytes.
  const Bytes as_bgr = y::encode_image_message(bgr, p.envelope, {.pixel_code = y::pixel::bgr});
  const Decoded m2 = decode_message(as_bgr);
  const y::Payload p2 = y::parse_payload(m2.payload);
  cv::Mat fallback;
  bool shared = false;
  const cv::Mat wrapped = y::decode_image_shared(p2.body, fallback, {}, &shared);
  EXPECT_TRUE(shared);
  EXPECT_TRUE(fallback.empty());
  EXPECT_EQ(wrapped.data, p2.body.data() + y::kImageHeaderSize);
  EXPECT_EQ(cv::norm(wrapped, bgr, cv::NORM_INF), 0.0);
}

y::Bottle detections() {
  return y::Bottle{y::Bottle{"cup", 0.93, 10, 20, 50, 80}, y::Bottle{"ball", 0.5, 100, 60, 32, 32}};
}

TEST(YarpSamples, DetectionsBottleDecodesAndReencodesToThe173Bytes) {
  ICV_REQUIRE_DATASET(dir, yarp_test::kWireSample);
  const Bytes wire = yarp_test::read_bytes(dir / "bottle-msg-detections.bin");
  ASSERT_EQ(wire.size(), 173u);
  const Decoded m = decode_message(wire);
  EXPECT_EQ(m.blocks, (std::vector<std::int32_t>{8, 135}));
  const y::Payload p = y::parse_payload(m.payload);
  EXPECT_EQ(p.command.wire_ch, 'D');
  EXPECT_EQ(p.command.kind(), y::PortCommand::Kind::data);
  EXPECT_FALSE(p.envelope);

  const y::Bottle b = y::decode_bottle(p.body);
  EXPECT_EQ(b, detections());
  EXPECT_EQ(b[0].as_list()[1].as_float64(), 0.93);
  EXPECT_EQ(b[1].as_list()[0].as_string(), "ball");
  EXPECT_EQ(b[1].as_list()[2].as_int32(), 100);
  EXPECT_EQ(y::encode_bottle_message(detections()), wire);
  EXPECT_EQ(y::to_text(b, {.floats = y::TextOptions::Floats::shortest}),
            "(cup 0.93 10 20 50 80) (ball 0.5 100 60 32 32)");
  EXPECT_EQ(y::to_text(b), "(cup 0.93000000000000004885 10 20 50 80) (ball 0.5 100 60 32 32)");
}

TEST(YarpSamples, TheDocumentedDetectionBytes) {
  // ../shared/docs/yarp-protocol.md, "Bottles": (cup 0.93 10 20 50 80) (ball 0.5 100 60 32 32).
  const Bytes doc = {0x00, 0x01, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00,                          // list, 2 items
                     0x00, 0x01, 0x00, 0x00, 0x06, 0x00, 0x00, 0x00,                          // mixed list, 6
                     0x04, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x63, 0x75, 0x70,        // "cup"
                     0x0a, 0x00, 0x00, 0x00, 0xc3, 0xf5, 0x28, 0x5c, 0x8f, 0xc2, 0xed, 0x3f,  // 0.93
                     0x01, 0x00, 0x00, 0x00, 0x0a, 0x00, 0x00, 0x00};                         // int32 10
  const Bytes encoded = y::encode_bottle(detections());
  ASSERT_GE(encoded.size(), doc.size());
  EXPECT_EQ(Bytes(encoded.begin(), encoded.begin() + static_cast<std::ptrdiff_t>(doc.size())), doc);
  EXPECT_EQ(encoded.size(), 135u);
  EXPECT_EQ(y::decode_bottle(encoded), detections());
}

TEST(YarpSamples, DataDumperBottleLogLinesParseAndPrintBackTheSame) {
  ICV_REQUIRE_DATASET(dir, "yarp-datadumper-sample/icv_detections");
  std::ifstream in(dir / "data.log");
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    // "seq tx rx (cup 0.900000000000000022204 10 20 50 80)"
    std::size_t at = 0;
    for (int field = 0; field < 3; ++field) at = line.find(' ', at) + 1;
    const std::string text = line.substr(at);
    const y::Bottle b = y::parse_text(text);
    ASSERT_EQ(b.size(), 1u) << text;
    const y::Bottle& d = b[0].as_list();
    ASSERT_EQ(d.size(), 6u);
    EXPECT_EQ(d[0].as_string(), "cup");
    EXPECT_NEAR(d[1].as_float64(), 0.9 - 0.1 * lines, 1e-12);
    EXPECT_EQ(d[2].as_int32(), 10 + 5 * lines);
    EXPECT_EQ(y::to_text(b), text);  // byte for byte what yarpdatadumper wrote
  }
  EXPECT_EQ(lines, 3);
}

}  // namespace
