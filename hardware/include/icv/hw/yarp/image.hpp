// YARP images <-> cv::Mat [yarp sig/ImageNetworkHeader.h, sig/Image.cpp]. An image message's
// body (after the port command) is a Bottle of fixed layout, 60 bytes then the pixels:
//   256 4 | 9 "mat\0" | 9 <pixel code> | 257 5 depth imgSize quantum|topIsLow<<16 width height |
//   12 imgSize | pixels: row-major, each row padded with zeros to a multiple of quantum.
// YARP 3 packs quantum (low 16 bits) and topIsLow (high 16) into one int32; YARP 4 sends the
// quantum as a plain int32.
//
// Decoded images are in the project's channel order: rgb -> CV_8UC3 BGR, bgr -> CV_8UC3,
// rgba -> CV_8UC4 BGRA, bgra -> CV_8UC4, mono -> CV_8UC1, mo16 -> CV_16UC1, dec -> CV_32FC1.
// Other pixel codes (yuvc, Bayer grbg, ...) throw UnsupportedFormat.
//
// topIsLow: YARP's ImageNetworkHeader.h says 0 means "top row first", but the YARP 3.12
// fakeFrameGrabber capture in ../shared carries 1 for images whose doc says top row first. The
// rows are therefore never flipped unless ImageOptions::bottom_up_when names the value that
// means bottom-up; encoding writes top_is_low = 1, as captured.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string_view>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/error.hpp"
#include "icv/hw/yarp/wire.hpp"

namespace icv::hw::yarp {

constexpr std::uint32_t make_vocab32(std::string_view text) {
  std::uint32_t code = 0;
  for (std::size_t i = 0; i < text.size() && i < 4; ++i) {
    code |= std::uint32_t{static_cast<unsigned char>(text[i])} << (8 * i);
  }
  return code;
}

namespace pixel {
inline constexpr std::uint32_t rgb = make_vocab32("rgb");
inline constexpr std::uint32_t bgr = make_vocab32("bgr");
inline constexpr std::uint32_t rgba = make_vocab32("rgba");
inline constexpr std::uint32_t bgra = make_vocab32("bgra");
inline constexpr std::uint32_t mono = make_vocab32("mono");
inline constexpr std::uint32_t mono16 = make_vocab32("mo16");
inline constexpr std::uint32_t mono_float = make_vocab32("dec");
}  // namespace pixel

inline constexpr std::size_t kImageHeaderSize = 60;

struct ImageHeader {
  std::uint32_t pixel_code = 0;  // a vocab: pixel::rgb, ...
  std::int32_t depth = 0;        // bytes per pixel
  std::int32_t image_size = 0;   // bytes of pixels, rows padded
  std::int32_t quantum = 0;      // row alignment in bytes; 0 and 1 mean none
  std::int32_t top_is_low = 0;   // YARP 3's 16-bit field as sent (YARP 4: 0)
  std::int32_t width = 0;
  std::int32_t height = 0;

  std::size_t row_bytes() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(depth); }
  std::size_t stride() const;  // row_bytes() rounded up to the quantum
};

struct ImageOptions {
  TagSet tags = TagSet::yarp3();                              // tags.major == 4: the quantum is a plain int32
  Limits limits = Limits{};                                   // limits.max_blob bounds the pixel bytes
  std::optional<std::int32_t> bottom_up_when = std::nullopt;  // top_is_low value whose rows are flipped
};

struct ImageView {
  ImageHeader header;
  std::span<const std::uint8_t> pixels;  // header.image_size bytes, inside the parsed bytes
};

// Checks the layout (tags, sizes, stride x height == imgSize == blob length, nothing after the
// pixels) and returns the header with a view of the pixels. Throws ProtocolError; does not look
// at whether the pixel code is supported.
ImageView parse_image(std::span<const std::uint8_t> body, const ImageOptions& options = {});

// The cv::Mat type an image of `pixel_code` decodes to; UnsupportedFormat for other codes.
int mat_type_for(std::uint32_t pixel_code);

// Decodes into `out` (converted to BGR order, rows unpadded). `out` keeps its buffer when it
// already has the size and type, so decoding every frame into the same Mat allocates nothing;
// clone() a frame to keep it past the next decode. Returns the header.
ImageHeader decode_image(std::span<const std::uint8_t> body, cv::Mat& out, const ImageOptions& options = {});

// Like decode_image, but without any copy when the layout allows it (bgr, bgra, mono, mo16 or dec;
// no row padding; pixels aligned for their type; no flip): then the returned Mat is a header over
// `body`'s own bytes, valid only as long as they are unchanged (e.g. keep the StreamDecoder's
// payload with swap_payload()), and to be treated as read-only. Otherwise it decodes into
// `fallback` and returns it. `shared` receives which happened.
cv::Mat decode_image_shared(std::span<const std::uint8_t> body, cv::Mat& fallback,
                            const ImageOptions& options = {}, bool* shared = nullptr);

struct ImageEncodeOptions {
  // 0: from the Mat's type: CV_8UC3 (BGR) -> rgb, CV_8UC4 (BGRA) -> rgba, CV_8UC1 -> mono,
  // CV_16UC1 -> mo16, CV_32FC1 -> dec.
  std::uint32_t pixel_code = 0;
  std::int32_t quantum = 8;     // YARP's default row alignment
  std::int32_t top_is_low = 1;  // the field as YARP 3.12 sent it in the capture
  TagSet tags = TagSet::yarp3();
};

// The header `image` will be sent with. std::invalid_argument when the Mat's type does not fit
// the pixel code.
ImageHeader image_header_for(const cv::Mat& image, const ImageEncodeOptions& options = {});
// The 60 bytes up to the pixels.
void append_image_header(Bytes& out, const ImageHeader& header, const TagSet& tags = {});
// The pixels as sent: in the pixel code's channel order, rows padded with zeros.
void append_image_pixels(Bytes& out, const cv::Mat& image, const ImageHeader& header);
// The whole image Bottle (header and pixels).
void append_image(Bytes& out, const cv::Mat& image, const ImageEncodeOptions& options = {});
// A whole message as YARP writes it: [command + envelope] [header] [pixels] as three blocks.
void append_image_message(Bytes& out, const cv::Mat& image, const std::optional<Envelope>& envelope,
                          const ImageEncodeOptions& options = {});
Bytes encode_image_message(const cv::Mat& image, const std::optional<Envelope>& envelope,
                           const ImageEncodeOptions& options = {});

}  // namespace icv::hw::yarp
