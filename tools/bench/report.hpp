// cgpip-bench reports: one JSON document (schema "cgpip-bench-report", version 1) from which every
// other form (Markdown, JUnit, HTML) is rendered, so that they cannot disagree.
//
// Metrics objects ("metrics"), pooled over some pixels (mask pixels other than 0 and 255 left out):
//   {"mcc": F, "iou": F, "f1": F, "precision": F, "recall": F, "tp": I, "fp": I, "tn": I, "fn": I}
//
// Document:
// {
//   "schema": "cgpip-bench-report", "version": 1,
//   "kind": "score" | "suite",
//   "tool": "cgpip-bench 0.1.0", "written": "2026-12-13T23:00:00Z",
//   "machine": {"cores": 2, "cpu": "AMD EPYC"},
//   "suite": {"name": S, "file": PATH},                     (suite only)
//   "protocol": {"time_budget": F, "max_evals": I, "seeds": [I], "threads": I, "max_side": I},  (suite)
//   "filters": [                                              (score only: one entry a filter)
//     {"name": S, "path": PATH, "kind": "genome"|"cpp"|"plugin", "max_side": I,
//      "pooled": metrics, "ms_per_frame": F (median over repeats, one thread, on the test images),
//      "images": [{"image": ABS_PATH, "mask": ABS_PATH, "metrics": metrics, "ms": F}]}],
//   "tasks": [                                                (suite only: one entry a task)
//     {"key": S, "status": "ok" | "failed", "error": S (failed only), "max_side": I,
//      "train": [{"image": ABS_PATH, "mask": ABS_PATH}], "test": [{"image": ..., "mask": ...}],
//      "runs": [{"seed": I, "evaluations": I, "seconds": F, "active_nodes": I, "pruned_nodes": I,
//                "train": metrics, "test": metrics, "ms_per_frame": F,
//                "images": [{"image": ABS_PATH, "mask": ABS_PATH, "metrics": metrics}],   (test images)
//                "curve": [[evaluations, best_fitness], ...],   (at every synchronisation)
//                "genome": GENOME_JSON (the pruned winner, docs/genome-format.md)}],
//      "summary": {"test_mcc": {"median": F, "min": F, "max": F}, "train_mcc": {...}, "ms_per_frame": {...}},
//      "best_run": I (index into runs: the median test MCC run),
//      "baselines": [{"name": "otsu"|"channel-box"|"random-forest", "detail": S,
//                     "train_mcc": F, "test": metrics, "seconds": F}],
//      "baseline_seconds": F}],
//   "gates": {"passed": B, "failures": [S]},                  (when any gate was given)
//   "seconds": F, "baseline_seconds": F                       (whole run; the baselines' share)
// }
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace icv_bench {

std::string render_markdown(const nlohmann::json& report);
// One <testcase> a task (suite) or filter (score); a case fails when its gate failed or it failed.
std::string render_junit(const nlohmann::json& report);
// A self-contained page: the table, test images with overlays (the winner genome or the filter
// re-applied, images inlined as data: URIs), fitness curves over evaluations (inline SVG), and
// each winner's graph (inline SVG). Reads the images named in the report.
std::string render_html(const nlohmann::json& report);

}  // namespace icv_bench
