// Gates: minimum MCC, maximum ms a frame, and no regression against an earlier report.
#include <cgpip/json_reader.hpp>
#include <map>

#include "bench/bench.hpp"
#include "bench/svg.hpp"

namespace icv_bench {
namespace {

std::string fixed(double v, int digits = 3) { return svg::fixed(v, digits); }

// The figures a gate looks at: test MCC (suite: the median over seeds) and ms a frame.
struct Figures {
  bool ok = false;
  double mcc = 0.0, ms = 0.0;
};

Figures figures(const nlohmann::json& item, bool score) {
  if (score) return {true, item["pooled"]["mcc"].get<double>(), item["ms_per_frame"].get<double>()};
  if (item.value("status", "") != "ok" || item["runs"].empty()) return {};
  return {true, item["summary"]["test_mcc"]["median"].get<double>(),
          item["summary"]["ms_per_frame"]["median"].get<double>()};
}

std::string key_of(const nlohmann::json& item) {
  return item.contains("key") ? item["key"].get<std::string>() : item["name"].get<std::string>();
}

// The same from an earlier report (--against): a user's file, so read with checked access.
Figures earlier_figures(const cgpip::JsonValue& item, bool score) {
  if (score) return {true, item["pooled"].require<double>("mcc"), item.require<double>("ms_per_frame")};
  if (item.optional<std::string>("status", "") != "ok" || item["runs"].size() == 0) return {};
  const cgpip::JsonValue summary = item["summary"];
  return {true, summary["test_mcc"].require<double>("median"),
          summary["ms_per_frame"].require<double>("median")};
}

std::string earlier_key(const cgpip::JsonValue& item) {
  return item.has("key") ? item.require<std::string>("key") : item.require<std::string>("name");
}

// Every task's or filter's figures in an earlier report, by key; InputError naming the file and
// the field when the report does not hold them.
std::map<std::string, Figures> earlier_report(const nlohmann::json& report, const std::string& file) {
  std::map<std::string, Figures> old;
  const cgpip::JsonValue doc(report, "--against '" + file + "'");
  if (doc.optional<std::string>("schema", "") != "cgpip-bench-report")
    doc.fail("not a cgpip-bench JSON report (no \"schema\": \"cgpip-bench-report\")");
  const bool old_score = doc.optional<std::string>("kind", "") == "score";
  if (const auto list = doc.find(old_score ? "filters" : "tasks")) {
    for (const cgpip::JsonValue& item : list->elements())
      old[earlier_key(item)] = earlier_figures(item, old_score);
  }
  return old;
}

}  // namespace

Gates read_gates(std::optional<double> min_mcc, std::optional<double> max_ms, const std::string& against_file,
                 double tolerance) {
  Gates gates;
  gates.min_mcc = min_mcc;
  gates.max_ms = max_ms;
  gates.tolerance = tolerance;
  if (!against_file.empty()) {
    gates.against = cgpip::read_json_file(against_file, "--against");
    gates.against_file = against_file;
    earlier_report(*gates.against, against_file);  // checked now, before a run it would end
  }
  return gates;
}

bool apply_gates(nlohmann::json& report, const Gates& gates) {
  const bool score = report.value("kind", "") == "score";
  nlohmann::json& items = score ? report["filters"] : report["tasks"];
  const std::map<std::string, Figures> old =
      gates.against ? earlier_report(*gates.against, gates.against_file) : std::map<std::string, Figures>{};
  nlohmann::json failures = nlohmann::json::array();
  for (auto& item : items) {
    const std::string key = key_of(item);
    const Figures now = figures(item, score);
    nlohmann::json mine = nlohmann::json::array();
    if (!now.ok) {
      mine.push_back(key + ": failed, no figures to gate");
    } else {
      if (gates.min_mcc && now.mcc < *gates.min_mcc) {
        mine.push_back(key + ": test MCC " + fixed(now.mcc) + " < --min-mcc " + fixed(*gates.min_mcc));
      }
      if (gates.max_ms && now.ms > *gates.max_ms) {
        mine.push_back(key + ": " + fixed(now.ms, 2) + " ms/frame > --max-ms " + fixed(*gates.max_ms, 2));
      }
      if (gates.against) {
        const auto it = old.find(key);
        if (it != old.end() && it->second.ok && now.mcc < it->second.mcc - gates.tolerance) {
          mine.push_back(key + ": test MCC " + fixed(now.mcc) + " < " + fixed(it->second.mcc) + " - " +
                         fixed(gates.tolerance) + " in " + gates.against_file);
        }
      }
    }
    if (!mine.empty()) {
      item["gate_failures"] = mine;
      for (const auto& f : mine) failures.push_back(f);
    }
  }
  const bool passed = failures.empty();
  report["gates"] = {{"passed", passed}, {"failures", failures}};
  if (gates.min_mcc) report["gates"]["min_mcc"] = *gates.min_mcc;
  if (gates.max_ms) report["gates"]["max_ms"] = *gates.max_ms;
  if (gates.against) {
    report["gates"]["against"] = gates.against_file;
    report["gates"]["tolerance"] = gates.tolerance;
  }
  return passed;
}

}  // namespace icv_bench
