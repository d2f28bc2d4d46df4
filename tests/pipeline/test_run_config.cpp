// icv-run's assembly as a library: a RunConfig builds the pipeline that icv-run runs (the same
// detection lines), and bad settings are input errors naming the value, before any output exists.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cgpip/genome.hpp"
#include "error_of.hpp"
#include "icv/pipeline/run_config.hpp"
#include "tool_runner.hpp"

namespace {

namespace fs = std::filesystem;
using icv_test::error_of;
using icv_test::TempDir;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// A bright square moving right on a dark ground, one PNG a frame.
void write_frames(const fs::path& dir, int count) {
  fs::create_directories(dir);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(20, 20, 20));
    cv::rectangle(image, cv::Rect(2 + 3 * i, 10, 12, 9), cv::Scalar(250, 250, 250), cv::FILLED);
    cv::imwrite((dir / cv::format("frame%02d.png", i)).string(), image);
  }
}

// THRESHOLD(grey, 128): the bright square, as a genome file.
fs::path write_bright_genome(const fs::path& dir) {
  cgpip::Genome g;
  cgpip::NodeGenes n;
  n.function = cgpip::function_index("THRESHOLD");
  n.in0 = 0;
  n.params.p0 = 128.0f;
  g.nodes = {n};
  cgpip::GenomeInfo info;
  info.mcc = 0.9;
  const fs::path file = dir / "bright.json";
  std::ofstream(file) << cgpip::genome_to_json(g, info).dump(2) << "\n";
  return file;
}

// The lines of a detections file without the times (latency, run times), which differ from run
// to run.
std::vector<std::string> lines_without_latency(const fs::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("latency_ms");
    for (auto& [name, eyes] : j["filters"].items()) {
      for (auto& [eye, detection] : eyes.items()) detection.erase("ms");
    }
    lines.push_back(j.dump());
  }
  return lines;
}

struct Scene {
  TempDir dir;
  fs::path frames, genome;
  Scene() : frames(dir.path() / "frames"), genome(write_bright_genome(dir.path())) {
    write_frames(frames, 6);
  }
  icv::RunConfig config() const {
    icv::RunConfig c;
    c.filters = {"bright=" + genome.string()};
    c.source = "dir:" + frames.string();
    c.cache_dir = (dir.path() / "cache").string();
    c.threads = 2;
    return c;
  }
};

TEST(RunConfig, BuildsThePipelineIcvRunRunsWithTheSameDetections) {
  const Scene scene;
  icv::RunConfig config = scene.config();
  config.detections = (scene.dir.path() / "library.jsonl").string();
  icv::PreparedRun run = icv::build_pipeline(config);
  ASSERT_TRUE(run.pipeline);
  EXPECT_EQ(run.workers, 2);
  ASSERT_EQ(run.filters->size(), 1u);
  EXPECT_EQ(run.filters->front().name, "bright");
  const icv::RunStats stats = run.pipeline->run();
  EXPECT_EQ(stats.frames, 6);
  const nlohmann::json report = icv::run_report(stats, run);
  EXPECT_EQ(report["threads"], 2);
  EXPECT_EQ(report["filter_list"][0]["name"], "bright");
  EXPECT_EQ(report["frames"], 6);

  const auto tool =
      icv_test::run_tool("icv-run",
                         "--filter bright=" + q(scene.genome) + " --source dir:" + q(scene.frames) +
                             " --threads 2 --quiet --detections " + q(scene.dir.path() / "tool.jsonl"),
                         scene.dir);
  ASSERT_EQ(tool.status, 0) << tool.err;
  const auto library = lines_without_latency(scene.dir.path() / "library.jsonl");
  ASSERT_EQ(library.size(), 6u);
  EXPECT_EQ(library, lines_without_latency(scene.dir.path() / "tool.jsonl"));
  for (int i = 0; i < 6; ++i) {
    const auto blob =
        nlohmann::json::parse(library[static_cast<std::size_t>(i)])["filters"]["bright"]["left"]["blobs"][0];
    EXPECT_EQ(blob["x"], 2 + 3 * i);
    EXPECT_EQ(blob["w"], 12);
    EXPECT_EQ(blob["area"], 12 * 9);
  }
}

TEST(RunConfig, BadValuesAreInputErrorsNamingTheValue) {
  const Scene scene;
  const auto error = [&](auto change) {
    icv::RunConfig c = scene.config();
    change(c);
    return error_of([&] { icv::build_pipeline(c); });
  };
  EXPECT_EQ(error([](icv::RunConfig& c) { c.source.clear(); }),
            "no input: give source SRC or left SRC right SRC");
  EXPECT_EQ(error([](icv::RunConfig& c) { c.left = "dir:x"; }), "give either source or left/right, not both");
  EXPECT_EQ(error([](icv::RunConfig& c) { c.world = "w.jsonl"; }),
            "world needs localiser (positions to model)");
  EXPECT_EQ(error([&](icv::RunConfig& c) { c.filters.push_back("bright=" + scene.genome.string()); }),
            "filter bright: the name is given twice");
  EXPECT_EQ(error([](icv::RunConfig& c) { c.publish = "tcp:/x"; }),
            "publish 'tcp:/x': expected yarp:/PORT, e.g. yarp:/icv/detections:o");
  EXPECT_EQ(error([](icv::RunConfig& c) {
              c.left = c.right = c.source;
              c.source.clear();
              c.localiser = "sonar";
            }),
            "localiser 'sonar': expected geometric or model:MODEL.json");
  EXPECT_EQ(error([](icv::RunConfig& c) { c.gaze_track = "cup"; }), "gaze-track needs gaze");
  // A tool whose flags are the settings' labels names its flags.
  EXPECT_EQ(error([](icv::RunConfig& c) {
              c.flag_prefix = "--";
              c.world = "w.jsonl";
            }),
            "--world needs --localiser (positions to model)");
  // Found later, by the gaze sink: a SettingError, which the tool names by its flag.
  EXPECT_EQ(error([](icv::RunConfig& c) {
              c.gaze = "g.jsonl";
              c.gaze_track = "cup";
            }),
            "gaze-track cup: no filter of that name");
  EXPECT_EQ(error_of([] { icv::parse_working_range("0.5,0.1", "working-range"); }),
            "working-range '0.5,0.1': expected MIN,MAX metres with 0 < MIN <= MAX, or off");
  EXPECT_EQ(error_of([] { icv::parse_working_range("0.1,2x", "--working-range"); }),
            "--working-range '0.1,2x': expected MIN,MAX metres with 0 < MIN <= MAX, or off");
  EXPECT_EQ(icv::parse_working_range("0.1,2", "working-range"), std::make_pair(0.1, 2.0));
  EXPECT_FALSE(icv::parse_working_range("off", "working-range"));
}

TEST(RunConfig, NoOutputIsMadeWhenACheckFails) {
  const Scene scene;
  icv::RunConfig c = scene.config();
  c.masks = (scene.dir.path() / "masks").string();
  c.record = (scene.dir.path() / "record").string();
  c.detections = (scene.dir.path() / "missing" / "d.jsonl").string();
  const std::string e = error_of([&] { icv::build_pipeline(c); });
  EXPECT_EQ(e, "detections '" + c.detections + "': folder '" + (scene.dir.path() / "missing").string() +
                   "' does not exist");
  EXPECT_FALSE(fs::exists(c.masks));
  EXPECT_FALSE(fs::exists(c.record));
}

TEST(RunConfig, LoadRunFiltersIsWhatCompileOnlyLoads) {
  const Scene scene;
  icv::RunConfig c = scene.config();
  c.source.clear();  // the filters alone need no input
  const icv::FilterSet filters = icv::load_run_filters(c);
  ASSERT_EQ(filters->size(), 1u);
  EXPECT_EQ(filters->front().path, scene.genome);
  EXPECT_TRUE(filters->front().plugin.empty()) << "a genome is interpreted, not compiled";
}

}  // namespace
