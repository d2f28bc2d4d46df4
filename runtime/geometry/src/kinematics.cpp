#include "icv/geometry/kinematics.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace icv::geometry {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kDeg = std::numbers::pi / 180.0;

// iKin iCubEye, heads before 2.0 (v1) and 2.0-2.9 (v2). Only links 2-5 differ between versions,
// and only link 6 (the half baseline, +-0.034 m) between the eyes.
constexpr std::array<DhLink, kEyeChainLinks> make_chain(HeadVersion version, Eye eye) {
  const bool v1 = version == HeadVersion::v1;
  const double half_baseline = eye == Eye::right ? 0.034 : -0.034;
  return {{
      {"torso pitch", 0.032, 0.0, kHalfPi, 0.0, -22.0, 84.0},
      {"torso roll", 0.0, -0.0055, kHalfPi, -kHalfPi, -39.0, 39.0},
      {"torso yaw", v1 ? 0.00231 : 0.0, v1 ? -0.1933 : -0.2233, -kHalfPi, -kHalfPi, -59.0, 59.0},
      {"neck pitch", v1 ? 0.033 : 0.0095, 0.0, kHalfPi, kHalfPi, -40.0, 30.0},
      {"neck roll", 0.0, v1 ? 0.001 : 0.0, -kHalfPi, -kHalfPi, -70.0, 60.0},
      {"neck yaw", v1 ? -0.054 : -0.0509, v1 ? 0.0825 : 0.08205, -kHalfPi, kHalfPi, -55.0, 55.0},
      {"eye tilt", 0.0, half_baseline, -kHalfPi, 0.0, -35.0, 15.0},
      {"eye pan", 0.0, 0.0, kHalfPi, -kHalfPi, -50.0, 50.0},
  }};
}

constexpr std::array<DhLink, kEyeChainLinks> kV1Left = make_chain(HeadVersion::v1, Eye::left);
constexpr std::array<DhLink, kEyeChainLinks> kV1Right = make_chain(HeadVersion::v1, Eye::right);
constexpr std::array<DhLink, kEyeChainLinks> kV2Left = make_chain(HeadVersion::v2, Eye::left);
constexpr std::array<DhLink, kEyeChainLinks> kV2Right = make_chain(HeadVersion::v2, Eye::right);

void check_finite(std::span<const double> values, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument(std::string(what) + " encoder " + std::to_string(i) +
                                  " is not a finite number");
    }
  }
}

}  // namespace

const char* to_string(Eye eye) { return eye == Eye::left ? "left" : "right"; }

const std::array<DhLink, kEyeChainLinks>& eye_chain(HeadVersion version, Eye eye) {
  if (version == HeadVersion::v1) return eye == Eye::left ? kV1Left : kV1Right;
  return eye == Eye::left ? kV2Left : kV2Right;
}

Eigen::Isometry3d eye_chain_base() {
  Eigen::Matrix4d h0;
  h0 << 0, -1, 0, 0,  //
      0, 0, -1, 0,    //
      1, 0, 0, 0,     //
      0, 0, 0, 1;
  return Eigen::Isometry3d(h0);
}

Eigen::Isometry3d dh_transform(const DhLink& link, double q_rad) {
  const double theta = q_rad + link.offset;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(link.alpha), sa = std::sin(link.alpha);
  Eigen::Matrix4d m;
  m << ct, -st * ca, st * sa, link.a * ct,  //
      st, ct * ca, -ct * sa, link.a * st,   //
      0, sa, ca, link.d,                    //
      0, 0, 0, 1;
  return Eigen::Isometry3d(m);
}

Encoders Encoders::from(std::span<const double> torso_deg, std::span<const double> head_deg) {
  if (torso_deg.size() != 3) {
    throw std::invalid_argument("torso encoders: expected 3 values (yaw, roll, pitch), got " +
                                std::to_string(torso_deg.size()));
  }
  if (head_deg.size() != 6) {
    throw std::invalid_argument(
        "head encoders: expected 6 values (neck pitch, neck roll, neck yaw, eyes tilt, version, "
        "vergence), got " +
        std::to_string(head_deg.size()));
  }
  check_finite(torso_deg, "torso");
  check_finite(head_deg, "head");
  Encoders e;
  for (int i = 0; i < 3; ++i) e.torso_deg[i] = torso_deg[static_cast<std::size_t>(i)];
  for (int i = 0; i < 6; ++i) e.head_deg[i] = head_deg[static_cast<std::size_t>(i)];
  return e;
}

double eye_pan_deg(Eye eye, double version_deg, double vergence_deg) {
  return eye == Eye::left ? version_deg + vergence_deg / 2.0 : version_deg - vergence_deg / 2.0;
}

EyeJoints eye_joint_angles(const Encoders& encoders, Eye eye) {
  // Encoders built by hand (not through from()) are checked here too.
  check_finite({encoders.torso_deg.data(), 3}, "torso");
  check_finite({encoders.head_deg.data(), 6}, "head");
  const auto& t = encoders.torso_deg;
  const auto& h = encoders.head_deg;
  EyeJoints q_deg;
  q_deg << t[2], t[1], t[0],  // the torso port gives yaw, roll, pitch; the chain starts at pitch
      h[0], h[1], h[2], h[3], eye_pan_deg(eye, h[4], h[5]);
  return q_deg * kDeg;
}

EyeKinematics::EyeKinematics(HeadVersion version, LimitPolicy policy) : version_(version), policy_(policy) {}

Eigen::Isometry3d EyeKinematics::forward(Eye eye, const EyeJoints& q_rad) const {
  const auto& chain = eye_chain(version_, eye);
  Eigen::Isometry3d h = eye_chain_base();
  for (int i = 0; i < kEyeChainLinks; ++i) h = h * dh_transform(chain[static_cast<std::size_t>(i)], q_rad[i]);
  return h;
}

EyePoses EyeKinematics::eye_poses(const Encoders& encoders) const {
  EyePoses poses;
  for (const Eye eye : {Eye::left, Eye::right}) {
    const auto& chain = eye_chain(version_, eye);
    EyeJoints q = eye_joint_angles(encoders, eye);
    for (int i = 0; i < kEyeChainLinks; ++i) {
      const DhLink& link = chain[static_cast<std::size_t>(i)];
      const double deg = q[i] / kDeg;
      // A tiny tolerance so that a limit given exactly in degrees is not reported after the
      // degree/radian round trip.
      constexpr double kTolDeg = 1e-9;
      if (deg >= link.min_deg - kTolDeg && deg <= link.max_deg + kTolDeg) continue;
      const LimitViolation v{eye, i, deg, link.min_deg, link.max_deg};
      if (policy_ == LimitPolicy::reject) throw std::out_of_range(describe(v));
      if (policy_ == LimitPolicy::clamp) q[i] = (deg < link.min_deg ? link.min_deg : link.max_deg) * kDeg;
      poses.violations.push_back(v);
    }
    (eye == Eye::left ? poses.left : poses.right) = forward(eye, q);
  }
  return poses;
}

EyePoses EyeKinematics::eye_poses(std::span<const double> torso_deg, std::span<const double> head_deg) const {
  return eye_poses(Encoders::from(torso_deg, head_deg));
}

std::string describe(const LimitViolation& violation) {
  std::ostringstream os;
  os << eye_chain(HeadVersion::v1, violation.eye)[static_cast<std::size_t>(violation.link)].name << " of the "
     << to_string(violation.eye) << " eye: " << violation.value_deg << " deg outside [" << violation.min_deg
     << ", " << violation.max_deg << "]";
  return os.str();
}

}  // namespace icv::geometry
