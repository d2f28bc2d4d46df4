// The robot's motion in a simulated recording: the true joints of every frame (drawn within the
// joint limits, or scripted), and what the encoders report (offsets and noise added).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "icv/base/rng.hpp"
#include "icv/sim/scene.hpp"

namespace icv::sim {

// "neck pitch", ..., "vergence"; "torso yaw", "torso roll", "torso pitch".
extern const std::array<const char*, 6> kHeadJointNames;
extern const std::array<const char*, 3> kTorsoJointNames;

// The limits of each port joint: those of the chain's links (icub-facts.md), version in
// [-50, 50] and vergence in [0, 50]; the eye pans (version +- vergence / 2) are checked apart.
struct JointLimits {
  std::array<JointRange, 6> head;
  std::array<JointRange, 3> torso;
};
JointLimits joint_limits(geometry::HeadVersion version);

// Throws icv::InputError "WHERE: neck pitch -45 deg outside [-40, 30]" (or the eye pan's limit).
void check_joints(const Joints& joints, geometry::HeadVersion version, const std::string& where);

// A pose drawn uniformly from the ranges (redrawn until the eye pans are within their limits).
Joints sample_joints(const Motion& motion, geometry::HeadVersion version, icv::Rng& rng);

// The true joints of frames 0..frames-1.
std::vector<Joints> plan_motion(const Motion& motion, geometry::HeadVersion version, int frames,
                                std::uint64_t seed);

// What the encoders report at `frame`: truth + offset + Gaussian noise (seeded by seed and frame),
// rounded to the 6 decimals the recording carries, so that reading it back gives these values.
Joints reported_joints(const Joints& truth, const Noise& noise, std::uint64_t seed, int frame);

// A value as the recording prints it ("%.6f") and parses back.
double recorded_value(double v);

}  // namespace icv::sim
