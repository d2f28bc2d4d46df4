// The central test: emitted, compiled filters compute the interpreter's masks bit for bit, for many
// random genomes, every function alone, and pruned genomes; pruning keeps the training masks.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cgpip/evaluate.hpp"
#include "cgpip/rng.hpp"
#include "compile_support.hpp"
#include "icv/codegen/emit.hpp"
#include "icv/codegen/prune.hpp"
#include "random_genes.hpp"

namespace {

using icv_test::TempDir;

struct Case {
  std::string name;
  cgpip::LoadedGenome genome;
  std::string group;  // random, function, pruned
};

struct Built {
  std::unique_ptr<TempDir> dir;
  std::vector<Case> cases;
  std::vector<std::string> images;  // paths
  std::vector<cgpip::LabelledImage> training;
  std::string compile_log;
  int compile_status = -1;
  int run_status = -1;
  std::string run_err;
  int pruned_nodes_before = 0, pruned_nodes_after = 0;
  int pruned_mask_mismatches = 0;
  bool committee_pruned_identical = true;
};

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

using icv_test::random_params;

// Training images: a synthetic pair always, the mug's training frames when ../shared is there.
std::vector<cgpip::LabelledImage> training_images(const TempDir& dir, int max_side) {
  icv_test::write_synthetic_pair(dir, "synthetic", 3);
  std::vector<cgpip::PairPath> pairs = {{dir / "synthetic.png", dir / "synthetic_mask.png"}};
  const auto manifest = icv_test::source_dir() / "datasets/vosvs-ycb-robot/mg_mug.json";
  if (!icv_test::dataset_path("vosvs-ycb-robot/mg_mug").empty()) {
    for (const auto& p : cgpip::load_manifest(manifest).train) pairs.push_back(p);
  }
  return cgpip::load_pairs(pairs, max_side);
}

Built build_all() {
  Built b;
  b.dir = std::make_unique<TempDir>();
  const TempDir& dir = *b.dir;
  cgpip::Rng rng(99);

  // Random genomes at three working scales, half of them inverted.
  for (int seed = 1; seed <= 80; ++seed) {
    cgpip::Rng grng(static_cast<std::uint64_t>(seed));
    Case c{"Random" + std::to_string(seed), {}, "random"};
    c.genome.genome = cgpip::random_genome(50, grng);
    c.genome.max_side = seed % 3 == 0 ? 0 : (seed % 3 == 1 ? 160 : 320);
    c.genome.mcc = seed % 2 ? 0.4 : -0.4;
    b.cases.push_back(std::move(c));
  }
  // Every function alone, twice with different genes (the second inverted).
  const auto table = cgpip::function_table();
  for (std::size_t f = 0; f < table.size(); ++f) {
    for (int variant = 0; variant < 2; ++variant) {
      Case c{"Fn" + std::string(table[f].name) + "_" + std::to_string(variant), {}, "function"};
      cgpip::NodeGenes n;
      n.function = static_cast<int>(f);
      n.in0 = rng.uniform_int(0, 6);
      n.in1 = (n.in0 + rng.uniform_int(1, 6)) % 7;
      n.params = random_params(rng);
      c.genome.genome.nodes = {n};
      c.genome.genome.threshold = static_cast<float>(rng.uniform(0.0, 255.0));
      c.genome.max_side = 160;
      c.genome.mcc = variant == 0 ? 0.3 : -0.3;
      b.cases.push_back(std::move(c));
    }
  }
  // Pruned random genomes, against the training masks at their working scale.
  b.training = training_images(dir, 160);
  const cgpip::TrainingSet set = cgpip::make_training_set(b.training, cgpip::AugmentConfig{}, 0);
  for (int seed = 101; seed <= 108; ++seed) {
    cgpip::Rng grng(static_cast<std::uint64_t>(seed));
    cgpip::LoadedGenome g;
    g.genome = cgpip::random_genome(40, grng);
    g.max_side = 160;
    g.mcc = seed % 2 ? 0.5 : -0.5;
    const auto r = icv::codegen::prune(g, set, {});
    b.pruned_nodes_before += r.active_before;
    b.pruned_nodes_after += r.active_after;
    const auto before = icv::codegen::training_masks(g.genome, g.inverted(), set);
    const auto after = icv::codegen::training_masks(r.genome, g.inverted(), set);
    for (std::size_t i = 0; i < before.size(); ++i)
      b.pruned_mask_mismatches += cv::countNonZero(before[i] != after[i]);
    cgpip::LoadedGenome pruned = g;
    pruned.genome = r.genome;
    b.cases.push_back({"Original" + std::to_string(seed), g, "original"});
    b.cases.push_back({"Pruned" + std::to_string(seed), pruned, "pruned"});
  }

  // Committees of random members, some inverted, with every vote count; and pruned committees,
  // whose members keep their training masks, so the vote keeps its own.
  for (int seed = 201; seed <= 212; ++seed) {
    cgpip::Rng grng(static_cast<std::uint64_t>(seed));
    cgpip::LoadedGenome g;
    const int members = seed % 2 ? 3 : 5;
    g.genome = cgpip::random_genome(30, grng);
    g.max_side = seed % 3 == 0 ? 0 : 160;
    g.mcc = 0.4;
    for (int k = 1; k < members; ++k)
      g.committee.push_back({cgpip::random_genome(30, grng), k % 2 ? -0.4 : 0.4});
    g.votes = 1 + seed % members;
    b.cases.push_back({"Committee" + std::to_string(seed), g, "committee"});
    if (seed > 208 && g.max_side == 160) {
      const auto r = icv::codegen::prune_filter(g, set, {});
      b.committee_pruned_identical = b.committee_pruned_identical && r.masks_identical;
      b.cases.push_back({"CommitteePruned" + std::to_string(seed), r.filter, "committee"});
    }
  }

  // Shape steps on random genomes and committees: bands of random width, some keeping nothing,
  // the 1.0 bound and shares that are not short decimals, so that the emitted literals must read
  // back exactly.
  for (int seed = 301; seed <= 310; ++seed) {
    cgpip::Rng grng(static_cast<std::uint64_t>(seed));
    cgpip::LoadedGenome g;
    g.genome = cgpip::random_genome(30, grng);
    g.max_side = seed % 3 == 0 ? 0 : 160;
    g.mcc = seed % 4 == 0 ? -0.4 : 0.4;
    if (seed % 2) {
      for (int k = 1; k < 3; ++k) g.committee.push_back({cgpip::random_genome(30, grng), 0.4});
      g.votes = 2;
    }
    const double low = grng.uniform(0.0, 0.02) / 3.0,
                 high = seed % 5 == 0 ? 1.0 : low + grng.uniform(0.0, 0.5);
    g.shape = cgpip::ShapeStep{.min_share = low, .max_share = high};
    g.shaped_mcc = 0.5;
    b.cases.push_back({"Shape" + std::to_string(seed), g, "shape"});
  }

  // Frames: synthetic ones of odd sizes, and real ones.
  {
    cv::Mat frame(71, 97, CV_8UC3);
    cv::RNG cv_rng(7);
    cv_rng.fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    cv::imwrite(dir / "noise.png", frame);
    b.images = {dir / "synthetic.png", dir / "noise.png"};
  }
  if (const auto mug = icv_test::dataset_path("vosvs-ycb-robot/mg_mug/images/00000.png"); !mug.empty()) {
    b.images.push_back(mug.string());
    b.images.push_back(icv_test::dataset_path("vosvs-ycb-robot/mg_mug/images/00010.png").string());
  }

  // Emit everything into two translation units of filters and one driver: three compiler runs
  // side by side instead of one per genome.
  std::string chunks[2], headers, body;
  for (std::size_t k = 0; k < b.cases.size(); ++k) {
    const Case& c = b.cases[k];
    nlohmann::json doc =
        cgpip::genome_to_json(c.genome.genome, {c.genome.max_side, c.genome.fitness, c.genome.mcc});
    cgpip::add_committee_json(doc, c.genome);
    cgpip::add_shape_json(doc, c.genome);
    const auto code = icv::codegen::emit_cpp(c.genome, doc, c.name, c.name + ".json", false);
    write_file(dir / (c.name + ".hpp"), code.header);
    write_file(dir / (c.name + ".cpp"), code.source);
    chunks[k % 2] += "#include \"" + c.name + ".cpp\"\n";
    headers += "#include \"" + c.name + ".hpp\"\n";
    body += "    {\"" + c.name + "\", [] { return std::unique_ptr<icv::icFilter>(new " + c.name + "); }},\n";
  }
  write_file(dir / "filters0.cpp", chunks[0]);
  write_file(dir / "filters1.cpp", chunks[1]);
  // The driver: a table of factories and one loop, cheap to compile.
  write_file(
      dir / "driver.cpp",
      headers +
          "#include <cgpip/dataset.hpp>\n#include <filesystem>\n#include <memory>\n#include <string>\n\n" +
          "struct Entry {\n  const char* name;\n  std::unique_ptr<icv::icFilter> (*make)();\n};\n" +
          "const Entry kFilters[] = {\n" + body + "};\n\n" +
          "int main(int argc, char** argv) {\n  const std::filesystem::path out = argv[1];\n" +
          "  for (int i = 2; i < argc; ++i) {\n    const cv::Mat image = cgpip::read_image(argv[i]);\n" +
          "    for (const auto& e : kFilters) {\n" +
          "      const std::string file = std::string(e.name) + \"_\" + std::to_string(i - 2) + \".png\";\n" +
          "      cgpip::write_image_atomically(out / file, e.make()->apply(image));\n    }\n" +
          "  }\n  return 0;\n}\n");
  const auto t0 = std::chrono::steady_clock::now();
  b.compile_status =
      icv_test::compile_emitted({dir / "filters0.cpp", dir / "filters1.cpp", dir / "driver.cpp"},
                                dir / "all_filters", dir, b.compile_log);
  std::cout << "[ info ] " << b.cases.size() << " emitted filters compiled in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  if (b.compile_status != 0) return b;
  const auto t1 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir / "masks");
  std::string args = "'" + (dir / "masks") + "'";
  for (const auto& image : b.images) args += " '" + image + "'";
  const auto run = icv_test::run_program(dir / "all_filters", args, dir);
  b.run_status = run.status;
  b.run_err = run.err;
  std::cout << "[ info ] the compiled filters ran on " << b.images.size() << " frames in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() << " s\n";
  return b;
}

const Built& built() {
  static const Built b = build_all();
  return b;
}

// Compares the compiled filters of one group with cgpip::apply_filter on every frame.
void expect_group_equal(const std::string& group) {
  const Built& b = built();
  ASSERT_EQ(b.compile_status, 0) << b.compile_log.substr(0, 4000);
  ASSERT_EQ(b.run_status, 0) << b.run_err;
  int compared = 0, nontrivial = 0;
  for (std::size_t i = 0; i < b.images.size(); ++i) {
    const cv::Mat image = cgpip::read_image(b.images[i]);
    for (const auto& c : b.cases) {
      if (c.group != group) continue;
      const cv::Mat expected = cgpip::apply_filter(c.genome, image);
      const cv::Mat got =
          cv::imread(*b.dir / ("masks/" + c.name + "_" + std::to_string(i) + ".png"), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(got.empty()) << c.name << " wrote no mask for " << b.images[i];
      ASSERT_EQ(got.size(), expected.size()) << c.name;
      ASSERT_EQ(got.type(), CV_8UC1) << c.name;
      EXPECT_EQ(cv::countNonZero(got != expected), 0)
          << c.name << " differs from the interpreter on " << b.images[i];
      const int on = cv::countNonZero(expected);
      nontrivial += on > 0 && on < static_cast<int>(expected.total());
      ++compared;
    }
  }
  EXPECT_GT(compared, 0);
  // The comparison is not vacuous: a good share of the masks are neither empty nor full.
  EXPECT_GT(nontrivial * 5, compared) << nontrivial << " of " << compared << " masks are non-trivial";
  std::cout << "[ info ] " << group << ": " << compared << " masks identical (" << nontrivial
            << " non-trivial), " << b.images.size() << " frames\n";
}

// One test, so that ctest (one process per test) builds and compiles everything once.
TEST(Equivalence, EmittedFiltersMatchTheInterpreter) {
  for (const char* group : {"random", "function", "original", "pruned", "committee", "shape"}) {
    SCOPED_TRACE(group);
    expect_group_equal(group);
  }
  // Pruning kept the training masks of the random genomes and removed nodes from them.
  const Built& b = built();
  EXPECT_EQ(b.pruned_mask_mismatches, 0);
  EXPECT_TRUE(b.committee_pruned_identical);
  EXPECT_LT(b.pruned_nodes_after, b.pruned_nodes_before) << "pruning removed nothing from 8 random genomes";
  std::cout << "[ info ] pruning: " << b.pruned_nodes_before << " -> " << b.pruned_nodes_after
            << " active nodes over 8 random genomes, " << b.training.size() << " training images\n";
}

}  // namespace
