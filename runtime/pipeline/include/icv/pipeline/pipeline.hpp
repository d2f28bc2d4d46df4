// The per-frame pipeline: input -> stages -> sinks, with a bounded number of frames in flight.
//
//   input (serial, in order)  reads the next frame (or stereo pair), paced when --realtime
//   stages (parallel)         channels -> filters -> blobs -> (localisation, saliency, ...)
//   sinks: prepare (parallel) then write (serial, in frame order)
//
// A new stage or sink is a class behind the interfaces below; the frame loop never changes.
#pragma once

#include <any>
#include <cgpip/channels.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <icv/hw/source.hpp>
#include <icv/pipeline/blobs.hpp>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace icv {

// One filter's result on one eye.
struct Detection {
  cv::Mat mask;             // 0/255 at the frame's size
  std::vector<Blob> blobs;  // largest first
  double run_ms = 0.0;      // the filter's run time on this eye (mask scaled back included)
};

struct EyeFrame {
  std::string eye;                          // "left" or "right" ("left" for a single camera)
  hw::Frame frame;                          // the decoded frame
  std::map<int, cgpip::Channels> channels;  // the 7 channels by working scale (max_side)
  std::vector<Detection> detections;        // one a filter, in the order the filters were given
};

// One filter's 3D position from a localisation stage (localisation_stage.hpp), or why there is none.
struct ObjectPosition {
  std::optional<cv::Point3d> point;  // metres; absent: no position, and `reason` says why
  std::string reason;
  std::string frame;                 // "root" (the robot's root frame) or "model" (a learned model's)
  std::string source;                // "triangulated", "clamped", "hybrid" or "learned"
  std::optional<double> residual_m;  // triangulated: the distance between the two rays
  std::optional<double> range_m;     // clamped: the distance from the eyes it was clamped to
  std::optional<cv::Point2d> left_px, right_px;  // the blob centres it came from
  std::optional<double> joint_speed_dps;         // the fastest joint's speed, when known
};

struct FrameData {
  std::int64_t index = 0;  // delivered frames (pairs) before this one
  double timestamp = 0.0;  // the first eye's
  std::vector<EyeFrame> eyes;
  std::chrono::steady_clock::time_point arrival;  // when the input delivered it
  std::vector<double> stage_ms;                   // by stage, as the pipeline measured them
  // The localisation stage's result by filter name; absent when there is no such stage.
  std::optional<std::map<std::string, ObjectPosition>> localisation;
  // Results of stages that have no typed member above (a new stage's): written by the detection
  // writer as they are. Sinks read the typed members, never this.
  nlohmann::json extra = nlohmann::json::object();
  std::vector<std::any> prepared;  // by sink: what its prepare() made
};

// The frames, one at a time. Skipped frames are reported, not fatal.
class Input {
 public:
  struct Result {
    enum class Kind { Frames, Skipped, End } kind = Kind::End;
    std::vector<EyeFrame> eyes;  // Kind::Frames
    std::string reason;          // Kind::Skipped
  };
  virtual ~Input() = default;
  virtual Result next() = 0;
  virtual std::vector<std::string> eye_names() const = 0;
  virtual double nominal_fps() const = 0;                                       // 0 when unknown
  virtual nlohmann::json counters() const { return nlohmann::json::object(); }  // e.g. unmatched frames
};

std::unique_ptr<Input> make_mono_input(std::unique_ptr<hw::FrameSource> source);
std::unique_ptr<Input> make_stereo_input(std::unique_ptr<hw::StereoPairer> pairer);

// Runs in the parallel section; must be safe to run on several frames at once.
class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  virtual void process(FrameData& frame) = 0;
  // The untimed first pass (PipelineOptions::warm_up). A stage with state across frames (tracking,
  // inhibition of return) overrides it so that the pass leaves that state alone.
  virtual void warm_up(FrameData& frame) { process(frame); }
};

// prepare() runs in the parallel section after the stages (render, encode) and returns what
// write() needs; write() runs in frame order, one frame at a time; finish() once at the end.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual std::string name() const = 0;
  virtual std::any prepare(const FrameData& /*frame*/) { return {}; }
  virtual void write(const FrameData& frame, const std::any& prepared) = 0;
  virtual void finish() {}
};

struct TimingSummary {
  std::int64_t count = 0;
  double mean_ms = 0, p50_ms = 0, p95_ms = 0, max_ms = 0;
  nlohmann::json to_json() const;
};
TimingSummary summarise(std::vector<double> samples_ms);

struct RunStats {
  std::int64_t frames = 0;                // delivered and processed
  std::int64_t skipped = 0;               // frames the input skipped
  std::vector<std::string> skip_reasons;  // the first few, for the summary
  double wall_s = 0.0;
  bool interrupted = false;
  std::vector<std::pair<std::string, TimingSummary>> stages;   // input, each stage, sinks
  std::vector<std::pair<std::string, TimingSummary>> filters;  // by filter (both eyes' runs)
  TimingSummary latency;    // from the input delivering a frame to its sinks having written it
  double warm_up_ms = 0.0;  // the untimed first pass (PipelineOptions::warm_up)
  nlohmann::json input_counters;
  double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
  nlohmann::json to_json() const;
  std::string to_text() const;  // the summary printed at exit
};

struct PipelineOptions {
  std::size_t max_in_flight = 4;
  bool realtime = false;              // pace frames by their timestamps
  std::int64_t max_frames = -1;       // stop after this many processed frames (-1: all)
  std::function<bool()> should_stop;  // polled before each frame (SIGINT)
  // The first frame goes through the stages once untimed before it is timed for real: thread
  // pools, allocators and lazily initialised tables cost tens of milliseconds once, and that is
  // start-up, not per-frame latency. RunStats::warm_up_ms reports what it took.
  bool warm_up = true;
  std::function<void(const std::string&)> on_skip;  // told about every skipped frame
  std::function<void(std::int64_t)> on_frame;       // after each written frame (progress)
  std::vector<std::string> filter_names;            // for the per-filter timing
};

class Pipeline {
 public:
  Pipeline(std::unique_ptr<Input> input, std::vector<std::unique_ptr<Stage>> stages,
           std::vector<std::unique_ptr<Sink>> sinks, PipelineOptions options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  // Runs until the input ends, max_frames, or should_stop; every sink is finished in every case
  // (an exception from a stage or sink is rethrown after that).
  RunStats run();

 private:
  std::unique_ptr<Input> input_;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::vector<std::unique_ptr<Sink>> sinks_;
  PipelineOptions options_;
};

}  // namespace icv
