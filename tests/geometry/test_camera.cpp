// Camera models: the distortion model and its inverse, scaling to a stream's resolution, and the
// real icubEyes.ini files (values checked against the files' text).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "geometry_test_util.hpp"
#include "icv/geometry/calibration.hpp"
#include "icv/geometry/camera.hpp"
#include "test_support.hpp"

namespace {

namespace g = icv::geometry;

TEST(Camera, PinholeProjection) {
  const g::PinholeCamera cam(320, 240, 220, 221, 160, 120);
  const auto px = cam.project({0.1, -0.05, 0.5});
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 160 + 220 * 0.2, 1e-12);
  EXPECT_NEAR(px->y(), 120 - 221 * 0.1, 1e-12);
  EXPECT_FALSE(cam.project({0.1, 0.1, 0.0}));
  EXPECT_FALSE(cam.project({0.1, 0.1, -1.0}));
  EXPECT_TRUE(cam.back_project(*px).isApprox(Eigen::Vector3d(0.2, -0.1, 1.0), 1e-12));
}

TEST(Camera, DistortionModelIsOpenCvs) {
  const g::PinholeCamera cam(320, 240, 220, 220, 160, 120, {-0.4, 0.16, 0.002, -0.001});
  const double x = 0.3, y = -0.2, r2 = x * x + y * y, radial = 1 - 0.4 * r2 + 0.16 * r2 * r2;
  const Eigen::Vector2d d = cam.distort_normalised({x, y});
  EXPECT_NEAR(d.x(), x * radial + 2 * 0.002 * x * y - 0.001 * (r2 + 2 * x * x), 1e-15);
  EXPECT_NEAR(d.y(), y * radial + 0.002 * (r2 + 2 * y * y) + 2 * -0.001 * x * y, 1e-15);
}

// undistort(distort(p)) == p over the whole image and a margin beyond it, and the other way round
// for every raw pixel of the image, corners included.
TEST(Camera, UndistortInvertsDistort) {
  for (const g::PinholeCamera& cam :
       {geo_test::typical_camera(), geo_test::typical_camera().scaled_to(640, 480),
        g::PinholeCamera(320, 240, 219.057, 219.028, 174.742, 102.874,
                         {-0.374173, 0.205428, 0.00282356, 0.00270998})}) {
    double worst = 0.0;
    for (double u = -0.1 * cam.width(); u <= 1.1 * cam.width(); u += cam.width() / 40.0) {
      for (double v = -0.1 * cam.height(); v <= 1.1 * cam.height(); v += cam.height() / 30.0) {
        const Eigen::Vector2d p(u, v);
        worst = std::max(worst, (cam.undistort_pixel(cam.distort_pixel(p)) - p).norm());
        if (cam.contains(p)) worst = std::max(worst, (cam.distort_pixel(cam.undistort_pixel(p)) - p).norm());
      }
    }
    EXPECT_LT(worst, 1e-8);
  }
}

TEST(Camera, UndistortionMovesCornersOutward) {
  // Barrel distortion (k1 < 0) pulls the image corners in; undistorting pushes them out.
  const g::PinholeCamera cam = geo_test::typical_camera();
  const Eigen::Vector2d corner(0, 0);
  const Eigen::Vector2d centre(cam.cx(), cam.cy());
  EXPECT_GT((cam.undistort_pixel(corner) - centre).norm(), (corner - centre).norm() + 10);
  EXPECT_TRUE(cam.undistort_pixel(centre).isApprox(centre, 1e-12));
}

TEST(Camera, UndistortionFarOutsideTheModelThrows) {
  // Beyond the fold of the polynomial there is no physical inverse.
  const g::PinholeCamera cam(320, 240, 220, 220, 160, 120, {-0.9, 0.0, 0, 0});
  EXPECT_THROW(cam.undistort_normalised({3.0, 3.0}), std::domain_error);
}

TEST(Camera, ScalingTo640x480DoublesTheIntrinsics) {
  const g::PinholeCamera cam = geo_test::typical_camera();
  const g::PinholeCamera big = cam.scaled_to(640, 480);
  EXPECT_EQ(big.width(), 640);
  EXPECT_EQ(big.height(), 480);
  EXPECT_DOUBLE_EQ(big.fx(), 2 * cam.fx());
  EXPECT_DOUBLE_EQ(big.fy(), 2 * cam.fy());
  EXPECT_DOUBLE_EQ(big.cx(), 2 * cam.cx());
  EXPECT_DOUBLE_EQ(big.cy(), 2 * cam.cy());
  EXPECT_DOUBLE_EQ(big.distortion().k1, cam.distortion().k1);
  // A point images at twice the pixel coordinates.
  const Eigen::Vector3d p(0.05, -0.03, 0.4);
  EXPECT_TRUE(big.project(p)->isApprox(2.0 * *cam.project(p), 1e-12));
  const g::PinholeCamera back = big.scaled_to(320, 240);
  EXPECT_DOUBLE_EQ(back.fx(), cam.fx());
  EXPECT_DOUBLE_EQ(back.cy(), cam.cy());
  EXPECT_TRUE(cam.without_distortion().distortion().is_zero());
}

void expect_camera(const g::PinholeCamera& c, int w, int h, double fx, double fy, double cx, double cy,
                   g::Distortion d) {
  EXPECT_EQ(c.width(), w);
  EXPECT_EQ(c.height(), h);
  EXPECT_DOUBLE_EQ(c.fx(), fx);
  EXPECT_DOUBLE_EQ(c.fy(), fy);
  EXPECT_DOUBLE_EQ(c.cx(), cx);
  EXPECT_DOUBLE_EQ(c.cy(), cy);
  EXPECT_DOUBLE_EQ(c.distortion().k1, d.k1);
  EXPECT_DOUBLE_EQ(c.distortion().k2, d.k2);
  EXPECT_DOUBLE_EQ(c.distortion().p1, d.p1);
  EXPECT_DOUBLE_EQ(c.distortion().p2, d.p2);
}

TEST(RealIni, IcubMainIcubEyes) {
  ICV_REQUIRE_DATASET(file, "icub-camera-calibration/icub-main/icubEyes.ini");
  const g::StereoCalibration c = g::read_icub_eyes_ini(file);
  expect_camera(c.left, 320, 240, 219.057, 219.028, 174.742, 102.874,
                {-0.374173, 0.205428, 0.00282356, 0.00270998});
  expect_camera(c.right, 320, 240, 225.904, 227.041, 157.858, 113.51,
                {-0.377318, 0.155149, -0.000726514, 0.000317338});
  EXPECT_FALSE(c.hn);
  EXPECT_EQ(c.source, file.string());
  EXPECT_EQ(&c[g::Eye::left], &c.left);
}

TEST(RealIni, IcubMain640x480) {
  ICV_REQUIRE_DATASET(file, "icub-camera-calibration/icub-main/icubEyes_640x480.ini");
  const g::StereoCalibration c = g::read_icub_eyes_ini(file);
  expect_camera(c.right, 640, 480, 446.30787465601099, 448.44778322512855, 313.73434091798771,
                224.4691342181579,
                {-0.32616218659596552, 0.086072743232755614, -0.001835706149853529, -0.001007764102799745});
  expect_camera(c.left, 640, 480, 443.59549, 444.751606, 344.89962, 207.652054,
                {-0.32121817642921552, 0.081499928514089562, -0.000925993397250783, 2.6147302026114336e-05});
}

TEST(RealIni, StereoDisparityHn) {
  ICV_REQUIRE_DATASET(file, "icub-camera-calibration/robots-configuration/iCubErzelli02__icubEyes.ini");
  const g::StereoCalibration c = g::read_icub_eyes_ini(file);
  expect_camera(c.left, 320, 240, 239.223, 238.714, 149.938, 137.651,
                {-0.447545, 0.20688, 0.000404799, 0.0019929});
  ASSERT_TRUE(c.hn);
  Eigen::Matrix4d hn;
  hn << 0.999847, 0.0159663, -0.00708505, -0.0676285, -0.0160708, 0.999759, -0.0149532, 0.00137222,
      0.00684459, 0.0150648, 0.999863, -0.00620564, 0, 0, 0, 1;
  EXPECT_EQ(*c.hn, hn);
  // The translation is about the 68 mm baseline.
  const Eigen::Vector3d translation = c.hn->topRightCorner<3, 1>();
  EXPECT_NEAR(translation.norm(), 0.068, 0.002);
}

// The data's robot, iCubLugano01: the 2013 calibration scaled to 640x480 is the derived file's.
TEST(RealIni, Lugano01ScaledTo640x480MatchesTheDerivedFile) {
  ICV_REQUIRE_DATASET(file,
                      "icub-localisation-leitner/calibration/robots-configuration/"
                      "2013-03-05_iCubLugano01__conf__icubEyes.ini");
  ICV_REQUIRE_DATASET(derived,
                      "icub-localisation-leitner/derived/icubEyes_iCubLugano01_640x480_SCALED_DERIVED.ini");
  const g::StereoCalibration c = g::read_icub_eyes_ini(file);
  expect_camera(c.right, 320, 240, 243.99, 244.153, 172.624, 132.869,
                {-0.491524, 0.238139, 0.000163985, 0.00818097});
  const g::StereoCalibration scaled = c.scaled_to(640, 480);
  const g::StereoCalibration d =
      g::read_icub_eyes_ini(derived, "CAMERA_CALIBRATION_LEFT_20130305_640x480_SCALED",
                            "CAMERA_CALIBRATION_RIGHT_20130305_640x480_SCALED");
  for (const g::Eye eye : {g::Eye::left, g::Eye::right}) {
    const g::PinholeCamera &a = scaled[eye], &b = d[eye];
    EXPECT_EQ(a.width(), b.width());
    EXPECT_NEAR(a.fx(), b.fx(), 1e-9);
    EXPECT_NEAR(a.fy(), b.fy(), 1e-9);
    EXPECT_NEAR(a.cx(), b.cx(), 1e-9);
    EXPECT_NEAR(a.cy(), b.cy(), 1e-9);
    EXPECT_EQ(a.distortion().k1, b.distortion().k1);
  }
  EXPECT_DOUBLE_EQ(d.right.fx(), 487.98);  // the derived file's text
}

// Every real icubEyes*.ini parses, with plausible values (fx about 0.7 of the width).
TEST(RealIni, AllRealFilesParse) {
  int files = 0;
  for (const char* dir : {"icub-camera-calibration", "icub-localisation-leitner/calibration"}) {
    const auto root = icv_test::dataset_path(dir);
    if (root.empty()) continue;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
      const std::string name = entry.path().filename().string();
      if (name.find("icubEyes") == std::string::npos || entry.path().extension() != ".ini") continue;
      SCOPED_TRACE(entry.path().string());
      ++files;
      const g::StereoCalibration c = g::read_icub_eyes_ini(entry.path());
      for (const g::PinholeCamera* cam : {&c.left, &c.right}) {
        EXPECT_TRUE(cam->width() == 320 || cam->width() == 640);
        EXPECT_GT(cam->fx() / cam->width(), 0.6);
        EXPECT_LT(cam->fx() / cam->width(), 0.8);
        EXPECT_LT(cam->distortion().k1, 0.0);
      }
    }
  }
  if (files == 0) GTEST_SKIP() << "no icubEyes*.ini under ../shared/datasets";
  EXPECT_GE(files, 12);
}

}  // namespace
