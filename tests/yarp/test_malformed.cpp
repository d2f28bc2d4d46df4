// Malformed input: truncated at every byte, huge and negative lengths, bad tags, deep nesting,
// random corruption. Every decoder throws ProtocolError (or reports "more bytes needed"); none
// crashes or reads out of bounds (this runs under ASan/UBSan with the unit tests).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/stream.hpp"
#include "icv/hw/yarp/wire.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using E = y::StreamDecoder::Event;
using Start = y::StreamDecoder::Start;

void put32(Bytes& b, std::size_t at, std::int32_t v) { std::memcpy(b.data() + at, &v, 4); }

Bytes le32(std::int32_t v) {
  Bytes b(4);
  std::memcpy(b.data(), &v, 4);
  return b;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// Every way the socket layer and its callers decode a complete message's bytes.
void decode_everything(std::span<const std::uint8_t> wire) {
  y::StreamDecoder d(Start::established);
  for (std::span<const std::uint8_t> rest = wire; !rest.empty();) {
    rest = rest.subspan(d.feed(rest));
    if (d.event() != E::message) continue;
    const y::Payload p = y::parse_payload(d.payload());
    try {
      cv::Mat out, fallback;
      y::decode_image(p.body, out);
      y::decode_image_shared(p.body, fallback);
    } catch (const y::ProtocolError&) {
      y::decode_bottle(p.body);  // not an image: perhaps a Bottle
    }
  }
}

// A well-formed message cut at `cut` bytes: the stream decoder waits for more (no event, no
// throw); the payload decoders, given the cut payload, throw.
void expect_truncation_handled(const Bytes& wire, std::size_t cut, std::size_t payload_at) {
  y::StreamDecoder d(Start::established);
  std::span<const std::uint8_t> prefix(wire.data(), cut);
  EXPECT_EQ(d.feed(prefix), cut);
  EXPECT_EQ(d.event(), E::none) << cut;
  EXPECT_EQ(d.at_boundary(), cut == 0) << cut;
  if (cut <= payload_at) return;
  const std::span<const std::uint8_t> payload(wire.data() + payload_at, cut - payload_at);
  bool threw = false;
  try {
    const y::Payload p = y::parse_payload(payload);
    try {
      y::parse_image(p.body);
    } catch (const y::ProtocolError&) {
      y::decode_bottle(p.body);
    }
  } catch (const y::ProtocolError&) {
    threw = true;
  }
  // A cut right after the port command leaves an empty body, which neither decoder accepts.
  EXPECT_TRUE(threw) << "cut at " << cut;
}

class YarpSampleBytes : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = icv_test::dataset_path(yarp_test::kWireSample);
    if (dir.empty()) GTEST_SKIP() << "dataset ../shared/datasets/yarp-wire-sample is absent";
    dir_ = dir;
  }
  std::filesystem::path dir_;
};

TEST_F(YarpSampleBytes, TruncatedAtEveryByteOffset) {
  const Bytes small = yarp_test::read_bytes(dir_ / "image-msg-5x2-rgb.bin");
  for (std::size_t cut = 0; cut < small.size(); ++cut) expect_truncation_handled(small, cut, 34);
  const Bytes bottle = yarp_test::read_bytes(dir_ / "bottle-msg-detections.bin");
  for (std::size_t cut = 0; cut < bottle.size(); ++cut) expect_truncation_handled(bottle, cut, 30);
  // The 320x240 one: every offset of the headers and the last bytes, every 997th in between.
  const Bytes big = yarp_test::read_bytes(dir_ / "image-msg-320x240-rgb.bin");
  for (std::size_t cut = 0; cut < big.size(); cut += cut < 256 || cut + 256 > big.size() ? 1 : 997) {
    expect_truncation_handled(big, cut, 34);
  }
}

TEST_F(YarpSampleBytes, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(12345);
  int errors = 0;
  for (const char* name : {"image-msg-5x2-rgb.bin", "bottle-msg-detections.bin"}) {
    const Bytes sample = yarp_test::read_bytes(dir_ / name);
    for (int round = 0; round < 3000; ++round) {
      Bytes wire = sample;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int i = 0; i < flips; ++i) {
        wire[rng() % wire.size()] = static_cast<std::uint8_t>(rng());
      }
      try {
        decode_everything(wire);
      } catch (const y::ProtocolError&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 100);
}

TEST(YarpMalformed, HugeAndNegativeLengthsAreRefusedBeforeAllocating) {
  Bytes msg = y::encode_bottle_message(y::Bottle{1, 2});
  // Block length 0x7fffffff: over the 64 MiB message limit.
  Bytes huge = msg;
  put32(huge, 22, 0x7fffffff);
  EXPECT_THROW(decode_everything(huge), y::ProtocolError);
  Bytes negative = msg;
  put32(negative, 22, -5);
  EXPECT_THROW(decode_everything(negative), y::ProtocolError);
  // Two blocks each under the limit whose sum is over it.
  Bytes sum = msg;
  put32(sum, 18, 40 << 20);
  put32(sum, 22, 40 << 20);
  EXPECT_THROW(decode_everything(sum), y::ProtocolError);
  // A custom limit.
  y::StreamDecoder d(Start::established, {.max_message = 10});
  EXPECT_THROW(d.feed(msg), y::ProtocolError);
  EXPECT_THROW(d.feed(msg), y::ProtocolError);  // and it stays broken

  // Bottle counts and lengths, with the bytes there are.
  for (const Bytes& bad : {cat({le32(256), le32(0x7fffffff)}), cat({le32(256), le32(-1)}),
                           cat({le32(257), le32(1000000)}),  // 4 MB of int32 claimed, none there
                           cat({le32(256), le32(1), le32(4), le32(0x7fffffff)}),
                           cat({le32(256), le32(1), le32(4), le32(-3), {'a'}}),
                           cat({le32(256), le32(1), le32(12), le32(1 << 30)})}) {
    EXPECT_THROW(y::decode_bottle(bad), y::ProtocolError);
  }
  EXPECT_THROW(y::decode_bottle(cat({le32(260), le32(2000000)})), y::ProtocolError);  // over max_list_items
  EXPECT_THROW(
      y::decode_bottle(cat({le32(256), le32(1), le32(4), le32(3), {'a', 'b', 'c'}}), {}, {.max_string = 2}),
      y::ProtocolError);
  // Ack lengths and sender names.
  Bytes ack;
  y::append_number(ack, -1);
  EXPECT_THROW(y::StreamDecoder(Start::established).feed(ack), y::ProtocolError);
  Bytes name;
  y::append_number(name, y::kTcpMagic);
  const Bytes long_name = le32(1 << 20);
  name.insert(name.end(), long_name.begin(), long_name.end());
  EXPECT_THROW(y::StreamDecoder(Start::handshake).feed(name), y::ProtocolError);
  Bytes zero_name;
  y::append_number(zero_name, y::kTcpMagic);
  const Bytes zero = le32(0);
  zero_name.insert(zero_name.end(), zero.begin(), zero.end());
  EXPECT_THROW(y::StreamDecoder(Start::handshake).feed(zero_name), y::ProtocolError);
}

TEST(YarpMalformed, BadTagsAndHeaders) {
  for (const std::int32_t tag : {0, 2, 3, 5, 1000, 256 + 3, 256 + 512 + 1, -1, 0x7fffffff}) {
    EXPECT_THROW(y::decode_bottle(cat({le32(256), le32(1), le32(tag), le32(0), le32(0)})), y::ProtocolError)
        << tag;
  }
  EXPECT_THROW(y::decode_bottle(cat({le32(1), le32(5)})), y::ProtocolError);         // top level not a list
  EXPECT_THROW(y::decode_bottle(cat({le32(768), le32(0)})), y::ProtocolError);       // nor a dict
  EXPECT_THROW(y::decode_bottle(cat({le32(256), le32(0), {0}})), y::ProtocolError);  // trailing byte
  // A dict whose entries are not lists.
  EXPECT_THROW(y::decode_bottle(cat({le32(256), le32(1), le32(768), le32(257), le32(1), le32(5)})),
               y::ProtocolError);
  // Not a YARP number, an unknown carrier, a payload without '~'.
  EXPECT_THROW(y::StreamDecoder(Start::established).feed(yarp_test::bytes_of("GET / HTTP/1.1\r\n")),
               y::ProtocolError);
  Bytes udp;
  y::append_number(udp, 7777);
  EXPECT_THROW(y::StreamDecoder(Start::handshake).feed(udp), y::ProtocolError);
  EXPECT_THROW(y::StreamDecoder(Start::reply).feed(yarp_test::bytes_of("garbage!")), y::ProtocolError);
  EXPECT_THROW(y::parse_payload(Bytes{0, 0, 0, 0, 'x', 'D', 0, 1}), y::ProtocolError);
  EXPECT_THROW(y::parse_payload(Bytes{5, 0, 0, 0, '~', 'D', 0, 1}), y::ProtocolError);  // length with ch
  EXPECT_THROW(y::parse_payload(Bytes{2, 0, 0, 0, '~', 0, 0, 1, 'q', 'x'}), y::ProtocolError);   // no NUL
  EXPECT_THROW(y::parse_payload(Bytes{3, 0, 0, 0, '~', 0, 0, 1, 'q', 0, 0}), y::ProtocolError);  // NUL inside
  EXPECT_THROW(y::parse_payload(Bytes{0xff, 0xff, 0xff, 0x7f, '~', 0, 0, 1, 'q'}), y::ProtocolError);
  EXPECT_THROW(y::parse_payload(Bytes{0, 0, 0, 0x80, '~', 0, 0, 1, 'q'}), y::ProtocolError);  // negative
}

TEST(YarpMalformed, ImageHeadersThatLie) {
  const cv::Mat mono(4, 6, CV_8UC1, cv::Scalar(9));
  Bytes good;
  y::append_image(good, mono);
  cv::Mat out;
  ASSERT_NO_THROW(y::decode_image(good, out));
  struct Lie {
    std::size_t at;
    std::int32_t value;
  };
  for (const Lie lie :
       {Lie{0, 257}, Lie{4, 5}, Lie{12, 0}, Lie{24, 256}, Lie{28, 6}, Lie{32, 0}, Lie{32, -1},
        Lie{32, 1 << 20}, Lie{36, 25}, Lie{36, -1}, Lie{40, -1}, Lie{44, -6}, Lie{44, 0x7fffffff},
        Lie{48, 0x7fffffff}, Lie{48, -4}, Lie{52, 4}, Lie{56, 25}, Lie{56, 0x7fffffff}}) {
    Bytes bad = good;
    put32(bad, lie.at, lie.value);
    EXPECT_THROW(y::decode_image(bad, out), y::ProtocolError) << lie.at << " = " << lie.value;
    EXPECT_THROW(y::parse_image(bad), y::ProtocolError);
  }
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_THROW(y::parse_image(longer), y::ProtocolError);
  // The quantum's upper half is topIsLow, not part of the quantum.
  Bytes q = good;
  put32(q, 40, 8 | (5 << 16));
  EXPECT_EQ(y::parse_image(q).header.top_is_low, 5);
  EXPECT_THROW(y::parse_image(good, {.limits = {.max_blob = 10}}), y::ProtocolError);
}

TEST(YarpMalformed, DeepNestingIsBounded) {
  // 100000 nested list headers: refused at depth 65, never recursing further.
  Bytes deep;
  for (int i = 0; i < 100000; ++i) {
    const Bytes level = cat({le32(256), le32(1)});
    deep.insert(deep.end(), level.begin(), level.end());
  }
  EXPECT_THROW(y::decode_bottle(deep), y::ProtocolError);
  EXPECT_THROW(y::parse_text(std::string(100000, '(')), y::ProtocolError);
  // Dicts count as levels too.
  Bytes dicts;
  for (int i = 0; i < 1000; ++i) {
    const Bytes level = cat({le32(768), le32(256), le32(1)});
    dicts.insert(dicts.end(), level.begin(), level.end());
  }
  EXPECT_THROW(y::decode_bottle(cat({le32(256), le32(1), dicts})), y::ProtocolError);
}

TEST(YarpMalformed, RandomBytesNeverCrash) {
  std::mt19937 rng(99);
  for (int round = 0; round < 2000; ++round) {
    Bytes junk(rng() % 200);
    for (auto& b : junk) {
      b = static_cast<std::uint8_t>(rng() % 4 == 0 ? rng() : rng() % 3);  // many small values
    }
    for (const Start start : {Start::handshake, Start::reply, Start::established}) {
      try {
        y::Limits limits;
        limits.max_message = 1 << 16;
        y::StreamDecoder d(start, limits);
        for (std::span<const std::uint8_t> rest = junk; !rest.empty();) rest = rest.subspan(d.feed(rest));
      } catch (const y::ProtocolError&) {
      }
    }
    try {
      y::decode_bottle(junk);
    } catch (const y::ProtocolError&) {
    }
    try {
      cv::Mat out;
      y::decode_image(junk, out);
    } catch (const y::ProtocolError&) {
    }
    try {
      y::parse_text(std::string(junk.begin(), junk.end()));
    } catch (const y::ProtocolError&) {
    }
  }
}

}  // namespace
