// Self-calibration of the geometric localiser from taught rows: encoder offsets and a small
// misalignment of each eye camera, fitted (with the root -> teacher similarity transform) by
// Levenberg-Marquardt so that the triangulated blobs land on the teacher's positions. Real heads
// carry both, and a rigid transform alone cannot take out the depth error they cause.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace icv {
class JsonValue;
}

namespace icv::localisation {

struct GeometryCorrection {
  // Added to the encoders: head 0..5 (neck pitch, roll, yaw, eyes tilt, version, vergence), then
  // torso yaw, roll, pitch; degrees.
  Eigen::Matrix<double, 9, 1> encoder_offsets_deg = Eigen::Matrix<double, 9, 1>::Zero();
  // Rotation of each camera in its own frame, about its x, y, z axes in turn; degrees.
  Eigen::Vector3d left_rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_rotation_deg = Eigen::Vector3d::Zero();
  // Change of each camera's focal lengths (fx and fy alike), percent: left, right. The
  // calibrations on file post-date the data.
  Eigen::Vector2d focal_change_percent = Eigen::Vector2d::Zero();
  // Change of each camera's radial distortion k1, in hundredths: left, right.
  Eigen::Vector2d k1_change_hundredths = Eigen::Vector2d::Zero();

  // Change of each encoder's gain (the reading is scaled by 1 + g/100 before the offset), percent,
  // in the order of the offsets.
  Eigen::Matrix<double, 9, 1> encoder_gain_percent = Eigen::Matrix<double, 9, 1>::Zero();

  static constexpr int kParameters = 28;
  Eigen::Matrix<double, kParameters, 1> vector() const;
  static GeometryCorrection from_vector(const Eigen::Matrix<double, kParameters, 1>& v);
  nlohmann::json to_json() const;
  static GeometryCorrection from_json(const nlohmann::json& j, const std::string& what);
  static GeometryCorrection from_json(const icv::JsonValue& j);
};

}  // namespace icv::localisation
