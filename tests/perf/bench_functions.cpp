// Google Benchmark: the cost of every function of the table on one 320x240 frame, one thread.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "cgpip/channels.hpp"
#include "cgpip/functions.hpp"

namespace {

const cgpip::Channels& frame() {
  static const cgpip::Channels channels = [] {
    cv::Mat image(240, 320, CV_8UC3);
    cv::RNG rng(1);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    cv::GaussianBlur(image, image, cv::Size(7, 7), 2.0);
    return cgpip::make_channels(image);
  }();
  return channels;
}

void run_function(benchmark::State& state, int index, int p) {
  cv::setNumThreads(1);
  const auto& spec = cgpip::function_table()[static_cast<std::size_t>(index)];
  cgpip::Params params{37.5f, p, p, 4, 2};
  const cv::Mat& a = frame()[1];
  const cv::Mat& b = frame()[5];
  for (auto _ : state) {
    if (!spec.eval) continue;
    cv::Mat out = spec.eval(a, b, params);
    benchmark::DoNotOptimize(out.data);
  }
}

// What MEDIAN ran before its own median (cgpip/median.hpp), on the same frame.
void run_opencv_median(benchmark::State& state, int k) {
  cv::setNumThreads(1);
  const cv::Mat& a = frame()[1];
  for (auto _ : state) {
    cv::Mat out;
    cv::medianBlur(a, out, k);
    benchmark::DoNotOptimize(out.data);
  }
}

// One benchmark per function at a small and a large size parameter (and MEDIAN at 1, its 3x3).
const int registered = [] {
  const auto table = cgpip::function_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    for (const int p : {1, 2, 16}) {
      if (p == 1 && std::string(table[i].name) != "MEDIAN") continue;
      benchmark::RegisterBenchmark(("fn/" + std::string(table[i].name) + "/p" + std::to_string(p)).c_str(),
                                   run_function, static_cast<int>(i), p)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (const int k : {3, 5})
    benchmark::RegisterBenchmark(("ref/cv::medianBlur/k" + std::to_string(k)).c_str(), run_opencv_median, k)
        ->Unit(benchmark::kMicrosecond);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
