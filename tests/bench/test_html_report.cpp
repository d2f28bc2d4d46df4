// render_html: the page's content from reports built here on real images, and (when chromium is
// installed) that a real browser loads it without script errors and decodes every image.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bench/report.hpp>
#include <cgpip/functions.hpp>
#include <cgpip/genome.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "tool_runner.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kDataset = "vosvs-ycb-robot/gl_gelatin_box";

int count(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size()))
    ++n;
  return n;
}

json metrics(double mcc) {
  return {{"mcc", mcc}, {"iou", mcc * 0.8}, {"f1", mcc * 0.9}, {"precision", 0.7}, {"recall", 0.6},
          {"tp", 100},  {"fp", 20},         {"tn", 900},       {"fn", 30}};
}

cgpip::NodeGenes node(const char* function, int in0, int in1 = 0) {
  cgpip::NodeGenes n;
  n.function = cgpip::function_index(function);
  EXPECT_GE(n.function, 0) << function;
  n.in0 = in0;
  n.in1 = in1;
  return n;
}

// THRESHOLD(R, 120) thresholded at 0: the gelatin box is red.
cgpip::Genome red_threshold() {
  cgpip::Genome g;
  g.nodes = {node("THRESHOLD", 1)};
  g.nodes[0].params.p0 = 120.0f;
  return g;
}

// SUB(GAUSS(R), G) > 20, with an inactive CANNY node that the graph must leave out.
cgpip::Genome red_minus_green() {
  cgpip::Genome g;
  g.nodes = {node("GAUSS", 1), node("CANNY", 3), node("SUB", 7, 2)};
  g.nodes[0].params.p1 = 2;
  g.output = 2;
  g.threshold = 20.0f;
  return g;
}

json genome_json(const cgpip::Genome& g, int max_side) {
  cgpip::GenomeInfo info;
  info.max_side = max_side;
  info.mcc = 0.6;
  info.fitness = 0.4;
  return cgpip::genome_to_json(g, info);
}

json pair(const fs::path& data, const std::string& stem, double mcc) {
  return {{"image", (data / "images" / (stem + ".png")).string()},
          {"mask", (data / "masks_640x480" / (stem + ".png")).string()},
          {"metrics", metrics(mcc)}};
}

json run(int seed, const json& genome, const json& images) {
  json curve = json::array();
  for (int e = 0; e <= 4; ++e) curve.push_back({e * 250, 0.9 - 0.1 * e - 0.02 * seed});
  return {{"seed", seed},
          {"evaluations", 1000},
          {"seconds", 2.5},
          {"active_nodes", 3},
          {"pruned_nodes", 3},
          {"train", metrics(0.7)},
          {"test", metrics(0.6 + 0.01 * seed)},
          {"ms_per_frame", 1.25},
          {"images", images},
          {"curve", curve},
          {"genome", genome}};
}

json baselines() {
  json out = json::array();
  for (const auto& [name, mcc] :
       {std::pair{"otsu", 0.412}, {"channel-box", 0.523}, {"random-forest", 0.634}}) {
    out.push_back({{"name", name},
                   {"detail", "channel R"},
                   {"train_mcc", mcc},
                   {"test", metrics(mcc)},
                   {"seconds", 0.1}});
  }
  return out;
}

json task(const std::string& key, const json& runs, const json& test) {
  return {{"key", key},
          {"status", "ok"},
          {"max_side", 160},
          {"train", test},
          {"test", test},
          {"runs", runs},
          {"summary",
           {{"test_mcc", {{"median", 0.615}, {"min", 0.605}, {"max", 0.625}}},
            {"train_mcc", {{"median", 0.7}, {"min", 0.7}, {"max", 0.7}}},
            {"ms_per_frame", {{"median", 1.25}, {"min", 1.0}, {"max", 1.5}}}}},
          {"best_run", runs.size() - 1},
          {"baselines", baselines()},
          {"baseline_seconds", 0.3}};
}

// Two tasks on real images (the second lists a missing image and more than four) and a failed one.
json suite_report(const fs::path& data) {
  const json a_images = {pair(data, "00000", 0.61), pair(data, "00001", 0.62), pair(data, "00002", 0.63)};
  const json b_images = {pair(data, "00005", 0.5),
                         {{"image", (data / "images" / "missing.png").string()}, {"mask", "/nowhere/m.png"}},
                         pair(data, "00006", 0.5),
                         pair(data, "00007", 0.5),
                         pair(data, "00008", 0.5)};
  const json a = genome_json(red_threshold(), 160), b = genome_json(red_minus_green(), 0);
  json failed = {{"key", "broken-task"},
                 {"status", "failed"},
                 {"error", "evolve failed: <script>alert(1)</script> & more"}};
  return {
      {"schema", "cgpip-bench-report"},
      {"version", 1},
      {"kind", "suite"},
      {"tool", "cgpip-bench 0.1.0"},
      {"written", "2026-12-13T23:00:00Z"},
      {"machine", {{"cores", 2}, {"cpu", "Test CPU"}}},
      {"suite", {{"name", "ycb & <friends>"}, {"file", "/tmp/suite.json"}}},
      {"protocol",
       {{"time_budget", 5.0}, {"max_evals", 1000}, {"seeds", {1, 2}}, {"threads", 1}, {"max_side", 160}}},
      {"tasks",
       {task("gelatin-red", {run(1, a, a_images), run(2, a, a_images)}, a_images),
        task("gelatin-sub", json::array({run(1, b, b_images)}), b_images), failed}},
      {"gates", {{"passed", false}, {"failures", json::array({"gelatin-sub: test MCC 0.5 < 0.9 <min>"})}}},
      {"seconds", 12.0},
      {"baseline_seconds", 0.6}};
}

// Keeps a rendered page for a human to look at when ICV_TEST_KEEP_HTML names a folder.
void keep(const std::string& html, const std::string& name) {
  if (const char* dir = std::getenv("ICV_TEST_KEEP_HTML")) std::ofstream(fs::path(dir) / name) << html;
}

// The bytes of a base64 text (the test's own decoder, independent of the report's encoder).
std::vector<uchar> unbase64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uchar> out;
  unsigned acc = 0;
  int bits = 0;
  for (const char c : text) {
    const auto v = alphabet.find(c);
    if (v == std::string::npos) break;  // '=' padding or the end of the URI
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uchar>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

cv::Mat first_image(const std::string& html) {
  const std::string prefix = "<img src=\"data:image/jpeg;base64,";
  const auto at = html.find(prefix);
  if (at == std::string::npos) return {};
  const auto start = at + prefix.size();
  return cv::imdecode(unbase64(html.substr(start, html.find('"', start) - start)), cv::IMREAD_COLOR);
}

TEST(HtmlReport, SuitePageHasTableImagesCurvesAndGraphs) {
  ICV_REQUIRE_DATASET(data, kDataset);
  const std::string html = icv_bench::render_html(suite_report(data));
  keep(html, "suite.html");

  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<table id=\"results\""), std::string::npos);
  for (const char* key : {"gelatin-red", "gelatin-sub", "broken-task"})
    EXPECT_NE(html.find(key), std::string::npos) << key;
  // Everything from the report is escaped: only the page's own two scripts exist.
  EXPECT_NE(html.find("evolve failed: &lt;script&gt;alert(1)&lt;/script&gt; &amp; more"), std::string::npos);
  EXPECT_EQ(count(html, "<script"), 2);
  EXPECT_NE(html.find("ycb &amp; &lt;friends&gt;"), std::string::npos);
  EXPECT_NE(html.find("gates failed"), std::string::npos);
  EXPECT_NE(html.find("<li>gelatin-sub: test MCC 0.5 &lt; 0.9 &lt;min&gt;</li>"), std::string::npos);
  // Header and table values.
  EXPECT_NE(html.find("cgpip-bench 0.1.0"), std::string::npos);
  EXPECT_NE(html.find("Test CPU"), std::string::npos);
  EXPECT_NE(html.find("2026-12-13T23:00:00Z"), std::string::npos);
  EXPECT_NE(html.find("0.615 <span class=\"range\">[0.605–0.625]</span>"), std::string::npos);
  for (const char* b : {"0.412", "0.523", "0.634"}) EXPECT_NE(html.find(b), std::string::npos) << b;
  // 3 images for the first task, 4 listed for the second of which one is missing: 6 inlined.
  EXPECT_EQ(count(html, "<img "), 6);
  EXPECT_EQ(count(html, "<img src=\"data:image/jpeg;base64,"), 6);
  EXPECT_NE(html.find("image not found: " + (data / "images" / "missing.png").string()), std::string::npos);
  EXPECT_EQ(html.find("00008.png"), std::string::npos) << "at most four images a task";
  // One chart a task, one line a run; one graph a task, with only the active nodes.
  EXPECT_EQ(count(html, "<svg class=\"chart\""), 2);
  EXPECT_EQ(count(html, "<polyline class=\"series\""), 3);
  EXPECT_NE(html.find(">seed 2</text>"), std::string::npos);
  EXPECT_EQ(count(html, "<svg class=\"graph\""), 2);
  for (const char* fn : {">THRESHOLD<", ">GAUSS<", ">SUB<", ">R<", ">G<", "p1=2", "&gt; 20.0"}) {
    EXPECT_NE(html.find(fn), std::string::npos) << fn;
  }
  EXPECT_EQ(html.find("CANNY"), std::string::npos) << "inactive nodes are not drawn";
  // Self-contained.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);

  // The overlay is shrunk to 320 px and shows both the red tint and the green outline.
  const cv::Mat shown = first_image(html);
  ASSERT_FALSE(shown.empty());
  EXPECT_EQ(shown.cols, 320);
  EXPECT_EQ(shown.rows, 240);
  cv::Mat red, green;
  cv::inRange(shown, cv::Scalar(0, 0, 150), cv::Scalar(120, 120, 255), red);
  cv::inRange(shown, cv::Scalar(0, 150, 0), cv::Scalar(120, 255, 120), green);
  EXPECT_GT(cv::countNonZero(red), 100);
  EXPECT_GT(cv::countNonZero(green), 50);
}

TEST(HtmlReport, ScorePageReappliesTheFilterAndListsEveryImage) {
  ICV_REQUIRE_DATASET(data, kDataset);
  icv_test::TempDir dir;
  const std::string genome_file = dir / "red.json";
  std::ofstream(genome_file) << genome_json(red_threshold(), 160).dump(2);
  json images = {pair(data, "00000", 0.71), pair(data, "00001", 0.72), pair(data, "00002", 0.73)};
  for (auto& im : images) im["ms"] = 0.875;
  const json report = {{"schema", "cgpip-bench-report"},
                       {"version", 1},
                       {"kind", "score"},
                       {"tool", "cgpip-bench 0.1.0"},
                       {"written", "2026-12-13T23:00:00Z"},
                       {"machine", {{"cores", 2}, {"cpu", "Test CPU"}}},
                       {"filters",
                        {{{"name", "red"},
                          {"path", genome_file},
                          {"kind", "genome"},
                          {"max_side", 160},
                          {"pooled", metrics(0.72)},
                          {"ms_per_frame", 0.9},
                          {"images", images}},
                         {{"name", "gone"},
                          {"path", dir / "gone.so"},
                          {"kind", "plugin"},
                          {"max_side", 0},
                          {"pooled", metrics(0.1)},
                          {"ms_per_frame", 0.5},
                          {"images", json::array({pair(data, "00005", 0.1)})}}}}};
  const std::string html = icv_bench::render_html(report);
  keep(html, "score.html");

  EXPECT_NE(html.find("<table id=\"results\""), std::string::npos);
  EXPECT_NE(html.find(">red</a>"), std::string::npos);
  EXPECT_NE(html.find(">gone</a>"), std::string::npos);
  EXPECT_NE(html.find("0.720"), std::string::npos);
  // A per-image row each, for both filters, with the image's own MCC.
  EXPECT_EQ(count(html, "<td class=\"name\""), 4);
  for (const char* v :
       {">00000.png<", ">00001.png<", ">00002.png<", ">00005.png<", ">0.710<", ">0.730<", ">0.88<"}) {
    EXPECT_NE(html.find(v), std::string::npos) << v;
  }
  // The genome filter is re-applied to its images; the missing plugin gets a note instead.
  EXPECT_EQ(count(html, "<img src=\"data:image/jpeg;base64,"), 3);
  EXPECT_NE(html.find("cannot re-load the filter"), std::string::npos);
  EXPECT_EQ(count(html, "<svg class=\"graph\""), 1);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(HtmlReport, ToleratesSparseReports) {
  // Fields a runner failed to fill show as "–"; nothing throws.
  for (const char* text : {R"({})", R"({"kind": "suite"})", R"({"kind": "score", "filters": [{}]})",
                           R"({"kind": "suite", "tasks": [{"key": "k", "status": "ok"}, 3, {"runs": 1}]})",
                           R"({"kind": "suite", "tasks": [{"key": "k", "status": "ok", "best_run": 7,
                               "runs": [{"curve": [[0, 1], "x", [5]], "genome": {"format": "nope"}}]}]})"}) {
    std::string html;
    EXPECT_NO_THROW(html = icv_bench::render_html(json::parse(text))) << text;
    EXPECT_NE(html.find("</html>"), std::string::npos) << text;
  }
}

// The absolute path of `name` on PATH, or empty.
fs::path on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');) {
    const fs::path p = fs::path(d.empty() ? "." : d) / name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

std::string attribute(const std::string& dom, const std::string& name) {
  std::smatch m;
  return std::regex_search(dom, m, std::regex(name + "=\"([^\"]*)\"")) ? m[1].str() : std::string();
}

TEST(HtmlReport, LoadsInAHeadlessBrowser) {
  ICV_REQUIRE_DATASET(data, kDataset);
  const fs::path chromium = on_path("chromium");
  if (chromium.empty()) GTEST_SKIP() << "chromium is not on PATH (`make deps` installs it)";
  const fs::path timeout = on_path("timeout");
  ASSERT_FALSE(timeout.empty()) << "coreutils' timeout is not on PATH";
  icv_test::TempDir dir;
  const std::string page = dir / "report.html";
  std::ofstream(page) << icv_bench::render_html(suite_report(data));
  // A private profile, no sandbox (tests may run as root) and no GPU: what works in a container.
  const std::string common = "60 '" + chromium.string() +
                             "' --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run "
                             "--user-data-dir='" +
                             (dir / "profile") + "' --virtual-time-budget=5000 ";

  const auto start = std::chrono::steady_clock::now();
  const auto dumped = icv_test::run_program(timeout, common + "--dump-dom 'file://" + page + "'", dir);
  ASSERT_EQ(dumped.status, 0) << dumped.err;
  const std::string& dom = dumped.out;
  const std::string loaded = attribute(dom, "data-images-loaded"),
                    total = attribute(dom, "data-images-total");
  EXPECT_EQ(total, "6") << dumped.err;
  EXPECT_EQ(loaded, total) << "images that did not decode; stderr:\n" << dumped.err;
  const std::string errors = attribute(dom, "data-errors");
  EXPECT_TRUE(errors.empty() || errors == "0") << errors << " script errors; stderr:\n" << dumped.err;
  const auto table = dom.find("<table id=\"results\"");
  ASSERT_NE(table, std::string::npos) << dom.substr(0, 2000);
  const std::string rows = dom.substr(table, dom.find("</table>", table) - table);
  EXPECT_EQ(count(rows, "<tr"), 4) << "a header and three task rows";
  EXPECT_NE(rows.find("gelatin-sub"), std::string::npos);

  const std::string shot = dir / "shot.png";
  const auto shot_run = icv_test::run_program(
      timeout, common + "--window-size=1280,2000 --screenshot='" + shot + "' 'file://" + page + "'", dir);
  ASSERT_EQ(shot_run.status, 0) << shot_run.err;
  const cv::Mat png = cv::imread(shot, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(png.empty()) << "no screenshot; stderr:\n" << shot_run.err;
  EXPECT_EQ(png.cols, 1280);
  double lo = 0, hi = 0;
  cv::minMaxLoc(png, &lo, &hi);
  EXPECT_GT(hi - lo, 100) << "the screenshot is (nearly) one colour";
  std::cout << "[ chromium ] both runs took "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
}

}  // namespace
