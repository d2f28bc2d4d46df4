#include "icv/world/world_model.hpp"

#include <cmath>
#include <stdexcept>

namespace icv::world {

const char* to_string(Update u) {
  switch (u) {
    case Update::created:
      return "created";
    case Update::updated:
      return "updated";
    case Update::outlier:
      return "outlier";
    case Update::reacquired:
      return "reacquired";
  }
  return "?";
}

WorldModel::WorldModel(Options options) : options_(options) {
  if (!(options_.time_constant_s > 0) || !(options_.gate_m > 0) || !(options_.forget_s > 0) ||
      options_.reacquire < 1) {
    throw std::invalid_argument(
        "world model: time constant, gate and forget time must be positive, reacquire >= 1");
  }
}

namespace {

void accept(ObjectState& s, const Observation& o) {
  s.observed = o.position;
  s.left = o.left;
  s.right = o.right;
  s.last_seen = o.time;
  s.frame = o.frame;
  ++s.observations;
}

ObjectState fresh(const Observation& o) {
  ObjectState s;
  s.name = o.name;
  s.position = o.position;
  s.first_seen = o.time;
  accept(s, o);
  return s;
}

}  // namespace

Update WorldModel::observe(const Observation& o) {
  auto it = objects_.find(o.name);
  Pending& pending = pending_[o.name];
  if (it == objects_.end() || it->second.lost || it->second.frame != o.frame) {
    const long rejected = it == objects_.end() ? 0 : it->second.rejected;
    objects_[o.name] = fresh(o);
    objects_[o.name].rejected = rejected;
    pending.outliers.clear();
    return Update::created;
  }
  ObjectState& s = it->second;
  if ((o.position - s.position).norm() > options_.gate_m) {
    // Outliers count as a move only when they agree with each other.
    if (!pending.outliers.empty() &&
        (o.position - pending.outliers.back().position).norm() > options_.gate_m) {
      s.rejected += static_cast<long>(pending.outliers.size());
      pending.outliers.clear();
    }
    pending.outliers.push_back(o);
    if (static_cast<int>(pending.outliers.size()) < options_.reacquire) return Update::outlier;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pending.outliers) mean += p.position;
    s.position = mean / static_cast<double>(pending.outliers.size());
    for (const auto& p : pending.outliers) accept(s, p);
    pending.outliers.clear();
    return Update::reacquired;
  }
  s.rejected += static_cast<long>(pending.outliers.size());
  pending.outliers.clear();
  // At least a millisecond: two eyes' frames of one instant still move the estimate a little.
  const double dt = std::max(o.time - s.last_seen, 1e-3);
  const double alpha = 1.0 - std::exp(-dt / options_.time_constant_s);
  s.position += alpha * (o.position - s.position);
  accept(s, o);
  return Update::updated;
}

std::vector<std::string> WorldModel::expire(double now) {
  std::vector<std::string> lost;
  for (auto& [name, s] : objects_) {
    if (!s.lost && now - s.last_seen > options_.forget_s) {
      s.lost = true;
      s.rejected += static_cast<long>(pending_[name].outliers.size());
      pending_[name].outliers.clear();
      lost.push_back(name);
    }
  }
  return lost;
}

const ObjectState* WorldModel::find(const std::string& name) const {
  const auto it = objects_.find(name);
  return it == objects_.end() ? nullptr : &it->second;
}

nlohmann::json to_json(const ObjectState& s) {
  const auto box = [](const std::optional<Box>& b) -> nlohmann::json {
    if (!b) return nullptr;
    return {b->x, b->y, b->w, b->h};
  };
  return {{"name", s.name},
          {"frame", s.frame},
          {"position", {s.position.x(), s.position.y(), s.position.z()}},
          {"observed", {s.observed.x(), s.observed.y(), s.observed.z()}},
          {"left_box", box(s.left)},
          {"right_box", box(s.right)},
          {"first_seen", s.first_seen},
          {"last_seen", s.last_seen},
          {"observations", s.observations},
          {"rejected", s.rejected},
          {"lost", s.lost}};
}

}  // namespace icv::world
