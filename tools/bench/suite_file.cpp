// cgpip-bench suite files (docs/cgpip-bench.md): reading and checking them. Apart from running the
// suite (suite.cpp) so that the JSON fuzzer (tests/fuzz) links only this.
#include <cgpip/json_reader.hpp>
#include <set>

#include "bench/bench.hpp"

namespace icv_bench {
namespace fs = std::filesystem;

namespace {

std::vector<cgpip::PairPath> pairs_of(const cgpip::JsonValue& list, const fs::path& base) {
  std::vector<cgpip::PairPath> out;
  for (const cgpip::JsonValue& p : list.elements(1)) {
    out.push_back({base / p.require<std::string>("image"), base / p.require<std::string>("mask")});
  }
  return out;
}

}  // namespace

Suite load_suite(const fs::path& file) {
  const nlohmann::json j = cgpip::read_json_file(file, "suite");
  return suite_from_json(cgpip::JsonValue(j, file.string()), file);
}

Suite suite_from_json(const cgpip::JsonValue& j, const fs::path& file) {
  if (j.optional<std::string>("format", "") != "cgpip-bench-suite")
    j.fail("not a cgpip-bench suite (\"format\": \"cgpip-bench-suite\" missing)");
  if (j.optional<int>("version", 0) != 1) j["version"].fail("unsupported suite version (expected 1)");
  Suite suite;
  suite.file = file;
  suite.name = j.optional<std::string>("name", file.stem().string());
  const fs::path base = file.parent_path();
  Protocol& pr = suite.protocol;
  if (const auto p = j.find("protocol")) {
    // Bounds that keep a run finite: a suite of 1e9 seeds or threads is a typo, not a plan.
    pr.time_budget = p->optional<double>("time_budget", pr.time_budget, 0.0, 1e7);
    pr.max_evals = p->optional<std::int64_t>("max_evals", pr.max_evals, -1, std::int64_t{1} << 50);
    if (const auto seeds = p->find("seeds")) {
      pr.seeds.clear();
      for (const cgpip::JsonValue& seed : seeds->elements(1, 1000))
        pr.seeds.push_back(seed.as<std::uint64_t>());
    }
    pr.threads = p->optional<int>("threads", pr.threads, 0, 1024);
    pr.max_side = p->optional<int>("max_side", pr.max_side, 0, 1 << 16);
    pr.baselines = p->optional<bool>("baselines", pr.baselines);
    pr.committee.members = p->optional<int>("committee", pr.committee.members, 1, 64);
    pr.committee.votes = p->optional<int>("votes", pr.committee.votes, 0, 64);
    pr.holdout.share = p->optional<double>("holdout", pr.holdout.share, 0.0, 0.5);
    pr.holdout.tile = p->optional<int>("holdout_tile", pr.holdout.tile, 1, 1 << 16);
    pr.augment.copies = p->optional<int>("augment", pr.augment.copies, 0, 64);
    pr.augment.scale_jitter = p->optional<double>("scale_jitter", pr.augment.scale_jitter, 0.0, 0.9);
    pr.leave_one_out =
        p->optional<double>("leave_one_out", pr.leave_one_out, 0.0, cgpip::kMaxLeaveOneOutShare);
    if (const auto shape = p->find("shape"))
      pr.committee.shape = cgpip::shape_mode_from_string(shape->string(), shape->where());
    if (const auto pooling = p->find("pooling"))
      pr.pooling = cgpip::pooling_from_string(pooling->string(), pooling->where());
  }
  if (pr.time_budget == 0 && pr.max_evals < 0) j.fail("protocol needs a time_budget > 0 or max_evals >= 0");
  try {
    cgpip::validate(pr.committee);
    cgpip::validate(pr.holdout);
  } catch (const icv::SettingError& e) {
    throw e.prefixed(j.where() + ": protocol: ");  // named as the tool names the setting
  } catch (const cgpip::InputError& e) {
    j.fail(std::string("protocol: ") + e.what());
  }
  std::set<std::string> keys;
  for (const cgpip::JsonValue& t : j["tasks"].elements(1)) {
    Task task;
    const cgpip::JsonValue key = t["key"];
    task.key = key.string();
    if (task.key.empty()) key.fail("a task key must not be empty");
    if (!keys.insert(task.key).second) key.fail("task key " + task.key + " is given twice");
    task.max_side = t.optional<int>("max_side", pr.max_side, 0, 1 << 16);
    if (const auto dataset = t.find("dataset")) {
      const cgpip::Manifest m = [&] {
        try {
          return cgpip::load_manifest(base / dataset->string());
        } catch (const cgpip::InputError& e) {
          dataset->fail(e.what());  // the suite's field that named the manifest, then the manifest's problem
        }
      }();
      task.train = m.train;
      task.test = m.test;
    } else {
      if (!t.has("train") || !t.has("test")) t.fail("give \"dataset\" or both \"train\" and \"test\"");
      task.train = pairs_of(t["train"], base);
      task.test = pairs_of(t["test"], base);
    }
    if (task.train.empty() || task.test.empty()) t.fail("needs training and test pairs");
    suite.tasks.push_back(std::move(task));
  }
  return suite;
}

}  // namespace icv_bench
