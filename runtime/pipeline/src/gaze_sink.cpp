#include "icv/pipeline/gaze_sink.hpp"

#include <algorithm>
#include <cgpip/dataset.hpp>
#include <icv/geometry/stereo.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "line_writer.hpp"

namespace icv {
namespace {

struct Maps {
  cv::Mat1f saliency;  // of the left eye's frame (both eyes combined when stereo), known objects out
  cv::Size image_size;
};

class GazeSink final : public Sink {
 public:
  explicit GazeSink(GazeConfig config)
      : config_(std::move(config)), model_(config_.model), attention_(config_.attention) {
    if (!(config_.dwell_s >= 0)) throw std::invalid_argument("gaze: the dwell time must not be negative");
    if (!(config_.centre_prior >= 0 && config_.centre_prior <= 1))
      throw std::invalid_argument("gaze: the centre prior's weight must be within 0..1");
    if (!config_.track.empty()) {
      const auto it = std::find(config_.filter_names.begin(), config_.filter_names.end(), config_.track);
      if (it == config_.filter_names.end())
        throw icv::SettingError(
            {icv::Setting{"gaze-track"}, " " + config_.track + ": no filter of that name"});
      track_index_ = static_cast<std::size_t>(it - config_.filter_names.begin());
    }
    if (!config_.file.empty()) writer_.emplace(config_.file);
  }
  std::string name() const override { return "gaze"; }

  std::any prepare(const FrameData& frame) override {
    Maps maps;
    if (frame.eyes.empty()) return maps;
    const cv::Mat& left = frame.eyes[0].frame.image;
    maps.image_size = left.size();
    maps.saliency = model_.compute(left);
    if (frame.eyes.size() == 2 && frame.eyes[1].frame.image.size() == left.size()) {
      maps.saliency = saliency::combine_eyes(maps.saliency, model_.compute(frame.eyes[1].frame.image));
    }
    if (config_.centre_prior > 0)
      maps.saliency = saliency::apply_centre_prior(maps.saliency, config_.centre_prior);
    if (config_.mask_known) mask_known_objects(frame, maps);
    return maps;
  }

  void write(const FrameData& frame, const std::any& prepared) override {
    const Maps& maps = std::any_cast<const Maps&>(prepared);
    nlohmann::json line = {{"time", frame.timestamp}, {"frame", frame.index}};
    std::string reason;
    const std::optional<GazeTarget> target = choose(frame, maps, reason);
    line["target"] = target ? gaze_target_json(*target) : nlohmann::json(nullptr);
    if (!reason.empty()) line["reason"] = reason;
    if (writer_) writer_->write_line(line.dump());
    if (config_.publish && target) config_.publish(*target, frame.index, frame.timestamp);
  }

 private:
  // The filters' blobs (in the left eye) zeroed in the map: those objects are known.
  void mask_known_objects(const FrameData& frame, Maps& maps) const {
    const double sx = static_cast<double>(maps.saliency.cols) / maps.image_size.width;
    const double sy = static_cast<double>(maps.saliency.rows) / maps.image_size.height;
    for (const auto& d : frame.eyes[0].detections) {
      for (const auto& b : d.blobs) {
        const cv::Rect cells(static_cast<int>(std::floor(b.box.x * sx)),
                             static_cast<int>(std::floor(b.box.y * sy)),
                             static_cast<int>(std::ceil(b.box.width * sx)) + 1,
                             static_cast<int>(std::ceil(b.box.height * sy)) + 1);
        maps.saliency(cells & cv::Rect(0, 0, maps.saliency.cols, maps.saliency.rows)) = 0.0f;
      }
    }
  }

  // The target, or nullopt and the reason there is none.
  std::optional<GazeTarget> choose(const FrameData& frame, const Maps& maps, std::string& reason) {
    if (maps.saliency.empty()) {
      reason = "no image";
      return std::nullopt;
    }
    if (track_index_) {
      const auto& dets = frame.eyes[0].detections;
      if (*track_index_ < dets.size() && !dets[*track_index_].blobs.empty()) {
        GazeTarget target;
        target.source = GazeTarget::Source::object;
        target.name = config_.track;
        target.eye = frame.eyes[0].eye;
        target.pixel = dets[*track_index_].blobs.front().centroid;
        if (frame.localisation) {
          const auto it = frame.localisation->find(config_.track);
          if (it != frame.localisation->end()) target.point = it->second.point;
        }
        target.fresh = !tracking_;
        tracking_ = true;
        current_.reset();
        return target;
      }
    }
    tracking_ = false;
    // Hold the current saliency target for the dwell time, then let attention move on.
    if (current_ && frame.timestamp - current_->time_s < config_.dwell_s)
      return saliency_target(*current_, false);
    const std::optional<saliency::ViewPose> pose = config_.pose ? config_.pose(frame) : std::nullopt;
    auto winner = attention_.next_winner(maps.saliency, maps.image_size, frame.timestamp, pose);
    if (!winner) {
      current_.reset();
      reason = "nothing salient above the floor";
      return std::nullopt;
    }
    current_ = *winner;
    return saliency_target(*current_, true);
  }

  static GazeTarget saliency_target(const saliency::Winner& w, bool fresh) {
    GazeTarget target;
    target.pixel = w.pixel;
    target.saliency = w.saliency;
    if (w.point) target.point = cv::Point3d(w.point->x(), w.point->y(), w.point->z());
    target.fresh = fresh;
    return target;
  }

  GazeConfig config_;
  saliency::Model model_;
  saliency::Attention attention_;
  std::optional<std::size_t> track_index_;
  std::optional<saliency::Winner> current_;
  bool tracking_ = false;
  std::optional<LineWriter> writer_;
};

}  // namespace

nlohmann::json gaze_target_json(const GazeTarget& target) {
  const bool object = target.source == GazeTarget::Source::object;
  nlohmann::json out = {{"source", object ? "object" : "saliency"},
                        {"eye", target.eye},
                        {"pixel", {target.pixel.x, target.pixel.y}},
                        {"point", nullptr},
                        {"new", target.fresh}};
  if (object) out["name"] = target.name;
  if (!object) out["saliency"] = target.saliency;
  if (target.point) out["point"] = {target.point->x, target.point->y, target.point->z};
  return out;
}

std::unique_ptr<Sink> make_gaze_sink(GazeConfig config) {
  return std::make_unique<GazeSink>(std::move(config));
}

saliency::ViewPose left_eye_view(const geometry::StereoCalibration& cameras,
                                 const geometry::EyeKinematics& kinematics, const Joints& joints,
                                 cv::Size image_size) {
  const auto scaled = cameras.scaled_to(image_size.width, image_size.height);
  const geometry::StereoView view(kinematics, scaled, joints.torso, joints.head);
  return {scaled.left, view.pose(geometry::Eye::left)};
}

std::function<std::optional<saliency::ViewPose>(const FrameData&)> left_eye_pose(
    geometry::StereoCalibration cameras, LocalisationConfig config) {
  const auto kinematics = std::make_shared<const geometry::EyeKinematics>(config.head_version);
  return [cameras = std::move(cameras), config = std::move(config),
          kinematics](const FrameData& frame) -> std::optional<saliency::ViewPose> {
    if (!config.head || frame.eyes.empty()) return std::nullopt;
    const auto joints = joints_at(config, frame.timestamp);
    if (!std::holds_alternative<Joints>(joints)) return std::nullopt;
    return left_eye_view(cameras, *kinematics, std::get<Joints>(joints), frame.eyes[0].frame.image.size());
  };
}

}  // namespace icv
