// The iCub's eye chains (iKin iCubEye): torso + neck + eye, standard DH, for head versions 1 and 2,
// and the forward kinematics from encoder values to each eye's camera pose in the root frame.
//
// Root frame: x backward, y right, z up, metres. Camera frame: z is the optical axis, x points to
// the image's right, y down (the chain's end frame).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <vector>

namespace icv::geometry {

enum class HeadVersion { v1, v2 };  // v2: heads 2.0-2.9
enum class Eye { left, right };

const char* to_string(Eye eye);

// One link of a standard DH chain: A = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha).
struct DhLink {
  const char* name;  // "torso pitch", ..., "eye pan"
  double a;          // metres
  double d;          // metres
  double alpha;      // radians
  double offset;     // radians, added to the joint angle
  double min_deg;    // joint limits, degrees
  double max_deg;
};

inline constexpr int kEyeChainLinks = 8;  // torso pitch, roll, yaw; neck pitch, roll, yaw; eye tilt, pan
using EyeJoints = Eigen::Matrix<double, kEyeChainLinks, 1>;  // link angles in chain order, radians

// The DH table of one eye's chain.
const std::array<DhLink, kEyeChainLinks>& eye_chain(HeadVersion version, Eye eye);

// The base transform H0 (root frame <- frame of link 0), for heads before 3.0.
Eigen::Isometry3d eye_chain_base();

// The transform of one DH link for the joint angle q (radians).
Eigen::Isometry3d dh_transform(const DhLink& link, double q_rad);

// What happens to a link angle outside its limits.
enum class LimitPolicy {
  clamp,   // set to the nearest limit and report it (what iKin does)
  reject,  // throw std::out_of_range naming the joint
  ignore,  // use the angle as it is (e.g. to study encoder offsets)
};

// A link angle that was outside its limits.
struct LimitViolation {
  Eye eye;
  int link;          // index into eye_chain()
  double value_deg;  // as computed from the encoders
  double min_deg;
  double max_deg;
};

// Encoder values in degrees, as the iCub's state ports give them:
//   torso: yaw, roll, pitch (the chain takes them reversed);
//   head:  neck pitch, neck roll, neck yaw, eyes tilt, version, vergence.
struct Encoders {
  Eigen::Vector3d torso_deg = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> head_deg = Eigen::Matrix<double, 6, 1>::Zero();

  // Checks the lengths (3 and 6) and that every value is finite: std::invalid_argument otherwise.
  static Encoders from(std::span<const double> torso_deg, std::span<const double> head_deg);
};

// Left eye pan = version + vergence/2, right eye pan = version - vergence/2 (degrees).
double eye_pan_deg(Eye eye, double version_deg, double vergence_deg);

// The chain's 8 link angles (radians, chain order, before any limit handling) for one eye.
EyeJoints eye_joint_angles(const Encoders& encoders, Eye eye);

// Both eyes' camera poses (root <- camera) and the limits that were hit.
struct EyePoses {
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d right = Eigen::Isometry3d::Identity();
  std::vector<LimitViolation> violations;  // clamped (LimitPolicy::clamp) or ignored ones

  const Eigen::Isometry3d& operator[](Eye eye) const { return eye == Eye::left ? left : right; }
};

// The iCub head (both eye chains) of one version.
class EyeKinematics {
 public:
  explicit EyeKinematics(HeadVersion version, LimitPolicy policy = LimitPolicy::clamp);

  HeadVersion version() const { return version_; }
  LimitPolicy policy() const { return policy_; }

  // Camera pose (root <- camera) of one eye from its 8 link angles in radians, no limit handling.
  Eigen::Isometry3d forward(Eye eye, const EyeJoints& q_rad) const;

  // Both camera poses from the encoders, with the limits handled as the policy says.
  EyePoses eye_poses(const Encoders& encoders) const;
  // The same from raw vectors (checked as Encoders::from does).
  EyePoses eye_poses(std::span<const double> torso_deg, std::span<const double> head_deg) const;

 private:
  HeadVersion version_;
  LimitPolicy policy_;
};

// "eye pan of the left eye: 55 deg outside [-50, 50]"
std::string describe(const LimitViolation& violation);

}  // namespace icv::geometry
