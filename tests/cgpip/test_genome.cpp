#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cgpip/dataset.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/rng.hpp"

namespace {

using cgpip::Genome;

int fn(const char* name) {
  const int i = cgpip::function_index(name);
  EXPECT_GE(i, 0) << name;
  return i;
}

TEST(Genome, RandomGenomesAreValidAndMutationKeepsThemValid) {
  cgpip::Rng rng(7);
  for (int k = 0; k < 50; ++k) {
    Genome g = cgpip::random_genome(50, rng);
    ASSERT_NO_THROW(cgpip::validate(g, "random"));
    for (int m = 0; m < 20; ++m) {
      cgpip::mutate(g, 40, rng);
      ASSERT_NO_THROW(cgpip::validate(g, "mutated"));
    }
  }
}

TEST(Genome, JsonRoundTripIsExact) {
  cgpip::Rng rng(3);
  for (int k = 0; k < 20; ++k) {
    const Genome g = cgpip::random_genome(30, rng);
    cgpip::GenomeInfo info;
    info.max_side = 320;
    info.mcc = -0.5;
    const nlohmann::json j = cgpip::genome_to_json(g, info);
    const auto back = cgpip::genome_from_json(nlohmann::json::parse(j.dump()), "test");
    EXPECT_EQ(back.genome, g);
    EXPECT_EQ(back.max_side, 320);
    EXPECT_TRUE(back.inverted());
  }
}

Genome chain_genome() {
  // node0 = INP (-> R), node1 = INP (-> G), node2 = ADD(node0, node1), node3 = unused SQRT
  Genome g;
  g.nodes.resize(4);
  g.nodes[0].function = fn("INP");
  g.nodes[1].function = fn("INP");
  g.nodes[2] = {fn("ADD"), 7, 8, {}};
  g.nodes[3] = {fn("SQRT"), 9, 0, {}};
  g.output = 2;
  g.threshold = 100.0f;
  return g;
}

TEST(Decode, KeepsActiveNodesAndResolvesTheInputPointer) {
  const cgpip::Phenotype ph = cgpip::decode(chain_genome());
  ASSERT_EQ(ph.steps.size(), 3u);
  EXPECT_EQ(ph.steps[0].channel, 1);  // the pointer starts at grey; INP moves it to R
  EXPECT_EQ(ph.steps[1].channel, 2);  // then to G
  EXPECT_EQ(ph.steps[2].src0, cgpip::kNumChannels + 0);
  EXPECT_EQ(ph.steps[2].src1, cgpip::kNumChannels + 1);
  EXPECT_EQ(ph.output_slot, cgpip::kNumChannels + 2);
  // An input node is its channel: the same key as reading the channel directly.
  EXPECT_EQ(ph.steps[0].key, cgpip::channel_key(1));
}

TEST(Decode, InactiveAndUnreadGenesAreNeutral) {
  Genome a = chain_genome();
  Genome b = a;
  b.nodes[3].function = fn("GAUSS");  // inactive node
  b.nodes[2].params.p1 = 5;           // ADD reads no parameter
  b.nodes[2].params.gabor_orient = -3;
  EXPECT_EQ(cgpip::decode(a).key, cgpip::decode(b).key);
  b.threshold = 101.0f;
  EXPECT_NE(cgpip::decode(a).key, cgpip::decode(b).key);
  Genome c = a;
  c.nodes[1].function = fn("INPP");  // now reads R again: a different graph
  EXPECT_NE(cgpip::decode(a).key, cgpip::decode(c).key);
}

TEST(Decode, SkipMovesThePointerModuloSeven) {
  Genome g;
  g.nodes.resize(1);
  g.nodes[0].function = fn("SKIP");
  g.nodes[0].params.p0 = -3.7f;  // trunc -> -3: 0 - 3 = 4 (mod 7)
  g.output = 0;
  EXPECT_EQ(cgpip::decode(g).steps[0].channel, 4);
  g.nodes[0].params.p0 = 250.0f;  // 250 mod 7 = 5
  EXPECT_EQ(cgpip::decode(g).steps[0].channel, 5);
}

TEST(GenomeErrors, BadGenesAreRejectedWithTheNodeNamed) {
  const Genome g = chain_genome();
  nlohmann::json j = cgpip::genome_to_json(g, {});
  const auto expect_error = [](nlohmann::json bad, const std::string& fragment) {
    try {
      cgpip::genome_from_json(bad, "g.json");
      ADD_FAILURE() << "accepted: " << fragment;
    } catch (const cgpip::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  auto bad = j;
  bad["nodes"][1]["function"] = "NO_SUCH_FUNCTION";
  expect_error(bad, "g.json: nodes[1].function: unknown function 'NO_SUCH_FUNCTION'");
  bad = j;
  bad["nodes"][2]["in"] = {3, 9};  // node 2 may read addresses < 9
  expect_error(bad, "g.json: nodes[2].in[1]: expected an integer in [0, 8], got 9");
  bad = j;
  bad["nodes"][0]["p1"] = 17;
  expect_error(bad, "g.json: nodes[0].p1: expected an integer in [-16, 16], got 17");
  bad = j;
  bad["nodes"][0]["p0"] = 1000.0;
  expect_error(bad, "g.json: nodes[0].p0: expected a number in [-255, 255], got 1000");
  bad = j;
  bad["output"] = 4;
  expect_error(bad, "g.json: output: expected an integer in [0, 3], got 4");
  bad = j;
  bad["threshold"] = "high";
  expect_error(bad, "g.json: threshold: expected a number, got a string");
  bad = j;
  bad["format"] = "something";
  expect_error(bad, "g.json: format: expected \"cgpip-genome\"");
  bad = j;
  bad.erase("nodes");
  expect_error(bad, "g.json: missing field 'nodes'");
  bad = j;
  bad["inverted"] = true;  // mcc is 0
  expect_error(bad, "g.json: inverted: contradicts the sign of 'mcc'");
}

}  // namespace
