// Helpers of the hardware tests: temporary folders, test images, a scripted FrameSource.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <deque>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "icv/hw/source.hpp"

namespace hw_test {

inline std::filesystem::path shared_path(const std::string& relative) {
  return std::filesystem::path(ICV_SHARED_DIR) / relative;
}

// A fresh folder under the system's temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("icv_hw_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::vector<char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A different, non-uniform image for every seed.
inline cv::Mat pattern(cv::Size size, int type, std::uint64_t seed) {
  cv::Mat image(size, type);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  return image;
}

inline bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Plays back a script of results, then End.
class ScriptedSource : public icv::hw::FrameSource {
 public:
  explicit ScriptedSource(std::vector<icv::hw::ReadResult> script, bool live = false)
      : script_(script.begin(), script.end()) {
    info_.spec = "scripted";
    info_.kind = "test";
    info_.live = live;
  }
  icv::hw::ReadResult next() override {
    if (script_.empty()) return {};
    icv::hw::ReadResult r = std::move(script_.front());
    script_.pop_front();
    return r;
  }
  const icv::hw::SourceInfo& info() const override { return info_; }

 private:
  std::deque<icv::hw::ReadResult> script_;
  icv::hw::SourceInfo info_;
};

inline icv::hw::ReadResult frame_at(double timestamp, std::int64_t index, int value = 0) {
  icv::hw::ReadResult r;
  r.kind = icv::hw::ReadResult::Kind::Frame;
  r.frame.image = cv::Mat(2, 2, CV_8UC1, cv::Scalar(value));
  r.frame.timestamp = timestamp;
  r.frame.index = index;
  r.frame.origin = "f" + std::to_string(index);
  return r;
}

inline icv::hw::ReadResult skipped_at(double timestamp, std::int64_t index, std::string reason) {
  icv::hw::ReadResult r;
  r.kind = icv::hw::ReadResult::Kind::Skipped;
  r.frame.timestamp = timestamp;
  r.frame.index = index;
  r.reason = std::move(reason);
  return r;
}

}  // namespace hw_test

// Skips the test when ../shared (or one dataset in it) is absent.
#define HW_REQUIRE_SHARED(var, relative)                                                       \
  const std::filesystem::path var = ::hw_test::shared_path(relative);                          \
  if (!std::filesystem::exists(var)) {                                                         \
    GTEST_SKIP() << "../shared absent: " << var.string() << " not found (set ICV_SHARED_DIR)"; \
  }
