// The world model: every localised object as a record (name, position, both bounding boxes, time),
// smoothed over frames. Observations arrive in time order (icv-run's sinks write in frame order).
//
// Smoothing is exponential in time, not in frames, so that a dropped frame does not change how
// fast the estimate follows: alpha = 1 - exp(-dt / time_constant). An observation farther than
// `gate_m` from the estimate is held back as an outlier (one bad blob must not throw the object
// across the table); when `reacquire` outliers in a row agree with each other, the object has moved
// and the estimate jumps to them. An object not seen for `forget_s` is lost; seen again, it starts
// afresh.
#pragma once

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace icv::world {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;  // pixels, top-left corner and size
  friend bool operator==(const Box&, const Box&) = default;
};

struct Observation {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // metres
  std::string frame = "root";                          // the frame of reference ("root", "model")
  std::optional<Box> left, right;
  double time = 0.0;  // seconds: the frame's timestamp
};

struct Options {
  double time_constant_s = 0.1;
  double gate_m = 0.08;
  int reacquire = 3;
  double forget_s = 1.0;
};

struct ObjectState {
  std::string name;
  std::string frame;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // the smoothed estimate
  Eigen::Vector3d observed = Eigen::Vector3d::Zero();  // the last accepted observation
  std::optional<Box> left, right;                      // of the last accepted observation
  double first_seen = 0.0, last_seen = 0.0;
  long observations = 0;  // accepted
  long rejected = 0;      // outliers held back and dropped
  bool lost = false;
};

enum class Update {
  created,     // first seen, or seen again after being lost
  updated,     // accepted and smoothed in
  outlier,     // held back: too far from the estimate
  reacquired,  // several outliers agreed: the estimate jumped to them
};
const char* to_string(Update u);

class WorldModel {
 public:
  // Throws std::invalid_argument for a non-positive time constant, gate or forget time, or
  // reacquire < 1.
  explicit WorldModel(Options options = {});

  Update observe(const Observation& o);
  // Objects not seen since `now - forget_s` become lost; returns their names (each once).
  std::vector<std::string> expire(double now);

  const ObjectState* find(const std::string& name) const;  // nullptr when never seen
  const std::map<std::string, ObjectState>& objects() const { return objects_; }
  const Options& options() const { return options_; }

 private:
  struct Pending {
    std::vector<Observation> outliers;  // consecutive, not yet accepted
  };
  Options options_;
  std::map<std::string, ObjectState> objects_;
  std::map<std::string, Pending> pending_;
};

// The record as JSON: {"name", "frame", "position": [x,y,z], "observed": [...], "left_box":
// [x,y,w,h] or null, "right_box", "first_seen", "last_seen", "observations", "rejected", "lost"}.
nlohmann::json to_json(const ObjectState& s);

}  // namespace icv::world
