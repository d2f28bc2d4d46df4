// The emitter's building blocks: exact float literals, class names, the shape of the code.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "cgpip/dataset.hpp"
#include "cgpip/functions.hpp"
#include "cgpip/rng.hpp"
#include "icv/codegen/emit.hpp"
#include "icv/codegen/prune.hpp"

namespace {

TEST(FloatLiteral, ReadsBackExactly) {
  cgpip::Rng rng(11);
  for (int i = 0; i < 20000; ++i) {
    float v;
    if (i % 2) {
      v = static_cast<float>(rng.uniform(-255.0, 255.0));
    } else {
      const auto bits = static_cast<std::uint32_t>(rng.next());
      std::memcpy(&v, &bits, sizeof v);
      if (!std::isfinite(v)) continue;
    }
    const std::string lit = icv::codegen::float_literal(v);
    ASSERT_EQ(lit.back(), 'f') << lit;
    ASSERT_NE(lit.find_first_of(".e"), std::string::npos) << lit << " is an integer literal";
    const float back = std::strtof(lit.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << lit;
  }
  EXPECT_EQ(icv::codegen::float_literal(150.0f), "150.0f");
  EXPECT_EQ(icv::codegen::float_literal(-17.25f), "-17.25f");
  EXPECT_EQ(icv::codegen::float_literal(230.7218f), "230.7218f");
}

TEST(ClassName, IdentifiersThatAreNotKeywords) {
  for (const char* ok : {"GreenTeaBoxDetector", "mug_v2", "_x", "A"})
    EXPECT_TRUE(icv::codegen::is_valid_class_name(ok)) << ok;
  for (const char* bad : {"", "9lives", "class", "int", "and", "my-filter", "a b", "__x", "_Upper", "a__b",
                          "icImage", "main", "naïve"}) {
    EXPECT_FALSE(icv::codegen::is_valid_class_name(bad)) << bad;
  }
}

cgpip::LoadedGenome sample_genome() {
  // node0 INP (-> R), node1 unused, node2 = ABSDIFF(V, node0), node3 = BILATERAL(node2), output 3.
  auto f = [](const char* n) { return cgpip::function_index(n); };
  cgpip::LoadedGenome g;
  g.genome.nodes = {{f("INP"), 0, 0, {}},
                    {f("SQRT"), 2, 0, {}},
                    {f("ABSDIFF"), 6, 7, {}},
                    {f("BILATERAL"), 9, 0, {0.5f, 3, 2, 1, 1}}};
  g.genome.output = 3;
  g.genome.threshold = 230.7218f;
  g.max_side = 320;
  g.mcc = -0.75;
  g.fitness = 0.25;
  return g;
}

TEST(EmitCpp, OneStatementPerActiveNodeNamedByNodeNumber) {
  const auto g = sample_genome();
  nlohmann::json doc = {
      {"seed", 42},
      {"evaluations", 1000},
      {"created", "2024-01-01T00:00:00Z"},
      {"training", {{"manifest", "m.json"}, {"pairs", {{{"image", "a.png"}, {"mask", "a_mask.png"}}}}}}};
  const auto code = icv::codegen::emit_cpp(g, doc, "GreenTeaBoxDetector", "best.json", true);
  const std::string& s = code.source;
  EXPECT_NE(s.find("icImage GreenTeaBoxDetector::runFilter() {"), std::string::npos) << s;
  EXPECT_NE(s.find("  icImage node0 = InputImages[1];"), std::string::npos) << s;
  EXPECT_NE(s.find("  icImage node2 = InputImages[6].absdiff(node0);"), std::string::npos) << s;
  EXPECT_NE(s.find("  icImage node3 = node2.SmoothBilateral(3, 2);"), std::string::npos) << s;
  EXPECT_EQ(s.find("node1"), std::string::npos) << "an inactive node was emitted";
  // Inverted: the output marks the object.
  EXPECT_NE(s.find("  icImage out = node3.thresholdInv(230.7218f);\n  return out;"), std::string::npos) << s;
  for (const char* what : {"Fitness 0.25", "MCC -0.75", "inverted", "Seed 42", "m.json", "a.png",
                           "max_side 320", "cgpip-emit", "2024-01-01"}) {
    EXPECT_NE(s.find(what), std::string::npos) << what;
  }
  EXPECT_NE(code.header.find("class GreenTeaBoxDetector : public icv::icFilter"), std::string::npos);
  EXPECT_NE(code.header.find("return 320;"), std::string::npos);
  EXPECT_NE(code.main.find("int main(int argc, char** argv)"), std::string::npos);
  EXPECT_THROW(icv::codegen::emit_cpp(g, doc, "delete", "best.json", false), cgpip::InputError);
}

TEST(EmitDot, ActiveGraphWithFunctionsAndGenes) {
  const std::string d = icv::codegen::emit_dot(sample_genome(), "G");
  EXPECT_NE(d.find("digraph \"G\""), std::string::npos);
  EXPECT_NE(d.find("BILATERAL\\np1=3, p2=2"), std::string::npos) << d;
  EXPECT_NE(d.find("in6 -> node2"), std::string::npos) << d;
  EXPECT_NE(d.find("node3 -> out"), std::string::npos) << d;
  EXPECT_NE(d.find("<= 230.7218"), std::string::npos) << d;
  EXPECT_EQ(d.find("node1"), std::string::npos) << d;
}

TEST(Compact, ResolvesInputPointersAndDropsInactiveNodes) {
  const auto g = sample_genome();
  const cgpip::Genome c = icv::codegen::compact(g.genome);
  ASSERT_EQ(c.nodes.size(), 2u);  // ABSDIFF(V, R), BILATERAL(node0)
  EXPECT_EQ(c.nodes[0].function, cgpip::function_index("ABSDIFF"));
  EXPECT_EQ(c.nodes[0].in0, 6);
  EXPECT_EQ(c.nodes[0].in1, 1);
  EXPECT_EQ(c.nodes[1].in0, 7);
  EXPECT_EQ(c.output, 1);
  cgpip::validate(c, "compact");
  // An output that is an input channel becomes NOP of it.
  cgpip::Genome only_input;
  only_input.nodes = {{cgpip::function_index("INPP"), 0, 0, {}}};
  const cgpip::Genome n = icv::codegen::compact(only_input);
  ASSERT_EQ(n.nodes.size(), 1u);
  EXPECT_EQ(n.nodes[0].function, cgpip::function_index("NOP"));
  EXPECT_EQ(n.nodes[0].in0, 6);
  // Same outputs on random genomes.
  cgpip::Rng rng(5);
  cv::Mat frame(30, 40, CV_8UC3);
  cv::RNG(1).fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  const auto channels = cgpip::make_channels(frame);
  for (int i = 0; i < 200; ++i) {
    const cgpip::Genome r = cgpip::random_genome(20, rng);
    const cgpip::Genome k = icv::codegen::compact(r);
    cgpip::validate(k, "compact");
    const cv::Mat a = cgpip::run_phenotype(cgpip::decode(r), channels);
    const cv::Mat b = cgpip::run_phenotype(cgpip::decode(k), channels);
    ASSERT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "genome " << i;
    EXPECT_EQ(cgpip::decode(k).steps.size(), k.nodes.size());
  }
}

TEST(Prune, BypassesAbsorbedNodesAndMergesDuplicates) {
  auto f = [](const char* n) { return cgpip::function_index(n); };
  // node0 = MAX(B, B) (an identity), node1 = NOP(node0), node2 = GAUSS(node1), node3 = GAUSS(B) (the
  // same subgraph), node4 = ADD(node2, node3), node5 = THRESHOLD(node4, 250); output node5 at 10.
  cgpip::LoadedGenome g;
  g.genome.nodes = {{f("MAX"), 3, 3, {}},
                    {f("NOP"), 7, 0, {}},
                    {f("GAUSS"), 8, 0, {0, 2, 0, 0, 0}},
                    {f("GAUSS"), 3, 0, {0, 2, 0, 0, 0}},
                    {f("ADD"), 9, 10, {}},
                    {f("THRESHOLD"), 11, 0, {250.0f, 0, 0, 0, 0}}};
  g.genome.output = 5;
  g.genome.threshold = 10.0f;
  g.mcc = 0.5;
  cv::Mat frame(48, 64, CV_8UC3);
  cv::RNG(3).fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::Mat mask(frame.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(10, 10, 20, 20)).setTo(255);
  const auto set = cgpip::make_training_set({{frame, mask, "f"}}, cgpip::AugmentConfig{}, 0);
  const auto r = icv::codegen::prune(g, set, {});
  EXPECT_EQ(r.active_before, 6);
  EXPECT_TRUE(r.masks_identical);
  // MAX and NOP bypassed, the GAUSS computed once: THRESHOLD(ADD(G, G)) or smaller.
  EXPECT_LE(r.active_after, 3);
  const auto before = icv::codegen::training_masks(g.genome, false, set);
  const auto after = icv::codegen::training_masks(r.genome, false, set);
  EXPECT_EQ(cv::countNonZero(before[0] != after[0]), 0);
  cgpip::validate(r.genome, "pruned");
}

}  // namespace
