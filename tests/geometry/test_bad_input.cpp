// Bad input: ini files without the camera sections or with missing or bad keys (icv::InputError
// naming the file and the section/key), encoders of the wrong length or not finite
// (std::invalid_argument), joints out of range under LimitPolicy::reject, bad pixels and depths.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <string>

#include "geometry_test_util.hpp"
#include "icv/base/error.hpp"
#include "icv/geometry/calibration.hpp"
#include "icv/geometry/stereo.hpp"
#include "tool_runner.hpp"

namespace {

namespace g = icv::geometry;
using g::Eye;
using g::HeadVersion;

const char* const kGoodIni = R"([CAMERA_CALIBRATION_RIGHT]
projection         pinhole
w 320
h 240
fx 225.904
fy 227.041
cx 157.858
cy 113.51
k1 -0.377318
k2 0.155149
p1 -0.000726514
p2 0.000317338

[CAMERA_CALIBRATION_LEFT]
w  320   // YARP comment
h  240   # another comment
fx 219.057
fy 219.028
cx 174.742
cy 102.874
k1 -0.374173
k2 0.205428
p1 0.00282356
p2 0.00270998
)";

// The message of the InputError that parsing `text` throws ("" when it does not throw).
std::string input_error(const std::string& text) {
  try {
    g::parse_icub_eyes_ini(text, "eyes.ini");
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(BadIni, TheGoodOneParses) {
  const g::StereoCalibration c = g::parse_icub_eyes_ini(kGoodIni, "eyes.ini");
  EXPECT_EQ(c.left.width(), 320);
  EXPECT_DOUBLE_EQ(c.left.fx(), 219.057);
  EXPECT_DOUBLE_EQ(c.right.distortion().p2, 0.000317338);
  EXPECT_EQ(c.source, "eyes.ini");
}

TEST(BadIni, NoCameraSections) {
  const std::string message = input_error("[STEREO_CALIBRATION_CONFIGURATION]\nboardWidth 8\n");
  EXPECT_NE(message.find("eyes.ini"), std::string::npos) << message;
  EXPECT_NE(message.find("[CAMERA_CALIBRATION_LEFT]"), std::string::npos) << message;
  EXPECT_NE(input_error("").find("CAMERA_CALIBRATION_LEFT"), std::string::npos);
  // Only the left one.
  const std::string left_only =
      std::string(kGoodIni).substr(std::string(kGoodIni).find("[CAMERA_CALIBRATION_LEFT]"));
  EXPECT_NE(input_error(left_only).find("[CAMERA_CALIBRATION_RIGHT]"), std::string::npos);
}

TEST(BadIni, MissingKeyIsNamed) {
  for (const char* key : {"w", "h", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"}) {
    // Remove the key from the right section (the first one in the text).
    std::string text = kGoodIni;
    const auto at = text.find(std::string("\n") + key + " ");
    ASSERT_NE(at, std::string::npos);
    text.erase(at + 1, text.find('\n', at + 1) - at);
    const std::string message = input_error(text);
    EXPECT_EQ(message, std::string("eyes.ini: [CAMERA_CALIBRATION_RIGHT] has no key '") + key + "'");
  }
  // A key with no value is missing too.
  EXPECT_NE(input_error(replaced(kGoodIni, "fy 219.028", "fy")).find("has no key 'fy'"), std::string::npos);
}

TEST(BadIni, BadValuesAreNamed) {
  EXPECT_EQ(input_error(replaced(kGoodIni, "fx 225.904", "fx abc")),
            "eyes.ini: [CAMERA_CALIBRATION_RIGHT] fx = 'abc' is not a number");
  EXPECT_NE(input_error(replaced(kGoodIni, "fx 225.904", "fx 225.9x")).find("fx = '225.9x'"),
            std::string::npos);
  EXPECT_NE(input_error(replaced(kGoodIni, "w 320", "w 320.5")).find("w = '320.5' is not an integer"),
            std::string::npos);
  EXPECT_NE(input_error(replaced(kGoodIni, "k1 -0.374173", "k1 nan"))
                .find("[CAMERA_CALIBRATION_LEFT] k1 is not finite"),
            std::string::npos);
  EXPECT_NE(input_error(replaced(kGoodIni, "fx 219.057", "fx -219"))
                .find("[CAMERA_CALIBRATION_LEFT] camera: focal"),
            std::string::npos);
  EXPECT_NE(input_error(replaced(kGoodIni, "h 240", "h 0")).find("image size must be positive"),
            std::string::npos);
  // HN must have 16 numbers.
  const std::string hn = std::string(kGoodIni) + "[STEREO_DISPARITY]\nHN (1 0 0 0 0 1 0 0 0 0 1 0 0 0 0)\n";
  EXPECT_NE(input_error(hn).find("HN has 15 numbers, expected 16"), std::string::npos);
  const std::string hn_ok =
      std::string(kGoodIni) + "[STEREO_DISPARITY]\nHN (1 0 0 -0.068 0 1 0 0 0 0 1 0 0 0 0 1)\n";
  EXPECT_DOUBLE_EQ((*g::parse_icub_eyes_ini(hn_ok, "x").hn)(0, 3), -0.068);
}

TEST(BadIni, FilesNameThemselves) {
  icv_test::TempDir dir;
  const std::string missing = dir / "nothere.ini";
  try {
    g::read_icub_eyes_ini(missing);
    FAIL() << "no exception";
  } catch (const icv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_THROW(g::read_icub_eyes_ini(dir.path()), icv::InputError);  // a folder
  const std::string file = dir / "eyes.ini";
  std::ofstream(file) << replaced(kGoodIni, "cy 102.874\n", "");
  try {
    g::read_icub_eyes_ini(file);
    FAIL() << "no exception";
  } catch (const icv::InputError& e) {
    EXPECT_EQ(std::string(e.what()), file + ": [CAMERA_CALIBRATION_LEFT] has no key 'cy'");
  }
  EXPECT_THROW(g::read_camera_section(file, "CAMERA_CALIBRATION_LEFT"), icv::InputError);
  EXPECT_NO_THROW(g::read_camera_section(file, "CAMERA_CALIBRATION_RIGHT"));
  try {
    g::read_icub_eyes_ini(file, "LEFT_X", "CAMERA_CALIBRATION_RIGHT");
    FAIL() << "no exception";
  } catch (const icv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no [LEFT_X] section"), std::string::npos) << e.what();
  }
}

TEST(BadEncoders, WrongLengths) {
  const g::EyeKinematics k(HeadVersion::v1);
  const std::vector<double> three(3, 0.0), six(6, 0.0), two(2, 0.0), nine(9, 0.0);
  EXPECT_NO_THROW(k.eye_poses(three, six));
  try {
    k.eye_poses(two, six);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "torso encoders: expected 3 values (yaw, roll, pitch), got 2");
  }
  try {
    k.eye_poses(three, nine);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("head encoders: expected 6 values"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got 9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(g::Encoders::from(three, {}), std::invalid_argument);
  EXPECT_THROW(g::StereoView(k, geo_test::typical_calibration(), two, six), std::invalid_argument);
}

TEST(BadEncoders, NonFiniteValues) {
  const g::EyeKinematics k(HeadVersion::v1);
  std::vector<double> torso(3, 0.0), head(6, 0.0);
  head[4] = std::numeric_limits<double>::quiet_NaN();
  try {
    k.eye_poses(torso, head);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "head encoder 4 is not a finite number");
  }
  head[4] = 0.0;
  torso[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(k.eye_poses(torso, head), std::invalid_argument);
  // Encoders filled in by hand are checked too.
  g::Encoders e;
  e.head_deg[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(k.eye_poses(e), std::invalid_argument);
}

TEST(BadEncoders, OutOfRangeUnderReject) {
  const g::EyeKinematics k(HeadVersion::v2, g::LimitPolicy::reject);
  g::Encoders e;
  e.head_deg << 0, 0, 0, 0, 0, -110;  // left pan -55, right pan +55
  try {
    k.eye_poses(e);
    FAIL() << "no exception";
  } catch (const std::out_of_range& err) {
    EXPECT_EQ(std::string(err.what()), "eye pan of the left eye: -55 deg outside [-50, 50]");
  }
}

TEST(BadQueries, PixelsDepthsAndCameras) {
  const g::StereoView view(g::EyeKinematics(HeadVersion::v1), geo_test::typical_calibration(), g::Encoders{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(view.ray(Eye::left, {nan, 1.0}), std::invalid_argument);
  EXPECT_THROW(view.triangulate({100, 100}, {nan, 100}), std::invalid_argument);
  EXPECT_THROW(view.point_at_depth(Eye::left, {100, 100}, 0.0), std::invalid_argument);
  EXPECT_THROW(view.point_at_depth(Eye::left, {100, 100}, -1.0), std::invalid_argument);
  EXPECT_THROW(view.point_at_depth(Eye::left, {100, 100}, nan), std::invalid_argument);
  EXPECT_THROW(view.project(Eye::left, {nan, 0, 0}), std::invalid_argument);
  EXPECT_THROW(view.intersect(Eye::left, {100, 100}, g::Plane{Eigen::Vector3d::Zero(), 0.0}),
               std::invalid_argument);
  EXPECT_THROW(g::PinholeCamera(0, 240, 220, 220, 160, 120), std::invalid_argument);
  EXPECT_THROW(g::PinholeCamera(320, 240, 0, 220, 160, 120), std::invalid_argument);
  EXPECT_THROW(g::PinholeCamera(320, 240, 220, 220, nan, 120), std::invalid_argument);
  EXPECT_THROW(g::PinholeCamera(320, 240, 220, 220, 160, 120, {nan, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(geo_test::typical_camera().scaled_to(640, 0), std::invalid_argument);
}

}  // namespace
