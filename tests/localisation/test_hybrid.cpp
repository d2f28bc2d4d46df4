// The geometric and hybrid localisers on synthetic rows made with the geometry library: a known
// root -> teacher transform, eye and encoder errors the localiser does not know, pixel noise.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <random>

#include "icv/base/error.hpp"
#include "icv/geometry/stereo.hpp"
#include "icv/localisation/localiser.hpp"

namespace loc = icv::localisation;
namespace geo = icv::geometry;

namespace {

geo::StereoCalibration cameras() {
  return {geo::PinholeCamera(640, 480, 440.0, 440.0, 330.0, 240.0, {-0.38, 0.17, 0.0005, -0.0003}),
          geo::PinholeCamera(640, 480, 445.0, 444.0, 318.0, 246.0, {-0.40, 0.16, -0.0004, 0.0002}),
          std::nullopt, "synthetic"};
}

// The teacher's frame: millimetres, rotated and moved from the root frame.
loc::RigidTransform teacher() {
  loc::RigidTransform t;
  t.scale = 1000.0;
  t.rotation = Eigen::AngleAxisd(3.0, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  t.translation = Eigen::Vector3d(350.0, -20.0, -150.0);
  return t;
}

// `targets` positions, each seen from about 12 poses near one another. The robot's real eyes are
// off from what the localiser assumes by `vergence_error` degrees of vergence, a tilt offset and a
// small roll of the right camera; pixels carry `noise_px` of Gaussian noise. The encoders' vergence
// is random (2-8 degrees, and +-1 about a target) or, with `vergence` >= 0, held there; the targets
// lie `near`..`far` metres from the left eye.
loc::Table synthetic_rows(int targets, double vergence_error, double noise_px, unsigned seed,
                          double vergence = -1.0, double near = 0.3, double far = 0.6) {
  std::mt19937 rng(seed);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  std::normal_distribution<double> noise(0.0, noise_px);
  const geo::EyeKinematics kinematics(geo::HeadVersion::v1, geo::LimitPolicy::ignore);
  const auto cams = cameras();
  const loc::GeometrySpec names;
  loc::Table t;
  t.source = "synthetic";
  t.names = names.left_px;
  for (const auto* v : {&names.right_px, &names.head, &names.torso})
    t.names.insert(t.names.end(), v->begin(), v->end());
  t.names.insert(t.names.end(), {"x_mm", "y_mm", "z_mm", "target"});
  std::vector<Eigen::VectorXd> rows;
  Eigen::Isometry3d right_roll = Eigen::Isometry3d::Identity();
  right_roll.linear() =
      Eigen::AngleAxisd(0.007 * vergence_error, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int target = 0; target < targets; ++target) {
    geo::Encoders base;
    base.torso_deg << u(-10, 10), u(-8, 8), u(5, 30);
    base.head_deg << u(-25, -5), 0.0, 0.0, u(-15, 5), u(-15, 15), vergence >= 0 ? vergence : u(2, 8);
    const geo::StereoView v0(kinematics, cams, base);
    const Eigen::Vector3d point = v0.point_at_depth(geo::Eye::left, {u(200, 440), u(150, 330)}, u(near, far));
    int seen = 0;
    for (int attempt = 0; attempt < 200 && seen < 12; ++attempt) {
      geo::Encoders e = base;
      for (int i = 0; i < 3; ++i) e.torso_deg(i) += u(-4, 4);
      for (int i : {0, 3, 4}) e.head_deg(i) += u(-4, 4);
      if (vergence < 0) e.head_deg(5) += u(-1, 1);
      geo::Encoders real = e;
      real.head_deg(5) += vergence_error;
      real.head_deg(3) += 0.5 * vergence_error;
      const geo::EyePoses poses = kinematics.eye_poses(real);
      const geo::StereoView view(poses.left, poses.right * right_roll, cams.left, cams.right);
      auto l = view.project(geo::Eye::left, point);
      auto r = view.project(geo::Eye::right, point);
      if (!l || !r || !cams.left.contains(*l) || !cams.right.contains(*r)) continue;
      Eigen::VectorXd row(t.names.size());
      const Eigen::Vector3d y = teacher().apply(point);
      row << (*l)(0) + noise(rng), (*l)(1) + noise(rng), (*r)(0) + noise(rng), (*r)(1) + noise(rng),
          e.head_deg, e.torso_deg, y, target;
      rows.push_back(row);
      ++seen;
    }
  }
  t.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(t.names.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    t.values.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    t.lines.push_back(static_cast<int>(i) + 2);
  }
  return t;
}

loc::LocaliserSpec spec(loc::Method method) {
  loc::LocaliserSpec s;
  s.method = method;
  s.inputs = {"img1_cx_px",
              "img1_cy_px",
              "img2_cx_px",
              "img2_cy_px",
              "head0_neck_pitch_deg",
              "head3_eyes_tilt_deg",
              "head4_eyes_version_deg",
              "head5_eyes_vergence_deg",
              "torso0_yaw_deg",
              "torso1_roll_deg",
              "torso2_pitch_deg"};
  s.targets = {"x_mm", "y_mm", "z_mm"};
  s.training.hidden = {24, 24};
  s.training.epochs = 400;
  s.training.seed = 3;
  s.geometry.cameras = cameras();
  return s;
}

loc::CvResult run_cv(const loc::Table& t, loc::Method method, bool refine = false,
                     loc::Residual residual = loc::Residual::ann) {
  const auto groups = loc::group_ids(t.select({"target"}));
  auto s = spec(method);
  s.geometry.refine = refine;
  s.residual = residual;
  return loc::cross_validate(t, s, groups, loc::grouped_folds(groups, 4, 1));
}

long count(const std::vector<loc::Source>& sources, loc::Source which) {
  return static_cast<long>(std::count(sources.begin(), sources.end(), which));
}

}  // namespace

TEST(Geometric, ExactGeometryRecoversTheTeacherFrame) {
  const loc::Table t = synthetic_rows(20, 0.0, 0.0, 1);
  ASSERT_GT(t.rows(), 150);
  const loc::Localiser l = loc::Localiser::train(t, spec(loc::Method::geometric), {});
  EXPECT_NEAR(l.transform().scale, 1.0, 1e-9);  // the geometry already gives millimetres
  EXPECT_LT((l.transform().rotation - teacher().rotation).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::MatrixXd err = l.predict(t) - t.select({"x_mm", "y_mm", "z_mm"});
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 1e-3);  // mm
}

TEST(Hybrid, BeatsTheNetworkAloneAndTheGeometryAlone) {
  const loc::Table t = synthetic_rows(40, 1.5, 0.5, 2);
  ASSERT_GT(t.rows(), 300);
  const auto ann = run_cv(t, loc::Method::ann).report;
  const auto geometric = run_cv(t, loc::Method::geometric).report;
  const auto hybrid = run_cv(t, loc::Method::hybrid).report;
  const double a = ann.axes[3].mean, g = geometric.axes[3].mean, h = hybrid.axes[3].mean;
  EXPECT_LT(h, a) << "hybrid " << h << " mm, ann " << a << " mm";
  EXPECT_LT(h, g) << "hybrid " << h << " mm, geometric " << g << " mm";
  EXPECT_EQ(hybrid.missing, 0);
}

TEST(Geometric, RefiningFindsTheEyeErrors) {
  const loc::Table t = synthetic_rows(30, 1.5, 0.3, 4);
  const double plain = run_cv(t, loc::Method::geometric).report.axes[3].mean;
  const double refined = run_cv(t, loc::Method::geometric, true).report.axes[3].mean;
  EXPECT_LT(refined, 0.5 * plain) << "refined " << refined << " mm, plain " << plain << " mm";
  EXPECT_LT(refined, 5.0);
}

TEST(Localiser, ModelJsonRoundTrip) {
  const loc::Table t = synthetic_rows(12, 1.0, 0.3, 5);
  auto s = spec(loc::Method::hybrid);
  s.training.epochs = 30;
  s.geometry.refine = true;
  const loc::Localiser a = loc::Localiser::train(t, s, {});
  const loc::Localiser b = loc::Localiser::from_json(nlohmann::json::parse(a.to_json().dump()), "model.json");
  EXPECT_LT((a.predict(t) - b.predict(t)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_THROW(loc::Localiser::from_json(nlohmann::json::object(), "m.json"), icv::InputError);
}

TEST(Localiser, ModelJsonKeepsTheWorkingRangeAndTheFallback) {
  // Encoders that read parallel eyes while they converge by 3 degrees: the far rows' rays diverge.
  const loc::Table t = synthetic_rows(12, 3.0, 0.3, 7, 0.0, 0.4, 1.2);
  for (const auto residual : {loc::Residual::ann, loc::Residual::krr, loc::Residual::both}) {
    auto s = spec(loc::Method::hybrid);
    s.training.epochs = 30;
    s.residual = residual;
    const loc::Localiser a = loc::Localiser::train(t, s, {});
    const nlohmann::json j = a.to_json();
    ASSERT_TRUE(j["geometry"].contains("working_range_m")) << j["geometry"].dump();
    ASSERT_TRUE(j.contains("fallback"));
    const loc::Localiser b = loc::Localiser::from_json(nlohmann::json::parse(j.dump()), "model.json");
    const auto pa = a.predict_rows(t), pb = b.predict_rows(t);
    EXPECT_EQ(pa.source, pb.source);
    EXPECT_GT(count(pa.source, loc::Source::learned), 0) << loc::to_string(residual);
    EXPECT_GT(count(pa.source, loc::Source::hybrid), 0) << loc::to_string(residual);
    EXPECT_EQ(count(pa.source, loc::Source::none), 0);
    EXPECT_LT((pa.values - pb.values).cwiseAbs().maxCoeff(), 1e-6);
    // A model written before the fallback: the rows whose rays do not meet get no position.
    nlohmann::json old = j;
    old.erase("fallback");
    old["geometry"].erase("working_range_m");
    const auto po = loc::Localiser::from_json(old, "old.json").predict_rows(t);
    EXPECT_GT(count(po.source, loc::Source::none), 0);
    EXPECT_EQ(count(po.source, loc::Source::learned), 0);
  }
}

TEST(Geometric, RaysThatDoNotMeetAreClampedToTheWorkingRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  loc::RowRays rays{Eigen::MatrixXd::Constant(6, 3, nan), Eigen::MatrixXd::Zero(6, 3),
                    Eigen::MatrixXd::Zero(6, 3), Eigen::VectorXd::Zero(6)};
  rays.direction.col(0).setConstant(-1.0);  // every row looks along -x from the origin
  rays.origin(5, 0) = nan;                  // row 5: a pixel without a ray
  const std::vector<double> inverse{1 / 500.0, 1 / 5000.0, 0.0, -1 / 300.0, 1 / 50.0, nan};
  for (int r = 0; r < 6; ++r) {
    rays.inverse_range(r) = inverse[static_cast<std::size_t>(r)];
    if (r != 2 && r != 3 && r != 5) rays.point.row(r) << -1.0 / inverse[static_cast<std::size_t>(r)], 0, 0;
  }
  const loc::GeometricEstimate e = loc::clamp_to_range(rays, 200.0, 1000.0);
  using S = loc::Source;
  EXPECT_EQ(e.source,
            (std::vector<S>{S::triangulated, S::clamped, S::clamped, S::clamped, S::clamped, S::none}));
  EXPECT_DOUBLE_EQ(e.point(0, 0), -500.0);   // met within the range: as triangulated
  EXPECT_DOUBLE_EQ(e.point(1, 0), -1000.0);  // met beyond it: its far end
  EXPECT_DOUBLE_EQ(e.point(2, 0), -1000.0);  // parallel: the far end
  EXPECT_DOUBLE_EQ(e.point(3, 0), -1000.0);  // diverging (meeting behind the eyes): the far end
  EXPECT_DOUBLE_EQ(e.point(4, 0), -200.0);   // too near: the near end
  EXPECT_FALSE(e.point.row(5).allFinite());
}

// Rows whose encoders say the eyes are parallel while they converge by 3 degrees (as on the
// Leitner data): the rays of the far half diverge. Every method still gives every row a position,
// and the hybrid is no worse than the better of its parts.
TEST(Hybrid, EveryRowGetsAPositionWhenTheEyesLookParallel) {
  const loc::Table t = synthetic_rows(40, 3.0, 0.5, 8, 0.0, 0.4, 1.2);
  ASSERT_GT(t.rows(), 300);
  const auto geometric = run_cv(t, loc::Method::geometric);
  const auto ann = run_cv(t, loc::Method::ann);
  const auto krr = run_cv(t, loc::Method::krr);
  const auto hybrid = run_cv(t, loc::Method::hybrid);
  const auto hybrid_krr = run_cv(t, loc::Method::hybrid, false, loc::Residual::krr);
  for (const auto* r : {&geometric, &ann, &krr, &hybrid, &hybrid_krr}) {
    EXPECT_EQ(r->report.missing, 0) << loc::to_string(r->method);
    EXPECT_EQ(r->report.rows, t.rows());
    EXPECT_EQ(count(r->sources, loc::Source::none), 0);
  }
  const long clamped = count(geometric.sources, loc::Source::clamped);
  EXPECT_GT(clamped, t.rows() / 10) << "the test needs rows whose rays do not meet";
  EXPECT_EQ(clamped + count(geometric.sources, loc::Source::triangulated), t.rows());
  EXPECT_EQ(count(hybrid.sources, loc::Source::learned), clamped) << "the rows the geometry cannot meet";
  EXPECT_EQ(count(ann.sources, loc::Source::learned), t.rows());
  // Each hybrid against the geometry and its own learner alone (the fallback is that learner).
  for (const auto& [h, learned] : {std::pair{&hybrid, &ann}, std::pair{&hybrid_krr, &krr}}) {
    for (std::size_t axis = 0; axis < 4; ++axis) {
      const double best = std::min(geometric.report.axes[axis].mean, learned->report.axes[axis].mean);
      EXPECT_LE(h->report.axes[axis].mean, best)
          << h->report.axes[axis].name << ": geometric " << geometric.report.axes[axis].mean << ", "
          << loc::to_string(learned->method) << " " << learned->report.axes[axis].mean;
    }
  }
}
