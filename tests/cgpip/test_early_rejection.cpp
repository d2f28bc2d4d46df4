// Exact early rejection (issue 19): the bound never falls below a reachable score, and the search
// finds the same genomes with it as without it.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cgpip/evolve.hpp"
#include "cgpip/score_bound.hpp"
#include "test_support.hpp"

namespace {

using cgpip::ClassSizes;
using cgpip::Counts;
using cgpip::Pooling;

constexpr Pooling kPoolings[] = {Pooling::kPooled, Pooling::kMean, Pooling::kMin};

Counts random_counts(std::mt19937& rng, int max) {
  std::uniform_int_distribution<int> d(0, max);
  return {d(rng), d(rng), d(rng), d(rng)};
}

// Every completion of `remaining` (each image's objects split into TP/FN, background into FP/TN),
// calling f with the whole list of counts.
template <typename F>
void each_completion(std::vector<Counts>& all, const std::vector<ClassSizes>& remaining, std::size_t next,
                     const F& f) {
  if (next == remaining.size()) {
    f(all);
    return;
  }
  const ClassSizes& r = remaining[next];
  for (std::int64_t tp = 0; tp <= r.objects; ++tp) {
    for (std::int64_t fp = 0; fp <= r.background; ++fp) {
      all.push_back({tp, fp, r.background - fp, r.objects - tp});
      each_completion(all, remaining, next + 1, f);
      all.pop_back();
    }
  }
}

TEST(ScoreBound, NeverBelowTheScoreOfAnyCompletion) {
  std::mt19937 rng(19);
  int cases = 0;
  for (const Pooling pooling : kPoolings) {
    for (int trial = 0; trial < 3000; ++trial) {
      std::uniform_int_distribution<int> count(0, 3);
      std::vector<Counts> known;
      const int n_known = count(rng);
      // Small counts reach the degenerate cases (an empty class, an MCC of +-1).
      for (int k = 0; k < n_known; ++k) known.push_back(random_counts(rng, trial % 2 ? 3 : 9));
      std::vector<ClassSizes> remaining;
      const int n_remaining = std::uniform_int_distribution<int>(0, 2)(rng);
      for (int k = 0; k < n_remaining; ++k) {
        std::uniform_int_distribution<int> size(0, n_remaining == 2 ? 3 : 6);
        remaining.push_back({size(rng), size(rng)});
      }
      const double bound = cgpip::score_bound(known, remaining, pooling);
      std::vector<Counts> all = known;
      each_completion(all, remaining, 0, [&](const std::vector<Counts>& full) {
        const double score = std::abs(cgpip::pooled_score(full, pooling));
        ASSERT_GE(bound, score) << cgpip::to_string(pooling) << " trial " << trial;
        ++cases;
      });
    }
  }
  EXPECT_GT(cases, 10000);
}

TEST(ScoreBound, HoldsForImageSizedCountsAtTheCorners) {
  // Large counts (rounding in the MCC): the extreme completions and random ones.
  std::mt19937 rng(7);
  for (const Pooling pooling : kPoolings) {
    for (int trial = 0; trial < 2000; ++trial) {
      std::vector<Counts> known{random_counts(rng, 40000)};
      if (trial % 3 == 0) known.push_back(random_counts(rng, 40000));
      std::uniform_int_distribution<int> size(0, 40000);
      std::vector<ClassSizes> remaining{{size(rng), size(rng)}};
      const double bound = cgpip::score_bound(known, remaining, pooling);
      const ClassSizes r = remaining.front();
      std::uniform_int_distribution<std::int64_t> tp_d(0, r.objects), fp_d(0, r.background);
      for (int k = 0; k < 8; ++k) {
        const std::int64_t tp = k < 2 ? (k ? r.objects : 0) : tp_d(rng);
        const std::int64_t fp = k < 4 ? (k % 2 ? r.background : 0) : fp_d(rng);
        std::vector<Counts> full = known;
        full.push_back({tp, fp, r.background - fp, r.objects - tp});
        ASSERT_GE(bound, std::abs(cgpip::pooled_score(full, pooling))) << trial;
      }
    }
  }
}

TEST(ScoreBound, IsTightEnoughToReject) {
  // A known image scoring 0 of two: the mean can reach only 0.5, the min 0, the pooled MCC less
  // than 1 when the first image holds many pixels.
  const std::vector<Counts> known{{100, 100, 100, 100}};
  const std::vector<ClassSizes> remaining{{50, 50}};
  EXPECT_NEAR(cgpip::score_bound(known, remaining, Pooling::kMean), 0.5, 1e-6);
  EXPECT_NEAR(cgpip::score_bound(known, remaining, Pooling::kMin), 0.0, 1e-6);
  EXPECT_LT(cgpip::score_bound(known, remaining, Pooling::kPooled), 0.5);
  // Nothing left: the bound is the score itself.
  EXPECT_NEAR(cgpip::score_bound(known, {}, Pooling::kPooled), 0.0, 1e-6);
}

// Generated scenes: a red box on a noisy table, a grey box, speckles (as in test_evolve).
std::vector<cgpip::LabelledImage> generated_pairs(int count) {
  std::vector<cgpip::LabelledImage> out;
  cv::RNG rng(23);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(48, 64, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(140));
    cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
    const cv::Rect box(6 + 9 * i, 8 + 4 * i, 20 - 3 * i, 14);
    cv::rectangle(image, box, cv::Scalar(50, 60, 190), cv::FILLED);
    cv::rectangle(mask, box, cv::Scalar(255), cv::FILLED);
    cv::rectangle(image, cv::Rect(38 - 7 * i, 28, 14, 12), cv::Scalar(150, 140, 150), cv::FILLED);
    for (int k = 0; k < 8; ++k)
      cv::circle(image, cv::Point(rng.uniform(0, 64), rng.uniform(0, 48)), 1, cv::Scalar(60, 50, 180),
                 cv::FILLED);
    cv::Mat noise(image.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(50));
    image += noise;
    out.push_back({image, mask, "generated" + std::to_string(i)});
  }
  return out;
}

struct Run {
  cgpip::Genome best;
  double fitness = 0.0;
  cgpip::EvolveStats stats;
  nlohmann::json checkpoint;
};

Run run(const cgpip::TrainingSet& set, int threads, bool early, std::int64_t evals, int nodes = 20) {
  cgpip::EvolveConfig c;
  c.nodes = nodes;
  c.threads = threads;
  c.max_evals = evals;
  c.seed = 5;
  c.early_rejection = early;
  cgpip::Evolution e(set, c);
  e.run(nullptr);
  Run r{e.best(), e.best_evaluation().fitness, e.stats(), e.checkpoint()};
  r.checkpoint["stats"].erase("rejected_early");
  r.checkpoint.erase("elapsed");
  return r;
}

// The same search with and without early rejection: genome, fitness, every count but the
// rejections, and the whole search state (islands' parents and generators).
void expect_same_search(const cgpip::TrainingSet& set, std::int64_t evals, int nodes = 20) {
  const Run off = run(set, 1, false, evals, nodes);
  EXPECT_EQ(off.stats.rejected_early, 0);
  for (const int threads : {1, 2}) {
    const Run on = run(set, threads, true, evals, nodes);
    EXPECT_EQ(on.best, off.best) << threads << " threads";
    EXPECT_EQ(on.fitness, off.fitness);
    EXPECT_EQ(on.stats.evaluations, off.stats.evaluations);
    EXPECT_EQ(on.stats.evaluated, off.stats.evaluated);
    EXPECT_EQ(on.stats.skipped_identical, off.stats.skipped_identical);
    EXPECT_EQ(on.stats.computed_nodes, off.stats.computed_nodes);
    EXPECT_EQ(on.stats.reused_nodes, off.stats.reused_nodes);
    EXPECT_EQ(on.checkpoint, off.checkpoint);
    EXPECT_GT(on.stats.rejected_early, 0) << "nothing was rejected: the test tests nothing";
    EXPECT_LE(on.stats.rejected_early, on.stats.evaluated);
  }
}

TEST(EarlyRejection, SameSearchOnGeneratedImagesForEveryPooling) {
  const auto images = generated_pairs(3);
  for (const Pooling pooling : kPoolings) {
    SCOPED_TRACE(cgpip::to_string(pooling));
    expect_same_search(cgpip::make_training_set(images, {}, 3, {}, pooling), 1500);
    // Held-out tiles and two augmented copies of each image (9 images to stop early in).
    cgpip::AugmentConfig augment;
    augment.copies = 2;
    expect_same_search(cgpip::make_training_set(images, augment, 3, {.share = 0.25, .tile = 8}, pooling),
                       1000);
  }
}

TEST(EarlyRejection, SameSearchWithoutParsimony) {
  const auto set = cgpip::make_training_set(generated_pairs(2), {}, 4, {}, Pooling::kMean);
  cgpip::EvolveConfig c;
  c.nodes = 20;
  c.max_evals = 1200;
  c.parsimony = false;
  c.threads = 2;
  cgpip::Evolution on(set, c);
  on.run(nullptr);
  c.early_rejection = false;
  cgpip::Evolution off(set, c);
  off.run(nullptr);
  EXPECT_GT(on.stats().rejected_early, 0);
  EXPECT_EQ(on.best(), off.best());
  EXPECT_EQ(on.stats().computed_nodes, off.stats().computed_nodes);
}

TEST(EarlyRejection, SameSearchOnTheGelatinBoxFrames) {
  ICV_REQUIRE_DATASET(images_dir, "vosvs-ycb-robot/gl_gelatin_box/images");
  const auto masks_dir = images_dir.parent_path() / "masks_640x480";
  // The standard task's frames at a smaller working scale, so that the test stays short.
  const auto pairs = cgpip::load_pairs({{images_dir / "00017.png", masks_dir / "00017.png"},
                                        {images_dir / "00007.png", masks_dir / "00007.png"}},
                                       160);
  for (const Pooling pooling : kPoolings) {
    SCOPED_TRACE(cgpip::to_string(pooling));
    expect_same_search(cgpip::make_training_set(pairs, {}, 5, cgpip::kDefaultHoldout, pooling), 3000, 50);
  }
  cgpip::AugmentConfig augment;
  augment.copies = 2;
  expect_same_search(cgpip::make_training_set(pairs, augment, 5, cgpip::kDefaultHoldout, Pooling::kMean),
                     2000, 50);
}

TEST(EarlyRejection, AnEvaluationNotRejectedIsTheFullOneAndARejectedOneCannotMeetTheNeed) {
  const auto set =
      cgpip::make_training_set(generated_pairs(3), {}, 6, {.share = 0.25, .tile = 8}, Pooling::kMean);
  cgpip::Rng rng(31);
  int rejected = 0, kept = 0;
  for (int k = 0; k < 200; ++k) {
    const auto ph = cgpip::decode(cgpip::random_genome(25, rng));
    cgpip::EvalCounters counters;
    const auto full = cgpip::evaluate(ph, set, nullptr, nullptr, counters);
    // Any order of the images gives the same scores; every third evaluation takes them backwards.
    const std::vector<std::size_t> backwards{2, 1, 0};
    cgpip::Acceptance need{.fitness = rng.uniform(0.0, 1.0), .strict = k % 2 == 0, .order = {}};
    if (k % 3 == 0) need.order = backwards;
    cgpip::NodeCache cache;
    const auto e = cgpip::evaluate(ph, set, nullptr, &cache, counters, &need);
    if (e.rejected) {
      ++rejected;
      EXPECT_TRUE(need.strict ? full.fitness >= need.fitness : full.fitness > need.fitness);
      EXPECT_TRUE(std::isinf(e.fitness));
      EXPECT_TRUE(cache.empty());
    } else {
      ++kept;
      EXPECT_EQ(e.fitness, full.fitness);
      EXPECT_EQ(e.mcc, full.mcc);
      EXPECT_EQ(e.validation_mcc, full.validation_mcc);
      EXPECT_EQ(e.counts.tp, full.counts.tp);
      EXPECT_EQ(e.counts.fp, full.counts.fp);
      EXPECT_EQ(e.image_counts.size(), full.image_counts.size());
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(kept, 0);
}

}  // namespace
