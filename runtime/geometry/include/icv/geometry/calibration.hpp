// iCub's icubEyes.ini: the two eye cameras ([CAMERA_CALIBRATION_LEFT] / [CAMERA_CALIBRATION_RIGHT],
// keys w h fx fy cx cy k1 k2 p1 p2) and, when present, [STEREO_DISPARITY] HN (the 4x4 transform
// that stereoCalib writes, left eye to right eye).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>

#include "icv/geometry/camera.hpp"
#include "icv/geometry/kinematics.hpp"

namespace icv::geometry {

inline constexpr const char* kLeftCameraSection = "CAMERA_CALIBRATION_LEFT";
inline constexpr const char* kRightCameraSection = "CAMERA_CALIBRATION_RIGHT";

struct StereoCalibration {
  PinholeCamera left;
  PinholeCamera right;
  std::optional<Eigen::Matrix4d> hn;  // [STEREO_DISPARITY] HN, row-major as written; absent in many files
  std::string source;                 // the file (or name) it was read from

  const PinholeCamera& operator[](Eye eye) const { return eye == Eye::left ? left : right; }
  // Both cameras scaled to a stream's resolution (PinholeCamera::scaled_to); hn is unchanged.
  StereoCalibration scaled_to(int width, int height) const;
};

// Reads an icubEyes.ini. The section names can be given for files that name them otherwise (e.g.
// CAMERA_CALIBRATION_LEFT_20130305_640x480_SCALED). Throws icv::InputError naming the file and
// the missing or bad section/key when the file cannot be read, a camera section or one of its keys
// is missing, a value is not a (finite) number, or the camera values are impossible.
StereoCalibration read_icub_eyes_ini(const std::filesystem::path& file,
                                     const std::string& left_section = kLeftCameraSection,
                                     const std::string& right_section = kRightCameraSection);

// The same from the text of such a file; `name` stands for the file in messages.
StereoCalibration parse_icub_eyes_ini(const std::string& text, const std::string& name,
                                      const std::string& left_section = kLeftCameraSection,
                                      const std::string& right_section = kRightCameraSection);

// One camera section only.
PinholeCamera read_camera_section(const std::filesystem::path& file, const std::string& section);

}  // namespace icv::geometry
