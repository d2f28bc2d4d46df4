// Median milliseconds per frame, one thread: a genome interpreted (cgpip::apply_filter) and as
// emitted, compiled C++, before and after pruning. Not built by CMake: run_emitted_perf.sh emits
// OriginalFilter and PrunedFilter with cgpip-emit and compiles this file with them against a
// staged install (pkg-config icvision).
//   emitted_perf ORIGINAL.json PRUNED.json FRAME... [--reps N]
#include <algorithm>
#include <cgpip/dataset.hpp>
#include <cgpip/evaluate.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "OriginalFilter.hpp"
#include "PrunedFilter.hpp"

namespace {

// Median ms per frame of each runner; the runners take turns on every frame, so that drift in the
// machine's speed (other load, frequency scaling) affects them alike.
std::vector<double> median_ms(const std::vector<cv::Mat>& frames, int reps,
                              const std::vector<std::function<cv::Mat(const cv::Mat&)>>& runners) {
  std::vector<std::vector<double>> ms(runners.size());
  for (const auto& f : frames)
    for (const auto& run : runners) (void)run(f);  // warm-up
  for (int r = 0; r < reps; ++r) {
    for (const auto& f : frames) {
      for (std::size_t k = 0; k < runners.size(); ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        const cv::Mat mask = runners[k](f);
        ms[k].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (mask.empty()) std::abort();
      }
    }
  }
  std::vector<double> medians;
  for (auto& m : ms) {
    std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(m.size() / 2), m.end());
    medians.push_back(m[m.size() / 2]);
  }
  return medians;
}

int active_nodes(const cgpip::LoadedGenome& g) {
  return static_cast<int>(cgpip::decode(g.genome).steps.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s ORIGINAL.json PRUNED.json FRAME... [--reps N]\n", argv[0]);
    return 2;
  }
  try {
    cv::setNumThreads(1);
    const cgpip::LoadedGenome original = cgpip::load_genome(argv[1]), pruned = cgpip::load_genome(argv[2]);
    std::vector<cv::Mat> frames;
    int reps = 30;
    for (int i = 3; i < argc; ++i) {
      if (std::strcmp(argv[i], "--reps") == 0 && i + 1 < argc) {
        reps = std::max(1, std::atoi(argv[++i]));
      } else {
        frames.push_back(cgpip::read_image(argv[i]));
      }
    }
    OriginalFilter emitted_original;
    PrunedFilter emitted_pruned;
    // The four must agree before they are timed.
    for (const auto& f : frames) {
      const cv::Mat ref = cgpip::apply_filter(original, f);
      if (cv::countNonZero(ref != emitted_original.apply(f)) ||
          cv::countNonZero(ref != cgpip::apply_filter(pruned, f)) ||
          cv::countNonZero(ref != emitted_pruned.apply(f))) {
        std::fprintf(stderr, "emitted_perf: the filters disagree on a frame\n");
        return 1;
      }
    }
    const auto medians = median_ms(frames, reps,
                                   {[&](const cv::Mat& f) { return cgpip::apply_filter(original, f); },
                                    [&](const cv::Mat& f) { return emitted_original.apply(f); },
                                    [&](const cv::Mat& f) { return cgpip::apply_filter(pruned, f); },
                                    [&](const cv::Mat& f) { return emitted_pruned.apply(f); }});
    const double interpreted = medians[0], emitted = medians[1], interpreted_pruned = medians[2],
                 emitted_pruned_ms = medians[3];
    const nlohmann::json j = {{"frame_size", {frames.front().cols, frames.front().rows}},
                              {"frames", frames.size()},
                              {"reps", reps},
                              {"threads", 1},
                              {"max_side", original.max_side},
                              {"active_nodes", active_nodes(original)},
                              {"active_nodes_pruned", active_nodes(pruned)},
                              {"ms_interpreted", interpreted},
                              {"ms_emitted", emitted},
                              {"ms_interpreted_pruned", interpreted_pruned},
                              {"ms_emitted_pruned", emitted_pruned_ms}};
    std::printf("%s\n", j.dump().c_str());
    std::fprintf(
        stderr,
        "median ms per %dx%d frame, one thread: interpreted %.3f, emitted %.3f, emitted after pruning %.3f "
        "(interpreted after pruning %.3f); active nodes %d -> %d\n",
        frames.front().cols, frames.front().rows, interpreted, emitted, emitted_pruned_ms, interpreted_pruned,
        active_nodes(original), active_nodes(pruned));
  } catch (const cgpip::InputError& e) {
    std::fprintf(stderr, "emitted_perf: %s\n", e.what());
    return 2;
  }
  return 0;
}
