// The geometric localiser's parts: triangulating rows through the kinematics (with a correction),
// and fitting that correction to taught rows.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "icv/base/error.hpp"
#include "icv/geometry/stereo.hpp"
#include "icv/localisation/localiser.hpp"

namespace icv::localisation {
namespace {

namespace geo = icv::geometry;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct GeometryColumns {
  Eigen::MatrixXd lp, rp, head, torso;
};

void require_count(const std::vector<std::string>& cols, std::size_t n, const std::string& setting) {
  if (cols.size() != n) {
    throw icv::SettingError({icv::Setting{setting}, ": expected " + std::to_string(n) +
                                                        " column names, got " + std::to_string(cols.size())});
  }
}

GeometryColumns columns_of(const Table& table, const GeometrySpec& g) {
  if (!g.cameras)
    throw icv::SettingError(
        {"geometric localisation needs ", icv::Setting{"calibration"}, " (an icubEyes.ini)"});
  require_count(g.left_px, 2, "left_px");
  require_count(g.right_px, 2, "right_px");
  require_count(g.head, 6, "head");
  require_count(g.torso, 3, "torso");
  return {table.select(g.left_px), table.select(g.right_px), table.select(g.head), table.select(g.torso)};
}

Eigen::Matrix3d small_rotation(const Eigen::Vector3d& deg) {
  return (Eigen::AngleAxisd(deg(0) * kDeg, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(deg(1) * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(deg(2) * kDeg, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Every row's two rays, in target units: where they meet in front of both eyes (NaN where they do
// not), and the cyclopean ray with an inverse range for the rows where they do not.
RowRays cast_columns(const GeometryColumns& c, const GeometrySpec& g, const GeometryCorrection& k) {
  // Encoders as recorded, offsets and all: no clamping to the joint limits.
  const geo::EyeKinematics kinematics(g.head_version, geo::LimitPolicy::ignore);
  Eigen::Isometry3d left_fix = Eigen::Isometry3d::Identity(), right_fix = Eigen::Isometry3d::Identity();
  left_fix.linear() = small_rotation(k.left_rotation_deg);
  right_fix.linear() = small_rotation(k.right_rotation_deg);
  auto adjust = [](const geo::PinholeCamera& cam, double percent, double k1_hundredths) {
    const double f = 1.0 + percent / 100.0;
    geo::Distortion d = cam.distortion();
    d.k1 += k1_hundredths / 100.0;
    return geo::PinholeCamera(cam.width(), cam.height(), cam.fx() * f, cam.fy() * f, cam.cx(), cam.cy(), d);
  };
  const geo::PinholeCamera left_cam =
      adjust(g.cameras->left, k.focal_change_percent(0), k.k1_change_hundredths(0));
  const geo::PinholeCamera right_cam =
      adjust(g.cameras->right, k.focal_change_percent(1), k.k1_change_hundredths(1));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index n = c.lp.rows();
  RowRays out{Eigen::MatrixXd::Constant(n, 3, nan), Eigen::MatrixXd::Constant(n, 3, nan),
              Eigen::MatrixXd::Constant(n, 3, nan), Eigen::VectorXd::Constant(n, nan)};
  const double unit = g.target_units_per_metre;
  for (Eigen::Index r = 0; r < n; ++r) {
    geo::Encoders enc;
    const Eigen::Matrix<double, 9, 1> gain = (1.0 + k.encoder_gain_percent.array() / 100.0).matrix();
    enc.head_deg = c.head.row(r).transpose().cwiseProduct(gain.head<6>()) + k.encoder_offsets_deg.head<6>();
    enc.torso_deg = c.torso.row(r).transpose().cwiseProduct(gain.tail<3>()) + k.encoder_offsets_deg.tail<3>();
    try {
      const geo::EyePoses poses = kinematics.eye_poses(enc);
      const geo::StereoView view(poses.left * left_fix, poses.right * right_fix, left_cam, right_cam);
      const geo::Ray left = view.ray(geo::Eye::left, c.lp.row(r).transpose());
      const geo::Ray right = view.ray(geo::Eye::right, c.rp.row(r).transpose());
      const Eigen::Vector3d origin = (left.origin + right.origin) / 2.0;
      out.origin.row(r) = origin.transpose() * unit;
      if (const auto tri = geo::triangulate(left, right)) {
        out.point.row(r) = tri->point.transpose() * unit;
        const Eigen::Vector3d to = tri->point - origin;
        out.direction.row(r) = to.normalized().transpose();
        out.inverse_range(r) = 1.0 / (to.norm() * unit);
        continue;
      }
      out.direction.row(r) = (left.direction + right.direction).normalized().transpose();
      // Parallel rays meet at infinity (inverse range 0), diverging ones behind (negative).
      const double along = geo::closest_approach_along(left, right);
      out.inverse_range(r) = along != 0.0 ? 1.0 / (along * unit) : 0.0;
    } catch (const std::domain_error&) {
      // A pixel the distortion model cannot invert: no ray, so no position rather than a made-up one.
    }
  }
  return out;
}

Eigen::MatrixXd triangulate_columns(const GeometryColumns& c, const GeometrySpec& g,
                                    const GeometryCorrection& k) {
  return cast_columns(c, g, k).point;
}

}  // namespace

Eigen::MatrixXd triangulate_rows(const Table& table, const GeometrySpec& g) {
  return triangulate_columns(columns_of(table, g), g, g.correction);
}

RowRays cast_rows(const Table& table, const GeometrySpec& g) {
  return cast_columns(columns_of(table, g), g, g.correction);
}

GeometricEstimate clamp_to_range(const RowRays& rays, double min_range, double max_range) {
  const Eigen::Index n = rays.point.rows();
  GeometricEstimate out{Eigen::MatrixXd::Constant(n, 3, std::numeric_limits<double>::quiet_NaN()),
                        std::vector<Source>(static_cast<std::size_t>(n), Source::none)};
  const double lo = 1.0 / max_range, hi = 1.0 / min_range;  // in inverse range
  for (Eigen::Index r = 0; r < n; ++r) {
    const double inv = rays.inverse_range(r);
    if (!std::isfinite(inv) || !rays.origin.row(r).allFinite()) continue;
    const bool met = rays.point.row(r).allFinite();
    if (met && inv >= lo && inv <= hi) {
      out.point.row(r) = rays.point.row(r);
      out.source[static_cast<std::size_t>(r)] = Source::triangulated;
      continue;
    }
    // Parallel, diverging (behind the eyes), nearer or farther than the working range: the
    // nearest range of it along the rays' mean direction. Diverging rays clamp to its far end.
    const double range = 1.0 / std::clamp(inv, lo, hi);
    out.point.row(r) = rays.origin.row(r) + range * rays.direction.row(r);
    out.source[static_cast<std::size_t>(r)] = Source::clamped;
  }
  return out;
}

namespace {

// The start: the vergence offset that lets the most rows triangulate, then the lowest error. A
// head whose eyes converge while the encoder reads 0 makes most rays diverge at no offset.
GeometryCorrection starting_correction(const GeometryColumns& cols, const GeometrySpec& g,
                                       const Eigen::MatrixXd& targets) {
  GeometryCorrection start;
  std::size_t best_count = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (double v = -10.0; v <= 20.0; v += 0.5) {
    GeometryCorrection c;
    c.encoder_offsets_deg(5) = v;
    const Eigen::MatrixXd tri = triangulate_columns(cols, g, c);
    std::vector<Eigen::Index> ok;
    for (Eigen::Index r = 0; r < tri.rows(); ++r) {
      if (tri.row(r).allFinite()) ok.push_back(r);
    }
    if (ok.size() < 10 || ok.size() + ok.size() / 50 < best_count) continue;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(ok.size()), 3), b(static_cast<Eigen::Index>(ok.size()), 3);
    for (std::size_t i = 0; i < ok.size(); ++i) {
      a.row(static_cast<Eigen::Index>(i)) = tri.row(ok[i]);
      b.row(static_cast<Eigen::Index>(i)) = targets.row(ok[i]);
    }
    const RigidTransform t = fit_rigid_trimmed(a, b, g.fit_scale);
    const Eigen::VectorXd e = (t.apply_rows(a) - b).rowwise().norm();
    const double cost = quantile(std::vector<double>(e.data(), e.data() + e.size()), 0.5);
    // More rows wins clearly (2%); among similar counts, the lower median error.
    if (ok.size() > best_count + best_count / 50 || cost < best_cost) {
      best_count = std::max(best_count, ok.size());
      best_cost = cost;
      start = c;
    }
  }
  return start;
}

// The columns (and in `y` the targets) of the rows that triangulate with the correction `start`;
// throws InputError when fewer than 10 do.
GeometryColumns triangulating_rows(const Table& table, const GeometryColumns& cols, const GeometrySpec& g,
                                   const GeometryCorrection& start, const Eigen::MatrixXd& targets,
                                   Eigen::MatrixXd& y) {
  const Eigen::MatrixXd initial = triangulate_columns(cols, g, start);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index r = 0; r < initial.rows(); ++r) {
    if (initial.row(r).allFinite()) rows.push_back(r);
  }
  if (rows.size() < 10) throw icv::InputError(table.source + ": fewer than 10 rows could be triangulated");
  const auto n = static_cast<Eigen::Index>(rows.size());
  y.resize(n, 3);
  GeometryColumns used{Eigen::MatrixXd(n, 2), Eigen::MatrixXd(n, 2), Eigen::MatrixXd(n, 6),
                       Eigen::MatrixXd(n, 3)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index r = rows[static_cast<std::size_t>(i)];
    used.lp.row(i) = cols.lp.row(r);
    used.rp.row(i) = cols.rp.row(r);
    used.head.row(i) = cols.head.row(r);
    used.torso.row(i) = cols.torso.row(r);
    y.row(i) = targets.row(r);
  }
  return used;
}

}  // namespace

RigidTransform refine_geometry(const Table& table, GeometrySpec& g, const Eigen::MatrixXd& targets) {
  using Vec = Eigen::Matrix<double, GeometryCorrection::kParameters, 1>;
  constexpr int np = GeometryCorrection::kParameters;
  const GeometryColumns cols = columns_of(table, g);
  const GeometryCorrection start = starting_correction(cols, g, targets);
  Eigen::MatrixXd y;
  const GeometryColumns used = triangulating_rows(table, cols, g, start, targets, y);
  const auto n = used.lp.rows();
  // A weak prior keeps unobservable combinations at zero: 1 degree (or 1 percent of focal length)
  // costs what 1 mm on every row does. A row that stops triangulating costs a fixed penalty.
  const double prior = std::sqrt(static_cast<double>(n)) * g.target_units_per_metre / 1000.0;
  const double penalty = 1000.0 * g.target_units_per_metre / 1000.0;
  RigidTransform fit;
  // Huber-like weights beyond `delta` (twice the median error at the start): a few wild rows (a
  // blob mistaken in one eye) must not bend the geometry for all others.
  double delta = std::numeric_limits<double>::infinity();
  auto residual = [&](const Vec& p, RigidTransform* t) {
    const Eigen::MatrixXd tri = triangulate_columns(used, g, GeometryCorrection::from_vector(p));
    std::vector<Eigen::Index> ok;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (tri.row(i).allFinite()) ok.push_back(i);
    }
    Eigen::VectorXd res = Eigen::VectorXd::Constant(3 * n + np, penalty);
    if (ok.size() < 3) return res;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(ok.size()), 3), b(static_cast<Eigen::Index>(ok.size()), 3);
    for (std::size_t i = 0; i < ok.size(); ++i) {
      a.row(static_cast<Eigen::Index>(i)) = tri.row(ok[i]);
      b.row(static_cast<Eigen::Index>(i)) = y.row(ok[i]);
    }
    const RigidTransform rt = fit_rigid(a, b, g.fit_scale);
    for (std::size_t i = 0; i < ok.size(); ++i) {
      const Eigen::Vector3d e = rt.apply(tri.row(ok[i]).transpose()) - y.row(ok[i]).transpose();
      const double norm = e.norm();
      res.segment<3>(3 * ok[i]) = norm > delta ? Eigen::Vector3d(e * std::sqrt(delta / norm)) : e;
    }
    res.tail<np>() = prior * p;
    if (t) *t = rt;
    return res;
  };
  Vec p = start.vector();
  Eigen::VectorXd r = residual(p, &fit);
  {
    std::vector<double> norms;
    for (Eigen::Index i = 0; i < n; ++i) norms.push_back(r.segment<3>(3 * i).norm());
    delta = 2.0 * quantile(norms, 0.5);
    r = residual(p, &fit);
  }
  double cost = r.squaredNorm(), lambda = 1e-2;
  for (int iter = 0; iter < 40; ++iter) {
    Eigen::MatrixXd jac(r.size(), np);
    for (int k = 0; k < np; ++k) {
      Vec q = p;
      q(k) += 1e-4;
      jac.col(k) = (residual(q, nullptr) - r) / 1e-4;
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-9).matrix();
      const Vec step = -a.ldlt().solve(jtr);
      RigidTransform t;
      const Eigen::VectorXd rn = residual(p + step, &t);
      if (rn.squaredNorm() < cost) {
        const double gain = (cost - rn.squaredNorm()) / cost;
        p += step;
        r = rn;
        cost = rn.squaredNorm();
        fit = t;
        lambda = std::max(lambda / 3.0, 1e-7);
        improved = true;
        if (gain < 1e-7) iter = 1000;  // converged
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) break;
  }
  g.correction = GeometryCorrection::from_vector(p);
  return fit;
}

}  // namespace icv::localisation
