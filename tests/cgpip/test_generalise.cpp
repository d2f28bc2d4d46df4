// What the search does to generalise: per-image pooling, held-out tiles (the estimate and early
// stopping) and committees (evolution, vote, checkpoints).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cgpip/committee.hpp"
#include "test_support.hpp"

namespace {

// A red box on a noisy table with a grey distractor, as in test_evolve, two sizes of box.
std::vector<cgpip::LabelledImage> scenes(int count) {
  std::vector<cgpip::LabelledImage> out;
  cv::RNG rng(7);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(48, 64, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(140));
    cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
    const cv::Rect box(6 + 9 * i, 8 + 4 * i, 20 - 6 * i, 16 - 4 * i);
    cv::rectangle(image, box, cv::Scalar(40, 40, 200), cv::FILLED);
    cv::rectangle(mask, box, cv::Scalar(255), cv::FILLED);
    cv::rectangle(image, cv::Rect(40 - 8 * i, 30, 12, 10), cv::Scalar(150, 150, 150), cv::FILLED);
    // Red speckles and sensor noise, so that no filter is perfect and every budget is spent.
    for (int k = 0; k < 8; ++k)
      cv::circle(image, cv::Point(rng.uniform(0, 64), rng.uniform(0, 48)), 1, cv::Scalar(50, 50, 190),
                 cv::FILLED);
    cv::Mat noise(image.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(60));
    image += noise;
    out.push_back({image, mask, "scene" + std::to_string(i)});
  }
  return out;
}

cgpip::EvolveConfig config(int threads, std::int64_t max_evals) {
  cgpip::EvolveConfig c;
  c.nodes = 20;
  c.threads = threads;
  c.max_evals = max_evals;
  c.seed = 3;
  return c;
}

cgpip::Counts counts(std::int64_t tp, std::int64_t fp, std::int64_t tn, std::int64_t fn) {
  cgpip::Counts c;
  c.tp = tp;
  c.fp = fp;
  c.tn = tn;
  c.fn = fn;
  return c;
}

TEST(Pooling, MeanAndMinScoreEachImageAlike) {
  // A close-up image found perfectly and a far one found badly.
  const std::vector<cgpip::Counts> per_image{counts(1000, 0, 3000, 0), counts(5, 20, 3950, 25)};
  const double far = cgpip::mcc(per_image[1]);
  EXPECT_GT(cgpip::pooled_score(per_image, cgpip::Pooling::kPooled), 0.9);  // the close-up dominates
  EXPECT_NEAR(cgpip::pooled_score(per_image, cgpip::Pooling::kMean), 0.5 * (1.0 + far), 1e-12);
  EXPECT_NEAR(cgpip::pooled_score(per_image, cgpip::Pooling::kMin), far, 1e-12);
  // An image without the object has no MCC and is left out of mean and min.
  const std::vector<cgpip::Counts> with_empty{counts(1000, 0, 3000, 0), counts(0, 10, 3990, 0)};
  EXPECT_DOUBLE_EQ(cgpip::pooled_score(with_empty, cgpip::Pooling::kMean), 1.0);
  EXPECT_DOUBLE_EQ(cgpip::pooled_score(with_empty, cgpip::Pooling::kMin), 1.0);
  // An inverted output keeps its sign: the worst image is the least negative.
  const std::vector<cgpip::Counts> inverted{counts(0, 3000, 0, 1000), counts(10, 3950, 20, 20)};
  EXPECT_LT(cgpip::pooled_score(inverted, cgpip::Pooling::kMin), 0.0);
  EXPECT_GT(cgpip::pooled_score(inverted, cgpip::Pooling::kMin),
            cgpip::pooled_score(inverted, cgpip::Pooling::kMean));
}

TEST(Pooling, NamesRoundTripAndBadNamesNameTheFlag) {
  for (const auto p : {cgpip::Pooling::kPooled, cgpip::Pooling::kMean, cgpip::Pooling::kMin})
    EXPECT_EQ(cgpip::pooling_from_string(cgpip::to_string(p), "--pooling"), p);
  try {
    cgpip::pooling_from_string("average", "--pooling");
    FAIL();
  } catch (const cgpip::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--pooling"), std::string::npos);
  }
}

TEST(Holdout, TilesCoverTheShareEverywhereAndDependOnTheSeed) {
  const cgpip::HoldoutConfig h{.share = 0.25, .tile = 16};
  const cv::Mat a = cgpip::holdout_tiles({320, 240}, h, 1);
  const cv::Mat b = cgpip::holdout_tiles({320, 240}, h, 1);
  const cv::Mat c = cgpip::holdout_tiles({320, 240}, h, 2);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  EXPECT_NEAR(cv::countNonZero(a) / (320.0 * 240.0), 0.25, 0.02);
  // Every band of tiles holds some out, so the held-out pixels span the image.
  for (int y = 0; y < 240; y += 16) EXPECT_GT(cv::countNonZero(a.rowRange(y, y + 16)), 0) << y;
  EXPECT_EQ(cv::countNonZero(cgpip::holdout_tiles({320, 240}, {}, 1)), 0);
  EXPECT_THROW(cgpip::validate(cgpip::HoldoutConfig{.share = 0.6}), cgpip::InputError);
  EXPECT_THROW(cgpip::validate(cgpip::HoldoutConfig{.share = 0.25, .tile = 2}), cgpip::InputError);
}

TEST(Holdout, FittedAndHeldOutPixelsSplitTheLabelledOnes) {
  const auto images = scenes(2);
  const cgpip::HoldoutConfig h{.share = 0.25, .tile = 8};
  const auto set = cgpip::make_training_set(images, {.copies = 1, .scale_jitter = 0.3}, 5, h);
  ASSERT_TRUE(set.has_validation());
  ASSERT_EQ(set.validation_masks.size(), set.inputs.size());
  for (std::size_t i = 0; i < set.inputs.size(); ++i) {
    const cgpip::CodedMask fitted = cgpip::code_mask(set.masks[i]);
    const cgpip::CodedMask& held = set.validation_masks[i];
    EXPECT_GT(held.objects + held.background, 0) << i;
    for (std::size_t w = 0; w < fitted.object_bits.size(); ++w) {
      EXPECT_EQ(fitted.object_bits[w] & held.object_bits[w], 0u);
      EXPECT_EQ(fitted.background_bits[w] & held.background_bits[w], 0u);
    }
    if (i < images.size()) {
      const cgpip::CodedMask all = cgpip::code_mask(images[i].mask);
      EXPECT_EQ(fitted.objects + held.objects, all.objects);
      EXPECT_EQ(fitted.background + held.background, all.background);
    }
  }
}

TEST(Holdout, EvaluationScoresTheHeldOutPixelsApart) {
  const auto images = scenes(2);
  const auto set = cgpip::make_training_set(images, {}, 5, {.share = 0.25, .tile = 8});
  cgpip::Rng rng(4);
  for (int k = 0; k < 20; ++k) {
    const auto ph = cgpip::decode(cgpip::random_genome(20, rng));
    cgpip::EvalCounters counters;
    const auto e = cgpip::evaluate(ph, set, nullptr, nullptr, counters);
    std::vector<cgpip::Counts> held;
    for (std::size_t i = 0; i < set.inputs.size(); ++i)
      held.push_back(cgpip::count_thresholded(cgpip::run_phenotype(ph, set.inputs[i]), ph.threshold,
                                              set.validation_masks[i]));
    EXPECT_DOUBLE_EQ(e.validation_mcc, cgpip::pooled_score(held, set.pooling));
    EXPECT_DOUBLE_EQ(e.validation_fitness, 1.0 - (e.mcc < 0 ? -e.validation_mcc : e.validation_mcc));
  }
}

TEST(Holdout, SelectionKeepsTheChampionBestOnHeldOutPixels) {
  const auto set = cgpip::make_training_set(scenes(2), {}, 5, {.share = 0.25, .tile = 8});
  auto c = config(2, 3000);
  c.select_on_heldout = true;
  cgpip::Evolution e(set, c);
  double best_heldout_fitness = 2.0;
  e.run([&](const cgpip::SyncRecord& r) {
    best_heldout_fitness = std::min(best_heldout_fitness, 1.0 - r.best_validation_mcc);
    EXPECT_LE(r.chosen_evaluations, r.evaluations);
  });
  EXPECT_DOUBLE_EQ(e.best_evaluation().validation_fitness, best_heldout_fitness);
  EXPECT_LE(e.best_evaluation().validation_fitness, e.champion_evaluation().validation_fitness);
  // Patience ends the run once the choice has stood still that long.
  c.patience = 2;
  c.max_evals = 200000;
  cgpip::Evolution patient(set, c);
  EXPECT_EQ(patient.run(nullptr), cgpip::StopReason::kPatience);
  EXPECT_LT(patient.stats().evaluations, 200000);
}

TEST(Committee, SameSeedSameCommitteeForAnyThreadCount) {
  const auto set = cgpip::make_training_set(scenes(2), {}, 3);
  const cgpip::CommitteeConfig three{.members = 3};
  cgpip::CommitteeEvolution one(set, config(1, 1500), three);
  one.run(nullptr);
  cgpip::CommitteeEvolution two(set, config(2, 1500), three);
  two.run(nullptr);
  const auto a = one.result(0), b = two.result(0);
  ASSERT_EQ(a.members(), 3);
  EXPECT_EQ(a.genome, b.genome);
  EXPECT_EQ(a.committee, b.committee);
  EXPECT_EQ(a.votes, 2);
  EXPECT_EQ(one.stats().evaluations, 1500);    // the budget is shared, not multiplied
  EXPECT_NE(a.committee[0].genome, a.genome);  // members evolve apart
}

TEST(Committee, OneMemberIsThePlainRun) {
  const auto set = cgpip::make_training_set(scenes(2), {}, 3);
  cgpip::CommitteeEvolution committee(set, config(2, 1000), {});
  committee.run(nullptr);
  cgpip::Evolution plain(set, config(2, 1000));
  plain.run(nullptr);
  const auto r = committee.result(0);
  EXPECT_FALSE(r.is_committee());
  EXPECT_EQ(r.genome, plain.best());
  EXPECT_EQ(committee.checkpoint()["islands"], plain.checkpoint()["islands"]);
}

TEST(Committee, TheVoteCountsMembers) {
  cv::Mat a = cv::Mat::zeros(2, 3, CV_8U), b = a.clone(), c = a.clone();
  a.setTo(255);
  b.colRange(0, 2).setTo(255);
  c.col(0).setTo(255);
  const cv::Mat two = cgpip::vote_masks({a, b, c}, 2), three = cgpip::vote_masks({a, b, c}, 3);
  EXPECT_EQ(cv::countNonZero(two), 4);
  EXPECT_EQ(cv::countNonZero(three), 2);
  EXPECT_EQ(cv::countNonZero(cgpip::vote_masks({a, b, c}, 1)), 6);
  EXPECT_EQ(two.at<unsigned char>(0, 1), 255);
}

TEST(Committee, ApplyFilterVotesItsMembers) {
  const auto images = scenes(2);
  const auto set = cgpip::make_training_set(images, {}, 3);
  cgpip::CommitteeEvolution e(set, config(2, 1500), {.members = 3, .votes = 3});
  e.run(nullptr);
  const auto filter = e.result(0);
  for (const auto& li : images) {
    std::vector<cv::Mat> masks;
    for (int k = 0; k < filter.members(); ++k) {
      cgpip::LoadedGenome one;
      one.genome = filter.member(k).genome;
      one.mcc = filter.member(k).mcc;
      masks.push_back(cgpip::apply_filter(one, li.image));
    }
    EXPECT_EQ(cv::norm(cgpip::apply_filter(filter, li.image), cgpip::vote_masks(masks, 3), cv::NORM_INF),
              0.0);
  }
  EXPECT_GT(filter.committee_mcc, 0.5);  // a red box is not hard
}

TEST(Committee, ResumingGivesTheUninterruptedCommittee) {
  const auto set = cgpip::make_training_set(scenes(2), {}, 3, {.share = 0.25, .tile = 8});
  const cgpip::CommitteeConfig three{.members = 3};
  cgpip::CommitteeEvolution straight(set, config(2, 2400), three);
  straight.run(nullptr);

  nlohmann::json saved;
  std::atomic<bool> interrupt{false};
  cgpip::CommitteeEvolution first(set, config(1, 2400), three);
  int syncs = 0;
  first.run(
      [&](int member, const cgpip::SyncRecord&) {
        if (member == 1 && ++syncs == 2) {
          saved = first.checkpoint();  // in the second member
          interrupt = true;
        }
      },
      &interrupt);
  ASSERT_FALSE(saved.is_null());
  // An interrupted committee is the members evolved so far.
  EXPECT_EQ(first.result(0).members(), 2);
  cgpip::CommitteeEvolution resumed(set, config(2, 2400), three);
  resumed.restore(saved, "checkpoint");
  resumed.run(nullptr);
  EXPECT_EQ(resumed.result(0).genome, straight.result(0).genome);
  EXPECT_EQ(resumed.result(0).committee, straight.result(0).committee);
  EXPECT_EQ(resumed.stats().evaluations, straight.stats().evaluations);
  EXPECT_DOUBLE_EQ(resumed.estimate().heldout_mcc, straight.estimate().heldout_mcc);

  cgpip::CommitteeEvolution other(set, config(2, 2400), {.members = 4});
  EXPECT_THROW(other.restore(saved, "checkpoint"), cgpip::InputError);
  cgpip::CommitteeEvolution single(set, config(2, 2400), {});
  EXPECT_THROW(single.restore(saved, "checkpoint"), cgpip::InputError);
}

TEST(Committee, JsonRoundTripAndErrors) {
  const auto set = cgpip::make_training_set(scenes(2), {}, 3);
  cgpip::CommitteeEvolution e(set, config(2, 900), {.members = 3});
  e.run(nullptr);
  const auto filter = e.result(160);
  nlohmann::json doc = cgpip::genome_to_json(filter.genome, {.max_side = 160, .mcc = filter.mcc});
  cgpip::add_committee_json(doc, filter);
  EXPECT_EQ(doc["version"], 2);
  const auto back = cgpip::genome_from_json(doc, "doc");
  EXPECT_EQ(back.genome, filter.genome);
  EXPECT_EQ(back.committee, filter.committee);
  EXPECT_EQ(back.votes, filter.votes);
  EXPECT_EQ(back.max_side, 160);

  auto bad = doc;
  bad["committee"]["votes"] = 4;
  EXPECT_THROW(cgpip::genome_from_json(bad, "doc"), cgpip::InputError);
  bad = doc;
  bad["version"] = 1;
  EXPECT_THROW(cgpip::genome_from_json(bad, "doc"), cgpip::InputError);
  bad = doc;
  bad.erase("committee");
  EXPECT_THROW(cgpip::genome_from_json(bad, "doc"), cgpip::InputError);
  bad = doc;
  bad["committee"]["members"][0]["nodes"][0]["function"] = "NOPE";
  try {
    cgpip::genome_from_json(bad, "doc");
    FAIL();
  } catch (const cgpip::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("doc: committee.members[0].nodes[0].function: unknown function"),
              std::string::npos)
        << err.what();
  }
  EXPECT_THROW(cgpip::validate(cgpip::CommitteeConfig{.members = 0}), cgpip::InputError);
  EXPECT_THROW(cgpip::validate(cgpip::CommitteeConfig{.members = 3, .votes = 4}), cgpip::InputError);
}

}  // namespace
