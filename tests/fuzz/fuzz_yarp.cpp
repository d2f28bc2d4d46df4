// libFuzzer target for the YARP decoders (make fuzz): the incremental stream decoder fed in
// input-dependent chunks, the port-command, Bottle, image and text decoders. Malformed input may
// only ever throw ProtocolError; anything else (a crash, a sanitizer report, another exception,
// a Bottle that does not survive re-encoding) is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <span>
#include <string_view>
#include <vector>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/stream.hpp"
#include "icv/hw/yarp/wire.hpp"

namespace {

namespace y = icv::hw::yarp;

// Smaller than the defaults so that a lying length cannot make one input slow.
y::Limits limits() {
  y::Limits l;
  l.max_message = 1 << 20;
  l.max_string = 1 << 16;
  l.max_blob = 1 << 20;
  l.max_list_items = 1 << 14;
  return l;
}

// A decoded Bottle must encode, and decode back to itself.
void check_round_trip(const y::Bottle& b, const y::TagSet& tags) {
  const std::vector<std::uint8_t> wire = y::encode_bottle(b, tags);
  y::Limits unlimited;  // the re-encoding may be larger than the input (a dict's key strings)
  if (!(y::decode_bottle(wire, tags, unlimited) == b)) std::abort();
  static_cast<void>(y::to_text(b));
}

void body(std::span<const std::uint8_t> bytes, const y::TagSet& tags) {
  try {
    check_round_trip(y::decode_bottle(bytes, tags, limits()), tags);
  } catch (const y::ProtocolError&) {
  }
  try {
    y::ImageOptions options;
    options.tags = tags;
    options.limits = limits();
    options.bottom_up_when = 0;
    cv::Mat out, fallback;
    y::decode_image(bytes, out, options);
    y::decode_image_shared(bytes, fallback, options);
  } catch (const y::ProtocolError&) {
  }
}

void stream(std::span<const std::uint8_t> data, y::StreamDecoder::Start start, unsigned seed) {
  try {
    y::StreamDecoder d(start, limits());
    std::size_t pos = 0;
    while (pos < data.size()) {
      seed = seed * 1103515245u + 12345u;
      std::span<const std::uint8_t> chunk =
          data.subspan(pos, std::min<std::size_t>(1 + (seed >> 16) % 64, data.size() - pos));
      pos += chunk.size();
      while (!chunk.empty()) {
        chunk = chunk.subspan(d.feed(chunk));
        if (d.event() != y::StreamDecoder::Event::message) continue;
        try {
          const y::Payload p = y::parse_payload(d.payload(), limits());
          body(p.body, y::TagSet::yarp3());
        } catch (const y::ProtocolError&) {
        }
      }
    }
  } catch (const y::ProtocolError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  const unsigned seed = size > 0 ? data[size - 1] : 0;
  stream(in, y::StreamDecoder::Start::established, seed);
  stream(in, y::StreamDecoder::Start::handshake, seed + 1);
  stream(in, y::StreamDecoder::Start::reply, seed + 2);
  body(in, y::TagSet::yarp3());
  body(in, y::TagSet::yarp4());
  try {
    y::parse_payload(in, limits());
  } catch (const y::ProtocolError&) {
  }
  if (size <= 4096) {
    try {
      const y::Bottle b =
          y::parse_text(std::string_view(reinterpret_cast<const char*>(data), size), limits());
      check_round_trip(b, y::TagSet::yarp4());  // text may hold vocab64s, which only YARP 4 can send
      static_cast<void>(y::parse_text(y::to_text(b)));
    } catch (const y::ProtocolError&) {
    }
  }
  return 0;
}
