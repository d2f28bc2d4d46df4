// cgpip-evolve --mpi and cgpip-bench suite --mpi under mpirun (issue 16), on generated demo data:
// the same genome and report for any rank count and as without MPI, resume on another rank
// count, a killed rank, Ctrl-C and bad flags. Oversubscribed (-np 4 on 2 cores) and allowed as
// root, as CI runs them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;
using icv_test::run_tool;
using icv_test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

// `mpirun -np N` of a built tool, quiet (-q: no banner of mpirun's own on a failure).
std::string mpirun(int ranks, const std::string& tool) {
  return std::string("--allow-run-as-root --oversubscribe -q -np ") + std::to_string(ranks) + " " +
         q((icv_test::bin_dir() / tool).string());
}

icv_test::ToolResult run_mpi(int ranks, const std::string& tool, const std::string& args,
                             const TempDir& dir) {
  return icv_test::run_program(ICV_MPIEXEC, mpirun(ranks, tool) + " " + args + " --mpi", dir);
}

// A genome without its timestamp.
nlohmann::json genome(const std::string& file) {
  nlohmann::json g = nlohmann::json::parse(icv_test::slurp(file));
  g.erase("created");
  return g;
}

// A suite report without its timings.
nlohmann::json untimed(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto& [k, v] : j.items())
      if (k != "seconds" && k != "ms_per_frame" && k != "baseline_seconds" && k != "written")
        out[k] = untimed(v);
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = untimed(v);
  return j;
}

// Runs a shell script in the scratch folder; returns its exit status.
int run_shell(const TempDir& dir, const std::string& script) {
  std::ofstream(dir / "script.sh") << script;
  return icv_test::run_program("/bin/sh", q(dir / "script.sh"), dir).status;
}

class Mpi : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r = run_tool("icv-make-demo", "--out " + q(dir / "data") + " --seed 2 --count 3", dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // Five islands, so that 2 and 4 ranks split them unevenly; the estimate's leave-one-out runs
  // (extra evolutions after the main one) are on by default.
  std::string evolve_args(int max_evals) const {
    return "--dataset " + q(dir / "data/manifest.json") + " --seed 3 --islands 5 --quiet --max-evals " +
           std::to_string(max_evals);
  }
  int shell(const std::string& script) const { return run_shell(dir, script); }
  TempDir dir;
};

TEST_F(Mpi, TheSameGenomeForAnyRankAndThreadCountAndWithoutMpi) {
  const std::string args = evolve_args(1500);
  auto r = run_tool("cgpip-evolve", args + " --threads 2 --out " + q(dir / "plain.json"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json plain = genome(dir / "plain.json");
  ASSERT_TRUE(plain["generalisation"].contains("left_out"));  // the estimate's runs took part
  for (const int ranks : {1, 2, 4}) {
    const std::string out = dir / ("ranks" + std::to_string(ranks) + ".json");
    r = run_mpi(ranks, "cgpip-evolve",
                args + " --threads " + std::to_string(ranks == 4 ? 1 : 2) + " --out " + q(out), dir);
    ASSERT_EQ(r.status, 0) << ranks << " ranks: " << r.err;
    EXPECT_EQ(genome(out), plain) << ranks << " ranks";
  }
}

TEST_F(Mpi, ACommitteeWithHeldOutSelectionIsTheSameOnTwoRanks) {
  const std::string args = evolve_args(1200) + " --committee 2 --select-on-heldout --leave-one-out 0";
  auto r = run_tool("cgpip-evolve", args + " --out " + q(dir / "plain.json"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_mpi(2, "cgpip-evolve", args + " --out " + q(dir / "two.json") + " --stats " + q(dir / "stats.json"),
              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(genome(dir / "two.json"), genome(dir / "plain.json"));
  EXPECT_TRUE(fs::exists(dir / "stats.json"));
}

TEST_F(Mpi, ResumesOnAnotherRankCount) {
  // 5 initial parents + 200 evaluations an epoch (5 islands x 4 offspring x 10 generations): the
  // first run stops at a synchronisation of the whole run, whose checkpoint the second continues.
  const std::string ck = dir / "ck.json";
  auto r = run_tool("cgpip-evolve", evolve_args(2000) + " --out " + q(dir / "whole.json"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_mpi(
      2, "cgpip-evolve",
      evolve_args(805) + " --leave-one-out 0 --checkpoint " + q(ck) + " --out " + q(dir / "first.json"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(nlohmann::json::parse(icv_test::slurp(ck))["stats"]["evaluations"], 805);
  r = run_mpi(4, "cgpip-evolve",
              evolve_args(2000) + " --resume " + q(ck) + " --out " + q(dir / "resumed.json"), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(genome(dir / "resumed.json"), genome(dir / "whole.json"));
}

TEST_F(Mpi, BadFlagsAndInputsAreOneLineFromRankZeroAndExitTwo) {
  const std::string out = dir / "out.json";
  for (const auto& [args, fragment] : std::vector<std::pair<std::string, std::string>>{
           {evolve_args(100) + " --islands 0", "--islands"},
           {"--dataset " + q(dir / "missing.json") + " --max-evals 100", "missing.json"},
           {evolve_args(100) + " --patience 3", "--patience"}}) {
    const auto r = run_mpi(2, "cgpip-evolve", args + " --out " + q(out), dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

// The job is started in the background, its stderr to `errors`; once the first checkpoint is
// written (the search is under way), `action` is run with $MP, mpirun's pid; the script exits with
// mpirun's status.
std::string background_run(const std::string& command, const std::string& checkpoint,
                           const std::string& action, const std::string& errors = "/dev/null") {
  return command + " >/dev/null 2>" + q(errors) + " &\nMP=$!\n" + "while [ ! -s " + q(checkpoint) +
         " ] && kill -0 $MP 2>/dev/null; do sleep 0.05; done\n" + action + "\nwait $MP\nexit $?\n";
}

// A search on `ranks` ranks whose rank `which` (pgrep -n: the newest child of mpirun, the last rank
// started; -o: the oldest, rank 0) is killed once the search is under way: mpirun's status and
// what the job printed. mpirun sends the live ranks SIGKILL a second after SIGTERM; on a loaded
// machine the rank that speaks might not be scheduled within it, so the test gives it ten.
struct Killed {
  int status = 0;
  std::string said;
};

Killed run_and_kill(const TempDir& dir, int ranks, const std::string& which) {
  const std::string ck = dir / "ck.json", errors = dir / "errors.txt";
  const std::string command = std::string(ICV_MPIEXEC) + " --mca odls_base_sigkill_timeout 10 " +
                              mpirun(ranks, "cgpip-evolve") + " --dataset " + q(dir / "data/manifest.json") +
                              " --time-budget 600 --quiet --mpi --checkpoint " + q(ck) + " --out " +
                              q(dir / "out.json");
  const int status =
      run_shell(dir, background_run(command, ck, "kill -9 $(pgrep " + which + " -P $MP)", errors));
  return {status, icv_test::slurp(errors)};
}

// The job failed, wrote no output, and one line (mpirun -q adds nothing of its own) names `rank`.
void expect_told_once(const Killed& k, const TempDir& dir, int rank) {
  EXPECT_NE(k.status, 0);
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  EXPECT_EQ(icv_test::count_lines(k.said), 1) << k.said;
  EXPECT_NE(k.said.find("cgpip-evolve: rank " + std::to_string(rank) + " (pid "), std::string::npos)
      << k.said;
}

TEST_F(Mpi, AKilledRankEndsTheJobNonZeroWithOneLineAndNoOutput) {
  const Killed k = run_and_kill(dir, 2, "-n");
  expect_told_once(k, dir, 1);  // by rank 0
  EXPECT_NE(k.said.find("died during the run"), std::string::npos) << k.said;
  // The last checkpoint stays usable.
  EXPECT_EQ(nlohmann::json::parse(icv_test::slurp(dir / "ck.json"))["format"], "cgpip-checkpoint");
}

// Rank 0's death is told by rank 1, through its liveness link to rank 0.
TEST_F(Mpi, AKilledRankZeroIsToldByRankOne) {
  const Killed k = run_and_kill(dir, 3, "-o");
  expect_told_once(k, dir, 0);
}

TEST_F(Mpi, CtrlCOnMpirunWritesTheBestGenomeSoFar) {
  const std::string ck = dir / "ck.json", out = dir / "out.json";
  const std::string command = std::string(ICV_MPIEXEC) + " " + mpirun(2, "cgpip-evolve") + " --dataset " +
                              q(dir / "data/manifest.json") +
                              " --time-budget 600 --quiet --mpi --checkpoint " + q(ck) + " --out " + q(out);
  shell(background_run(command, ck, "kill -INT $MP"));
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(genome(out)["search"]["stop_reason"], "interrupted");
}

TEST_F(Mpi, SuiteReportIsTheSameOnAnyRankCountApartFromTimings) {
  const fs::path data = dir.path() / "data";
  const nlohmann::json suite = {
      {"format", "cgpip-bench-suite"},
      {"version", 1},
      {"name", "demo"},
      {"protocol",
       {{"max_evals", 200}, {"time_budget", 0}, {"seeds", {1, 2}}, {"threads", 1}, {"max_side", 160}}},
      {"tasks",
       {{{"key", "teabox"}, {"dataset", (data / "manifest.json").string()}},
        {{"key", "no_mask"},
         {"train",
          {{{"image", (data / "images/000.png").string()}, {"mask", (data / "nosuch.png").string()}}}},
         {"test",
          {{{"image", (data / "images/002.png").string()}, {"mask", (data / "masks/002.png").string()}}}}}}}};
  std::ofstream(dir / "suite.json") << suite.dump(2);
  const std::string args = "suite " + q(dir / "suite.json") + " --quiet --json ";
  // Exit 1 for all: the failed task fails the run.
  auto r = run_tool("cgpip-bench", args + q(dir / "plain.json"), dir);
  ASSERT_EQ(r.status, 1) << r.err;
  const nlohmann::json plain = untimed(nlohmann::json::parse(icv_test::slurp(dir / "plain.json")));
  ASSERT_EQ(plain["tasks"].size(), 2u);
  ASSERT_EQ(plain["tasks"][0]["runs"].size(), 2u);
  for (const int ranks : {2, 4}) {
    const std::string out = dir / ("ranks" + std::to_string(ranks) + ".json");
    r = run_mpi(ranks, "cgpip-bench", args + q(out), dir);
    ASSERT_EQ(r.status, 1) << ranks << " ranks: " << r.err;
    EXPECT_EQ(untimed(nlohmann::json::parse(icv_test::slurp(out))), plain) << ranks << " ranks";
  }
}

}  // namespace
