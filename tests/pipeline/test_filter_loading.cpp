// Loading filters: genomes as the interpreter runs them, .cpp compiled once per content, plugins.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cgpip/dataset.hpp"
#include "cgpip/evaluate.hpp"
#include "cgpip/functions.hpp"
#include "icv/pipeline/filters.hpp"
#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;

const char* kBlueCpp = R"(#include <icv/icimage.hpp>
struct BlueAbove150 : icv::icFilter {
  int maxSide() const override { return 40; }
  icv::icImage runFilter() override { return InputImages[Blue].threshold(150.0f); }
};
)";

cgpip::LoadedGenome blue_genome() {
  cgpip::LoadedGenome g;
  cgpip::NodeGenes n;
  n.function = cgpip::function_index("THRESHOLD");
  n.in0 = 3;
  n.params.p0 = 150.0f;
  g.genome.nodes = {n};
  g.max_side = 40;
  g.mcc = 0.5;
  return g;
}

cv::Mat frame(std::uint64_t seed) {
  cv::Mat image(61, 97, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::circle(image, {48, 30}, 15, cv::Scalar(230, 40, 20), cv::FILLED);
  return image;
}

TEST(FilterLoading, GenomeFilterIsTheInterpreter) {
  const auto g = blue_genome();
  const auto filter = icv::make_genome_filter(g);
  EXPECT_EQ(filter->max_side(), 40);
  EXPECT_EQ(filter->kind(), "genome");
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const cv::Mat image = frame(seed);
    EXPECT_EQ(cv::countNonZero(icv::apply_to_frame(*filter, image) != cgpip::apply_filter(g, image)), 0);
  }
  // An inverted genome (negative MCC) gives the complement.
  auto inverted = g;
  inverted.mcc = -0.5;
  const cv::Mat image = frame(9);
  const cv::Mat a = icv::apply_to_frame(*filter, image),
                b = icv::apply_to_frame(*icv::make_genome_filter(inverted), image);
  EXPECT_EQ(cv::countNonZero(a == b), 0);
}

TEST(FilterLoading, CompiledOncePerContentWhereverTheFileIs) {
  icv_test::TempDir dir;
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  std::ofstream(dir / "a/Blue.cpp") << kBlueCpp;
  std::ofstream(dir / "b/Blue.cpp") << kBlueCpp;
  icv::CompileOptions options;
  options.cache_dir = dir / "cache";
  std::vector<std::string> log;
  options.log = [&](const std::string& line) { log.push_back(line); };
  const fs::path first = icv::compile_filter(dir / "a/Blue.cpp", options);
  const fs::path moved = icv::compile_filter(dir / "b/Blue.cpp", options);
  EXPECT_EQ(first, moved);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].rfind("compiling", 0), 0u) << log[0];
  EXPECT_EQ(log[1].rfind("cached", 0), 0u) << log[1];
  EXPECT_EQ(first.filename().string().rfind("BlueAbove150-", 0), 0u) << first;
  std::ofstream(dir / "b/Blue.cpp", std::ios::app) << "// edited\n";
  EXPECT_NE(icv::compile_filter(dir / "b/Blue.cpp", options), first) << "an edit makes a new plugin";

  // The plugin computes what the genome computes, at its own working scale.
  const auto plugin = icv::load_plugin(first);
  EXPECT_EQ(plugin->max_side(), 40);
  const auto genome = icv::make_genome_filter(blue_genome());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const cv::Mat image = frame(seed);
    EXPECT_EQ(cv::countNonZero(icv::apply_to_frame(*plugin, image) != icv::apply_to_frame(*genome, image)),
              0);
  }
}

TEST(FilterLoading, AHeaderBesideTheSourceIsPartOfTheKey) {
  icv_test::TempDir dir;
  std::ofstream(dir / "Level.hpp") << "constexpr float kLevel = 100.0f;\n";
  std::ofstream(dir / "Green.cpp")
      << "#include \"Level.hpp\"\n#include <icv/icimage.hpp>\nstruct GreenLevel : icv::icFilter "
         "{ icv::icImage runFilter() override { return InputImages[Green].threshold(kLevel); } };\n";
  icv::CompileOptions options;
  options.cache_dir = dir / "cache";
  const fs::path before = icv::compile_filter(dir / "Green.cpp", options);
  std::ofstream(dir / "Level.hpp") << "constexpr float kLevel = 200.0f;\n";
  EXPECT_NE(icv::compile_filter(dir / "Green.cpp", options), before);
}

TEST(FilterLoading, NamedSpecsAndTheirErrors) {
  icv_test::TempDir dir;
  icv::CompileOptions options;
  options.cache_dir = dir / "cache";
  cgpip::write_file_atomically(
      dir / "g.json", cgpip::genome_to_json(blue_genome().genome, {.max_side = 40, .mcc = 0.5}).dump());
  const auto named = icv::load_named_filter("blue=" + (dir / "g.json"), options);
  EXPECT_EQ(named.name, "blue");
  EXPECT_EQ(named.filter->kind(), "genome");
  EXPECT_EQ(named.filter->max_side(), 40);
  for (const std::string& bad : std::vector<std::string>{
           "blue", "=x.json", "blue=", "bl ue=" + (dir / "g.json"), "blue=" + (dir / "g.txt"),
           "blue=" + (dir / "none.json"), "blue=" + (dir / "none.cpp"), "blue=" + (dir / "none.so")}) {
    EXPECT_THROW(icv::load_named_filter(bad, options), cgpip::InputError) << bad;
  }
  try {
    icv::load_named_filter("blue=" + (dir / "none.so"), options);
  } catch (const cgpip::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("filter blue: ", 0), 0u) << e.what();
  }
}

}  // namespace
