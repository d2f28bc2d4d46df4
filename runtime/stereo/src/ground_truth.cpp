#include "icv/stereo/ground_truth.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "icv/base/error.hpp"
#include "icv/base/files.hpp"
#include "icv/stereo/disparity.hpp"

namespace fs = std::filesystem;

namespace icv::stereo {
namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// Larger than any disparity map we would meet; keeps width * height * 4 far from overflowing.
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;

std::string read_all(const fs::path& file) {
  if (!fs::exists(file)) throw icv::InputError(quoted(file) + ": no such file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw icv::InputError(quoted(file) + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// PFM header tokens are separated by whitespace; the pixel data start after the single
// whitespace byte that ends the scale token.
class HeaderReader {
 public:
  HeaderReader(const std::string& bytes, const fs::path& file) : bytes_(bytes), file_(file) {}

  std::string token(const char* what) {
    while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[pos_])) &&
           pos_ - start < 32) {
      ++pos_;
    }
    if (pos_ == start || pos_ >= bytes_.size()) {
      throw icv::InputError(quoted(file_) + ": not a PFM file (header ends before its " + what + ")");
    }
    return bytes_.substr(start, pos_ - start);
  }
  std::size_t data_start() const { return pos_ + 1; }  // past the one whitespace byte

 private:
  const std::string& bytes_;
  const fs::path& file_;
  std::size_t pos_ = 0;
};

std::int64_t parse_dimension(const std::string& text, const char* what, const fs::path& file) {
  if (text.empty() || text.size() > 9 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    throw icv::InputError(quoted(file) + ": PFM " + what + " '" + text + "' is not a positive integer");
  }
  const std::int64_t v = std::stoll(text);
  if (v <= 0) throw icv::InputError(quoted(file) + ": PFM " + what + " must be positive, not " + text);
  return v;
}

float byte_swapped(float v) {
  std::uint32_t u = std::bit_cast<std::uint32_t>(v);
  u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
  return std::bit_cast<float>(u);
}

}  // namespace

cv::Mat1f read_pfm(const fs::path& file) {
  const std::string bytes = read_all(file);
  HeaderReader header(bytes, file);
  const std::string magic = header.token("magic");
  if (magic == "PF") {
    throw icv::InputError(quoted(file) + ": colour PFM ('PF'); a disparity map is a grey PFM ('Pf')");
  }
  if (magic != "Pf") throw icv::InputError(quoted(file) + ": not a PFM file (no 'Pf' magic)");
  const std::int64_t width = parse_dimension(header.token("width"), "width", file);
  const std::int64_t height = parse_dimension(header.token("height"), "height", file);
  const std::string scale_text = header.token("scale");
  double scale = 0.0;
  try {
    std::size_t used = 0;
    scale = std::stod(scale_text, &used);
    if (used != scale_text.size()) scale = 0.0;
  } catch (const std::exception&) {
    scale = 0.0;
  }
  if (!std::isfinite(scale) || scale == 0.0) {
    throw icv::InputError(quoted(file) + ": PFM scale '" + scale_text + "' is not a non-zero number");
  }
  if (width * height > kMaxPixels) {
    throw icv::InputError(quoted(file) + ": PFM is " + std::to_string(width) + "x" + std::to_string(height) +
                          ", larger than this reader accepts");
  }
  const std::size_t need = static_cast<std::size_t>(width * height) * sizeof(float);
  const std::size_t start = header.data_start();
  if (start > bytes.size() || bytes.size() - start < need) {
    throw icv::InputError(quoted(file) + ": PFM is truncated (" + std::to_string(width) + "x" +
                          std::to_string(height) + " needs " + std::to_string(need) + " bytes of pixels, " +
                          std::to_string(start > bytes.size() ? 0 : bytes.size() - start) + " present)");
  }
  // Negative scale: little-endian data.
  const bool swap = (scale < 0) != (std::endian::native == std::endian::little);
  cv::Mat1f out(static_cast<int>(height), static_cast<int>(width));
  for (int y = 0; y < out.rows; ++y) {
    // Rows are stored bottom to top.
    const char* src =
        bytes.data() + start + static_cast<std::size_t>(out.rows - 1 - y) * out.cols * sizeof(float);
    float* dst = out.ptr<float>(y);
    std::memcpy(dst, src, static_cast<std::size_t>(out.cols) * sizeof(float));
    if (swap) {
      for (int x = 0; x < out.cols; ++x) dst[x] = byte_swapped(dst[x]);
    }
  }
  return out;
}

void write_pfm(const fs::path& file, const cv::Mat1f& image) {
  if (image.empty()) throw icv::InputError(quoted(file) + ": cannot write an empty PFM");
  std::string bytes = "Pf\n" + std::to_string(image.cols) + " " + std::to_string(image.rows) + "\n-1\n";
  const std::size_t header = bytes.size();
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * sizeof(float);
  bytes.resize(header + row_bytes * static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    char* dst = bytes.data() + header + static_cast<std::size_t>(image.rows - 1 - y) * row_bytes;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(dst, image.ptr<float>(y), row_bytes);
    } else {
      for (int x = 0; x < image.cols; ++x) {
        const float v = byte_swapped(image(y, x));
        std::memcpy(dst + x * sizeof(float), &v, sizeof(float));
      }
    }
  }
  icv::write_file_atomically(file, bytes);
}

cv::Mat1f read_disparity_png(const fs::path& file, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw icv::InputError(quoted(file) + ": disparity scale must be positive");
  }
  if (!fs::exists(file)) throw icv::InputError(quoted(file) + ": no such file");
  cv::Mat raw;
  try {
    raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
  }
  if (raw.empty()) throw icv::InputError(quoted(file) + ": not a readable image");
  if (raw.channels() != 1 || (raw.depth() != CV_8U && raw.depth() != CV_16U)) {
    throw icv::InputError(quoted(file) +
                          ": a disparity image must be 8- or 16-bit single-channel, this has " +
                          std::to_string(raw.channels()) + " channel(s)" +
                          (raw.depth() == CV_8U || raw.depth() == CV_16U ? "" : " of another depth"));
  }
  cv::Mat1f values;
  raw.convertTo(values, CV_32F, 1.0 / scale);
  values.setTo(kUnknown, raw == 0);
  return values;
}

void write_disparity_png16(const fs::path& file, const cv::Mat1f& disparity) {
  if (disparity.empty()) throw icv::InputError(quoted(file) + ": cannot write an empty disparity map");
  cv::Mat_<std::uint16_t> out(disparity.size());
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      // Unknown and negative: 0. Disparities of 256 px and more saturate at 65535 (255.996 px).
      o[x] = (known(d[x]) && d[x] >= 0.0f)
                 ? static_cast<std::uint16_t>(std::clamp(std::lround(d[x] * 256.0f), 1L, 65535L))
                 : 0;
    }
  }
  icv::write_image_atomically(file, out);
}

cv::Mat1f read_ground_truth(const fs::path& file, double png_scale) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pfm") {
    cv::Mat1f gt = read_pfm(file);
    gt.forEach([](float& v, const int*) {
      if (!std::isfinite(v)) v = kUnknown;
    });
    return gt;
  }
  if (ext == ".png") return read_disparity_png(file, png_scale);
  throw icv::InputError(quoted(file) + ": ground truth must be a .pfm or .png file");
}

}  // namespace icv::stereo
