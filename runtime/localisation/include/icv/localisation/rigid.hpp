// The similarity or rigid transform that best maps one point set onto another in the least-squares
// sense (Kabsch; Umeyama 1991 with the scale).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace icv {
class JsonValue;
}

namespace icv::localisation {

struct RigidTransform {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (rotation * p) + translation; }
  // Applies to every row of an n x 3 matrix.
  Eigen::MatrixXd apply_rows(const Eigen::MatrixXd& points) const;
  nlohmann::json to_json() const;
  static RigidTransform from_json(const nlohmann::json& j, const std::string& what);
  static RigidTransform from_json(const icv::JsonValue& j);
};

// dst ~ scale * R * src + t over the rows (n x 3 each, n >= 3 points not on one line). With
// `with_scale` false the scale stays 1 (Kabsch). R is a proper rotation (det +1). Throws
// icv::InputError for fewer than 3 rows or differing shapes.
RigidTransform fit_rigid(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, bool with_scale);

// The same, refitted `rounds` times on the rows whose residual is at most `cut` times the median
// residual of the previous fit: a few wild triangulations (rays nearly parallel) do not drag it.
RigidTransform fit_rigid_trimmed(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, bool with_scale,
                                 int rounds = 2, double cut = 3.0);

}  // namespace icv::localisation
