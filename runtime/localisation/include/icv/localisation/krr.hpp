// Kernel ridge regression with a Gaussian (RBF) kernel, in Eigen: a smooth non-parametric learner
// for small taught sets (hundreds of rows), where a network's result depends on its size, seed and
// early stopping. Inputs are normalised (zero mean, unit standard deviation) from the training rows
// and the targets centred; each target gets its own length scale and ridge, chosen from a grid by
// grouped inner cross-validation on the training rows only (a target position held out whole), on
// the mean absolute error. The final fit uses a Huber loss by default (KrrOptions::huber).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "icv/localisation/mlp.hpp"

namespace icv::localisation {

// iso: one length scale for every input, from the grid by inner cross-validation. ard (automatic
// relevance determination): then a multiplier of that length scale for each group of inputs
// (input_groups), by a coordinate search on the same grouped inner cross-validation.
enum class KrrKernel { iso, ard };

struct KrrOptions {
  // Length scales of k(a, b) = exp(-|a - b|^2 / (2 l^2 d)) on the normalised inputs (d of them, so
  // 1 means one standard deviation on every input), and ridges (the noise-to-signal ratio added to
  // the kernel's unit diagonal). With one value each, no inner cross-validation is run.
  std::vector<double> length_scales{0.25, 0.35, 0.5, 0.7, 1.0, 1.4};
  std::vector<double> ridges{1e-3, 1e-2, 3e-2, 0.1, 0.3};
  int inner_folds = 5;  // grouped; fewer when there are fewer groups
  // The final fit's loss: Huber (robust, by reweighting) or squared. The inner cross-validation
  // always fits the squared loss (one solve serves every target) and scores the absolute error.
  bool huber = true;
  std::uint64_t seed = 1;
  KrrKernel kernel = KrrKernel::iso;
  // ard: one id an input; inputs with one id share a length scale multiplier. Empty: one a column.
  std::vector<int> input_groups;
};

const char* to_string(KrrKernel k);
KrrKernel krr_kernel_from_string(const std::string& name);  // throws icv::InputError

struct KrrChoice {
  double length_scale = 0.0;
  double ridge = 0.0;
  double inner_mae = 0.0;  // mean absolute error of the choice in the inner folds (0 if none run)
  // ard: one length scale per input, k(a, b) = exp(-1/2 sum_i ((a_i - b_i) / l_i)^2) (the
  // isotropic kernel has l_i = length_scale sqrt(d)); empty for the isotropic kernel.
  std::vector<double> length_scales;
};

class KernelRidge {
 public:
  // Trains on rows x -> y; `groups` (one id a row, or empty for one group a row) keeps the rows of
  // a group in one inner fold. Throws icv::InputError for empty, mismatched or non-finite data
  // or bad options. Deterministic for a seed.
  std::vector<KrrChoice> train(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                               const std::vector<long>& groups, const KrrOptions& options);
  Eigen::MatrixXd predict(const Eigen::MatrixXd& x) const;  // one row per input row

  Eigen::Index inputs() const { return in_norm_.mean.size(); }
  Eigen::Index outputs() const { return y_mean_.size(); }
  const std::vector<KrrChoice>& choices() const { return choices_; }

  nlohmann::json to_json() const;
  // Throws icv::InputError (prefixed with `what`) when the JSON is not such a model.
  static KernelRidge from_json(const nlohmann::json& j, const std::string& what);
  static KernelRidge from_json(const icv::JsonValue& j);

 private:
  Normaliser in_norm_;
  Eigen::RowVectorXd y_mean_;
  Eigen::MatrixXd centres_;  // the normalised training inputs, one row each
  Eigen::MatrixXd alpha_;    // dual weights, one column per target
  std::vector<KrrChoice> choices_;
  bool huber_ = true;
};

}  // namespace icv::localisation
