// cgpip::GenomeProvenance: what a genome file records of how it was made, written and read by the
// same code.
#include <gtest/gtest.h>

#include "cgpip/provenance.hpp"

namespace {

cgpip::GenomeProvenance sample() {
  cgpip::GenomeProvenance p;
  cgpip::TrainingRecord t;
  t.pairs = {{"a.png", "a_mask.png", cv::Size(320, 240)}, {"b.png", "b_mask.png", std::nullopt}};
  t.max_side = 320;
  t.manifest = "m.json";
  p.training = t;
  p.generator = cgpip::GeneratorRecord{"cgpip-evolve", "1.2.3"};
  p.created = "2026-01-01T00:00:00Z";
  return p;
}

TEST(Provenance, ReadGivesBackWhatWasWritten) {
  const nlohmann::json j = sample().to_json();
  EXPECT_EQ(j["training"]["pairs"][0]["working_size"], nlohmann::json({320, 240}));
  EXPECT_EQ(j["generator"], nlohmann::json({{"tool", "cgpip-evolve"}, {"version", "1.2.3"}}));
  const cgpip::GenomeProvenance back = cgpip::GenomeProvenance::read(j);
  ASSERT_TRUE(back.training);
  ASSERT_EQ(back.training->pairs.size(), 2u);
  EXPECT_EQ(back.training->pairs[0].image, "a.png");
  EXPECT_EQ(back.training->pairs[0].working_size, cv::Size(320, 240));
  EXPECT_FALSE(back.training->pairs[1].working_size);
  EXPECT_EQ(back.training->max_side, 320);
  EXPECT_EQ(back.training->manifest, "m.json");
  ASSERT_TRUE(back.generator);
  EXPECT_EQ(back.generator->text(), "cgpip-evolve 1.2.3");
  EXPECT_EQ(back.created, "2026-01-01T00:00:00Z");
  EXPECT_EQ(back.to_json(), j);
}

TEST(Provenance, TheSearchIsWrittenWithTheAugmentation) {
  cgpip::GenomeProvenance p;
  cgpip::SearchRecord s;
  s.config.nodes = 25;
  s.recipe.augment.copies = 3;
  s.votes = 2;
  s.stop_reason = cgpip::StopReason::kTimeBudget;
  p.search = s;
  const nlohmann::json j = p.to_json();
  EXPECT_EQ(j["search"]["nodes"], 25);
  EXPECT_EQ(j["search"]["votes"], 2);
  EXPECT_EQ(j["search"]["stop_reason"], cgpip::to_string(cgpip::StopReason::kTimeBudget));
  EXPECT_EQ(j["augmentation"]["copies"], 3);
}

TEST(Provenance, ReadingIsLenient) {
  const nlohmann::json doc = {{"training", {{"pairs", {{{"mask", "no-image.png"}}, 7}}, {"manifest", 3}}},
                              {"generator", "by hand"},
                              {"created", 12}};
  const cgpip::GenomeProvenance p = cgpip::GenomeProvenance::read(doc);
  ASSERT_TRUE(p.training);
  EXPECT_TRUE(p.training->pairs.empty());
  EXPECT_FALSE(p.training->manifest);
  ASSERT_TRUE(p.generator);
  EXPECT_EQ(p.generator->text(), "\"by hand\"");  // as its JSON
  EXPECT_FALSE(p.created);
  EXPECT_FALSE(cgpip::GenomeProvenance::read(nlohmann::json::object()).training);
}

}  // namespace
