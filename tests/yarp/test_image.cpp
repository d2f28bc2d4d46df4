// Images of every supported pixel code both ways, row padding by quantum, zero-copy decoding,
// YARP 4's plain quantum, and the codes that are refused.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

#include "icv/hw/yarp/image.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;

cv::Mat random_mat(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  if (CV_MAT_DEPTH(type) == CV_32F) {
    rng.fill(m, cv::RNG::UNIFORM, -1000.0, 1000.0);
  } else {
    rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  }
  return m;
}

double max_diff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

struct Format {
  std::uint32_t code;
  int type;
  int depth;
};
const Format kFormats[] = {{y::pixel::rgb, CV_8UC3, 3},        {y::pixel::bgr, CV_8UC3, 3},
                           {y::pixel::rgba, CV_8UC4, 4},       {y::pixel::bgra, CV_8UC4, 4},
                           {y::pixel::mono, CV_8UC1, 1},       {y::pixel::mono16, CV_16UC1, 2},
                           {y::pixel::mono_float, CV_32FC1, 4}};

TEST(YarpImage, EveryPixelCodeRoundTripsWithAndWithoutPadding) {
  for (const Format& f : kFormats) {
    for (const int width : {1, 5, 7, 16}) {
      for (const int quantum : {0, 1, 4, 8, 16}) {
        const cv::Mat image = random_mat(3, width, f.type, static_cast<unsigned>(width * 31 + quantum));
        Bytes body;
        y::append_image(body, image, {.pixel_code = f.code, .quantum = quantum});
        const std::size_t row = static_cast<std::size_t>(width * f.depth);
        const std::size_t stride = quantum > 1 ? (row + quantum - 1) / quantum * quantum : row;
        ASSERT_EQ(body.size(), y::kImageHeaderSize + 3 * stride);
        for (int yy = 0; yy < 3; ++yy) {  // the pad bytes are zero
          for (std::size_t i = row; i < stride; ++i) {
            EXPECT_EQ(body[y::kImageHeaderSize + yy * stride + i], 0);
          }
        }
        cv::Mat back;
        const y::ImageHeader h = y::decode_image(body, back);
        EXPECT_EQ(h.stride(), stride);
        EXPECT_EQ(h.depth, f.depth);
        ASSERT_EQ(back.type(), f.type);
        EXPECT_EQ(max_diff(back, image), 0.0) << y::vocab_text(f.code) << " " << width << " q" << quantum;
        Bytes again;
        y::append_image(again, back, {.pixel_code = f.code, .quantum = quantum});
        EXPECT_EQ(again, body);
      }
    }
  }
}

TEST(YarpImage, RgbOnTheWireIsBgrInTheMat) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {1, 2, 3};
  bgr.at<cv::Vec3b>(0, 1) = {4, 5, 6};
  Bytes body;
  y::append_image(body, bgr, {.quantum = 1});
  EXPECT_EQ(Bytes(body.end() - 6, body.end()), (Bytes{3, 2, 1, 6, 5, 4}));
  cv::Mat bgra(1, 1, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  body.clear();
  y::append_image(body, bgra, {.quantum = 1});  // CV_8UC4 defaults to rgba
  EXPECT_EQ(Bytes(body.end() - 4, body.end()), (Bytes{3, 2, 1, 4}));
}

TEST(YarpImage, SharedDecodingWrapsThePayloadWhenTheLayoutAllows) {
  const cv::Mat mono = random_mat(4, 16, CV_8UC1, 1);
  Bytes body;
  y::append_image(body, mono);  // 16 bytes a row: no padding with quantum 8
  cv::Mat fallback;
  bool shared = false;
  cv::Mat m = y::decode_image_shared(body, fallback, {}, &shared);
  EXPECT_TRUE(shared);
  EXPECT_EQ(m.data, body.data() + y::kImageHeaderSize);
  EXPECT_EQ(max_diff(m, mono), 0.0);

  // Padded rows (width 5, quantum 8): decoded into the fallback, which is reused frame after frame.
  const cv::Mat padded = random_mat(4, 5, CV_8UC1, 2);
  body.clear();
  y::append_image(body, padded);
  m = y::decode_image_shared(body, fallback, {}, &shared);
  EXPECT_FALSE(shared);
  EXPECT_EQ(m.data, fallback.data);
  const uchar* buffer = fallback.data;
  y::decode_image_shared(body, fallback, {}, &shared);
  EXPECT_EQ(fallback.data, buffer);  // no new allocation
  EXPECT_EQ(max_diff(fallback, padded), 0.0);

  // 16-bit pixels at an odd address cannot be wrapped: copied instead (safe, same values).
  const cv::Mat deep = random_mat(2, 8, CV_16UC1, 3);
  Bytes odd{0};
  y::append_image(odd, deep);
  m = y::decode_image_shared(std::span(odd).subspan(1), fallback, {}, &shared);
  EXPECT_FALSE(shared);
  EXPECT_EQ(max_diff(m, deep), 0.0);
  Bytes even;
  y::append_image(even, deep);
  m = y::decode_image_shared(even, fallback, {}, &shared);
  EXPECT_EQ(shared, reinterpret_cast<std::uintptr_t>(even.data() + y::kImageHeaderSize) % 2 == 0);
  EXPECT_EQ(max_diff(m, deep), 0.0);
}

TEST(YarpImage, Yarp4SendsThePlainQuantum) {
  const cv::Mat mono = random_mat(2, 3, CV_8UC1, 4);
  y::ImageEncodeOptions v4{.quantum = 4, .tags = y::TagSet::yarp4()};
  Bytes body;
  y::append_image(body, mono, v4);
  EXPECT_EQ(Bytes(body.begin() + 40, body.begin() + 44), (Bytes{4, 0, 0, 0}));
  cv::Mat back;
  const y::ImageHeader h = y::decode_image(body, back, {.tags = y::TagSet::yarp4()});
  EXPECT_EQ(h.quantum, 4);
  EXPECT_EQ(h.top_is_low, 0);
  EXPECT_EQ(max_diff(back, mono), 0.0);
  // YARP 3 puts topIsLow in the upper half of the same word.
  body.clear();
  y::append_image(body, mono, {.quantum = 4, .top_is_low = 1});
  EXPECT_EQ(Bytes(body.begin() + 40, body.begin() + 44), (Bytes{4, 0, 1, 0}));
}

TEST(YarpImage, BottomUpRowsAreFlippedOnlyWhenAsked) {
  cv::Mat image(2, 1, CV_8UC1);
  image.at<uchar>(0, 0) = 10;
  image.at<uchar>(1, 0) = 20;
  Bytes body;
  y::append_image(body, image, {.top_is_low = 0});
  cv::Mat back;
  y::decode_image(body, back);
  EXPECT_EQ(back.at<uchar>(0, 0), 10);
  y::decode_image(body, back, {.bottom_up_when = 0});
  EXPECT_EQ(back.at<uchar>(0, 0), 20);
  cv::Mat rgb(2, 1, CV_8UC3, cv::Scalar(1, 2, 3));
  rgb.at<cv::Vec3b>(1, 0) = {7, 8, 9};
  body.clear();
  y::append_image(body, rgb, {.top_is_low = 0});
  y::decode_image(body, back, {.bottom_up_when = 0});
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 8, 9));
  bool shared = true;
  cv::Mat fallback;
  y::decode_image_shared(body, fallback, {.bottom_up_when = 0}, &shared);
  EXPECT_FALSE(shared);
}

TEST(YarpImage, UnsupportedCodesAndMismatchesAreRefused) {
  const cv::Mat mono = random_mat(2, 4, CV_8UC1, 5);
  Bytes body;
  y::append_image(body, mono);
  Bytes yuv = body;
  const std::uint32_t grbg = y::make_vocab32("grbg");
  std::memcpy(yuv.data() + 20, &grbg, 4);
  cv::Mat out;
  EXPECT_THROW(y::decode_image(yuv, out), y::UnsupportedFormat);
  EXPECT_NO_THROW(y::parse_image(yuv));  // well-formed all the same
  try {
    y::decode_image(yuv, out);
  } catch (const y::UnsupportedFormat& e) {
    EXPECT_NE(std::string(e.what()).find("'grbg'"), std::string::npos) << e.what();
  }
  Bytes as_rgb = body;  // mono bytes labelled rgb: depth 1 is wrong for rgb
  std::memcpy(as_rgb.data() + 20, &y::pixel::rgb, 4);
  EXPECT_THROW(y::decode_image(as_rgb, out), y::ProtocolError);
  EXPECT_THROW(y::append_image(body, mono, {.pixel_code = y::pixel::rgb}), std::invalid_argument);
  EXPECT_THROW(y::append_image(body, cv::Mat(2, 2, CV_64FC1)), std::invalid_argument);
  EXPECT_THROW(y::mat_type_for(y::make_vocab32("yuvc")), y::UnsupportedFormat);
  EXPECT_EQ(y::mat_type_for(y::pixel::mono16), CV_16UC1);
}

TEST(YarpImage, EmptyImage) {
  Bytes body;
  y::append_image(body, cv::Mat(0, 0, CV_8UC1));
  EXPECT_EQ(body.size(), y::kImageHeaderSize);
  cv::Mat out(3, 3, CV_8UC1);
  const y::ImageHeader h = y::decode_image(body, out);
  EXPECT_EQ(h.width, 0);
  EXPECT_TRUE(out.empty());
}

TEST(YarpImage, OnceRunningDecodingReusesItsBuffers) {
  // 640x480 rgb frames through the stream decoder into one Mat: after the first frame neither the
  // payload buffer nor the Mat's pixels move (no allocation per frame).
  Bytes stream;
  for (int i = 0; i < 3; ++i) {
    y::append_image_message(stream, random_mat(480, 640, CV_8UC3, static_cast<unsigned>(i)),
                            y::Envelope{i, 0.5 * i});
  }
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  cv::Mat frame;
  const std::uint8_t* payload = nullptr;
  const uchar* pixels = nullptr;
  int frames = 0;
  for (std::span<const std::uint8_t> rest = stream; !rest.empty();) {
    rest = rest.subspan(d.feed(rest.first(std::min<std::size_t>(rest.size(), 65536))));
    if (d.event() != y::StreamDecoder::Event::message) continue;
    const y::Payload p = y::parse_payload(d.payload());
    y::decode_image(p.body, frame);
    if (frames++ > 0) {
      EXPECT_EQ(d.payload().data(), payload);
      EXPECT_EQ(frame.data, pixels);
    }
    payload = d.payload().data();
    pixels = frame.data;
    EXPECT_EQ(p.envelope->sequence, frames - 1);
  }
  EXPECT_EQ(frames, 3);
}

TEST(YarpImage, ImageMessagesCarryTheEnvelope) {
  const cv::Mat bgr = random_mat(6, 10, CV_8UC3, 6);
  const Bytes wire = y::encode_image_message(bgr, y::Envelope{42, 1797187547.5});
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  ASSERT_EQ(d.feed(wire), wire.size());
  ASSERT_EQ(d.event(), y::StreamDecoder::Event::message);
  ASSERT_EQ(d.block_lengths().size(), 3u);
  EXPECT_EQ(d.block_lengths()[1], 60);
  const y::Payload p = y::parse_payload(d.payload());
  EXPECT_EQ(p.envelope, (y::Envelope{42, 1797187547.5}));
  cv::Mat back;
  y::decode_image(p.body, back);
  EXPECT_EQ(max_diff(back, bgr), 0.0);
}

}  // namespace
