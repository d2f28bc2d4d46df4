// A small feed-forward network (multi-layer perceptron) in Eigen: tanh or ReLU hidden layers, a
// linear output layer, squared-error loss with L2 weight decay, trained by mini-batch Adam with
// early stopping on a held-out share. Inputs and targets are normalised (zero mean, unit standard
// deviation) from the training rows; the network stores its normalisation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// Complete, not declared: Normaliser::from_json has a json and a JsonValue overload, and a json
// argument must not try converting itself to an incomplete type.
#include "icv/base/json_reader.hpp"

namespace icv::localisation {

enum class Activation { tanh, relu };
const char* to_string(Activation a);
Activation activation_from_string(const std::string& name);  // throws icv::InputError

// Per-column affine normalisation z = (x - mean) / scale.
struct Normaliser {
  Eigen::RowVectorXd mean;
  Eigen::RowVectorXd scale;  // 1 for constant columns, so they map to 0 rather than to inf

  static Normaliser fit(const Eigen::MatrixXd& x);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
  Eigen::MatrixXd invert(const Eigen::MatrixXd& z) const;
  nlohmann::json to_json() const;
  static Normaliser from_json(const nlohmann::json& j);
  static Normaliser from_json(const icv::JsonValue& j);
};

struct TrainOptions {
  std::vector<int> hidden{32, 32};
  Activation activation = Activation::tanh;
  double l2 = 1e-4;             // weight decay on the normalised scale
  double learning_rate = 3e-3;  // Adam's step
  int epochs = 1500;
  int batch = 32;                  // 0: full batch
  double validation_share = 0.15;  // held out for early stopping; 0 turns early stopping off
  int patience = 150;              // epochs without a better validation loss before stopping
  std::uint64_t seed = 1;
};

struct TrainReport {
  int epochs_run = 0;
  int best_epoch = 0;
  double train_loss = 0.0;       // mean squared error, normalised units, at the best epoch
  double validation_loss = 0.0;  // the same on the held-out share (0 without one)
};

class Mlp {
 public:
  Mlp() = default;

  // Trains on rows x (inputs) -> y (targets). `groups` (one id a row, or empty for one group a
  // row) keeps all rows of a group on the same side of the early-stopping split. Deterministic for
  // a seed.
  TrainReport train(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const std::vector<long>& groups,
                    const TrainOptions& options);
  // Predictions in target units, one row per input row.
  Eigen::MatrixXd predict(const Eigen::MatrixXd& x) const;

  Eigen::Index inputs() const { return in_norm_.mean.size(); }
  Eigen::Index outputs() const { return out_norm_.mean.size(); }
  Activation activation() const { return activation_; }

  nlohmann::json to_json() const;
  // Throws icv::InputError (prefixed with `what`) when the JSON is not such a network.
  static Mlp from_json(const nlohmann::json& j, const std::string& what);
  static Mlp from_json(const icv::JsonValue& j);

 private:
  struct Layer {
    Eigen::MatrixXd w;  // out x in
    Eigen::VectorXd b;
  };
  Eigen::MatrixXd forward_normalised(const Eigen::MatrixXd& z_in) const;  // columns are samples

  std::vector<Layer> layers_;
  Activation activation_ = Activation::tanh;
  Normaliser in_norm_;
  Normaliser out_norm_;
};

}  // namespace icv::localisation
