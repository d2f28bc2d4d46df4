#include <algorithm>
#include <cgpip/dataset.hpp>
#include <cmath>
#include <cstdio>
#include <icv/geometry/stereo.hpp>
#include <map>

#include "icv/pipeline/localisation_stage.hpp"

namespace icv {
namespace {

std::string decimal3(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", s);
  return buffer;
}

ObjectPosition no_position(std::string reason) {
  ObjectPosition out;
  out.reason = std::move(reason);
  return out;
}

ObjectPosition position_at(double x, double y, double z, std::string frame, std::string source) {
  ObjectPosition out;
  out.point = cv::Point3d(x, y, z);
  out.frame = std::move(frame);
  out.source = std::move(source);
  return out;
}

}  // namespace

void check_encoders(const LocalisationConfig& config) {
  if (!config.head)
    throw icv::SettingError({icv::Setting{"encoders"}, ": the head's encoder recording is needed"});
  if (config.head->width() != 6) {
    throw icv::SettingError({icv::Setting{"encoders"}, ": the head recording has " +
                                                           std::to_string(config.head->width()) +
                                                           " values a reading, the iCub head has 6 joints"});
  }
  if (config.torso && config.torso->width() != 3) {
    throw icv::SettingError({icv::Setting{"encoders"}, ": the torso recording has " +
                                                           std::to_string(config.torso->width()) +
                                                           " values a reading, the iCub torso has 3 joints"});
  }
}

LocalisationConfig encoder_config(const std::string& specs, geometry::HeadVersion version, double tolerance,
                                  const EncoderOpener& open) {
  LocalisationConfig config;
  config.head_version = version;
  const auto comma = specs.find(',');
  config.head = open(specs.substr(0, comma));
  if (comma != std::string::npos) config.torso = open(specs.substr(comma + 1));
  config.encoder_tolerance = tolerance;
  check_encoders(config);
  return config;
}

std::variant<Joints, std::string> joints_at(const LocalisationConfig& config, double frame_stamp) {
  const double timestamp = frame_stamp - config.camera_latency;
  const auto within = " s of the frame";
  if (!config.head) return std::string("no head encoder recording");
  const auto head =
      hw::sample_encoders(*config.head, timestamp, config.encoder_tolerance, config.encoder_sync);
  if (!head) return "no head encoder reading within " + decimal3(config.encoder_tolerance) + within;
  Joints joints{head->values, std::vector<double>(3, 0.0), std::nullopt};
  const auto fastest = [](const std::vector<double>& rate) {
    double m = 0;
    for (double r : rate) m = std::max(m, std::abs(r));
    return m;
  };
  if (!head->rate.empty()) joints.speed_dps = fastest(head->rate);
  if (config.torso) {
    const auto torso =
        hw::sample_encoders(*config.torso, timestamp, config.encoder_tolerance, config.encoder_sync);
    if (!torso) return "no torso encoder reading within " + decimal3(config.encoder_tolerance) + within;
    joints.torso = torso->values;
    if (torso->rate.empty()) {
      joints.speed_dps.reset();
    } else if (joints.speed_dps) {
      joints.speed_dps = std::max(*joints.speed_dps, fastest(torso->rate));
    }
  }
  return joints;
}

namespace {

// Finds the robot's pose of each frame; the subclass turns a blob pair and that pose into a position.
class LocalisationStage : public Stage {
 public:
  explicit LocalisationStage(LocalisationConfig config) : config_(std::move(config)) {
    check_encoders(config_);
  }
  std::string name() const override { return "localisation"; }

  void process(FrameData& frame) override {
    std::map<std::string, ObjectPosition> out;
    const auto none = [&](const std::string& reason) {
      for (const auto& n : config_.filter_names) out[n] = no_position(reason);
    };
    if (frame.eyes.size() != 2) {
      none("localisation needs both eyes");
    } else {
      const auto joints = joints_at(config_, frame.timestamp);
      if (const auto* reason = std::get_if<std::string>(&joints)) {
        none(*reason);
      } else {
        const auto& j = std::get<Joints>(joints);
        const bool limited = std::isfinite(config_.max_joint_speed);
        if (limited && !j.speed_dps) {
          none("the joints' speed is unknown (fewer than two encoder readings within " +
               decimal3(config_.encoder_tolerance) + " s of the frame) and --max-joint-speed is set");
        } else if (limited && *j.speed_dps > config_.max_joint_speed) {
          none("a joint turns at " + decimal3(*j.speed_dps) + " deg/s, over --max-joint-speed " +
               decimal3(config_.max_joint_speed));
        } else {
          const Pose pose{j.head, j.torso, frame.eyes[0].frame.image.size()};
          const auto locator = at_pose(pose);
          for (std::size_t f = 0; f < config_.filter_names.size(); ++f) {
            ObjectPosition& entry = out[config_.filter_names[f]] = locate(*locator, frame, f);
            if (j.speed_dps && entry.point) entry.joint_speed_dps = *j.speed_dps;
          }
        }
      }
    }
    frame.localisation = std::move(out);
  }

 protected:
  struct Pose {
    const std::vector<double>& head;
    const std::vector<double>& torso;
    cv::Size image_size;
  };
  // Positions of blob pairs at one pose, or why there is none.
  struct Locator {
    virtual ~Locator() = default;
    virtual ObjectPosition locate(cv::Point2d left, cv::Point2d right) const = 0;
  };
  virtual std::unique_ptr<Locator> at_pose(const Pose& pose) const = 0;

 private:
  static ObjectPosition locate(const Locator& locator, const FrameData& frame, std::size_t f) {
    const auto& left = frame.eyes[0].detections;
    const auto& right = frame.eyes[1].detections;
    const bool in_left = f < left.size() && !left[f].blobs.empty();
    const bool in_right = f < right.size() && !right[f].blobs.empty();
    if (!in_left || !in_right) {
      const std::string missing =
          !in_left && !in_right ? "either eye" : (!in_left ? "the left eye" : "the right eye");
      return no_position("no blob in " + missing);
    }
    const cv::Point2d l = left[f].blobs.front().centroid, r = right[f].blobs.front().centroid;
    ObjectPosition out = locator.locate(l, r);
    if (out.point) {
      out.left_px = l;
      out.right_px = r;
    }
    return out;
  }

 protected:
  LocalisationConfig config_;
};

class GeometricLocalisation final : public LocalisationStage {
 public:
  GeometricLocalisation(geometry::StereoCalibration cameras, LocalisationConfig config)
      : LocalisationStage(std::move(config)),
        cameras_(std::move(cameras)),
        kinematics_(config_.head_version) {}

 private:
  struct Triangulator final : Locator {
    Triangulator(geometry::StereoView v, std::optional<std::pair<double, double>> r)
        : view(std::move(v)), range(r) {}
    geometry::StereoView view;
    std::optional<std::pair<double, double>> range;
    ObjectPosition locate(cv::Point2d l, cv::Point2d r) const override {
      if (range) {
        const geometry::Ray left = view.ray(geometry::Eye::left, {l.x, l.y});
        const geometry::Ray right = view.ray(geometry::Eye::right, {r.x, r.y});
        const auto p = geometry::locate_within(left, right, range->first, range->second);
        ObjectPosition out = position_at(p.point.x(), p.point.y(), p.point.z(), "root",
                                         p.clamped ? "clamped" : "triangulated");
        if (p.clamped) {
          out.range_m = (p.point - (left.origin + right.origin) / 2.0).norm();
        } else {
          out.residual_m = p.residual;
        }
        return out;
      }
      const auto t = view.triangulate({l.x, l.y}, {r.x, r.y});
      if (!t) return no_position("the two rays do not meet in front of the eyes");
      ObjectPosition out = position_at(t->point.x(), t->point.y(), t->point.z(), "root", "triangulated");
      out.residual_m = t->residual;
      return out;
    }
  };
  std::unique_ptr<Locator> at_pose(const Pose& pose) const override {
    const auto cameras = cameras_.scaled_to(pose.image_size.width, pose.image_size.height);
    return std::make_unique<Triangulator>(geometry::StereoView(kinematics_, cameras, pose.torso, pose.head),
                                          config_.working_range_m);
  }

  geometry::StereoCalibration cameras_;
  geometry::EyeKinematics kinematics_;
};

// What a model column stands for in icv-run: a blob centre coordinate or an encoder.
struct ColumnSource {
  enum class Kind { left_x, left_y, right_x, right_y, head, torso } kind;
  std::size_t joint = 0;
};

class ModelLocalisation final : public LocalisationStage {
 public:
  ModelLocalisation(localisation::Localiser model, LocalisationConfig config, const std::string& what)
      : LocalisationStage(std::move(config)), model_(std::move(model)) {
    const auto& spec = model_.spec();
    const auto& g = spec.geometry;
    if (spec.targets.size() != 3) {
      throw icv::InputError(what + ": the model predicts " + std::to_string(spec.targets.size()) +
                            " values, a position needs 3");
    }
    if (spec.image_width <= 0) {
      throw icv::InputError(what +
                            ": the model does not say the resolution of its blob centres "
                            "(train it again with this icv-learn-loc)");
    }
    const auto add = [&](const std::vector<std::string>& names, auto kind_of) {
      for (std::size_t i = 0; i < names.size(); ++i) {
        names_.push_back(names[i]);
        sources_.push_back(kind_of(i));
      }
    };
    using K = ColumnSource::Kind;
    if (g.left_px.size() != 2 || g.right_px.size() != 2 || g.head.size() != 6 || g.torso.size() != 3)
      throw icv::InputError(what + ": the model's blob-centre or encoder columns are not 2, 2, 6 and 3");
    add(g.left_px, [](std::size_t i) { return ColumnSource{i == 0 ? K::left_x : K::left_y, 0}; });
    add(g.right_px, [](std::size_t i) { return ColumnSource{i == 0 ? K::right_x : K::right_y, 0}; });
    add(g.head, [](std::size_t i) { return ColumnSource{K::head, i}; });
    add(g.torso, [](std::size_t i) { return ColumnSource{K::torso, i}; });
    for (const auto& input : spec.inputs) {
      if (std::find(names_.begin(), names_.end(), input) == names_.end()) {
        throw icv::InputError(what + ": the model's input '" + input +
                              "' is neither a blob centre nor an encoder, icv-run cannot give it");
      }
    }
  }

 private:
  struct Predictor final : Locator {
    Predictor(const ModelLocalisation* s, Pose p) : stage(s), pose(p) {}
    const ModelLocalisation* stage;
    Pose pose;
    ObjectPosition locate(cv::Point2d l, cv::Point2d r) const override { return stage->predict(pose, l, r); }
  };
  std::unique_ptr<Locator> at_pose(const Pose& pose) const override {
    return std::make_unique<Predictor>(this, pose);
  }

  ObjectPosition predict(const Pose& pose, cv::Point2d l, cv::Point2d r) const {
    const auto& spec = model_.spec();
    // The model's pixels are at its training resolution.
    const double sx = static_cast<double>(spec.image_width) / pose.image_size.width;
    const double sy = static_cast<double>(spec.image_height) / pose.image_size.height;
    localisation::Table row;
    row.source = "frame";
    row.names = names_;
    row.values.resize(1, static_cast<Eigen::Index>(names_.size()));
    row.lines = {1};
    for (std::size_t c = 0; c < sources_.size(); ++c) {
      double v = 0;
      switch (sources_[c].kind) {
        case ColumnSource::Kind::left_x:
          v = l.x * sx;
          break;
        case ColumnSource::Kind::left_y:
          v = l.y * sy;
          break;
        case ColumnSource::Kind::right_x:
          v = r.x * sx;
          break;
        case ColumnSource::Kind::right_y:
          v = r.y * sy;
          break;
        case ColumnSource::Kind::head:
          v = pose.head[sources_[c].joint];
          break;
        case ColumnSource::Kind::torso:
          v = pose.torso[sources_[c].joint];
          break;
      }
      row.values(0, static_cast<Eigen::Index>(c)) = v;
    }
    const localisation::Localiser::Prediction pr = model_.predict_rows(row);
    const Eigen::MatrixXd& p = pr.values;
    if (!p.row(0).allFinite()) {
      return no_position("the model has no position for this blob pair");
    }
    const double unit = spec.geometry.target_units_per_metre;
    return position_at(p(0, 0) / unit, p(0, 1) / unit, p(0, 2) / unit, "model",
                       localisation::to_string(pr.source.front()));
  }

  localisation::Localiser model_;
  std::vector<std::string> names_;
  std::vector<ColumnSource> sources_;
};

}  // namespace

std::unique_ptr<Stage> make_localisation_stage(geometry::StereoCalibration cameras,
                                               LocalisationConfig config) {
  return std::make_unique<GeometricLocalisation>(std::move(cameras), std::move(config));
}

std::unique_ptr<Stage> make_model_localisation_stage(localisation::Localiser model, LocalisationConfig config,
                                                     const std::string& what) {
  return std::make_unique<ModelLocalisation>(std::move(model), std::move(config), what);
}

}  // namespace icv
