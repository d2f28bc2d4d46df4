// YARP image Bottles <-> cv::Mat [yarp sig/ImageNetworkHeader.h, sig/Image.cpp read/write].
#include "icv/hw/yarp/image.hpp"

#include <bit>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "byte_io.hpp"

namespace icv::hw::yarp {

// 16- and 32-bit pixels are little-endian on the wire and copied as they are.
static_assert(std::endian::native == std::endian::little,
              "the YARP image codec assumes a little-endian host");

namespace {

using detail::fail;

struct Format {
  std::uint32_t code;
  int depth;     // bytes per pixel
  int mat_type;  // what it decodes to
  int convert;   // cv::cvtColor code to BGR order, or -1 when the bytes are already in it
};

const Format kFormats[] = {
    {pixel::rgb, 3, CV_8UC3, cv::COLOR_RGB2BGR},
    {pixel::bgr, 3, CV_8UC3, -1},
    {pixel::rgba, 4, CV_8UC4, cv::COLOR_RGBA2BGRA},
    {pixel::bgra, 4, CV_8UC4, -1},
    {pixel::mono, 1, CV_8UC1, -1},
    {pixel::mono16, 2, CV_16UC1, -1},
    {pixel::mono_float, 4, CV_32FC1, -1},
};

const Format& format_of(std::uint32_t code) {
  for (const Format& f : kFormats) {
    if (f.code == code) return f;
  }
  throw UnsupportedFormat("YARP image: unsupported pixel code '" + vocab_text(code) +
                          "' (supported: rgb, bgr, rgba, bgra, mono, mo16, dec)");
}

void expect(detail::Reader& r, std::int32_t want, std::string_view what) {
  const std::size_t at = r.offset();
  const std::int32_t got = r.i32(what);
  if (got != want) {
    fail("image " + std::string(what) + ": expected " + std::to_string(want) + ", got " + std::to_string(got),
         at);
  }
}

bool must_flip(const ImageHeader& h, const ImageOptions& o) {
  return o.bottom_up_when && *o.bottom_up_when == h.top_is_low;
}

}  // namespace

std::size_t ImageHeader::stride() const {
  const std::size_t row = row_bytes();
  if (quantum <= 1) return row;
  const auto q = static_cast<std::size_t>(quantum);
  return (row + q - 1) / q * q;
}

ImageView parse_image(std::span<const std::uint8_t> body, const ImageOptions& options) {
  const TagSet& tags = options.tags;
  detail::Reader r(body);
  expect(r, tags.list, "list tag");
  expect(r, 4, "list length");
  expect(r, tags.vocab32, "tag of 'mat'");
  expect(r, static_cast<std::int32_t>(make_vocab32("mat")), "'mat'");
  expect(r, tags.vocab32, "pixel code tag");
  ImageHeader h;
  h.pixel_code = r.u32("pixel code");
  expect(r, tags.list + tags.int32, "parameter list tag");
  expect(r, 5, "parameter count");
  h.depth = r.i32("depth");
  h.image_size = r.i32("imgSize");
  const std::int32_t quantum_word = r.i32("quantum");
  if (tags.major >= 4) {
    h.quantum = quantum_word;
  } else {
    h.quantum = quantum_word & 0xffff;
    h.top_is_low = static_cast<std::int32_t>(static_cast<std::uint32_t>(quantum_word) >> 16);
  }
  h.width = r.i32("width");
  h.height = r.i32("height");
  expect(r, tags.blob, "blob tag");
  const std::size_t blob_at = r.offset();
  const std::size_t blob = r.length("image blob", options.limits.max_blob);
  if (h.depth < 1 || h.depth > 64) fail("image depth " + std::to_string(h.depth), 32);
  if (h.width < 0 || h.height < 0) {
    fail("image size " + std::to_string(h.width) + "x" + std::to_string(h.height), 44);
  }
  if (h.quantum < 0) fail("image quantum " + std::to_string(h.quantum), 40);
  // In 64 bits: width * depth * height cannot overflow for int32 width/height and depth <= 64.
  const std::uint64_t expected = std::uint64_t{h.stride()} * static_cast<std::uint64_t>(h.height);
  if (h.image_size < 0 || static_cast<std::uint64_t>(h.image_size) != expected || blob != expected) {
    fail("image " + std::to_string(h.width) + "x" + std::to_string(h.height) + " depth " +
             std::to_string(h.depth) + " quantum " + std::to_string(h.quantum) + " needs " +
             std::to_string(expected) + " bytes, imgSize says " + std::to_string(h.image_size) +
             " and the blob " + std::to_string(blob),
         blob_at);
  }
  ImageView view{h, r.bytes(blob, "image pixels")};
  if (!r.at_end()) fail(std::to_string(r.remaining()) + " bytes after the image pixels", r.offset());
  return view;
}

int mat_type_for(std::uint32_t pixel_code) { return format_of(pixel_code).mat_type; }

namespace {

const Format& checked_format(const ImageHeader& h) {
  const Format& f = format_of(h.pixel_code);
  if (h.depth != f.depth) {
    throw ProtocolError("YARP image: pixel code '" + vocab_text(h.pixel_code) + "' with depth " +
                        std::to_string(h.depth) + ", expected " + std::to_string(f.depth));
  }
  return f;
}

void decode_into(const ImageView& v, const Format& f, cv::Mat& out, bool flip) {
  const ImageHeader& h = v.header;
  if (h.width == 0 || h.height == 0) {
    out.release();
    return;
  }
  const std::size_t stride = h.stride();
  if (f.convert >= 0) {
    // 8-bit data: any stride and alignment is fine for a Mat header over the bytes.
    const cv::Mat src(h.height, h.width, f.mat_type, const_cast<std::uint8_t*>(v.pixels.data()), stride);
    cv::cvtColor(src, out, f.convert);
    if (flip) cv::flip(out, out, 0);
    return;
  }
  // Row by row with memcpy: the source may be unaligned for 16/32-bit pixels.
  out.create(h.height, h.width, f.mat_type);
  const std::size_t row = h.row_bytes();
  for (int y = 0; y < h.height; ++y) {
    const int from = flip ? h.height - 1 - y : y;
    std::memcpy(out.ptr(y), v.pixels.data() + static_cast<std::size_t>(from) * stride, row);
  }
}

}  // namespace

ImageHeader decode_image(std::span<const std::uint8_t> body, cv::Mat& out, const ImageOptions& options) {
  const ImageView v = parse_image(body, options);
  decode_into(v, checked_format(v.header), out, must_flip(v.header, options));
  return v.header;
}

cv::Mat decode_image_shared(std::span<const std::uint8_t> body, cv::Mat& fallback,
                            const ImageOptions& options, bool* shared) {
  const ImageView v = parse_image(body, options);
  const ImageHeader& h = v.header;
  const Format& f = checked_format(h);
  const std::size_t elem1 = CV_ELEM_SIZE1(f.mat_type);
  const bool wrap = f.convert < 0 && h.width > 0 && h.height > 0 && h.stride() == h.row_bytes() &&
                    !must_flip(h, options) && reinterpret_cast<std::uintptr_t>(v.pixels.data()) % elem1 == 0;
  if (shared) *shared = wrap;
  if (wrap) return cv::Mat(h.height, h.width, f.mat_type, const_cast<std::uint8_t*>(v.pixels.data()));
  decode_into(v, f, fallback, must_flip(h, options));
  return fallback;
}

// ---- encoding ----

ImageHeader image_header_for(const cv::Mat& image, const ImageEncodeOptions& options) {
  std::uint32_t code = options.pixel_code;
  if (code == 0) {
    switch (image.type()) {
      case CV_8UC3:
        code = pixel::rgb;
        break;
      case CV_8UC4:
        code = pixel::rgba;
        break;
      case CV_8UC1:
        code = pixel::mono;
        break;
      case CV_16UC1:
        code = pixel::mono16;
        break;
      case CV_32FC1:
        code = pixel::mono_float;
        break;
      default:
        throw std::invalid_argument("YARP image: no pixel code for this cv::Mat type");
    }
  }
  const Format& f = format_of(code);
  if (image.type() != f.mat_type) {
    throw std::invalid_argument("YARP image: pixel code '" + vocab_text(code) +
                                "' needs another cv::Mat type");
  }
  if (options.quantum < 0 || (options.tags.major < 4 && options.quantum > 0xffff)) {
    throw std::invalid_argument("YARP image: quantum " + std::to_string(options.quantum));
  }
  ImageHeader h;
  h.pixel_code = code;
  h.depth = f.depth;
  h.quantum = options.quantum;
  h.top_is_low = options.tags.major < 4 ? options.top_is_low : 0;
  h.width = image.cols;
  h.height = image.rows;
  h.image_size = detail::wire_length(h.stride() * static_cast<std::size_t>(h.height), "image");
  return h;
}

void append_image_header(Bytes& out, const ImageHeader& h, const TagSet& tags) {
  using namespace detail;
  put_i32(out, tags.list);
  put_i32(out, 4);
  put_i32(out, tags.vocab32);
  put_u32(out, make_vocab32("mat"));
  put_i32(out, tags.vocab32);
  put_u32(out, h.pixel_code);
  put_i32(out, tags.list + tags.int32);
  put_i32(out, 5);
  put_i32(out, h.depth);
  put_i32(out, h.image_size);
  put_u32(out, tags.major >= 4 ? static_cast<std::uint32_t>(h.quantum)
                               : (static_cast<std::uint32_t>(h.quantum) & 0xffff) |
                                     (static_cast<std::uint32_t>(h.top_is_low) << 16));
  put_i32(out, h.width);
  put_i32(out, h.height);
  put_i32(out, tags.blob);
  put_i32(out, h.image_size);
}

void append_image_pixels(Bytes& out, const cv::Mat& image, const ImageHeader& h) {
  const Format& f = format_of(h.pixel_code);
  if (image.type() != f.mat_type || image.cols != h.width || image.rows != h.height) {
    throw std::invalid_argument("YARP image: the cv::Mat does not match the header");
  }
  const std::size_t row = h.row_bytes();
  const std::size_t pad = h.stride() - row;
  const std::size_t at = out.size();
  out.resize(at + h.stride() * static_cast<std::size_t>(h.height));  // padding stays zero
  if (row == 0 || h.height == 0) return;
  std::uint8_t* dst = out.data() + at;
  if (f.convert >= 0) {
    // rgb/rgba from BGR(A): cvtColor writes straight into the padded rows of the buffer (the
    // conversion is its own inverse).
    cv::Mat rows(h.height, h.width, f.mat_type, dst, h.stride());
    cv::cvtColor(image, rows, f.convert);
    return;
  }
  for (int y = 0; y < h.height; ++y, dst += row + pad) std::memcpy(dst, image.ptr(y), row);
}

void append_image(Bytes& out, const cv::Mat& image, const ImageEncodeOptions& options) {
  const ImageHeader h = image_header_for(image, options);
  append_image_header(out, h, options.tags);
  append_image_pixels(out, image, h);
}

void append_image_message(Bytes& out, const cv::Mat& image, const std::optional<Envelope>& envelope,
                          const ImageEncodeOptions& options) {
  const ImageHeader h = image_header_for(image, options);
  MessageBuilder message(out, 3);
  append_data_command(out, envelope);
  message.end_block();
  append_image_header(out, h, options.tags);
  message.end_block();
  append_image_pixels(out, image, h);
  message.end_block();
  message.finish();
}

Bytes encode_image_message(const cv::Mat& image, const std::optional<Envelope>& envelope,
                           const ImageEncodeOptions& options) {
  Bytes out;
  append_image_message(out, image, envelope, options);
  return out;
}

}  // namespace icv::hw::yarp
