// The choice between a committee under --committee-floor and one genome evolved with the whole
// budget (icv/autolearn/autolearn.hpp, one_genome_replaces): clearly better, and where the committee
// fails --min-mcc, good as well.
#include <gtest/gtest.h>

#include <icv/autolearn/autolearn.hpp>

namespace {

using icv::autolearn::one_genome_replaces;

TEST(AutolearnCommitteeChoice, OneGenomeMustFitClearlyBetter) {
  EXPECT_FALSE(one_genome_replaces(0.80, 0.80, 0.7));
  EXPECT_FALSE(one_genome_replaces(0.80, 0.84, 0.7));
  EXPECT_TRUE(one_genome_replaces(0.80, 0.86, 0.7));
  EXPECT_FALSE(one_genome_replaces(0.89, 0.70, 0.7)) << "a worse genome";
}

TEST(AutolearnCommitteeChoice, WhereTheCommitteeFailsMinMccTheGenomeMustFitWell) {
  EXPECT_FALSE(one_genome_replaces(0.60, 0.84, 0.7));
  EXPECT_FALSE(one_genome_replaces(0.60, 0.8999, 0.7));
  EXPECT_TRUE(one_genome_replaces(0.60, 0.90, 0.7));
  EXPECT_TRUE(one_genome_replaces(0.00, 0.95, 0.7));
  // The same pair where the committee passes a lower --min-mcc: clearly better is enough.
  EXPECT_TRUE(one_genome_replaces(0.60, 0.84, 0.5));
  EXPECT_TRUE(one_genome_replaces(0.70, 0.84, 0.7)) << "a committee at --min-mcc passes it";
}

}  // namespace
