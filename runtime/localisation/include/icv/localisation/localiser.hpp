// Localisers that map a row (blob centres in both eyes, the robot's encoders) to a 3D position in
// the teacher's frame, and their grouped cross-validation:
//   geometric: triangulation through the iCub's kinematics and cameras, then the similarity
//              transform (root frame -> teacher frame) fitted on the training rows;
//   ann:       a feed-forward network on the chosen input columns;
//   krr:       RBF kernel ridge regression on the chosen input columns (krr.hpp);
//   hybrid:    the geometric estimate plus a learner (networks, kernel ridge or the average of
//              both: `Residual`) that learns only its residual, from the input columns and the
//              geometric estimate.
// Every row with a blob in both eyes gets a position: where the rays do not meet within the working
// range (parallel or diverging eyes, behind the cameras, too near or far), the geometric estimate is
// their closest approach clamped to that range, and the hybrid answers with a learner fitted on the
// raw inputs instead; `Source` says which gave each position.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "icv/geometry/calibration.hpp"
#include "icv/geometry/kinematics.hpp"
#include "icv/localisation/csv.hpp"
#include "icv/localisation/folds.hpp"
#include "icv/localisation/krr.hpp"
#include "icv/localisation/mlp.hpp"
#include "icv/localisation/refine.hpp"
#include "icv/localisation/rigid.hpp"

namespace icv::localisation {

enum class Method { geometric, ann, krr, hybrid };
const char* to_string(Method m);
Method method_from_string(const std::string& name);  // throws icv::InputError

// The hybrid's residual learner: the network ensemble, kernel ridge, or the mean of the two.
enum class Residual { ann, krr, both };
const char* to_string(Residual r);
Residual residual_from_string(const std::string& name);  // throws icv::InputError

// Where a row's position came from.
//   triangulated: the rays meet in front of both eyes, within the working range (geometric);
//   clamped:      they do not (parallel, diverging, behind the cameras, out of the range): the point
//                 at the range clamped into the working range along their mean direction (geometric);
//   hybrid:       triangulated, plus the learned residual;
//   learned:      a learner on the raw inputs (ann, krr, and the hybrid's fallback);
//   none:         no position (a pixel the camera model cannot turn into a ray; an old model).
enum class Source { none, triangulated, clamped, hybrid, learned };
const char* to_string(Source s);

// What the geometric part needs: the head, the cameras, and which columns hold what.
struct GeometrySpec {
  geometry::HeadVersion head_version = geometry::HeadVersion::v1;
  std::optional<geometry::StereoCalibration> cameras;  // at the blob centres' resolution
  std::vector<std::string> left_px{"img1_cx_px", "img1_cy_px"};
  std::vector<std::string> right_px{"img2_cx_px", "img2_cy_px"};
  std::vector<std::string> head{"head0_neck_pitch_deg", "head1_neck_roll_deg",    "head2_neck_yaw_deg",
                                "head3_eyes_tilt_deg",  "head4_eyes_version_deg", "head5_eyes_vergence_deg"};
  std::vector<std::string> torso{"torso0_yaw_deg", "torso1_roll_deg", "torso2_pitch_deg"};
  double target_units_per_metre = 1000.0;  // the targets are in mm; the geometry works in metres
  bool fit_scale = true;                   // Umeyama's scale in the root -> teacher transform
  bool refine = false;                     // fit encoder offsets and eye misalignment too (refine.hpp)
  GeometryCorrection correction;           // applied before triangulating (fitted when refine)
  // Distances from the eyes (the midpoint of the camera centres), metres, that positions are clamped
  // to; set by training (the training targets' span, widened by 10%); absent in models written
  // before it (their rows whose rays do not meet get no position).
  std::optional<std::pair<double, double>> working_range_m;

  nlohmann::json to_json() const;
  static GeometrySpec from_json(const nlohmann::json& j, const std::string& what);
  static GeometrySpec from_json(const icv::JsonValue& j);
};

struct LocaliserSpec {
  Method method = Method::ann;
  std::vector<std::string> inputs;   // network inputs (ann, hybrid)
  std::vector<std::string> targets;  // 3 for geometric and hybrid
  TrainOptions training;
  int ensemble = 1;                   // networks trained with different seeds; their predictions are averaged
  Residual residual = Residual::ann;  // hybrid only
  KrrOptions krr;                     // krr, and hybrid with a krr or both residual
  GeometrySpec geometry;              // ann: only its column names (which columns are blob centres, encoders)
  // The blob centres' resolution (0: unknown): a user of the model scales its pixels to it.
  int image_width = 0, image_height = 0;
};

// Each row's triangulated blob in the robot's root frame, in target units (n x 3); a NaN row where
// the two rays do not meet in front of the eyes. Throws icv::InputError for missing columns,
// NaN values or encoders the chain cannot take.
Eigen::MatrixXd triangulate_rows(const Table& table, const GeometrySpec& g);

// Each row's rays in the root frame, target units: `point` where they meet in front of both eyes
// (NaN elsewhere, as triangulate_rows), `origin` the midpoint of the camera centres, `direction`
// (unit) towards `point` or, where they do not meet, the mean of the two rays' directions, and
// `inverse_range` 1 / the distance along it (negative when the rays' closest approach is behind the
// eyes, 0 when they are parallel). NaN rows where a pixel has no ray.
struct RowRays {
  Eigen::MatrixXd point, origin, direction;
  Eigen::VectorXd inverse_range;
};
RowRays cast_rows(const Table& table, const GeometrySpec& g);

// The geometric position of every row with rays: `point` where the range is within
// [min_range, max_range] (target units) and the rays meet, else the range clamped into it along
// `direction` (diverging and parallel rays: max_range).
struct GeometricEstimate {
  Eigen::MatrixXd point;       // n x 3, root frame, target units
  std::vector<Source> source;  // triangulated, clamped or none
};
GeometricEstimate clamp_to_range(const RowRays& rays, double min_range, double max_range);

// Fits g.correction and the transform to the rows' targets (n x 3) by Levenberg-Marquardt, starting
// from no correction; returns the fitted transform and sets g.correction.
RigidTransform refine_geometry(const Table& table, GeometrySpec& g, const Eigen::MatrixXd& targets);

class Localiser {
 public:
  // Trains on every row of the table. `groups` (one id a row, or empty) keeps target positions
  // together in the early-stopping split.
  static Localiser train(const Table& table, const LocaliserSpec& spec, const std::vector<long>& groups);
  // One row of target values a table row, and where each came from; a NaN row (Source::none) only
  // where a pixel has no ray, or, for a model without a working range, the rays do not meet.
  struct Prediction {
    Eigen::MatrixXd values;
    std::vector<Source> source;
  };
  Prediction predict_rows(const Table& table) const;
  Eigen::MatrixXd predict(const Table& table) const { return predict_rows(table).values; }

  Method method() const { return spec_.method; }
  const LocaliserSpec& spec() const { return spec_; }
  const RigidTransform& transform() const { return transform_; }
  const std::vector<KernelRidge>& kernel_ridge() const { return kernel_ridge_; }
  // Training rows whose rays do not meet within the working range: the geometric method clamps
  // them, the hybrid fits its residual without them (its fallback learner covers them).
  long triangulation_failures() const { return failures_; }
  // False for a hybrid trained where the rays of fewer than 3 rows met: it is its fallback alone.
  bool has_residual() const {
    return spec_.method != Method::hybrid || !networks_.empty() || !kernel_ridge_.empty();
  }

  nlohmann::json to_json() const;
  static Localiser from_json(const nlohmann::json& j, const std::string& what);
  static Localiser from_json(const icv::JsonValue& j);

 private:
  LocaliserSpec spec_;
  RigidTransform transform_;
  std::vector<Mlp> networks_;
  std::vector<KernelRidge> kernel_ridge_;  // none or one
  // The hybrid's fallback: the same kind of learner on the raw inputs, for rows not triangulated.
  std::vector<Mlp> fallback_networks_;
  std::vector<KernelRidge> fallback_kernel_ridge_;
  long failures_ = 0;
};

struct CvResult {
  Method method;
  ErrorReport report;
  Eigen::MatrixXd predictions;  // out-of-fold, one row per table row
  std::vector<Source> sources;  // of each row's prediction
};

// K-fold cross-validation on the given folds (grouped_folds): each fold predicted by a localiser
// trained on the other folds.
CvResult cross_validate(const Table& table, const LocaliserSpec& spec, const std::vector<long>& groups,
                        const std::vector<int>& folds);

}  // namespace icv::localisation
