// cgpip-emit and cgpip-prune as tools: bad input, the standalone program against cgpip-apply, and
// pruning real evolved genomes without changing their training masks.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "compile_support.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

bool same_png(const std::string& a, const std::string& b) {
  const cv::Mat x = cv::imread(a, cv::IMREAD_UNCHANGED), y = cv::imread(b, cv::IMREAD_UNCHANGED);
  return !x.empty() && x.size() == y.size() && x.type() == y.type() && cv::countNonZero(x != y) == 0;
}

// A small evolved genome on the synthetic pair.
std::string evolve_synthetic(const TempDir& dir, int seed, const std::string& extra = "") {
  icv_test::write_synthetic_pair(dir, "pair", 2);
  const std::string out = dir / ("evolved" + std::to_string(seed) + ".json");
  const auto r = run_tool("cgpip-evolve",
                          "--train " + q(dir / "pair.png") + ":" + q(dir / "pair_mask.png") +
                              " --max-evals 300 --threads 1 --seed " + std::to_string(seed) + " --out " +
                              q(out) + " " + extra,
                          dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return out;
}

TEST(EmitTool, RejectsBadInputWithOneLineAndWritesNothing) {
  TempDir dir;
  const std::string genome = evolve_synthetic(dir, 1);
  struct Bad {
    std::string args;
    std::string says;
  };
  std::ofstream(dir / "broken.json") << "{ \"format\": ";
  nlohmann::json j = nlohmann::json::parse(icv_test::slurp(genome));
  j["nodes"][0]["p1"] = 99;
  std::ofstream(dir / "range.json") << j.dump();
  std::ofstream(dir / "a_file") << "x";
  const std::vector<Bad> cases = {
      {q(genome) + " --name class --out " + q(dir / "out"), "class name"},
      {q(genome) + " --name 9lives --out " + q(dir / "out"), "class name"},
      {q(dir / "broken.json") + " --name Good --out " + q(dir / "out"), "broken.json"},
      {q(dir / "range.json") + " --name Good --out " + q(dir / "out"), "p1"},
      {q(dir / "missing.json") + " --name Good --out " + q(dir / "out"), "missing.json"},
      {q(genome) + " --name Good --out " + q(dir / "a_file"), "a_file"},
      {q(genome) + " --name Good --out " + q(dir / "no/such/dir"), "no/such/dir"},
  };
  for (const auto& c : cases) {
    const auto r = run_tool("cgpip-emit", c.args, dir);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << c.args;
  }
}

TEST(EmitTool, DotGraph) {
  TempDir dir;
  const std::string genome = evolve_synthetic(dir, 2);
  const auto r = run_tool("cgpip-emit", q(genome) + " --name Graph --lang dot --out " + q(dir / "g"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string dot = icv_test::slurp(dir / "g/Graph.dot");
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  EXPECT_NE(dot.find("-> out"), std::string::npos);
  if (std::system("command -v dot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir / "g/Graph.svg"));
  } else {
    EXPECT_NE(r.err.find("not installed"), std::string::npos) << r.err;
  }
}

// --standalone: the program writes what cgpip-apply writes, bit for bit, on a synthetic frame and
// (when ../shared is there) real ones, for a plain and an inverted genome.
TEST(EmitTool, StandaloneProgramMatchesCgpipApply) {
  TempDir dir;
  std::vector<std::string> genomes = {evolve_synthetic(dir, 3, "--max-side 50")};
  {
    nlohmann::json j = nlohmann::json::parse(icv_test::slurp(evolve_synthetic(dir, 4, "--no-parsimony")));
    j["mcc"] = -std::abs(j["mcc"].get<double>());  // as if evolved inverted
    j["inverted"] = true;
    std::ofstream(dir / "inverted.json") << j.dump();
    genomes.push_back(dir / "inverted.json");
  }
  std::vector<std::string> images = {dir / "pair.png"};
  if (const auto p = icv_test::dataset_path("vosvs-ycb-robot/mg_mug/images/00003.png"); !p.empty()) {
    images.push_back(p.string());
  }
  std::vector<std::string> sources;
  std::string mains;
  for (std::size_t g = 0; g < genomes.size(); ++g) {
    const std::string name = "Standalone" + std::to_string(g);
    const auto r = run_tool("cgpip-emit",
                            q(genomes[g]) + " --name " + name + " --standalone --out " + q(dir / "src"), dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // Two programs, two compiler runs.
  for (std::size_t g = 0; g < genomes.size(); ++g) {
    const std::string name = "Standalone" + std::to_string(g);
    std::string log;
    ASSERT_EQ(icv_test::compile_emitted({dir / ("src/" + name + ".cpp"), dir / ("src/" + name + "_main.cpp")},
                                        dir / name, dir, log),
              0)
        << log.substr(0, 4000);
    for (std::size_t i = 0; i < images.size(); ++i) {
      const std::string mine = dir / (name + "_" + std::to_string(i) + ".png");
      const auto run = icv_test::run_program(dir / name, q(images[i]) + " " + q(mine), dir);
      ASSERT_EQ(run.status, 0) << run.err;
      std::filesystem::create_directories(dir / "apply");
      std::filesystem::copy_file(images[i], dir / "apply/frame.png",
                                 std::filesystem::copy_options::overwrite_existing);
      const auto applied =
          run_tool("cgpip-apply",
                   q(genomes[g]) + " " + q(dir / "apply/frame.png") + " --out " + q(dir / "applied"), dir);
      ASSERT_EQ(applied.status, 0) << applied.err;
      EXPECT_TRUE(same_png(mine, dir / "applied/frame.png")) << name << " on " << images[i];
    }
    const auto usage = icv_test::run_program(dir / name, "", dir);
    EXPECT_EQ(usage.status, 2);
    const auto missing = icv_test::run_program(dir / name, q(dir / "nope.png") + " " + q(dir / "x.png"), dir);
    EXPECT_EQ(missing.status, 2);
    EXPECT_EQ(icv_test::count_lines(missing.err), 1) << missing.err;
  }
}

void expect_prune_keeps_masks(const TempDir& dir, const std::string& genome, const std::string& data,
                              const std::vector<std::string>& train_images) {
  const std::string pruned = dir / "pruned.json";
  const auto r = run_tool("cgpip-prune", q(genome) + " " + data + " --out " + q(pruned) + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("active nodes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ms per"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto doc = nlohmann::json::parse(icv_test::slurp(pruned));
  ASSERT_TRUE(doc.contains("pruned"));
  EXPECT_EQ(doc["format"], "cgpip-genome");
  EXPECT_LE(summary["active_nodes_after"].get<int>(), summary["active_nodes_before"].get<int>());
  EXPECT_EQ(doc["active_nodes"].size(), doc["nodes"].size()) << "the pruned genome is compact";
  EXPECT_TRUE(summary["masks_identical"].get<bool>());
  const auto original = nlohmann::json::parse(icv_test::slurp(genome));
  EXPECT_EQ(doc["seed"], original["seed"]);
  EXPECT_EQ(doc["mcc"], original["mcc"]);
  // cgpip-apply gives the same masks on the training images.
  for (const char* which : {"a", "b"}) {
    std::string args = q(std::string(which) == "a" ? genome : pruned);
    for (const auto& im : train_images) args += " " + q(im);
    const auto applied = run_tool("cgpip-apply", args + " --out " + q(dir / which), dir);
    ASSERT_EQ(applied.status, 0) << applied.err;
  }
  for (const auto& im : train_images) {
    const std::string stem = std::filesystem::path(im).stem().string() + ".png";
    EXPECT_TRUE(same_png(dir / ("a/" + stem), dir / ("b/" + stem))) << im;
  }
}

TEST(PruneTool, SyntheticGenomeKeepsItsMasks) {
  TempDir dir;
  const std::string genome = evolve_synthetic(dir, 5, "--no-parsimony --nodes 60");
  expect_prune_keeps_masks(dir, genome, "--train " + q(dir / "pair.png") + ":" + q(dir / "pair_mask.png"),
                           {dir / "pair.png"});
}

TEST(PruneTool, EvolvedMugGenomeKeepsItsTrainingMasks) {
  ICV_REQUIRE_DATASET(mug, "vosvs-ycb-robot/mg_mug");
  TempDir dir;
  const std::string manifest = (icv_test::source_dir() / "datasets/vosvs-ycb-robot/mg_mug.json").string();
  const std::string genome = dir / "mug.json";
  const auto e = run_tool(
      "cgpip-evolve",
      "--dataset " + q(manifest) + " --max-evals 1500 --threads 1 --seed 9 --no-parsimony --out " + q(genome),
      dir);
  ASSERT_EQ(e.status, 0) << e.err;
  std::vector<std::string> train;
  const auto manifest_json = nlohmann::json::parse(icv_test::slurp(manifest));
  for (const auto& p : manifest_json["train"]) {
    train.push_back((std::filesystem::path(manifest).parent_path() / p["image"].get<std::string>()).string());
  }
  expect_prune_keeps_masks(dir, genome, "--dataset " + q(manifest), train);
}

TEST(PruneTool, RejectsBadInput) {
  TempDir dir;
  const std::string genome = evolve_synthetic(dir, 6);
  const std::string train = "--train " + q(dir / "pair.png") + ":" + q(dir / "pair_mask.png");
  for (const std::string& args : {q(genome) + " --out " + q(dir / "p.json"),
                                  q(genome) + " " + train + " --max-side 17 --out " + q(dir / "p.json"),
                                  q(genome) + " " + train + " --out " + q(dir / "no/dir/p.json"),
                                  q(dir / "none.json") + " " + train + " --out " + q(dir / "p.json"),
                                  q(genome) + " " + train + " --tolerance 2 --out " + q(dir / "p.json")}) {
    const auto r = run_tool("cgpip-prune", args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "p.json"));
  }
}

}  // namespace
