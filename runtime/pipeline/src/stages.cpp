// Channels, filters and blobs as pipeline stages; work inside a frame is spread with TBB.
#include "icv/pipeline/stages.hpp"

#include <tbb/parallel_for.h>

#include <cgpip/dataset.hpp>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <set>

namespace icv {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

class ChannelsStage final : public Stage {
 public:
  explicit ChannelsStage(FilterSet filters) {
    std::set<int> scales;
    for (const auto& f : *filters) scales.insert(f.filter->max_side());
    scales_.assign(scales.begin(), scales.end());
  }
  std::string name() const override { return "channels"; }
  void process(FrameData& frame) override {
    const std::size_t jobs = frame.eyes.size() * scales_.size();
    std::vector<cgpip::Channels> made(jobs);
    tbb::parallel_for(std::size_t{0}, jobs, [&](std::size_t j) {
      const auto& eye = frame.eyes[j / scales_.size()];
      made[j] = cgpip::make_channels(cgpip::to_working_scale(eye.frame.image, scales_[j % scales_.size()]));
    });
    for (std::size_t j = 0; j < jobs; ++j) {
      frame.eyes[j / scales_.size()].channels[scales_[j % scales_.size()]] = std::move(made[j]);
    }
  }

 private:
  std::vector<int> scales_;
};

class FiltersStage final : public Stage {
 public:
  explicit FiltersStage(FilterSet filters) : filters_(std::move(filters)) {}
  std::string name() const override { return "filters"; }
  void process(FrameData& frame) override {
    const std::size_t count = filters_->size();
    for (auto& eye : frame.eyes) eye.detections.assign(count, {});
    tbb::parallel_for(std::size_t{0}, frame.eyes.size() * count, [&](std::size_t j) {
      EyeFrame& eye = frame.eyes[j / count];
      const Filter& filter = *(*filters_)[j % count].filter;
      const auto start = std::chrono::steady_clock::now();
      cv::Mat mask = filter.run(eye.channels.at(filter.max_side()));
      if (mask.size() != eye.frame.image.size()) {
        cv::resize(mask, mask, eye.frame.image.size(), 0, 0, cv::INTER_NEAREST);
      }
      Detection& d = eye.detections[j % count];
      d.mask = std::move(mask);
      d.run_ms = ms_since(start);
    });
  }

 private:
  FilterSet filters_;
};

class BlobsStage final : public Stage {
 public:
  explicit BlobsStage(BlobOptions options) : options_(options) {}
  std::string name() const override { return "blobs"; }
  void process(FrameData& frame) override {
    std::vector<Detection*> all;
    for (auto& eye : frame.eyes) {
      for (auto& d : eye.detections) all.push_back(&d);
    }
    tbb::parallel_for(std::size_t{0}, all.size(),
                      [&](std::size_t j) { all[j]->blobs = find_blobs(all[j]->mask, options_); });
  }

 private:
  BlobOptions options_;
};

}  // namespace

std::unique_ptr<Stage> make_channels_stage(FilterSet filters) {
  return std::make_unique<ChannelsStage>(std::move(filters));
}
std::unique_ptr<Stage> make_filters_stage(FilterSet filters) {
  return std::make_unique<FiltersStage>(std::move(filters));
}
std::unique_ptr<Stage> make_blobs_stage(BlobOptions options) { return std::make_unique<BlobsStage>(options); }

}  // namespace icv
