// open_source: the spec's kind decides the source; every source is wrapped in a size guard.
#include <charconv>
#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "detail.hpp"
#include "icv/hw/source.hpp"

namespace icv::hw {
namespace detail {

double epoch_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

ReadResult make_frame(cv::Mat image, double timestamp, std::int64_t index, std::int64_t sequence,
                      std::string origin) {
  ReadResult r;
  r.kind = ReadResult::Kind::Frame;
  r.frame.image = std::move(image);
  r.frame.timestamp = timestamp;
  r.frame.index = index;
  r.frame.sequence = sequence;
  r.frame.origin = std::move(origin);
  return r;
}

ReadResult make_skipped(double timestamp, std::int64_t index, std::string origin, std::string reason) {
  ReadResult r;
  r.kind = ReadResult::Kind::Skipped;
  r.frame.timestamp = timestamp;
  r.frame.index = index;
  r.frame.origin = std::move(origin);
  r.reason = std::move(reason);
  return r;
}

}  // namespace detail

namespace {

constexpr std::string_view kAcceptedForms =
    "expected dir:PATH, video:PATH, datadumper:PATH, camera:N, yarp:/PORT, or a stream URL (rtsp://, "
    "http://, https://, udp://, tcp://)";

// Frames of another size or type than the stream's first good frame would break every consumer
// that keeps per-stream buffers, so they are skipped here, once for all kinds of source.
class SizeGuard final : public FrameSource {
 public:
  explicit SizeGuard(std::unique_ptr<FrameSource> inner) : inner_(std::move(inner)) {}

  ReadResult next() override {
    ReadResult r = inner_->next();
    if (r.kind != ReadResult::Kind::Frame) return r;
    const cv::Mat& image = r.frame.image;
    if (!size_) {
      size_ = image.size();
      type_ = image.type();
      return r;
    }
    if (image.size() == *size_ && image.type() == type_) return r;
    // Name the channels only when they are what differs.
    const bool same_size = image.size() == *size_;
    const std::string is = same_size ? detail::describe(image) : detail::describe(image.size());
    const std::string stream =
        same_size ? detail::describe(*size_, CV_MAT_CN(type_)) : detail::describe(*size_);
    return detail::make_skipped(r.frame.timestamp, r.frame.index, r.frame.origin,
                                "frame " + r.frame.origin + " is " + is + ", the stream is " + stream);
  }

  const SourceInfo& info() const override { return inner_->info(); }
  std::vector<std::pair<std::string, std::int64_t>> counters() const override { return inner_->counters(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  std::optional<cv::Size> size_;  // of the first good frame
  int type_ = 0;
};

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

[[noreturn]] void bad_spec(const std::string& spec, const std::string& problem) {
  throw SourceError("source '" + spec + "': " + problem + "; " + std::string(kAcceptedForms));
}

std::unique_ptr<FrameSource> open_unguarded(const std::string& spec, const SourceOptions& options) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) bad_spec(spec, "no kind given");
  const std::string kind = detail::lowercase(std::string_view(spec).substr(0, colon));
  const std::string rest = spec.substr(colon + 1);

  if (starts_with(rest, "//")) {
    if (kind == "rtsp" || kind == "http" || kind == "https" || kind == "udp" || kind == "tcp") {
      if (rest.size() == 2) bad_spec(spec, "empty URL");
      return detail::open_url(spec, spec, options);
    }
  }
  if (kind == "dir" || kind == "video" || kind == "datadumper") {
    if (rest.empty()) bad_spec(spec, "empty path");
    if (kind == "dir") return detail::open_dir(spec, rest, options);
    if (kind == "video") return detail::open_video(spec, rest, options);
    return detail::open_datadumper(spec, rest);
  }
  if (kind == "camera") {
    int device = -1;
    const char* end = rest.data() + rest.size();
    const auto [ptr, ec] = std::from_chars(rest.data(), end, device);
    if (rest.empty() || ec != std::errc() || ptr != end || device < 0) {
      bad_spec(spec, "camera needs a device number >= 0");
    }
    return detail::open_camera(spec, device, options);
  }
  if (kind == "yarp") {
    if (rest.empty() || rest.front() != '/' || rest.size() < 2)
      bad_spec(spec, "yarp needs a port name, yarp:/PORT");
    return detail::open_yarp(spec, rest, options);
  }
  bad_spec(spec, "unknown kind '" + kind + "'");
}

}  // namespace

std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options) {
  return std::make_unique<SizeGuard>(open_unguarded(spec, options));
}

}  // namespace icv::hw
