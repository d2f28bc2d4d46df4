// Overlays: each filter's mask tinted in its own colour, its largest blob boxed and labelled.
#include <unistd.h>

#include <cgpip/dataset.hpp>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "icv/pipeline/sinks.hpp"

namespace icv {
namespace fs = std::filesystem;
namespace {

// Distinct, saturated colours (BGR); red first, as in the publications' figures.
const cv::Scalar kPalette[] = {{40, 40, 230},  {230, 160, 30}, {40, 200, 40}, {20, 200, 230},
                               {200, 60, 200}, {230, 230, 40}, {0, 130, 255}, {160, 100, 40}};

cv::Mat render_eye(const EyeFrame& eye, const std::vector<std::string>& names) {
  cv::Mat image;
  if (eye.frame.image.channels() == 1) {
    cv::cvtColor(eye.frame.image, image, cv::COLOR_GRAY2BGR);
  } else {
    image = eye.frame.image.clone();
  }
  for (std::size_t f = 0; f < eye.detections.size() && f < names.size(); ++f) {
    const cv::Scalar colour = kPalette[f % std::size(kPalette)];
    const Detection& d = eye.detections[f];
    cv::Mat tinted;
    cv::addWeighted(image, 0.45, cv::Mat(image.size(), image.type(), colour), 0.55, 0.0, tinted);
    tinted.copyTo(image, d.mask);
  }
  // Boxes and labels after every tint, so that no filter's tint covers another's box.
  for (std::size_t f = 0; f < eye.detections.size() && f < names.size(); ++f) {
    const Detection& d = eye.detections[f];
    if (d.blobs.empty()) continue;
    const cv::Scalar colour = kPalette[f % std::size(kPalette)];
    const Blob& b = d.blobs.front();
    cv::rectangle(image, b.box, colour, 2);
    cv::drawMarker(image, cv::Point(cvRound(b.centroid.x), cvRound(b.centroid.y)), cv::Scalar(255, 255, 255),
                   cv::MARKER_CROSS, 12, 2);
    const cv::Point label(b.box.x, std::max(12, b.box.y - 4));
    cv::putText(image, names[f], label, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(image, names[f], label, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
  }
  return image;
}

class OverlayDirSink final : public Sink {
 public:
  OverlayDirSink(fs::path dir, std::vector<std::string> names)
      : dir_(std::move(dir)), names_(std::move(names)) {}
  std::string name() const override { return "overlay"; }
  std::any prepare(const FrameData& frame) override {
    std::vector<uchar> png;
    cv::imencode(".png", render_overlay(frame, names_), png);
    return png;
  }
  void write(const FrameData& frame, const std::any& prepared) override {
    const auto& png = std::any_cast<const std::vector<uchar>&>(prepared);
    char file[32];
    std::snprintf(file, sizeof file, "%08lld.png", static_cast<long long>(frame.index));
    icv::write_file_atomically(dir_ / file, std::string(png.begin(), png.end()));
  }

 private:
  fs::path dir_;
  std::vector<std::string> names_;
};

class OverlayVideoSink final : public Sink {
 public:
  OverlayVideoSink(fs::path file, std::vector<std::string> names, double fps)
      : file_(std::move(file)), names_(std::move(names)), fps_(fps > 0 ? fps : 30.0) {
    // The extension stays last: FFmpeg picks the container from it.
    temp_ = file_.parent_path() /
            ("." + file_.stem().string() + ".tmp" + std::to_string(::getpid()) + file_.extension().string());
  }
  ~OverlayVideoSink() override {
    if (writer_.isOpened()) {
      writer_.release();
      std::error_code ec;
      fs::remove(temp_, ec);
    }
  }
  OverlayVideoSink(const OverlayVideoSink&) = delete;
  OverlayVideoSink& operator=(const OverlayVideoSink&) = delete;
  std::string name() const override { return "overlay"; }
  std::any prepare(const FrameData& frame) override { return render_overlay(frame, names_); }
  void write(const FrameData&, const std::any& prepared) override {
    const auto& image = std::any_cast<const cv::Mat&>(prepared);
    if (!writer_.isOpened()) {
      const std::string ext = file_.extension().string();
      const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                       : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      size_ = image.size();
      if (!writer_.open(temp_.string(), cv::CAP_FFMPEG, fourcc, fps_, size_, true)) {
        throw std::runtime_error(file_.string() + ": cannot open a video writer (FFmpeg)");
      }
    }
    if (image.size() == size_) writer_.write(image);
  }
  void finish() override {
    if (!writer_.isOpened()) return;
    writer_.release();
    std::error_code ec;
    fs::rename(temp_, file_, ec);
    if (ec)
      throw std::runtime_error(file_.string() + ": cannot rename the finished video (" + ec.message() + ")");
  }

 private:
  fs::path file_, temp_;
  std::vector<std::string> names_;
  double fps_;
  cv::VideoWriter writer_;
  cv::Size size_;
};

}  // namespace

cv::Mat render_overlay(const FrameData& frame, const std::vector<std::string>& filter_names) {
  std::vector<cv::Mat> eyes;
  for (const auto& eye : frame.eyes) eyes.push_back(render_eye(eye, filter_names));
  if (eyes.size() == 1) return eyes.front();
  if (eyes.size() == 2 && eyes[0].rows != eyes[1].rows) {
    cv::resize(eyes[1], eyes[1], {eyes[1].cols * eyes[0].rows / std::max(1, eyes[1].rows), eyes[0].rows});
  }
  cv::Mat side_by_side;
  cv::hconcat(eyes, side_by_side);
  return side_by_side;
}

bool is_video_path(const std::string& target) {
  const std::string ext = fs::path(target).extension().string();
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv";
}

std::unique_ptr<Sink> make_overlay_sink(const std::string& target, std::vector<std::string> filter_names,
                                        double fps) {
  if (is_video_path(target)) return std::make_unique<OverlayVideoSink>(target, std::move(filter_names), fps);
  return std::make_unique<OverlayDirSink>(target, std::move(filter_names));
}

}  // namespace icv
