// Decoding image files into stream frames, with a reason for every file that cannot be used.
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "detail.hpp"

namespace icv::hw::detail {
namespace {

// libjpeg only warns on a truncated file and decodes the missing part as grey, so cv::imread
// returns an image for it. A complete JPEG has an end-of-image marker (FF D9) after its last
// start-of-scan (FF DA); looking after the last scan skips an EXIF thumbnail's own markers.
// Entropy-coded data never holds these byte pairs (0xFF is stuffed there).
bool jpeg_is_complete(const std::vector<uchar>& bytes) {
  std::size_t last_sos = 0;
  bool seen_sos = false;
  for (std::size_t i = 0; i + 1 < bytes.size(); ++i) {
    if (bytes[i] == 0xFF && bytes[i + 1] == 0xDA) {
      last_sos = i;
      seen_sos = true;
    }
  }
  if (!seen_sos) return false;
  for (std::size_t i = last_sos + 2; i + 1 < bytes.size(); ++i) {
    if (bytes[i] == 0xFF && bytes[i + 1] == 0xD9) return true;
  }
  return false;
}

bool looks_like_jpeg(const std::vector<uchar>& bytes) {
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

}  // namespace

std::string lowercase(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool is_image_extension(std::string_view extension) {
  if (!extension.empty() && extension.front() == '.') extension.remove_prefix(1);
  static constexpr std::array<std::string_view, 10> kExtensions = {"png", "jpg", "jpeg", "ppm",  "pgm",
                                                                   "pnm", "bmp", "tif",  "tiff", "webp"};
  const std::string lower = lowercase(extension);
  return std::find(kExtensions.begin(), kExtensions.end(), lower) != kExtensions.end();
}

std::string describe(cv::Size size, int channels) {
  std::string kind;
  switch (channels) {
    case 1:
      kind = "grey";
      break;
    case 3:
      kind = "BGR";
      break;
    default:
      kind = std::to_string(channels) + "-channel";
      break;
  }
  return describe(size) + " " + kind;
}

cv::Mat to_stream_image(const cv::Mat& decoded) {
  cv::Mat eight;
  switch (decoded.depth()) {
    case CV_8U:
      eight = decoded;
      break;
    case CV_16U: {
      // An exact >>8 (convertTo with scale 1/256 would round 0xFF80 up to 256 -> 255, and 0x0180
      // to 2): the high byte is what an 8-bit sensor would have given.
      eight.create(decoded.size(), CV_MAKETYPE(CV_8U, decoded.channels()));
      const int width = decoded.cols * decoded.channels();
      for (int y = 0; y < decoded.rows; ++y) {
        const auto* in = decoded.ptr<std::uint16_t>(y);
        auto* out = eight.ptr<std::uint8_t>(y);
        for (int x = 0; x < width; ++x) out[x] = static_cast<std::uint8_t>(in[x] >> 8);
      }
      break;
    }
    default:
      return {};
  }
  cv::Mat out;
  switch (eight.channels()) {
    case 1:
    case 3:
      return eight;
    case 2:  // grey + alpha
      cv::extractChannel(eight, out, 0);
      return out;
    case 4:
      cv::cvtColor(eight, out, cv::COLOR_BGRA2BGR);
      return out;
    default:
      return {};
  }
}

LoadedImage load_image_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return {{}, "missing file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return {{}, "cannot read file"};
  std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return {{}, "cannot read file"};
  if (bytes.empty()) return {{}, "empty file (0 bytes)"};
  if (looks_like_jpeg(bytes) && !jpeg_is_complete(bytes)) {
    return {{}, "truncated JPEG (no end-of-image marker)"};
  }
  // ANYCOLOR|ANYDEPTH keeps grey files grey and 16-bit files 16-bit (so they can be shifted
  // exactly), turns colour with alpha into 3 channels, and still applies EXIF orientation (which
  // IMREAD_UNCHANGED would not).
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty()) return {{}, "cannot decode image"};
  cv::Mat image = to_stream_image(decoded);
  if (image.empty()) return {{}, "unsupported pixel format (" + describe(decoded) + ", not 8/16-bit)"};
  return {image, {}};
}

}  // namespace icv::hw::detail
