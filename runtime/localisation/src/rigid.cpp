#include "icv/localisation/rigid.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <vector>

#include "icv/base/error.hpp"
#include "icv/base/json_reader.hpp"
#include "icv/localisation/folds.hpp"

namespace icv::localisation {

Eigen::MatrixXd RigidTransform::apply_rows(const Eigen::MatrixXd& points) const {
  return ((scale * points * rotation.transpose()).rowwise() + translation.transpose());
}

nlohmann::json RigidTransform::to_json() const {
  nlohmann::json r = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) r.push_back({rotation(i, 0), rotation(i, 1), rotation(i, 2)});
  return {
      {"scale", scale}, {"rotation", r}, {"translation", {translation(0), translation(1), translation(2)}}};
}

RigidTransform RigidTransform::from_json(const nlohmann::json& j, const std::string& what) {
  return from_json(icv::JsonValue(j, what));
}

RigidTransform RigidTransform::from_json(const icv::JsonValue& j) {
  RigidTransform t;
  t.scale = j.require<double>("scale");
  const icv::JsonValue translation = j["translation"], rotation = j["rotation"];
  translation.size(3, 3);
  rotation.size(3, 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    t.translation(e) = translation[i].number();
    const icv::JsonValue row = rotation[i];
    row.size(3, 3);
    for (std::size_t k = 0; k < 3; ++k) t.rotation(e, static_cast<Eigen::Index>(k)) = row[k].number();
  }
  return t;
}

RigidTransform fit_rigid(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, bool with_scale) {
  if (src.rows() != dst.rows() || src.cols() != 3 || dst.cols() != 3 || src.rows() < 3) {
    throw icv::InputError("rigid fit: need at least 3 matching 3D points");
  }
  const Eigen::RowVector3d ms = src.colwise().mean(), md = dst.colwise().mean();
  const Eigen::MatrixXd a = src.rowwise() - ms, b = dst.rowwise() - md;
  const auto n = static_cast<double>(src.rows());
  const Eigen::Matrix3d cov = b.transpose() * a / n;  // dst x src
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  // A reflection would fit mirrored data better; a rotation it must be.
  const Eigen::Matrix3d uv = svd.matrixU() * svd.matrixV().transpose();
  if (uv.determinant() < 0.0) s(2) = -1.0;
  RigidTransform t;
  t.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  if (with_scale) {
    const double var = a.squaredNorm() / n;
    t.scale = var > 0.0 ? svd.singularValues().dot(s) / var : 1.0;
  }
  t.translation = md.transpose() - t.scale * t.rotation * ms.transpose();
  return t;
}

RigidTransform fit_rigid_trimmed(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, bool with_scale,
                                 int rounds, double cut) {
  RigidTransform t = fit_rigid(src, dst, with_scale);
  for (int round = 0; round < rounds; ++round) {
    const Eigen::VectorXd res = (t.apply_rows(src) - dst).rowwise().norm();
    const double limit = cut * quantile(std::vector<double>(res.data(), res.data() + res.size()), 0.5);
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < res.size(); ++i) {
      if (res(i) <= limit) keep.push_back(i);
    }
    if (keep.size() < 3 || keep.size() == static_cast<std::size_t>(res.size())) break;
    Eigen::MatrixXd s(static_cast<Eigen::Index>(keep.size()), 3),
        d(static_cast<Eigen::Index>(keep.size()), 3);
    for (std::size_t i = 0; i < keep.size(); ++i) {
      s.row(static_cast<Eigen::Index>(i)) = src.row(keep[i]);
      d.row(static_cast<Eigen::Index>(i)) = dst.row(keep[i]);
    }
    t = fit_rigid(s, d, with_scale);
  }
  return t;
}

}  // namespace icv::localisation
