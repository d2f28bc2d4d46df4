// The pipeline: frames reach the sinks complete and in order with several in flight; skipped
// frames are counted; max-frames and stop requests end the run; failures still finish the sinks.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "cgpip/genome.hpp"
#include "icv/pipeline/filters.hpp"
#include "icv/pipeline/pipeline.hpp"
#include "icv/pipeline/sinks.hpp"
#include "icv/pipeline/stages.hpp"

namespace {

// A stream of synthetic frames: a bright square moving right, a skipped frame every `skip_every`.
class ScriptedInput final : public icv::Input {
 public:
  ScriptedInput(int frames, int skip_every, bool stereo)
      : frames_(frames), skip_every_(skip_every), stereo_(stereo) {}
  Result next() override {
    Result r;
    if (position_ >= frames_) return r;
    const int i = position_++;
    if (skip_every_ > 0 && i % skip_every_ == skip_every_ - 1) {
      r.kind = Result::Kind::Skipped;
      r.reason = "frame " + std::to_string(i) + " is corrupt";
      return r;
    }
    r.kind = Result::Kind::Frames;
    for (const auto& eye : eye_names()) {
      icv::hw::Frame f;
      f.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(20, 20, 20));
      cv::rectangle(f.image, cv::Rect(2 + i % 40, 10, 12, 12), cv::Scalar(250, 250, 250), cv::FILLED);
      f.index = i;
      f.timestamp = i / 10.0;
      r.eyes.push_back({eye, f, {}, {}});
    }
    return r;
  }
  std::vector<std::string> eye_names() const override {
    return stereo_ ? std::vector<std::string>{"left", "right"} : std::vector<std::string>{"left"};
  }
  double nominal_fps() const override { return 10.0; }

 private:
  int frames_, skip_every_;
  bool stereo_;
  int position_ = 0;
};

// Records what it is given; checks order.
class CollectingSink final : public icv::Sink {
 public:
  std::string name() const override { return "collect"; }
  std::any prepare(const icv::FrameData& frame) override { return frame.index * 10; }
  void write(const icv::FrameData& frame, const std::any& prepared) override {
    EXPECT_EQ(std::any_cast<std::int64_t>(prepared), frame.index * 10);
    indices.push_back(frame.index);
    ASSERT_FALSE(frame.eyes.empty());
    ASSERT_EQ(frame.eyes[0].detections.size(), 1u);
    const auto& blobs = frame.eyes[0].detections[0].blobs;
    box_x.push_back(blobs.empty() ? -1 : blobs[0].box.x);
  }
  void finish() override { ++finished; }
  std::vector<std::int64_t> indices;
  std::vector<int> box_x;
  int finished = 0;
};

// A stage that sleeps a varying time, so that frames overtake each other in the parallel section.
class JitterStage final : public icv::Stage {
 public:
  explicit JitterStage(int fail_at = -1) : fail_at_(fail_at) {}
  std::string name() const override { return "jitter"; }
  void process(icv::FrameData& frame) override {
    if (frame.index == fail_at_) throw std::runtime_error("stage failed on purpose");
    std::this_thread::sleep_for(std::chrono::milliseconds((frame.index * 7) % 5));
    max_concurrent.store(std::max(max_concurrent.load(), ++running));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    --running;
    frame.extra["jitter"] = frame.index;
  }
  std::atomic<int> running{0}, max_concurrent{0};

 private:
  std::int64_t fail_at_;
};

// THRESHOLD(grey, 128) thresholded at 0: the bright square. in0 = 0 is the grey channel.
icv::FilterSet bright_filter(int max_side = 0) {
  cgpip::LoadedGenome g;
  cgpip::NodeGenes n;
  n.function = cgpip::function_index("THRESHOLD");
  n.in0 = 0;
  n.params.p0 = 128.0f;
  g.genome.nodes = {n};
  g.max_side = max_side;
  g.mcc = 0.9;
  auto filters = std::make_shared<std::vector<icv::NamedFilter>>();
  filters->push_back({"bright", "bright.json", icv::make_genome_filter(g), {}});
  return filters;
}

icv::RunStats run_pipeline(std::unique_ptr<icv::Input> input, CollectingSink*& sink_out,
                           icv::PipelineOptions options, JitterStage** jitter_out = nullptr, int fail_at = -1,
                           int max_side = 0) {
  const auto filters = bright_filter(max_side);
  std::vector<std::unique_ptr<icv::Stage>> stages;
  stages.push_back(icv::make_channels_stage(filters));
  stages.push_back(icv::make_filters_stage(filters));
  stages.push_back(icv::make_blobs_stage({}));
  auto jitter = std::make_unique<JitterStage>(fail_at);
  if (jitter_out) *jitter_out = jitter.get();
  stages.push_back(std::move(jitter));
  auto sink = std::make_unique<CollectingSink>();
  sink_out = sink.get();
  std::vector<std::unique_ptr<icv::Sink>> sinks;
  sinks.push_back(std::move(sink));
  options.filter_names = {"bright"};
  static std::vector<std::unique_ptr<icv::Pipeline>> keep_alive;  // the sink outlives the run for the checks
  keep_alive.push_back(
      std::make_unique<icv::Pipeline>(std::move(input), std::move(stages), std::move(sinks), options));
  return keep_alive.back()->run();
}

TEST(Pipeline, FramesReachTheSinksInOrderWithSeveralInFlight) {
  CollectingSink* sink = nullptr;
  JitterStage* jitter = nullptr;
  icv::PipelineOptions options;
  options.max_in_flight = 6;
  const auto stats = run_pipeline(std::make_unique<ScriptedInput>(60, 0, false), sink, options, &jitter);
  ASSERT_EQ(sink->indices.size(), 60u);
  for (std::size_t i = 0; i < sink->indices.size(); ++i) {
    EXPECT_EQ(sink->indices[i], static_cast<std::int64_t>(i));
    EXPECT_EQ(sink->box_x[i], 2 + static_cast<int>(i) % 40) << "the square's blob";
  }
  EXPECT_EQ(sink->finished, 1);
  EXPECT_EQ(stats.frames, 60);
  EXPECT_EQ(stats.skipped, 0);
  EXPECT_FALSE(stats.interrupted);
  EXPECT_LE(jitter->max_concurrent.load(), 6) << "never more frames in flight than allowed";
  ASSERT_EQ(stats.stages.size(), 6u);  // input, 4 stages, sinks
  EXPECT_EQ(stats.stages[1].first, "channels");
  EXPECT_EQ(stats.stages[4].first, "jitter");
  for (const auto& [name, t] : stats.stages) EXPECT_EQ(t.count, 60) << name;
  ASSERT_EQ(stats.filters.size(), 1u);
  EXPECT_EQ(stats.filters[0].second.count, 60);
  EXPECT_EQ(stats.latency.count, 60);
  EXPECT_GE(stats.latency.max_ms, stats.latency.p50_ms);
}

TEST(Pipeline, OneFrameInFlightIsSerial) {
  CollectingSink* sink = nullptr;
  JitterStage* jitter = nullptr;
  icv::PipelineOptions options;
  options.max_in_flight = 1;
  run_pipeline(std::make_unique<ScriptedInput>(12, 0, false), sink, options, &jitter);
  EXPECT_EQ(sink->indices.size(), 12u);
  EXPECT_EQ(jitter->max_concurrent.load(), 1);
}

TEST(Pipeline, SkippedFramesAreCountedWithTheirReasons) {
  CollectingSink* sink = nullptr;
  std::vector<std::string> told;
  icv::PipelineOptions options;
  options.on_skip = [&](const std::string& reason) { told.push_back(reason); };
  const auto stats = run_pipeline(std::make_unique<ScriptedInput>(20, 4, false), sink, options);
  EXPECT_EQ(stats.frames, 15);
  EXPECT_EQ(stats.skipped, 5);
  ASSERT_EQ(told.size(), 5u);
  EXPECT_EQ(told[0], "frame 3 is corrupt");
  EXPECT_EQ(stats.skip_reasons, told);
  // Delivered frames are numbered without gaps; the source's own index keeps the skipped ones.
  for (std::size_t i = 0; i < sink->indices.size(); ++i)
    EXPECT_EQ(sink->indices[i], static_cast<std::int64_t>(i));
}

TEST(Pipeline, MaxFramesAndStopRequestsEndTheRun) {
  CollectingSink* sink = nullptr;
  icv::PipelineOptions options;
  options.max_frames = 7;
  auto stats = run_pipeline(std::make_unique<ScriptedInput>(50, 0, false), sink, options);
  EXPECT_EQ(stats.frames, 7);
  EXPECT_FALSE(stats.interrupted);
  EXPECT_EQ(sink->finished, 1);

  std::atomic<int> polls{0};
  icv::PipelineOptions stopping;
  stopping.should_stop = [&] { return ++polls > 10; };
  stats = run_pipeline(std::make_unique<ScriptedInput>(50, 0, false), sink, stopping);
  EXPECT_TRUE(stats.interrupted);
  EXPECT_LT(stats.frames, 11);
  EXPECT_GE(stats.frames, 9);
  EXPECT_EQ(sink->finished, 1);
}

TEST(Pipeline, AFailingStageStillFinishesTheSinksAndIsRethrown) {
  CollectingSink* sink = nullptr;
  icv::PipelineOptions options;
  EXPECT_THROW(run_pipeline(std::make_unique<ScriptedInput>(30, 0, false), sink, options, nullptr, 9),
               std::runtime_error);
  EXPECT_EQ(sink->finished, 1);
  EXPECT_LT(sink->indices.size(), 30u);
}

TEST(Pipeline, StereoRunsEveryFilterOnBothEyesAtTheWorkingScale) {
  CollectingSink* sink = nullptr;
  icv::PipelineOptions options;
  const auto stats =
      run_pipeline(std::make_unique<ScriptedInput>(10, 0, true), sink, options, nullptr, -1, 32);
  EXPECT_EQ(stats.frames, 10);
  EXPECT_EQ(stats.filters[0].second.count, 20);
  // Working scale 32 (from 64x48): the blob comes back at the frame's size, close to the square.
  for (std::size_t i = 0; i < sink->box_x.size(); ++i)
    EXPECT_NEAR(sink->box_x[i], 2 + static_cast<int>(i), 1) << i;
}

TEST(Pipeline, TimingSummaryUsesNearestRankPercentiles) {
  std::vector<double> samples;
  for (int i = 1; i <= 100; ++i) samples.push_back(i);
  const auto t = icv::summarise(samples);
  EXPECT_EQ(t.count, 100);
  EXPECT_DOUBLE_EQ(t.p50_ms, 50);
  EXPECT_DOUBLE_EQ(t.p95_ms, 95);
  EXPECT_DOUBLE_EQ(t.max_ms, 100);
  EXPECT_DOUBLE_EQ(t.mean_ms, 50.5);
  EXPECT_EQ(icv::summarise({}).count, 0);
  EXPECT_DOUBLE_EQ(icv::summarise({7.0}).p95_ms, 7.0);
}

TEST(Detections, JsonAndBottleOfAStereoFrame) {
  icv::FrameData frame;
  frame.index = 3;
  frame.timestamp = 12.5;
  for (const char* eye : {"left", "right"}) {
    icv::EyeFrame e;
    e.eye = eye;
    e.frame.index = 4;
    e.frame.sequence = 17;
    e.frame.timestamp = 12.5;
    icv::Detection d;
    if (std::string(eye) == "left") d.blobs.push_back({{10.25, 20.5}, {5, 15, 11, 12}, 100});
    d.run_ms = 1.5;
    e.detections = {d};
    frame.eyes.push_back(e);
  }
  frame.extra["localisation"] = {{"x", 1}};
  const auto j = icv::detections_json(frame, {"teabox"});
  EXPECT_EQ(j["frame"], 3);
  EXPECT_EQ(j["eyes"]["right"]["sequence"], 17);
  EXPECT_EQ(j["filters"]["teabox"]["left"]["blobs"][0]["cx"], 10.25);
  EXPECT_EQ(j["filters"]["teabox"]["left"]["blobs"][0]["w"], 11);
  EXPECT_TRUE(j["filters"]["teabox"]["right"]["blobs"].empty());
  EXPECT_EQ(j["filters"]["teabox"]["right"]["ms"], 1.5);
  EXPECT_EQ(j["localisation"]["x"], 1) << "later stages' results are written too";
  EXPECT_EQ(icv::detections_bottle(frame, {"teabox"}),
            "((name teabox) (left (10.250 20.500 11 12 100)) (right ()) (stamp 12.500000))");
}

}  // namespace
