// cgpip-bench score: metrics and speed of filters on a dataset's test pairs.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <opencv2/core.hpp>

#include "bench/bench.hpp"

namespace icv_bench {
namespace fs = std::filesystem;

nlohmann::json metrics_json(const cgpip::Counts& c) {
  const cgpip::Metrics m = cgpip::metrics(c);
  return {{"mcc", m.mcc},       {"iou", m.iou}, {"f1", m.f1}, {"precision", m.precision},
          {"recall", m.recall}, {"tp", c.tp},   {"fp", c.fp}, {"tn", c.tn},
          {"fn", c.fn}};
}

namespace {

// OpenCV's own threads off while timing: "ms a frame on one thread" means one thread.
class OneOpenCvThread {
 public:
  OneOpenCvThread() : saved_(cv::getNumThreads()) { cv::setNumThreads(1); }
  ~OneOpenCvThread() { cv::setNumThreads(saved_); }
  OneOpenCvThread(const OneOpenCvThread&) = delete;
  OneOpenCvThread& operator=(const OneOpenCvThread&) = delete;

 private:
  int saved_;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

nlohmann::json score_filters(const std::vector<std::string>& specs, const cgpip::Manifest& dataset,
                             const fs::path& dataset_file, const ScoreOptions& options) {
  if (dataset.test.empty())
    throw cgpip::InputError(dataset_file.string() + ": the manifest lists no test pairs");
  std::vector<icv::NamedFilter> filters;
  for (const auto& spec : specs) filters.push_back(icv::load_named_filter(spec, options.compile));
  // The test pairs at their own size: every filter runs at its own scale and returns a mask there.
  const std::vector<cgpip::LabelledImage> images = cgpip::load_pairs(dataset.test, 0);

  std::vector<std::vector<cgpip::Counts>> counts(filters.size(), std::vector<cgpip::Counts>(images.size()));
  tbb::parallel_for(std::size_t{0}, filters.size() * images.size(), [&](std::size_t j) {
    const std::size_t f = j / images.size(), i = j % images.size();
    counts[f][i] =
        cgpip::count_binary(icv::apply_to_frame(*filters[f].filter, images[i].image), images[i].mask);
  });

  nlohmann::json out = nlohmann::json::array();
  OneOpenCvThread one_thread;
  for (std::size_t f = 0; f < filters.size(); ++f) {
    std::vector<double> rounds;
    std::vector<std::vector<double>> per_image(images.size());
    for (int r = 0; r < std::max(1, options.repeats); ++r) {
      double total = 0.0;
      for (std::size_t i = 0; i < images.size(); ++i) {
        const auto start = std::chrono::steady_clock::now();
        const cv::Mat mask = icv::apply_to_frame(*filters[f].filter, images[i].image);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        per_image[i].push_back(ms);
        total += ms;
      }
      rounds.push_back(total / static_cast<double>(images.size()));
    }
    cgpip::Counts pooled;
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t i = 0; i < images.size(); ++i) {
      pooled += counts[f][i];
      rows.push_back({{"image", fs::absolute(dataset.test[i].image).lexically_normal().string()},
                      {"mask", fs::absolute(dataset.test[i].mask).lexically_normal().string()},
                      {"metrics", metrics_json(counts[f][i])},
                      {"ms", median(per_image[i])}});
    }
    out.push_back({{"name", filters[f].name},
                   {"path", fs::absolute(filters[f].path).lexically_normal().string()},
                   {"kind", filters[f].filter->kind()},
                   {"max_side", filters[f].filter->max_side()},
                   {"pooled", metrics_json(pooled)},
                   {"ms_per_frame", median(rounds)},
                   {"images", rows}});
  }
  return {
      {"dataset", {{"name", dataset.name}, {"file", fs::absolute(dataset_file).lexically_normal().string()}}},
      {"filters", out}};
}

}  // namespace icv_bench
