// The Markdown and JUnit forms of a report.
#include <limits>
#include <string>

#include "bench/report.hpp"
#include "bench/svg.hpp"

namespace icv_bench {
namespace {

std::string fixed(double v, int digits = 3) { return svg::fixed(v, digits); }
std::string xml_escape(const std::string& s) { return svg::escape(s); }

std::string cell(std::string s) {  // a Markdown table cell: no pipes or newlines
  for (char& c : s) {
    if (c == '|' || c == '\n') c = ' ';
  }
  return s;
}

double baseline_mcc(const nlohmann::json& task, const std::string& name) {
  for (const auto& b : task.value("baselines", nlohmann::json::array())) {
    if (b.value("name", "") == name) return b["test"]["mcc"].get<double>();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string maybe(double v) { return v == v ? fixed(v) : "–"; }

std::string gate_text(const nlohmann::json& item) {
  std::string out;
  for (const auto& f : item.value("gate_failures", nlohmann::json::array()))
    out += (out.empty() ? "" : "; ") + f.get<std::string>();
  return out;
}

}  // namespace

std::string render_markdown(const nlohmann::json& report) {
  std::string out;
  if (report.value("kind", "") == "score") {
    out += "| filter | kind | MCC | IoU | F1 | precision | recall | ms/frame | gates |\n";
    out += "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& f : report["filters"]) {
      const auto& m = f["pooled"];
      out += "| " + cell(f["name"].get<std::string>()) + " | " + f["kind"].get<std::string>() + " | " +
             fixed(m["mcc"]) + " | " + fixed(m["iou"]) + " | " + fixed(m["f1"]) + " | " +
             fixed(m["precision"]) + " | " + fixed(m["recall"]) + " | " + fixed(f["ms_per_frame"], 2) +
             " | " + cell(gate_text(f)) + " |\n";
    }
  } else {
    out +=
        "| task | test MCC median [min, max] | estimate | train MCC | IoU | F1 | ms/frame | nodes | Otsu | "
        "channel box | random forest | gates |\n";
    out += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& t : report["tasks"]) {
      const std::string key = cell(t["key"].get<std::string>());
      if (t["status"] != "ok" || t["runs"].empty()) {
        out += "| " + key + " | **failed**: " + cell(t.value("error", "no run finished")) +
               " | | | | | | | | | | " + cell(gate_text(t)) + " |\n";
        continue;
      }
      const auto& s = t["summary"];
      const auto& best = t["runs"][t["best_run"].get<std::size_t>()];
      out += "| " + key + " | " + fixed(s["test_mcc"]["median"]) + " [" + fixed(s["test_mcc"]["min"]) + ", " +
             fixed(s["test_mcc"]["max"]) + "] | " +
             (s.contains("estimate_mcc") ? fixed(s["estimate_mcc"]["median"]) : std::string("–")) + " | " +
             fixed(s["train_mcc"]["median"]) + " | " + fixed(best["test"]["iou"]) + " | " +
             fixed(best["test"]["f1"]) + " | " + fixed(s["ms_per_frame"]["median"], 2) + " | " +
             std::to_string(best["pruned_nodes"].get<int>()) + " | " + maybe(baseline_mcc(t, "otsu")) +
             " | " + maybe(baseline_mcc(t, "channel-box")) + " | " + maybe(baseline_mcc(t, "random-forest")) +
             " | " + cell(gate_text(t)) + " |\n";
    }
  }
  if (report.contains("gates")) {
    out += report["gates"]["passed"].get<bool>() ? "\nAll gates passed.\n" : "\n**Gates failed.**\n";
  }
  return out;
}

std::string render_junit(const nlohmann::json& report) {
  const bool score = report.value("kind", "") == "score";
  const nlohmann::json& items = score ? report["filters"] : report["tasks"];
  int failures = 0;
  std::string cases;
  for (const auto& item : items) {
    const std::string name =
        item.contains("key") ? item["key"].get<std::string>() : item["name"].get<std::string>();
    double seconds = 0.0;
    for (const auto& r : item.value("runs", nlohmann::json::array())) seconds += r.value("seconds", 0.0);
    cases += "    <testcase classname=\"" +
             xml_escape(score ? "cgpip-bench.score"
                              : "cgpip-bench." + report["suite"]["name"].get<std::string>()) +
             "\" name=\"" + xml_escape(name) + "\" time=\"" + fixed(seconds) + "\">\n";
    std::string failure;
    if (!score && item["status"] != "ok") failure = "task failed: " + item.value("error", "");
    const std::string gates = gate_text(item);
    if (!gates.empty()) failure += (failure.empty() ? "" : "; ") + gates;
    if (!failure.empty()) {
      ++failures;
      cases +=
          "      <failure message=\"" + xml_escape(failure) + "\">" + xml_escape(failure) + "</failure>\n";
    }
    const double mcc =
        score ? item["pooled"]["mcc"].get<double>()
              : (item["status"] == "ok" ? item["summary"]["test_mcc"]["median"].get<double>() : 0.0);
    cases += "      <system-out>test MCC " + fixed(mcc) + "</system-out>\n    </testcase>\n";
  }
  const std::string suite =
      score ? "cgpip-bench score" : "cgpip-bench suite " + report["suite"]["name"].get<std::string>();
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\"" +
         xml_escape(suite) + "\" tests=\"" + std::to_string(items.size()) + "\" failures=\"" +
         std::to_string(failures) + "\" errors=\"0\" time=\"" + fixed(report.value("seconds", 0.0)) +
         "\">\n" + cases + "  </testsuite>\n</testsuites>\n";
}

}  // namespace icv_bench
