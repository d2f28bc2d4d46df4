// Masks as PNG files, and the processed stream as a yarpdatadumper recording.
#include <cgpip/dataset.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "icv/pipeline/sinks.hpp"

namespace icv {
namespace fs = std::filesystem;
namespace {

double epoch_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

class MasksSink final : public Sink {
 public:
  MasksSink(fs::path dir, std::vector<std::string> names, std::vector<std::string> eyes)
      : names_(std::move(names)) {
    // Folders first, so that a bad --masks fails before the first frame.
    for (const auto& name : names_) {
      std::vector<fs::path> per_eye;
      for (const auto& eye : eyes) per_eye.push_back(eyes.size() == 1 ? dir / name : dir / name / eye);
      for (const auto& d : per_eye) {
        std::error_code ec;
        fs::create_directories(d, ec);
        if (!fs::is_directory(d))
          throw icv::SettingError({icv::Setting{"masks"}, ": cannot create " + d.string()});
      }
      dirs_.push_back(std::move(per_eye));
    }
  }
  std::string name() const override { return "masks"; }
  std::any prepare(const FrameData& frame) override {
    std::vector<std::string> encoded;
    for (const auto& eye : frame.eyes) {
      for (const auto& d : eye.detections) {
        std::vector<uchar> png;
        cv::imencode(".png", d.mask, png);
        encoded.emplace_back(png.begin(), png.end());
      }
    }
    return encoded;
  }
  void write(const FrameData& frame, const std::any& prepared) override {
    const auto& encoded = std::any_cast<const std::vector<std::string>&>(prepared);
    char file[32];
    std::snprintf(file, sizeof file, "%08lld.png", static_cast<long long>(frame.index));
    std::size_t k = 0;
    for (std::size_t e = 0; e < frame.eyes.size(); ++e) {
      for (std::size_t f = 0; f < frame.eyes[e].detections.size(); ++f, ++k) {
        icv::write_file_atomically(dirs_[f][e] / file, encoded[k]);
      }
    }
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<fs::path>> dirs_;  // by filter, then eye
};

class RecordSink final : public Sink {
 public:
  RecordSink(const fs::path& dir, std::vector<std::string> names, const std::vector<std::string>& eyes)
      : names_(std::move(names)) {
    std::error_code ec;
    fs::create_directory(dir, ec);
    if (!fs::is_directory(dir))
      throw icv::SettingError({icv::Setting{"record"}, ": cannot create " + dir.string()});
    try {
      for (const auto& eye : eyes) {
        eyes_.push_back(std::make_unique<hw::DataDumperWriter>(dir / eye, hw::DataDumperWriter::Type::Image,
                                                               "/icv-run/" + eye));
      }
      detections_ = std::make_unique<hw::DataDumperWriter>(
          dir / "detections", hw::DataDumperWriter::Type::Bottle, "/icv-run/detections:o");
    } catch (const hw::SourceError& e) {
      throw icv::SettingError({icv::Setting{"record"}, std::string(": ") + e.what()});
    }
  }
  std::string name() const override { return "record"; }
  void write(const FrameData& frame, const std::any&) override {
    const double rx = epoch_now();
    for (std::size_t e = 0; e < frame.eyes.size() && e < eyes_.size(); ++e) {
      const hw::Frame& f = frame.eyes[e].frame;
      eyes_[e]->write_image(f.sequence >= 0 ? f.sequence : frame.index, f.timestamp, rx, f.image);
    }
    detections_->write_bottle(frame.index, frame.timestamp, rx, detections_bottle(frame, names_));
  }
  void finish() override {
    for (auto& eye : eyes_) eye->close();
    detections_->close();
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<hw::DataDumperWriter>> eyes_;
  std::unique_ptr<hw::DataDumperWriter> detections_;
};

}  // namespace

std::unique_ptr<Sink> make_masks_sink(const std::string& dir, std::vector<std::string> filter_names,
                                      std::vector<std::string> eye_names) {
  return std::make_unique<MasksSink>(dir, std::move(filter_names), std::move(eye_names));
}

std::unique_ptr<Sink> make_record_sink(const std::string& dir, std::vector<std::string> filter_names,
                                       std::vector<std::string> eye_names) {
  return std::make_unique<RecordSink>(dir, std::move(filter_names), eye_names);
}

}  // namespace icv
