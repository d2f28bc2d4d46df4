#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cgpip/evolve.hpp"
#include "test_support.hpp"

namespace {

// A small scene: a red box on a noisy table under a light gradient, with a grey box and small red
// speckles as distractors, so that no single channel threshold is perfect.
std::vector<cgpip::LabelledImage> synthetic_pairs(int count) {
  std::vector<cgpip::LabelledImage> out;
  cv::RNG rng(5);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(48, 64, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(120));
    cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
    const cv::Rect box(8 + 10 * i, 10 + 3 * i, 18, 14);
    cv::rectangle(image, box, cv::Scalar(40, 40, 200), cv::FILLED);
    cv::rectangle(mask, box, cv::Scalar(255), cv::FILLED);
    cv::rectangle(image, cv::Rect(40 - 8 * i, 30, 12, 10), cv::Scalar(150, 150, 150), cv::FILLED);
    for (int k = 0; k < 6; ++k) {
      cv::circle(image, cv::Point(rng.uniform(0, 64), rng.uniform(0, 48)), 1, cv::Scalar(50, 50, 190),
                 cv::FILLED);
    }
    for (int x = 0; x < image.cols; ++x) {
      image.col(x) += cv::Scalar::all(x);  // light from the right
    }
    cv::Mat noise(image.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(40));
    image += noise;
    out.push_back({image, mask, "synthetic" + std::to_string(i)});
  }
  return out;
}

cgpip::EvolveConfig small_config(int threads, std::int64_t max_evals) {
  cgpip::EvolveConfig c;
  c.nodes = 20;
  c.threads = threads;
  c.max_evals = max_evals;
  c.target_fitness = 0.0;
  c.seed = 11;
  return c;
}

TEST(Evolve, SameSeedSameGenomeForAnyThreadCount) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 11);
  cgpip::Evolution one(set, small_config(1, 1500));
  one.run(nullptr);
  cgpip::Evolution two(set, small_config(2, 1500));
  two.run(nullptr);
  cgpip::Evolution three(set, small_config(3, 1500));
  three.run(nullptr);
  EXPECT_EQ(one.best(), two.best());
  EXPECT_EQ(one.best(), three.best());
  EXPECT_EQ(one.best_evaluation().fitness, two.best_evaluation().fitness);
}

TEST(Evolve, EvaluationBudgetIsExact) {
  const auto set = cgpip::make_training_set(synthetic_pairs(1), {}, 1);
  for (const std::int64_t budget : {0, 8, 9, 100, 333}) {
    auto c = small_config(2, budget);
    cgpip::Evolution e(set, c);
    const auto reason = e.run(nullptr);
    if (reason == cgpip::StopReason::kMaxEvals) {
      EXPECT_EQ(e.stats().evaluations, std::max<std::int64_t>(budget, c.islands)) << budget;
    }
    EXPECT_LE(e.stats().evaluations, std::max<std::int64_t>(budget, c.islands));
  }
}

TEST(Evolve, ImprovesOnTheInitialPopulationAndCountsReuse) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 2);
  cgpip::Evolution e(set, small_config(2, 0));
  e.run(nullptr);
  const double initial = e.best_evaluation().fitness;
  cgpip::Evolution longer(set, small_config(2, 3000));
  longer.run(nullptr);
  EXPECT_LT(longer.best_evaluation().fitness, initial);
  EXPECT_LT(longer.best_evaluation().fitness, 0.2);  // a red box is easy
  const auto& s = longer.stats();
  EXPECT_GT(s.skipped_identical, 0);
  EXPECT_GT(s.reused_nodes, 0);
  EXPECT_EQ(s.evaluations, s.evaluated + s.skipped_identical);
}

TEST(Evolve, IncrementalEvaluationEqualsFullEvaluation) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 3);
  cgpip::Rng rng(9);
  for (int k = 0; k < 30; ++k) {
    cgpip::Genome parent = cgpip::random_genome(30, rng);
    cgpip::NodeCache cache;
    cgpip::EvalCounters counters;
    cgpip::evaluate(cgpip::decode(parent), set, nullptr, &cache, counters);
    cgpip::Genome child = parent;
    cgpip::mutate(child, 5, rng);
    const auto ph = cgpip::decode(child);
    const auto incremental = cgpip::evaluate(ph, set, &cache, nullptr, counters);
    const auto full = cgpip::evaluate(ph, set, nullptr, nullptr, counters);
    EXPECT_EQ(incremental.counts.tp, full.counts.tp);
    EXPECT_EQ(incremental.counts.fp, full.counts.fp);
    EXPECT_EQ(incremental.counts.tn, full.counts.tn);
    EXPECT_EQ(incremental.counts.fn, full.counts.fn);
  }
}

TEST(Evolve, ResumingFromACheckpointGivesTheUninterruptedResult) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 4);
  cgpip::Evolution straight(set, small_config(2, 2000));
  straight.run(nullptr);

  nlohmann::json saved;
  cgpip::Evolution first(set, small_config(1, 2000));
  std::atomic<bool> interrupt{false};
  int syncs = 0;
  first.run(
      [&](const cgpip::SyncRecord&) {
        if (++syncs == 3) {
          saved = first.checkpoint();
          interrupt = true;  // the process "dies" after the third synchronisation
        }
      },
      &interrupt);
  ASSERT_FALSE(saved.is_null());
  cgpip::Evolution resumed(set, small_config(2, 2000));
  resumed.restore(saved, "checkpoint");
  resumed.run(nullptr);
  EXPECT_EQ(resumed.best(), straight.best());
  EXPECT_EQ(resumed.stats().evaluations, straight.stats().evaluations);
}

TEST(Evolve, RestoreRejectsOtherSettings) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 4);
  cgpip::Evolution e(set, small_config(1, 100));
  const auto saved = e.checkpoint();
  auto other = small_config(1, 100);
  other.seed = 12;
  cgpip::Evolution f(set, other);
  EXPECT_THROW(f.restore(saved, "ck"), cgpip::InputError);
  const auto other_set = cgpip::make_training_set(synthetic_pairs(1), {}, 4);
  cgpip::Evolution g(other_set, small_config(1, 100));
  EXPECT_THROW(g.restore(saved, "ck"), cgpip::InputError);
}

TEST(Evolve, LearnsTheGelatinBoxBeyondChanceOnRealFrames) {
  ICV_REQUIRE_DATASET(dir, "vosvs-ycb-robot/gl_gelatin_box");
  const auto train = cgpip::load_pairs({{dir / "images/00017.png", dir / "masks_640x480/00017.png"},
                                        {dir / "images/00007.png", dir / "masks_640x480/00007.png"}},
                                       160);
  const auto set = cgpip::make_training_set(train, {}, 1);
  auto c = small_config(2, 2000);
  c.nodes = 50;
  cgpip::Evolution e(set, c);
  e.run(nullptr);
  EXPECT_GT(e.best_evaluation().mcc, 0.5);
}

TEST(Augment, IsDeterministicAndKeepsMasks) {
  const auto pairs = synthetic_pairs(1);
  cgpip::AugmentConfig config;
  config.copies = 3;
  const auto a = cgpip::make_training_set(pairs, config, 5);
  const auto b = cgpip::make_training_set(pairs, config, 5);
  ASSERT_EQ(a.inputs.size(), 4u);
  EXPECT_EQ(a.originals, 1);
  for (std::size_t i = 0; i < a.inputs.size(); ++i) {
    EXPECT_EQ(cv::norm(a.inputs[i][0], b.inputs[i][0], cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.masks[i], pairs[0].mask, cv::NORM_INF), 0.0);
  }
  EXPECT_GT(cv::norm(a.inputs[1][0], a.inputs[0][0], cv::NORM_L1), 0.0);  // copies differ
}

}  // namespace
