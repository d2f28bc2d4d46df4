// stereo-bench: SGBM, SGBM+WLS and SGBM over the full width (icv_stereo, the iCub defaults scaled to the
// width) on the two stereo pairs of ../shared with ground truth, at their own size and shrunk to the iCub's
// 320 px: bad-2.0, average and RMS error on all and on non-occluded pixels (occlusion derived from the
// truth), coverage, and the median time a frame; then the time of the feature segmentation.
// Run: build/bin/stereo-bench --shared ../shared [--repeats N] [--threads N] [--json]
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "common/cli.hpp"
#include "icv/stereo/disparity.hpp"
#include "icv/stereo/ground_truth.hpp"
#include "icv/stereo/metrics.hpp"
#include "icv/stereo/segment.hpp"

namespace fs = std::filesystem;
namespace st = icv::stereo;
using nlohmann::json;

namespace {

struct Pair {
  std::string name;
  cv::Mat left, right;
  cv::Mat1f truth;
  cv::Point fixation;  // on the object, for timing the segmentation
};

// The pair shrunk to `width` (images by area averaging; the truth sampled and its disparities
// scaled, unknown kept).
Pair shrunk(const Pair& p, int width) {
  const double f = static_cast<double>(width) / p.left.cols;
  const cv::Size size(width, static_cast<int>(std::lround(p.left.rows * f)));
  Pair out{
      p.name, {}, {}, {}, cv::Point(static_cast<int>(p.fixation.x * f), static_cast<int>(p.fixation.y * f))};
  cv::resize(p.left, out.left, size, 0, 0, cv::INTER_AREA);
  cv::resize(p.right, out.right, size, 0, 0, cv::INTER_AREA);
  cv::Mat1f t;
  cv::resize(p.truth, t, size, 0, 0, cv::INTER_NEAREST);
  out.truth = t * f;
  return out;
}

template <class F>
double median_ms(int repeats, F&& run) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

json stats_json(const st::ErrorStats& s) {
  return {{"bad_percent", s.bad_percent},
          {"average_error", s.average_error},
          {"rms_error", s.rms_error},
          {"coverage_percent", s.coverage},
          {"bad_or_missing_percent", s.bad_or_missing_percent}};
}

std::string fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Disparity quality and speed of icv_stereo on the ../shared stereo pairs (docs/benchmarks.md)."};
  std::string shared = "../shared";
  int repeats = 5, threads = -1;
  bool json_out = false;
  app.add_option("--shared", shared, "The shared/ folder")->capture_default_str();
  app.add_option("--repeats", repeats, "Timed runs per configuration (the median is reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--threads", threads, "OpenCV threads (cv::setNumThreads; -1: OpenCV's default)")
      ->capture_default_str();
  app.add_flag("--json", json_out, "Print one JSON object per row instead of a Markdown table");

  return icv_tools::run_tool("stereo-bench", app, argc, argv, [&]() -> int {
    if (threads >= 0) cv::setNumThreads(threads);
    const fs::path data = fs::path(shared) / "datasets";
    const fs::path aloe = data / "stereo-opencv-aloe-and-chessboards/aloe";
    const fs::path moto = data / "stereo-middlebury2014-motorcycle-skimage";
    std::vector<Pair> pairs{
        {"aloe",
         cgpip::read_image(aloe / "aloeL.jpg"),
         cgpip::read_image(aloe / "aloeR.jpg"),
         st::read_ground_truth(aloe / "aloeGT.png"),
         {770, 790}},
        {"motorcycle",
         cgpip::read_image(moto / "motorcycle_left.png"),
         cgpip::read_image(moto / "motorcycle_right.png"),
         st::read_ground_truth(moto / "motorcycle_disp.pfm"),
         {405, 324}},
    };
    const std::size_t native = pairs.size();
    for (std::size_t i = 0; i < native; ++i) pairs.push_back(shrunk(pairs[i], st::kReferenceWidth));

    if (!json_out) {
      std::cout << "| pair | size | method | disparities, block | bad-2.0 all | avg all | RMS all | coverage "
                   "| bad or "
                   "missing | bad-2.0 non-occ | avg non-occ | ms/frame |\n"
                << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    }
    for (const Pair& p : pairs) {
      const cv::Mat1b nonocc = st::nonoccluded_from_truth(p.truth);
      for (const auto& [wls, full_width] : {std::pair{false, false}, {true, false}, {false, true}}) {
        st::DisparityOptions options;
        options.wls = wls;
        options.full_width = full_width;
        const std::string method = std::string(wls ? "SGBM+WLS" : "SGBM") + (full_width ? " full width" : "");
        cv::Mat1f d;
        const double ms = median_ms(repeats, [&] { d = st::compute_disparity(p.left, p.right, options); });
        const st::DisparityErrors e = st::evaluate(d, p.truth, 2.0, nonocc);
        const st::SgbmParams sp = st::effective_params(options, p.left.cols);
        const std::string size = std::to_string(p.left.cols) + "x" + std::to_string(p.left.rows);
        if (json_out) {
          std::cout << json{{"pair", p.name},
                            {"size", size},
                            {"method", method},
                            {"num_disparities", sp.num_disparities},
                            {"block_size", sp.block_size},
                            {"all", stats_json(e.all)},
                            {"nonoccluded", stats_json(*e.nonoccluded)},
                            {"ms_per_frame", ms}}
                           .dump()
                    << "\n";
        } else {
          std::cout << "| " << p.name << " | " << size << " | " << method << " | " << sp.num_disparities
                    << ", " << sp.block_size << " | " << fmt(e.all.bad_percent, 2) << "% | "
                    << fmt(e.all.average_error, 2) << " | " << fmt(e.all.rms_error, 2) << " | "
                    << fmt(e.all.coverage, 1) << "% | " << fmt(e.all.bad_or_missing_percent, 1) << "% | "
                    << fmt(e.nonoccluded->bad_percent, 2) << "% | " << fmt(e.nonoccluded->average_error, 2)
                    << " | " << fmt(ms, 1) << " |\n";
        }
      }
    }
    // The feature segmentation works at 320 px whatever the input; timed on the 320 px pairs.
    for (std::size_t i = native; i < pairs.size(); ++i) {
      const Pair& p = pairs[i];
      st::SegmentResult r;
      const double ms = median_ms(repeats, [&] { r = st::segment_at(p.left, p.right, p.fixation); });
      if (json_out) {
        std::cout << json{{"pair", p.name},
                          {"segment_ms_per_frame", ms},
                          {"ok", r.ok},
                          {"matches", r.matches},
                          {"cluster_matches", r.cluster.size()}}
                         .dump()
                  << "\n";
      } else {
        std::cout << "\nsegment_at " << p.name << " " << p.left.cols << "x" << p.left.rows << ": "
                  << fmt(ms, 1) << " ms/frame (" << r.left_features << "+" << r.right_features << " corners, "
                  << r.matches << " matches, cluster of " << r.cluster.size() << (r.ok ? "" : ": " + r.reason)
                  << ")";
      }
    }
    if (!json_out) std::cout << "\n";
    return icv_tools::kExitOk;
  });
}
