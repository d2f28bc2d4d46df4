#include "icv/sim/motion.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "icv/base/error.hpp"
#include "icv/sim/raycast.hpp"

namespace icv::sim {

namespace geo = icv::geometry;

const std::array<const char*, 6> kHeadJointNames{"neck pitch", "neck roll", "neck yaw",
                                                 "eyes tilt",  "version",   "vergence"};
const std::array<const char*, 3> kTorsoJointNames{"torso yaw", "torso roll", "torso pitch"};

namespace {

// The chain link of each head port joint (0-3), and of each torso port joint (reversed order).
constexpr std::array<int, 4> kHeadLink{3, 4, 5, 6};
constexpr std::array<int, 3> kTorsoLink{2, 1, 0};

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double lerp(double a, double b, double w) { return a + (b - a) * w; }

}  // namespace

JointLimits joint_limits(geo::HeadVersion version) {
  const auto& chain = geo::eye_chain(version, geo::Eye::left);
  JointLimits limits;
  for (std::size_t k = 0; k < kHeadLink.size(); ++k) {
    const auto& link = chain[static_cast<std::size_t>(kHeadLink[k])];
    limits.head[k] = {link.min_deg, link.max_deg};
  }
  limits.head[4] = {-50.0, 50.0};
  limits.head[5] = {0.0, 50.0};
  for (std::size_t k = 0; k < kTorsoLink.size(); ++k) {
    const auto& link = chain[static_cast<std::size_t>(kTorsoLink[k])];
    limits.torso[k] = {link.min_deg, link.max_deg};
  }
  return limits;
}

void check_joints(const Joints& joints, geo::HeadVersion version, const std::string& where) {
  const JointLimits limits = joint_limits(version);
  const auto check = [&](const char* name, double v, const JointRange& r) {
    if (!std::isfinite(v) || v < r.min || v > r.max) {
      throw icv::InputError(where + ": " + name + " " + number(v) + " deg outside [" + number(r.min) + ", " +
                            number(r.max) + "]");
    }
  };
  for (int k = 0; k < 6; ++k)
    check(kHeadJointNames[static_cast<std::size_t>(k)], joints.head[k],
          limits.head[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 3; ++k)
    check(kTorsoJointNames[static_cast<std::size_t>(k)], joints.torso[k],
          limits.torso[static_cast<std::size_t>(k)]);
  const auto& pan = geo::eye_chain(version, geo::Eye::left)[7];
  for (const auto eye : {geo::Eye::left, geo::Eye::right}) {
    const double p = geo::eye_pan_deg(eye, joints.head[4], joints.head[5]);
    if (p < pan.min_deg || p > pan.max_deg) {
      throw icv::InputError(where + ": eye pan of the " + geo::to_string(eye) +
                            " eye (version +- vergence/2) " + number(p) + " deg outside [" +
                            number(pan.min_deg) + ", " + number(pan.max_deg) + "]");
    }
  }
}

Joints sample_joints(const Motion& motion, geo::HeadVersion version, icv::Rng& rng) {
  const auto& pan = geo::eye_chain(version, geo::Eye::left)[7];
  for (;;) {
    Joints j;
    for (int k = 0; k < 6; ++k) {
      const auto& r = motion.head[static_cast<std::size_t>(k)];
      j.head[k] = rng.uniform(r.min, r.max);
    }
    for (int k = 0; k < 3; ++k) {
      const auto& r = motion.torso[static_cast<std::size_t>(k)];
      j.torso[k] = rng.uniform(r.min, r.max);
    }
    // validate() has checked that the ranges allow some pose (both pans at version 0 fit).
    const double left = geo::eye_pan_deg(geo::Eye::left, j.head[4], j.head[5]);
    const double right = geo::eye_pan_deg(geo::Eye::right, j.head[4], j.head[5]);
    if (left >= pan.min_deg && left <= pan.max_deg && right >= pan.min_deg && right <= pan.max_deg) return j;
  }
}

std::vector<Joints> plan_motion(const Motion& motion, geo::HeadVersion version, int frames,
                                std::uint64_t seed) {
  std::vector<Motion::Key> keys = motion.keys;
  if (motion.mode == Motion::Mode::random) {
    keys.clear();
    icv::Rng rng(hash_combine(seed, 0x6d6f74696f6eULL));  // "motion"
    for (int f = 0;; f += motion.keyframe_every) {
      keys.push_back({f, sample_joints(motion, version, rng)});
      if (f >= frames - 1) break;
    }
  }
  std::vector<Joints> out(static_cast<std::size_t>(frames));
  std::size_t k = 0;
  for (int f = 0; f < frames; ++f) {
    while (k + 1 < keys.size() && keys[k + 1].frame <= f) ++k;
    Joints& j = out[static_cast<std::size_t>(f)];
    if (f <= keys[k].frame || k + 1 == keys.size()) {
      j = keys[k].joints;
      continue;
    }
    const Motion::Key& a = keys[k];
    const Motion::Key& b = keys[k + 1];
    const double w = static_cast<double>(f - a.frame) / (b.frame - a.frame);
    for (int i = 0; i < 6; ++i) j.head[i] = lerp(a.joints.head[i], b.joints.head[i], w);
    for (int i = 0; i < 3; ++i) j.torso[i] = lerp(a.joints.torso[i], b.joints.torso[i], w);
  }
  return out;
}

double recorded_value(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6f", v);
  return std::strtod(buffer, nullptr);
}

Joints reported_joints(const Joints& truth, const Noise& noise, std::uint64_t seed, int frame) {
  const std::uint64_t base =
      hash_combine(hash_combine(seed, 0x656e636f646572ULL), static_cast<std::uint64_t>(frame));
  Joints r;
  for (int k = 0; k < 6; ++k) {
    const double n =
        noise.encoder_sigma_deg > 0
            ? noise.encoder_sigma_deg * hash_normal(hash_combine(base, static_cast<std::uint64_t>(k)))
            : 0.0;
    r.head[k] = recorded_value(truth.head[k] + noise.head_offset_deg[static_cast<std::size_t>(k)] + n);
  }
  for (int k = 0; k < 3; ++k) {
    const double n =
        noise.encoder_sigma_deg > 0
            ? noise.encoder_sigma_deg * hash_normal(hash_combine(base, static_cast<std::uint64_t>(6 + k)))
            : 0.0;
    r.torso[k] = recorded_value(truth.torso[k] + noise.torso_offset_deg[static_cast<std::size_t>(k)] + n);
  }
  return r;
}

}  // namespace icv::sim
