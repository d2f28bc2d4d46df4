// End to end: a JSON input whose values have the wrong type is bad input (exit 2, one line naming
// the file and the field, nothing written), as issue 17 found with mutated genomes and manifests.
#include <nlohmann/json.hpp>

#include "../../tools/common/cli.hpp"
#include "../json/json_mutator.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/rng.hpp"
#include "tool_runner.hpp"

namespace {

using icv_test::run_tool;
using icv_test::TempDir;
using nlohmann::json;

class JsonInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    cgpip::Rng rng(3);
    genome = cgpip::genome_to_json(cgpip::random_genome(20, rng), {});
    manifest = {{"format", "cgpip-dataset"},
                {"version", 1},
                {"train", {{{"image", dir / "a.png"}, {"mask", dir / "a_mask.png"}}}},
                {"test", {{{"image", dir / "b.png"}, {"mask", dir / "b_mask.png"}}}}};
  }
  // Writes `doc` to `name` in the scratch folder; returns its path.
  std::string write(const std::string& name, const json& doc) const {
    std::ofstream(dir / name) << doc.dump();
    return dir / name;
  }
  // Exit 2, exactly one line on stderr with `fragment`, and `output` not created.
  void expect_bad_input(const std::string& tool, const std::string& args, const std::string& fragment,
                        const std::string& output) const {
    const auto r = run_tool(tool, args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << "stderr: " << r.err << "expected: " << fragment;
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(output)) << output;
  }

  TempDir dir;
  const icv_test::TrainingPairs pairs{dir};
  json genome, manifest;
};

TEST_F(JsonInputs, ApplyNamesTheGenomeFileAndField) {
  const std::string masks = dir / "masks";
  json bad = genome;
  bad["format"] = -1;  // the case of the issue
  expect_bad_input("cgpip-apply", write("g1.json", bad) + " " + dir / "a.png --out " + masks,
                   "g1.json': format: expected a string, got a number", masks);
  bad = genome;
  bad["nodes"][3]["function"] = true;
  expect_bad_input("cgpip-apply", write("g2.json", bad) + " " + dir / "a.png --out " + masks,
                   "g2.json': nodes[3].function: expected a string, got true", masks);
  bad = genome;
  bad["nodes"][0]["in"] = {0, 1e12};
  expect_bad_input("cgpip-apply", write("g3.json", bad) + " " + dir / "a.png --out " + masks,
                   "g3.json': nodes[0].in[1]: expected an integer in [0, 6], got 1e+12", masks);
  // The valid genome runs, so the failures above are the fields'.
  const auto r = run_tool("cgpip-apply", write("g.json", genome) + " " + dir / "a.png --out " + masks, dir);
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(JsonInputs, EvolveNamesTheManifestFileAndField) {
  const std::string out = dir / "best.json";
  const std::string flags = " --max-evals 0 --quiet --out " + out;
  ASSERT_EQ(run_tool("cgpip-evolve", "--dataset " + write("m.json", manifest) + flags, dir).status, 0);
  std::filesystem::remove(out);
  json bad = manifest;
  bad["name"] = nullptr;
  expect_bad_input("cgpip-evolve", "--dataset " + write("m1.json", bad) + flags,
                   "m1.json': name: expected a string, got null", out);
  bad = manifest;
  bad["version"] = "1";
  expect_bad_input("cgpip-evolve", "--dataset " + write("m2.json", bad) + flags,
                   "m2.json': version: expected an integer, got a string", out);
  bad = manifest;
  bad["test"][0]["mask"] = {{"a", 1}};
  expect_bad_input("cgpip-evolve", "--dataset " + write("m3.json", bad) + flags,
                   "m3.json': test[0].mask: expected a string, got an object", out);
}

TEST_F(JsonInputs, MutatedGenomesExitWithZeroOrTwo) {
  icv_test::JsonMutator mutator(17);
  const std::string masks = dir / "masks";
  for (int m = 0; m < 8; ++m) {
    const std::string file = write("mutant.json", mutator.mutate(genome));
    const auto r = run_tool("cgpip-apply", file + " " + dir / "a.png --out " + masks, dir);
    EXPECT_TRUE(r.status == 0 || r.status == 2) << "mutant " << m << ": " << r.status << " " << r.err;
    if (r.status == 2) {
      EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
      EXPECT_NE(r.err.find("mutant.json'"), std::string::npos) << r.err;
      EXPECT_FALSE(std::filesystem::exists(masks)) << r.err;
    }
    std::filesystem::remove_all(masks);
  }
}

// The tools' last resort: a json::exception that a reader let through is still bad input (exit 2),
// reported on one line naming the JSON file read last.
TEST_F(JsonInputs, ALeftoverJsonExceptionIsBadInputNamingTheFile) {
  const std::string file = write("read-last.json", genome);
  CLI::App app;
  const char* argv[] = {"tool"};
  ::testing::internal::CaptureStderr();
  const int status = icv_tools::run_tool("tool", app, 1, const_cast<char**>(argv), [&] {
    const json document = cgpip::read_json_file(file);
    return static_cast<int>(document["format"].get<double>());  // a string: type_error 302
  });
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, icv_tools::kExitUsage);
  EXPECT_EQ(icv_test::count_lines(err), 1) << err;
  EXPECT_EQ(err.rfind("tool: '" + file + "': unexpected JSON content (", 0), 0u) << err;
}

}  // namespace
