// render_html: the report as one self-contained page. Everything is inline (CSS, JPEG data: URIs,
// SVG) so that the file can be mailed, archived or opened offline and still show everything.
#include <algorithm>
#include <cgpip/evaluate.hpp>
#include <cgpip/genome.hpp>
#include <exception>
#include <filesystem>
#include <functional>
#include <icv/pipeline/filters.hpp>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench/report.hpp"
#include "bench/svg.hpp"

namespace icv_bench {
namespace {

using nlohmann::json;
using svg::escape;
using svg::fixed;

constexpr int kMaxImagesPerItem = 4;
constexpr int kThumbWidth = 320;
constexpr int kJpegQuality = 85;

// --- Tolerant field access: a missing or mistyped field shows as "–", it never aborts the page.

const json& none() {
  static const json null_value;
  return null_value;
}

const json& at(const json& j, const char* key) {
  if (!j.is_object()) return none();
  const auto it = j.find(key);
  return it == j.end() ? none() : *it;
}

std::optional<double> number(const json& j) {
  return j.is_number() ? std::optional<double>(j.get<double>()) : std::nullopt;
}

std::string text(const json& j) {
  if (j.is_string()) return j.get<std::string>();
  return j.is_null() ? std::string() : j.dump();
}

std::string num(const json& j, int decimals) {
  const auto v = number(j);
  return v ? fixed(*v, decimals) : "–";
}

std::string cell(const std::string& html, const char* css = "num") {
  return std::string("<td class=\"") + css + "\">" + html + "</td>";
}

// "k: v, k: v" for a small object such as machine or protocol; strings unquoted.
std::string describe(const json& j) {
  if (!j.is_object()) return escape(text(j));
  std::string out;
  for (const auto& [k, v] : j.items()) out += (out.empty() ? "" : ", ") + escape(k) + ": " + escape(text(v));
  return out;
}

std::string base64(const std::vector<uchar>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    const unsigned v = (unsigned{bytes[i]} << 16) | (n > 1 ? unsigned{bytes[i + 1]} << 8 : 0u) |
                       (n > 2 ? unsigned{bytes[i + 2]} : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += n > 1 ? kAlphabet[(v >> 6) & 63] : '=';
    out += n > 2 ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string note(const std::string& message) { return "<p class=\"note\">" + escape(message) + "</p>"; }

// --- Overlays

// Detections tinted red and the ground truth outlined in green, at most kThumbWidth wide. The
// outline is drawn after shrinking so that its width does not depend on the source size.
cv::Mat overlay(const cv::Mat& image, const cv::Mat& detected, const cv::Mat& truth) {
  cv::Mat shown = image.clone();
  if (!detected.empty()) {
    cv::Mat red(image.size(), image.type(), cv::Scalar(0, 0, 255)), blended;
    cv::addWeighted(image, 0.45, red, 0.55, 0.0, blended);
    cv::Mat hit = detected > 0;
    if (hit.size() != image.size()) cv::resize(hit, hit, image.size(), 0, 0, cv::INTER_NEAREST);
    blended.copyTo(shown, hit);
  }
  if (shown.cols > kThumbWidth) {
    const double f = static_cast<double>(kThumbWidth) / shown.cols;
    cv::resize(shown, shown, cv::Size(kThumbWidth, std::max(1, static_cast<int>(shown.rows * f + 0.5))), 0, 0,
               cv::INTER_AREA);
  }
  if (!truth.empty()) {
    cv::Mat small;
    cv::resize(truth > 127, small, shown.size(), 0, 0, cv::INTER_NEAREST);  // 255 is object
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(small, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(shown, contours, -1, cv::Scalar(0, 220, 0), 2, cv::LINE_AA);
  }
  return shown;
}

using MaskFn = std::function<cv::Mat(const cv::Mat&)>;

// One test image as a figure: the overlay and a caption, or a note when it cannot be shown.
std::string figure(const json& entry, const MaskFn& mask_of) {
  const std::string image_path = text(at(entry, "image")), mask_path = text(at(entry, "mask"));
  const std::string name = std::filesystem::path(image_path).filename().string();
  std::error_code ec;  // checked first: imread would also log a warning for a missing file
  const cv::Mat image =
      std::filesystem::is_regular_file(image_path, ec) ? cv::imread(image_path, cv::IMREAD_COLOR) : cv::Mat();
  if (image.empty())
    return "<figure class=\"missing\">" + note("image not found: " + image_path) + "</figure>";
  cv::Mat detected, truth = std::filesystem::is_regular_file(mask_path, ec)
                                ? cv::imread(mask_path, cv::IMREAD_GRAYSCALE)
                                : cv::Mat();
  std::string problem;
  try {
    detected = mask_of(image);
  } catch (const std::exception& e) {
    problem = std::string("filter failed: ") + e.what();
  }
  if (truth.empty()) problem += (problem.empty() ? "" : "; ") + std::string("no ground truth: ") + mask_path;
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", overlay(image, detected, truth), jpeg, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
  const auto mcc = number(at(at(entry, "metrics"), "mcc"));
  return "<figure><img src=\"data:image/jpeg;base64," + base64(jpeg) + "\" alt=\"" + escape(name) +
         "\"><figcaption title=\"" + escape(image_path) + "\">" + escape(name) +
         (mcc ? " · MCC " + fixed(*mcc, 3) : "") + "</figcaption>" + (problem.empty() ? "" : note(problem)) +
         "</figure>";
}

// Up to kMaxImagesPerItem figures from a list of {"image", "mask", ...}.
std::string figures(const json& entries, const MaskFn& mask_of) {
  if (!entries.is_array() || entries.empty()) return note("no test images listed");
  std::string out = "<div class=\"figures\">";
  for (std::size_t i = 0; i < entries.size() && i < kMaxImagesPerItem; ++i)
    out += figure(entries[i], mask_of);
  return out + "</div>";
}

// --- Suite

std::string mcc_range(const json& stats) {
  if (!number(at(stats, "median"))) return "–";
  return num(at(stats, "median"), 3) + " <span class=\"range\">[" + num(at(stats, "min"), 3) + "–" +
         num(at(stats, "max"), 3) + "]</span>";
}

constexpr const char* kBaselines[] = {"otsu", "channel-box", "random-forest"};

const json& baseline(const json& task, std::string_view name) {
  for (const auto& b : at(task, "baselines")) {
    if (text(at(b, "name")) == name) return b;
  }
  return none();
}

const json& best_run(const json& task) {
  const json& runs = at(task, "runs");
  const auto best = number(at(task, "best_run"));
  if (!runs.is_array() || runs.empty()) return none();
  const auto i = best ? static_cast<std::size_t>(std::max(0.0, *best)) : 0;
  return runs[i < runs.size() ? i : 0];
}

std::string suite_table(const json& tasks) {
  std::string out =
      "<table id=\"results\" class=\"results\"><thead><tr><th>task</th><th>status</th><th>test MCC median "
      "[min–max]</th><th>train MCC</th><th>IoU</th><th>F1</th><th>ms/frame</th><th>active / pruned</th>";
  for (const char* b : kBaselines) out += std::string("<th>") + b + "<br>test MCC</th>";
  out += "</tr></thead><tbody>";
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const json& t = tasks[i];
    const std::string status = text(at(t, "status"));
    const bool ok = status == "ok";
    out += "<tr class=\"" + std::string(ok ? "ok" : "failed") + "\"><td class=\"key\"><a href=\"#task-" +
           std::to_string(i) + "\">" + escape(text(at(t, "key"))) + "</a></td>" +
           cell(escape(status), "status");
    if (!ok) {
      out += "<td class=\"error\" colspan=\"" + std::to_string(6 + std::size(kBaselines)) + "\">" +
             escape(text(at(t, "error"))) + "</td></tr>";
      continue;
    }
    const json &summary = at(t, "summary"), &run = best_run(t);
    const json& ms = number(at(at(summary, "ms_per_frame"), "median"))
                         ? at(at(summary, "ms_per_frame"), "median")
                         : at(run, "ms_per_frame");
    out += cell(mcc_range(at(summary, "test_mcc"))) + cell(num(at(at(summary, "train_mcc"), "median"), 3)) +
           cell(num(at(at(run, "test"), "iou"), 3)) + cell(num(at(at(run, "test"), "f1"), 3)) +
           cell(num(ms, 2)) + cell(num(at(run, "active_nodes"), 0) + " / " + num(at(run, "pruned_nodes"), 0));
    for (const char* b : kBaselines) out += cell(num(at(at(baseline(t, b), "test"), "mcc"), 3));
    out += "</tr>";
  }
  return out + "</tbody></table>";
}

std::string runs_table(const json& task) {
  const json& runs = at(task, "runs");
  if (!runs.is_array() || runs.empty()) return "";
  const auto best = number(at(task, "best_run")).value_or(0);
  std::string out =
      "<table class=\"runs\"><thead><tr><th>seed</th><th>evaluations</th><th>seconds</th><th>train MCC</th>"
      "<th>test "
      "MCC</th><th>IoU</th><th>F1</th><th>active</th><th>pruned</th><th>ms/frame</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const json& r = runs[i];
    out += std::string("<tr") + (static_cast<double>(i) == best ? " class=\"best\"" : "") + ">" +
           cell(num(at(r, "seed"), 0)) + cell(num(at(r, "evaluations"), 0)) + cell(num(at(r, "seconds"), 1)) +
           cell(num(at(at(r, "train"), "mcc"), 3)) + cell(num(at(at(r, "test"), "mcc"), 3)) +
           cell(num(at(at(r, "test"), "iou"), 3)) + cell(num(at(at(r, "test"), "f1"), 3)) +
           cell(num(at(r, "active_nodes"), 0)) + cell(num(at(r, "pruned_nodes"), 0)) +
           cell(num(at(r, "ms_per_frame"), 2)) + "</tr>";
  }
  return out + "</tbody></table>";
}

std::string baselines_table(const json& task) {
  const json& list = at(task, "baselines");
  if (!list.is_array() || list.empty()) return "";
  std::string out =
      "<table class=\"baselines\"><thead><tr><th>baseline</th><th>detail</th><th>train MCC</th><th>test "
      "MCC</th>"
      "<th>IoU</th><th>F1</th><th>seconds</th></tr></thead><tbody>";
  for (const auto& b : list) {
    out += "<tr>" + cell(escape(text(at(b, "name"))), "name") +
           cell(escape(text(at(b, "detail"))), "detail") + cell(num(at(b, "train_mcc"), 3)) +
           cell(num(at(at(b, "test"), "mcc"), 3)) + cell(num(at(at(b, "test"), "iou"), 3)) +
           cell(num(at(at(b, "test"), "f1"), 3)) + cell(num(at(b, "seconds"), 2)) + "</tr>";
  }
  return out + "</tbody></table>";
}

std::string curves(const json& runs) {
  std::vector<svg::Series> series;
  for (const auto& r : runs) {
    svg::Series s{"seed " + num(at(r, "seed"), 0), {}};
    for (const auto& p : at(r, "curve")) {
      if (p.is_array() && p.size() >= 2 && p[0].is_number() && p[1].is_number()) {
        s.points.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
    }
    series.push_back(std::move(s));
  }
  if (series.empty()) return note("no fitness curves recorded");
  return "<div class=\"scroll\">" + svg::line_chart(series, "evaluations", "best fitness (1 − |MCC|)") +
         "</div>";
}

std::string graph(const cgpip::LoadedGenome& g, const std::string& id) {
  return "<div class=\"scroll\">" + svg::genome_graph(g.genome, g.inverted(), id) +
         "</div><p class=\"hint\">Active nodes only. Solid: first input, dashed: second; hover a box for "
         "what "
         "it computes.</p>";
}

std::string task_section(const json& t, std::size_t index) {
  const std::string key = text(at(t, "key")), id = "task-" + std::to_string(index);
  std::string out = "<section class=\"task\" id=\"" + id + "\"><h2>" + escape(key) + "</h2>";
  if (text(at(t, "status")) != "ok")
    return out + "<p class=\"error\">" + escape(text(at(t, "error"))) + "</p></section>";
  out += "<p class=\"meta\">max side " + num(at(t, "max_side"), 0) + " · " +
         std::to_string(at(t, "train").size()) + " training, " + std::to_string(at(t, "test").size()) +
         " test images · baselines " + num(at(t, "baseline_seconds"), 1) + " s</p>";
  out += runs_table(t) + baselines_table(t);
  const json& run = best_run(t);
  std::optional<cgpip::LoadedGenome> genome;
  std::string problem;
  try {
    genome = cgpip::genome_from_json(at(run, "genome"), key + ": best run's genome");
  } catch (const std::exception& e) {
    problem = e.what();
  }
  out += "<h3>Test images, best run (seed " + num(at(run, "seed"), 0) + ")</h3>";
  if (genome) {
    const json& listed = at(run, "images").is_array() ? at(run, "images") : at(t, "test");
    out += figures(listed, [&](const cv::Mat& image) { return cgpip::apply_filter(*genome, image); });
  } else {
    out += note("cannot apply the winner: " + problem);
  }
  out += "<h3>Fitness</h3>" + curves(at(t, "runs"));
  out += "<h3>Winner's graph</h3>" + (genome ? graph(*genome, id) : note("no genome: " + problem));
  return out + "</section>";
}

// --- Score

std::string metric_cells(const json& m) {
  std::string out;
  for (const char* k : {"mcc", "iou", "f1", "precision", "recall"}) out += cell(num(at(m, k), 3));
  return out;
}

std::string score_table(const json& filters) {
  std::string out =
      "<table id=\"results\" class=\"results\"><thead><tr><th>filter</th><th>kind</th><th>pooled MCC</th>"
      "<th>IoU</th><th>F1</th><th>precision</th><th>recall</th><th>ms/frame</th></tr></thead><tbody>";
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const json& f = filters[i];
    out += "<tr><td class=\"key\"><a href=\"#filter-" + std::to_string(i) + "\">" +
           escape(text(at(f, "name"))) + "</a></td>" + cell(escape(text(at(f, "kind"))), "kind") +
           metric_cells(at(f, "pooled")) + cell(num(at(f, "ms_per_frame"), 2)) + "</tr>";
  }
  return out + "</tbody></table>";
}

std::string filter_section(const json& f, std::size_t index) {
  const std::string name = text(at(f, "name")), path = text(at(f, "path")),
                    id = "filter-" + std::to_string(index);
  std::string out = "<section class=\"filter\" id=\"" + id + "\"><h2>" + escape(name) +
                    "</h2><p class=\"meta\">" + escape(text(at(f, "kind"))) + " · <code>" + escape(path) +
                    "</code> · max side " + num(at(f, "max_side"), 0) + "</p>";
  const json& images = at(f, "images");
  out +=
      "<table class=\"images\"><thead><tr><th>image</th><th>MCC</th><th>IoU</th><th>F1</th><th>precision</th>"
      "<th>recall</th><th>ms</th></tr></thead><tbody>";
  for (const auto& im : images) {
    const std::string image = text(at(im, "image"));
    out += "<tr><td class=\"name\" title=\"" + escape(image) + "\">" +
           escape(std::filesystem::path(image).filename().string()) + "</td>" +
           metric_cells(at(im, "metrics")) + cell(num(at(im, "ms"), 2)) + "</tr>";
  }
  out += "</tbody></table>";
  std::shared_ptr<const icv::Filter> filter;
  try {
    filter = icv::load_named_filter(name + "=" + path, icv::CompileOptions{}).filter;
  } catch (const std::exception& e) {
    return out + note("cannot re-load the filter, no images shown: " + std::string(e.what())) + "</section>";
  }
  out += "<h3>Test images</h3>" +
         figures(images, [&](const cv::Mat& image) { return icv::apply_to_frame(*filter, image); });
  if (std::filesystem::path(path).extension() == ".json") {
    try {
      out += "<h3>Graph</h3>" + graph(cgpip::load_genome(path), id);
    } catch (const std::exception&) {  // the filter loaded, so this cannot really fail; no graph then
    }
  }
  return out + "</section>";
}

// --- Page

constexpr const char* kStyle = R"(
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;background:#fff}
h1{font-size:1.5em;margin:0 0 .3em}h2{margin-top:1.6em;border-bottom:1px solid #ccc}h3{font-size:1.05em}
dl.meta{display:grid;grid-template-columns:max-content auto;gap:.15em 1em;margin:0 0 1em}dt{font-weight:600}dd{margin:0}
table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:.25em .5em;vertical-align:top}
th{background:#f3f3f3;font-weight:600}td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.failed td{background:#fdecea}td.error,p.error{color:#a00;white-space:pre-wrap;font-family:monospace}
tr.best td{background:#eef6ee}.range{color:#777}.note{color:#8a6d00;font-style:italic}
.figures{display:flex;flex-wrap:wrap;gap:.8em}figure{margin:0;max-width:320px;overflow-wrap:anywhere}figcaption{font-size:.85em;color:#555}
.scroll{overflow-x:auto}svg text{font-size:11px;fill:#333}svg .grid{stroke:#e5e5e5}svg .axis{stroke:#888}
svg .frame{fill:none;stroke:#888}svg .series{stroke-width:1.8}svg .edge{fill:none;stroke:#555;stroke-width:1.2}
svg .edge.second{stroke-dasharray:4 3}svg rect{stroke:#666}svg .node rect{fill:#f4f4f4}
svg .channel rect{fill:#dcebf7}svg .output rect{fill:#dff0d8}svg .fn{font-weight:600}svg .params{font-size:9.5px}
.hint{font-size:.85em;color:#777}.gates.passed{color:#060}.gates.failed{color:#a00}
)";

// Counts errors before the body exists; the load handler publishes them with the image counts.
constexpr const char* kHeadScript =
    "<script>window.icvErrors=0;window.onerror=function(){window.icvErrors++;"
    "if(document.body)document.body.dataset.errors=window.icvErrors;};</script>";
constexpr const char* kLoadScript =
    "<script>window.addEventListener('load',function(){var im=document.images,n=0;"
    "for(var i=0;i<im.length;i++)if(im[i].complete&&im[i].naturalWidth>0)n++;var d=document.body.dataset;"
    "d.imagesLoaded=n;d.imagesTotal=im.length;d.errors=window.icvErrors;});</script>";

std::string gates(const json& g) {
  if (g.is_null()) return "";
  const bool passed = at(g, "passed").is_boolean() && at(g, "passed").get<bool>();
  std::string out = "<section id=\"gates\"><h2>Gates</h2><p class=\"gates " +
                    std::string(passed ? "passed" : "failed") + "\">" +
                    (passed ? "all gates passed" : "gates failed") + "</p>";
  const json& failures = at(g, "failures");
  if (failures.is_array() && !failures.empty()) {
    out += "<ul class=\"failures\">";
    for (const auto& f : failures) out += "<li>" + escape(text(f)) + "</li>";
    out += "</ul>";
  }
  return out + "</section>";
}

}  // namespace

std::string render_html(const json& report) {
  const std::string kind = text(at(report, "kind"));
  const bool suite = kind == "suite";
  const std::string suite_name = text(at(at(report, "suite"), "name"));
  const std::string title = "cgpip-bench " + kind + (suite_name.empty() ? "" : ": " + suite_name);

  std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">" +
                    std::string(kHeadScript) +
                    "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>" +
                    escape(title) + "</title><style>" + kStyle + "</style></head><body>\n<header><h1>" +
                    escape(title) + "</h1><dl class=\"meta\">";
  const auto meta = [&](const char* label, const std::string& html) {
    if (!html.empty()) out += std::string("<dt>") + label + "</dt><dd>" + html + "</dd>";
  };
  meta("kind", escape(kind));
  if (suite) {
    meta("suite", escape(suite_name) + " <code>" + escape(text(at(at(report, "suite"), "file"))) + "</code>");
  }
  meta("tool", escape(text(at(report, "tool"))));
  meta("written", escape(text(at(report, "written"))));
  meta("machine", describe(at(report, "machine")));
  if (suite) meta("protocol", describe(at(report, "protocol")));
  if (number(at(report, "seconds"))) {
    meta("time",
         num(at(report, "seconds"), 1) + " s (baselines " + num(at(report, "baseline_seconds"), 1) + " s)");
  }
  out += "</dl></header>\n";

  const json& items = at(report, suite ? "tasks" : "filters");
  if (!items.is_array()) {
    out += note("the report lists no " + std::string(suite ? "tasks" : "filters"));
  } else {
    out += (suite ? suite_table(items) : score_table(items)) + gates(at(report, "gates")) + "\n";
    for (std::size_t i = 0; i < items.size(); ++i) {
      try {  // one odd entry (an OpenCV error on a strange image, ...) costs its section, not the page
        out += (suite ? task_section(items[i], i) : filter_section(items[i], i)) + "\n";
      } catch (const std::exception& e) {
        out += note("section " + std::to_string(i) + " could not be rendered: " + e.what());
      }
    }
  }
  return out + kLoadScript + "\n</body></html>\n";
}

}  // namespace icv_bench
