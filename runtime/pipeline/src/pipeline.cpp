// The frame loop: a TBB parallel pipeline with a bounded number of frames in flight.
#include "icv/pipeline/pipeline.hpp"

#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>

namespace icv {
namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// A live source's counters as a JSON object (empty for a recording).
nlohmann::json source_counters(const hw::FrameSource& source) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, value] : source.counters()) out[name] = value;
  return out;
}

class MonoInput final : public Input {
 public:
  explicit MonoInput(std::unique_ptr<hw::FrameSource> source) : source_(std::move(source)) {}
  Result next() override {
    hw::ReadResult r = source_->next();
    Result out;
    switch (r.kind) {
      case hw::ReadResult::Kind::Frame:
        out.kind = Result::Kind::Frames;
        out.eyes.push_back({"left", std::move(r.frame), {}, {}});
        break;
      case hw::ReadResult::Kind::Skipped:
        out.kind = Result::Kind::Skipped;
        out.reason = r.reason;
        break;
      case hw::ReadResult::Kind::End:
        break;
    }
    return out;
  }
  std::vector<std::string> eye_names() const override { return {"left"}; }
  double nominal_fps() const override { return source_->info().nominal_fps; }
  nlohmann::json counters() const override {
    nlohmann::json out = nlohmann::json::object();
    if (auto c = source_counters(*source_); !c.empty()) out["source"] = std::move(c);
    return out;
  }

 private:
  std::unique_ptr<hw::FrameSource> source_;
};

class StereoInput final : public Input {
 public:
  explicit StereoInput(std::unique_ptr<hw::StereoPairer> pairer) : pairer_(std::move(pairer)) {}
  Result next() override {
    hw::StereoResult r = pairer_->next();
    Result out;
    switch (r.kind) {
      case hw::StereoResult::Kind::Pair:
        out.kind = Result::Kind::Frames;
        out.eyes.push_back({"left", std::move(r.pair.left), {}, {}});
        out.eyes.push_back({"right", std::move(r.pair.right), {}, {}});
        break;
      case hw::StereoResult::Kind::Skipped:
        out.kind = Result::Kind::Skipped;
        out.reason = r.reason;
        break;
      case hw::StereoResult::Kind::End:
        break;
    }
    return out;
  }
  std::vector<std::string> eye_names() const override { return {"left", "right"}; }
  double nominal_fps() const override { return pairer_->left_info().nominal_fps; }
  nlohmann::json counters() const override {
    nlohmann::json out = {{"unmatched_left", pairer_->unmatched_left()},
                          {"unmatched_right", pairer_->unmatched_right()}};
    if (auto c = source_counters(pairer_->left()); !c.empty()) out["left_source"] = std::move(c);
    if (auto c = source_counters(pairer_->right()); !c.empty()) out["right_source"] = std::move(c);
    return out;
  }

 private:
  std::unique_ptr<hw::StereoPairer> pairer_;
};

}  // namespace

std::unique_ptr<Input> make_mono_input(std::unique_ptr<hw::FrameSource> source) {
  return std::make_unique<MonoInput>(std::move(source));
}
std::unique_ptr<Input> make_stereo_input(std::unique_ptr<hw::StereoPairer> pairer) {
  return std::make_unique<StereoInput>(std::move(pairer));
}

TimingSummary summarise(std::vector<double> samples) {
  TimingSummary s;
  s.count = static_cast<std::int64_t>(samples.size());
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  double sum = 0;
  for (const double v : samples) sum += v;
  const auto at = [&](double q) {  // nearest-rank percentile
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
    return samples[std::min(samples.size() - 1, rank == 0 ? 0 : rank - 1)];
  };
  s.mean_ms = sum / static_cast<double>(samples.size());
  s.p50_ms = at(0.5);
  s.p95_ms = at(0.95);
  s.max_ms = samples.back();
  return s;
}

nlohmann::json TimingSummary::to_json() const {
  return {{"count", count}, {"mean_ms", mean_ms}, {"p50_ms", p50_ms}, {"p95_ms", p95_ms}, {"max_ms", max_ms}};
}

nlohmann::json RunStats::to_json() const {
  nlohmann::json stage_json = nlohmann::json::object(), filter_json = nlohmann::json::object();
  for (const auto& [name, t] : stages) stage_json[name] = t.to_json();
  for (const auto& [name, t] : filters) filter_json[name] = t.to_json();
  return {{"frames", frames},         {"skipped", skipped},     {"skip_reasons", skip_reasons},
          {"wall_s", wall_s},         {"fps", fps()},           {"interrupted", interrupted},
          {"stages", stage_json},     {"filters", filter_json}, {"latency", latency.to_json()},
          {"warm_up_ms", warm_up_ms}, {"input", input_counters}};
}

std::string RunStats::to_text() const {
  std::string out;
  char line[256];
  std::snprintf(
      line, sizeof line,
      "%lld frames in %.2f s (%.1f fps), %lld skipped%s; latency p50 %.1f ms, p95 %.1f ms, max %.1f ms\n",
      static_cast<long long>(frames), wall_s, fps(), static_cast<long long>(skipped),
      interrupted ? ", interrupted" : "", latency.p50_ms, latency.p95_ms, latency.max_ms);
  out += line;
  for (const auto& [key, value] : input_counters.items()) out += "  " + key + ": " + value.dump() + "\n";
  std::snprintf(line, sizeof line, "  %-24s %8s %8s %8s %8s  (ms)\n", "stage", "mean", "p50", "p95", "max");
  out += line;
  const auto row = [&](const std::string& name, const TimingSummary& t) {
    std::snprintf(line, sizeof line, "  %-24s %8.2f %8.2f %8.2f %8.2f\n", name.c_str(), t.mean_ms, t.p50_ms,
                  t.p95_ms, t.max_ms);
    out += line;
  };
  for (const auto& [name, t] : stages) row(name, t);
  for (const auto& [name, t] : filters) row("filter " + name, t);
  for (const auto& reason : skip_reasons) out += "  skipped: " + reason + "\n";
  if (!out.empty()) out.pop_back();
  return out;
}

Pipeline::Pipeline(std::unique_ptr<Input> input, std::vector<std::unique_ptr<Stage>> stages,
                   std::vector<std::unique_ptr<Sink>> sinks, PipelineOptions options)
    : input_(std::move(input)),
      stages_(std::move(stages)),
      sinks_(std::move(sinks)),
      options_(std::move(options)) {}
Pipeline::~Pipeline() = default;

namespace {

// One run's state: the three steps of the TBB pipeline (read, process, write) and the failure
// that stops it. The read and write steps run serially, in frame order; process in parallel.
class FrameLoop {
 public:
  FrameLoop(Input& input, std::vector<std::unique_ptr<Stage>>& stages,
            std::vector<std::unique_ptr<Sink>>& sinks, const PipelineOptions& options)
      : input_(input),
        stages_(stages),
        sinks_(sinks),
        options_(options),
        samples_(stages.size() + 2),
        filter_samples_(options.filter_names.size()) {}

  // Runs the frames through; every sink is finished, and a failure rethrown after that.
  RunStats run() {
    const Clock::time_point start = Clock::now();
    try {
      tbb::parallel_pipeline(
          std::max<std::size_t>(1, options_.max_in_flight),
          tbb::make_filter<void, std::shared_ptr<FrameData>>(
              tbb::filter_mode::serial_in_order,
              [this](tbb::flow_control& control) { return read(control); }) &
              tbb::make_filter<std::shared_ptr<FrameData>, std::shared_ptr<FrameData>>(
                  tbb::filter_mode::parallel,
                  [this](std::shared_ptr<FrameData> frame) { return process(std::move(frame)); }) &
              tbb::make_filter<std::shared_ptr<FrameData>, void>(
                  tbb::filter_mode::serial_in_order,
                  [this](std::shared_ptr<FrameData> frame) { write(*frame); }));
    } catch (...) {
      failure_ = std::current_exception();
    }
    finish_sinks();
    if (failure_) std::rethrow_exception(failure_);
    stats_.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
    summarise_timings();
    stats_.input_counters = input_.counters();
    return std::move(stats_);
  }

 private:
  static constexpr std::size_t kMaxReasons = 20;
  static constexpr std::int64_t kNoFailure = std::numeric_limits<std::int64_t>::max();

  // The next frame from the input (skipped ones counted), or nullptr when the run ends.
  std::shared_ptr<FrameData> read(tbb::flow_control& control) {
    while (true) {
      if (failed_at_.load() != kNoFailure) {
        control.stop();
        return nullptr;
      }
      if ((options_.max_frames >= 0 && delivered_ >= options_.max_frames) ||
          (options_.should_stop && options_.should_stop())) {
        stats_.interrupted = options_.should_stop && options_.should_stop();
        control.stop();
        return nullptr;
      }
      const Clock::time_point read_start = Clock::now();
      Input::Result r = input_.next();
      if (r.kind == Input::Result::Kind::End) {
        control.stop();
        return nullptr;
      }
      if (r.kind == Input::Result::Kind::Skipped) {
        ++stats_.skipped;
        if (stats_.skip_reasons.size() < kMaxReasons) stats_.skip_reasons.push_back(r.reason);
        if (options_.on_skip) options_.on_skip(r.reason);
        continue;
      }
      const double read_ms = ms_between(read_start, Clock::now());
      if (options_.warm_up && delivered_ == 0) warm_up(r.eyes);
      if (options_.realtime) pacer_.wait(r.eyes.front().frame.timestamp);
      auto frame = std::make_shared<FrameData>();
      frame->index = delivered_++;
      frame->timestamp = r.eyes.front().frame.timestamp;
      frame->eyes = std::move(r.eyes);
      frame->arrival = Clock::now();
      frame->stage_ms.assign(stages_.size() + 2, 0.0);
      frame->stage_ms[0] = read_ms;
      frame->prepared.resize(sinks_.size());
      return frame;
    }
  }

  // The stages once on a copy of the first frame's images, untimed (PipelineOptions::warm_up).
  void warm_up(const std::vector<EyeFrame>& eyes) {
    const Clock::time_point warm_start = Clock::now();
    FrameData warm;
    for (const auto& eye : eyes) warm.eyes.push_back({eye.eye, eye.frame, {}, {}});
    for (auto& stage : stages_) stage->warm_up(warm);
    stats_.warm_up_ms = ms_between(warm_start, Clock::now());
  }

  // The stages, then every sink's prepare(); parallel.
  std::shared_ptr<FrameData> process(std::shared_ptr<FrameData> frame) {
    try {
      for (std::size_t s = 0; s < stages_.size(); ++s) {
        const Clock::time_point t = Clock::now();
        stages_[s]->process(*frame);
        frame->stage_ms[s + 1] = ms_between(t, Clock::now());
      }
      const Clock::time_point t = Clock::now();
      for (std::size_t k = 0; k < sinks_.size(); ++k) frame->prepared[k] = sinks_[k]->prepare(*frame);
      frame->stage_ms.back() = ms_between(t, Clock::now());
    } catch (...) {
      record_failure(frame->index);
    }
    return frame;
  }

  // Every sink's write(), then the frame's timings; serial, in frame order.
  void write(FrameData& frame) {
    if (frame.index >= failed_at_.load()) return;  // after a failure: not written
    const Clock::time_point t = Clock::now();
    try {
      for (std::size_t k = 0; k < sinks_.size(); ++k) sinks_[k]->write(frame, frame.prepared[k]);
    } catch (...) {
      record_failure(frame.index);
      return;
    }
    const Clock::time_point done = Clock::now();
    frame.stage_ms.back() += ms_between(t, done);
    latencies_.push_back(ms_between(frame.arrival, done));
    for (std::size_t s = 0; s < samples_.size(); ++s) samples_[s].push_back(frame.stage_ms[s]);
    for (const auto& eye : frame.eyes) {
      for (std::size_t f = 0; f < eye.detections.size() && f < filter_samples_.size(); ++f)
        filter_samples_[f].push_back(eye.detections[f].run_ms);
    }
    ++stats_.frames;
    if (options_.on_frame) options_.on_frame(stats_.frames);
  }

  // A failing stage or sink must not throw through TBB: a cancelled parallel_pipeline never
  // destroys the frames in flight. The first failure is kept; the input stops, the frames from the
  // failed one on are not written, and it is rethrown once every sink is finished.
  void record_failure(std::int64_t index) {
    const std::lock_guard<std::mutex> lock(failure_mutex_);
    if (!failure_) failure_ = std::current_exception();
    if (index < failed_at_.load()) failed_at_.store(index);
  }

  // Every sink is finished, also after a failure: what was written stays complete.
  void finish_sinks() {
    for (auto& sink : sinks_) {
      try {
        sink->finish();
      } catch (...) {
        if (!failure_) failure_ = std::current_exception();
      }
    }
  }

  void summarise_timings() {
    stats_.stages.emplace_back("input", summarise(samples_[0]));
    for (std::size_t s = 0; s < stages_.size(); ++s)
      stats_.stages.emplace_back(stages_[s]->name(), summarise(samples_[s + 1]));
    stats_.stages.emplace_back("sinks", summarise(samples_.back()));
    for (std::size_t f = 0; f < filter_samples_.size(); ++f)
      stats_.filters.emplace_back(options_.filter_names[f], summarise(filter_samples_[f]));
    stats_.latency = summarise(latencies_);
  }

  Input& input_;
  std::vector<std::unique_ptr<Stage>>& stages_;
  std::vector<std::unique_ptr<Sink>>& sinks_;
  const PipelineOptions& options_;
  RunStats stats_;
  // Samples by timed step: the input, each stage, the sinks (prepare + write).
  std::vector<std::vector<double>> samples_;
  std::vector<std::vector<double>> filter_samples_;
  std::vector<double> latencies_;
  hw::RealtimePacer pacer_;
  std::int64_t delivered_ = 0;
  std::exception_ptr failure_;
  std::mutex failure_mutex_;
  std::atomic<std::int64_t> failed_at_{kNoFailure};
};

}  // namespace

RunStats Pipeline::run() { return FrameLoop(*input_, stages_, sinks_, options_).run(); }

}  // namespace icv
