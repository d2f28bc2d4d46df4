// video:PATH (a file, read through FFmpeg) and live sources (camera:N, stream URLs), which are
// reopened by ReconnectingSource when they fail.
#include <cmath>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "detail.hpp"
#include "icv/hw/reconnect.hpp"

namespace icv::hw::detail {
namespace {

class VideoFileSource final : public FrameSource {
 public:
  VideoFileSource(SourceInfo info, cv::VideoCapture capture, std::string origin, double fallback_fps)
      : info_(std::move(info)),
        capture_(std::move(capture)),
        origin_(std::move(origin)),
        fps_(info_.nominal_fps > 0.0 ? info_.nominal_fps : fallback_fps) {}

  ReadResult next() override {
    if (ended_) return {};
    cv::Mat decoded;
    if (!capture_.read(decoded) || decoded.empty()) {
      ended_ = true;
      capture_.release();
      return {};
    }
    const std::int64_t index = index_++;
    const std::string origin = origin_ + "#" + std::to_string(index);
    const double timestamp = frame_time(index);
    cv::Mat image = to_stream_image(decoded);
    if (image.empty()) return make_skipped(timestamp, index, origin, "unsupported pixel format");
    return make_frame(std::move(image), timestamp, index, -1, origin);
  }

  const SourceInfo& info() const override { return info_; }

 private:
  // The decoder's presentation time of the frame just read; containers without timestamps give
  // 0 (or garbage) after the first frame, then the frame's place at the nominal rate is used.
  double frame_time(std::int64_t index) {
    const double msec = capture_.get(cv::CAP_PROP_POS_MSEC);
    const bool usable = std::isfinite(msec) && msec >= 0.0 && (index == 0 || msec / 1000.0 > last_time_);
    const double t = usable ? msec / 1000.0 : static_cast<double>(index) / fps_;
    last_time_ = t;
    return t;
  }

  SourceInfo info_;
  cv::VideoCapture capture_;
  std::string origin_;
  double fps_;
  double last_time_ = 0.0;
  std::int64_t index_ = 0;
  bool ended_ = false;
};

// One connection to a camera or URL. End on the first failed read: reconnecting is the wrapper's
// job. Origins are left empty for the wrapper to number across connections.
class LiveCaptureSource final : public FrameSource {
 public:
  LiveCaptureSource(SourceInfo info, cv::VideoCapture capture)
      : info_(std::move(info)), capture_(std::move(capture)) {}

  ReadResult next() override {
    if (ended_ || !capture_.grab()) return end();
    const double timestamp = epoch_now();  // at grab, before the (slower) decode
    cv::Mat decoded;
    if (!capture_.retrieve(decoded) || decoded.empty()) return end();
    cv::Mat image = to_stream_image(decoded);
    if (image.empty()) return make_skipped(timestamp, index_++, {}, "unsupported pixel format");
    return make_frame(std::move(image), timestamp, index_++, -1, {});
  }

  const SourceInfo& info() const override { return info_; }

 private:
  ReadResult end() {
    ended_ = true;
    capture_.release();
    return {};
  }

  SourceInfo info_;
  cv::VideoCapture capture_;
  std::int64_t index_ = 0;
  bool ended_ = false;
};

// Linux cameras are V4L2 devices. Asking V4L2 directly skips GStreamer's plugin scan on every
// (re)open: seconds saved per attempt, and the leaks of its USB plugins under LeakSanitizer.
#if defined(__linux__)
constexpr int kCameraApi = cv::CAP_V4L2;
#else
constexpr int kCameraApi = cv::CAP_ANY;
#endif

SourceInfo live_info(const std::string& spec, const std::string& kind) {
  SourceInfo info;
  info.spec = spec;
  info.kind = kind;
  info.live = true;
  return info;
}

std::unique_ptr<FrameSource> wrap_capture(const SourceInfo& base, cv::VideoCapture capture) {
  if (!capture.isOpened()) return nullptr;
  SourceInfo info = base;
  const double fps = capture.get(cv::CAP_PROP_FPS);
  info.nominal_fps = std::isfinite(fps) && fps > 0.0 ? fps : 0.0;
  return std::make_unique<LiveCaptureSource>(std::move(info), std::move(capture));
}

}  // namespace

std::unique_ptr<FrameSource> open_video(const std::string& spec, const std::filesystem::path& file,
                                        const SourceOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw SourceError(spec + ": no such file");
  cv::VideoCapture capture;
  try {
    capture.open(file.string(), cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    throw SourceError(spec + ": cannot open (" + e.what() + ")");
  }
  if (!capture.isOpened()) throw SourceError(spec + ": cannot open (not a video FFmpeg can read)");

  SourceInfo info;
  info.spec = spec;
  info.kind = "video";
  const double fps = capture.get(cv::CAP_PROP_FPS);
  info.nominal_fps = std::isfinite(fps) && fps > 0.0 ? fps : 0.0;
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  info.frame_count = std::isfinite(count) && count > 0.0 ? static_cast<std::int64_t>(count) : -1;
  return std::make_unique<VideoFileSource>(std::move(info), std::move(capture), file.string(),
                                           options.dir_fps);
}

std::unique_ptr<FrameSource> open_camera(const std::string& spec, int device, const SourceOptions& options) {
  const SourceInfo info = live_info(spec, "camera");
  auto opener = [info, device]() -> std::unique_ptr<FrameSource> {
    return wrap_capture(info, cv::VideoCapture(device, kCameraApi));
  };
  return std::make_unique<ReconnectingSource>(info, std::move(opener), options);
}

std::unique_ptr<FrameSource> open_url(const std::string& spec, const std::string& url,
                                      const SourceOptions& options) {
  const SourceInfo info = live_info(spec, "url");
  auto opener = [info, url]() -> std::unique_ptr<FrameSource> {
    // FFmpeg is the backend for network streams; bounded timeouts keep a dead server from
    // blocking the reconnect loop (and a stop request) for FFmpeg's default of 30 s or more.
    const std::vector<int> params = {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, 10000, cv::CAP_PROP_READ_TIMEOUT_MSEC,
                                     5000};
    return wrap_capture(info, cv::VideoCapture(url, cv::CAP_FFMPEG, params));
  };
  return std::make_unique<ReconnectingSource>(info, std::move(opener), options);
}

}  // namespace icv::hw::detail
