#include "icv/pipeline/world_sink.hpp"

#include "line_writer.hpp"

namespace icv {
namespace {

std::optional<world::Box> largest_box(const FrameData& frame, std::size_t eye, std::size_t f) {
  if (eye >= frame.eyes.size() || f >= frame.eyes[eye].detections.size()) return std::nullopt;
  const auto& blobs = frame.eyes[eye].detections[f].blobs;
  if (blobs.empty()) return std::nullopt;
  const cv::Rect& b = blobs.front().box;
  return world::Box{static_cast<double>(b.x), static_cast<double>(b.y), static_cast<double>(b.width),
                    static_cast<double>(b.height)};
}

class WorldSink final : public Sink {
 public:
  explicit WorldSink(WorldSinkConfig config)
      : config_(std::move(config)), model_(config_.options), failures_(config_.remotes.size(), 0) {
    if (!config_.file.empty()) writer_.emplace(config_.file);
  }
  std::string name() const override { return "world"; }

  void write(const FrameData& frame, const std::any&) override {
    for (std::size_t f = 0; f < config_.filter_names.size(); ++f) {
      if (!frame.localisation) break;
      const auto it = frame.localisation->find(config_.filter_names[f]);
      if (it == frame.localisation->end() || !it->second.point) continue;
      world::Observation o;
      o.name = config_.filter_names[f];
      const cv::Point3d& p = *it->second.point;
      o.position = {p.x, p.y, p.z};
      o.frame = it->second.frame;
      o.left = largest_box(frame, 0, f);
      o.right = largest_box(frame, 1, f);
      o.time = frame.timestamp;
      const world::Update u = model_.observe(o);
      const world::ObjectState& s = *model_.find(o.name);
      nlohmann::json line = event(frame, world::to_string(u), s);
      if (u == world::Update::outlier) line["observation"] = {o.position.x(), o.position.y(), o.position.z()};
      emit(line);
      if (u != world::Update::outlier) {
        for (std::size_t r = 0; r < config_.remotes.size(); ++r)
          guarded(r, s.name, [&] { config_.remotes[r]->update(s, u); });
      }
    }
    for (const auto& lost : model_.expire(frame.timestamp)) {
      const world::ObjectState& s = *model_.find(lost);
      emit(event(frame, "lost", s));
      for (std::size_t r = 0; r < config_.remotes.size(); ++r)
        guarded(r, s.name, [&] { config_.remotes[r]->lost(s); });
    }
  }

  void finish() override {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& [name, s] : model_.objects()) objects.push_back(world::to_json(s));
    nlohmann::json final_line = {{"event", "final"}, {"objects", std::move(objects)}};
    if (!config_.remotes.empty()) {
      nlohmann::json failures = nlohmann::json::object();
      for (std::size_t r = 0; r < config_.remotes.size(); ++r) {
        failures[config_.remotes[r]->name()] = failures_[r];
        if (failures_[r] > 0 && config_.log)
          config_.log(config_.remotes[r]->name() + ": " + std::to_string(failures_[r]) + " updates failed");
      }
      final_line["remote_failures"] = std::move(failures);
    }
    emit(final_line);
  }

 private:
  static nlohmann::json event(const FrameData& frame, const char* what, const world::ObjectState& s) {
    return {
        {"time", frame.timestamp}, {"frame", frame.index}, {"event", what}, {"object", world::to_json(s)}};
  }
  // A remote's failure is the robot's problem, not the run's: counted, and told once a minute
  // at most for each remote and object (a dead port fails every frame).
  template <typename F>
  void guarded(std::size_t remote, const std::string& object, F&& call) {
    try {
      call();
    } catch (const std::exception& e) {
      ++failures_[remote];
      const auto now = std::chrono::steady_clock::now();
      const auto key = std::make_pair(remote, object);
      const auto it = last_told_.find(key);
      if (it != last_told_.end() && now - it->second < std::chrono::minutes{1}) return;
      last_told_[key] = now;
      if (config_.log) {
        config_.log(config_.remotes[remote]->name() + ": " + object + ": " + e.what() +
                    " (told once a minute at most)");
      }
    }
  }

  void emit(const nlohmann::json& line) {
    if (writer_) writer_->write_line(line.dump());
  }

  WorldSinkConfig config_;
  world::WorldModel model_;
  std::optional<LineWriter> writer_;
  std::vector<std::int64_t> failures_;  // by remote
  std::map<std::pair<std::size_t, std::string>, std::chrono::steady_clock::time_point> last_told_;
};

}  // namespace

std::unique_ptr<Sink> make_world_sink(WorldSinkConfig config) {
  return std::make_unique<WorldSink>(std::move(config));
}

}  // namespace icv
