#include <cgpip/dataset.hpp>
#include <cmath>
#include <cstdio>
#include <icv/geometry/stereo.hpp>

#include "icv/localisation_stage.hpp"

namespace icv {
namespace {

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", s);
  return buffer;
}

class LocalisationStage final : public Stage {
 public:
  LocalisationStage(geometry::StereoCalibration cameras, LocalisationConfig config)
      : cameras_(std::move(cameras)), config_(std::move(config)), kinematics_(config_.head_version) {
    if (!config_.head) throw cgpip::InputError("--encoders: the head's encoder recording is needed");
    if (config_.head->width() != 6) {
      throw cgpip::InputError("--encoders: the head recording has " + std::to_string(config_.head->width()) +
                              " values a reading, the iCub head has 6 joints");
    }
    if (config_.torso && config_.torso->width() != 3) {
      throw cgpip::InputError("--encoders: the torso recording has " +
                              std::to_string(config_.torso->width()) +
                              " values a reading, the iCub torso has 3 joints");
    }
  }
  std::string name() const override { return "localisation"; }

  void process(FrameData& frame) override {
    nlohmann::json out = nlohmann::json::object();
    const auto no_position = [&](const std::string& reason) {
      for (const auto& n : config_.filter_names) out[n] = {{"position", nullptr}, {"reason", reason}};
    };
    if (frame.eyes.size() != 2) {
      no_position("localisation needs both eyes");
    } else {
      const hw::EncoderReading* head = config_.head->nearest(frame.timestamp, config_.encoder_tolerance);
      const hw::EncoderReading* torso =
          config_.torso ? config_.torso->nearest(frame.timestamp, config_.encoder_tolerance) : nullptr;
      if (!head) {
        no_position("no head encoder reading within " + seconds_text(config_.encoder_tolerance) +
                    " s of the frame");
      } else if (config_.torso && !torso) {
        no_position("no torso encoder reading within " + seconds_text(config_.encoder_tolerance) +
                    " s of the frame");
      } else {
        const std::vector<double> zero_torso(3, 0.0);
        const cv::Size size = frame.eyes[0].frame.image.size();
        const geometry::StereoCalibration cameras = cameras_.scaled_to(size.width, size.height);
        const geometry::StereoView view(kinematics_, cameras, torso ? torso->values : zero_torso,
                                        head->values);
        for (std::size_t f = 0; f < config_.filter_names.size(); ++f) {
          out[config_.filter_names[f]] = locate(view, frame, f);
        }
      }
    }
    frame.extra["localisation"] = std::move(out);
  }

 private:
  static nlohmann::json locate(const geometry::StereoView& view, const FrameData& frame, std::size_t f) {
    const auto& left = frame.eyes[0].detections;
    const auto& right = frame.eyes[1].detections;
    const bool in_left = f < left.size() && !left[f].blobs.empty();
    const bool in_right = f < right.size() && !right[f].blobs.empty();
    if (!in_left || !in_right) {
      const std::string missing =
          !in_left && !in_right ? "either eye" : (!in_left ? "the left eye" : "the right eye");
      return {{"position", nullptr}, {"reason", "no blob in " + missing}};
    }
    const cv::Point2d l = left[f].blobs.front().centroid, r = right[f].blobs.front().centroid;
    const auto t = view.triangulate({l.x, l.y}, {r.x, r.y});
    if (!t) return {{"position", nullptr}, {"reason", "the two rays do not meet in front of the eyes"}};
    return {{"x", t->point.x()},         {"y", t->point.y()},     {"z", t->point.z()},
            {"residual_m", t->residual}, {"left_px", {l.x, l.y}}, {"right_px", {r.x, r.y}}};
  }

  geometry::StereoCalibration cameras_;
  LocalisationConfig config_;
  geometry::EyeKinematics kinematics_;
};

}  // namespace

std::unique_ptr<Stage> make_localisation_stage(geometry::StereoCalibration cameras,
                                               LocalisationConfig config) {
  return std::make_unique<LocalisationStage>(std::move(cameras), std::move(config));
}

}  // namespace icv
