#include "icv/localisation/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "icv/base/error.hpp"
#include "icv/base/json_reader.hpp"
#include "icv/localisation/folds.hpp"

namespace icv::localisation {
namespace {

using Json = nlohmann::json;

// Far above any network icv-learn-loc trains; the arrays' own lengths bound what is allocated.
constexpr std::size_t kMaxJsonMatrixSide = std::size_t{1} << 20;

Json matrix_to_json(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

Eigen::MatrixXd matrix_from_json(const icv::JsonValue& j) {
  const auto rows = j.elements(1, kMaxJsonMatrixSide);
  const std::size_t cols = rows[0].size(1, kMaxJsonMatrixSide);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto row = rows[r].elements(cols, cols);
    for (std::size_t c = 0; c < cols; ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c].number();
  }
  return m;
}

Eigen::RowVectorXd row_from_json(const icv::JsonValue& j) {
  const auto elements = j.elements(1, kMaxJsonMatrixSide);
  Eigen::RowVectorXd v(static_cast<Eigen::Index>(elements.size()));
  for (std::size_t i = 0; i < elements.size(); ++i) v(static_cast<Eigen::Index>(i)) = elements[i].number();
  return v;
}

Json row_to_json(const Eigen::RowVectorXd& v) {
  return Json(std::vector<double>(v.data(), v.data() + v.size()));
}

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), m.cols());
  for (std::size_t i = 0; i < idx.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(idx[i]);
  return out;
}

// Adam's moment estimates for one parameter array.
struct Moments {
  Eigen::MatrixXd m, v;
};

void adam_step(Eigen::MatrixXd& param, const Eigen::MatrixXd& grad, Moments& mo, double lr, int t) {
  constexpr double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  mo.m = b1 * mo.m + (1.0 - b1) * grad;
  mo.v = b2 * mo.v + (1.0 - b2) * grad.cwiseProduct(grad);
  const double c1 = 1.0 - std::pow(b1, t), c2 = 1.0 - std::pow(b2, t);
  param.array() -= lr * (mo.m.array() / c1) / ((mo.v.array() / c2).sqrt() + eps);
}

void check_training(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const TrainOptions& o) {
  if (x.rows() != y.rows() || x.rows() == 0)
    throw icv::InputError("training: no rows, or inputs and targets differ in rows");
  if (o.epochs < 1 || o.learning_rate <= 0.0 || o.l2 < 0.0 || o.batch < 0 || o.validation_share < 0.0 ||
      o.validation_share >= 1.0) {
    throw icv::InputError(
        "training: epochs >= 1, learning rate > 0, l2 >= 0, batch >= 0 and a validation share in [0, 1)");
  }
  for (int h : o.hidden) {
    if (h < 1) throw icv::InputError("training: hidden layer sizes must be positive");
  }
}

// The early-stopping split of the rows, by whole groups (none held out without a validation share).
void split_rows(const std::vector<long>& groups, Eigen::Index rows, const TrainOptions& o,
                std::vector<Eigen::Index>& fit_rows, std::vector<Eigen::Index>& val_rows) {
  const std::vector<bool> held = o.validation_share > 0.0
                                     ? grouped_holdout(groups, o.validation_share, o.seed + 1)
                                     : std::vector<bool>(static_cast<std::size_t>(rows), false);
  for (Eigen::Index r = 0; r < rows; ++r)
    (held[static_cast<std::size_t>(r)] ? val_rows : fit_rows).push_back(r);
  if (fit_rows.empty()) fit_rows.swap(val_rows);
}

// The widths of the layers' inputs, then of the output.
std::vector<int> layer_sizes(Eigen::Index inputs, const std::vector<int>& hidden, Eigen::Index outputs) {
  std::vector<int> sizes{static_cast<int>(inputs)};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(static_cast<int>(outputs));
  return sizes;
}

// Adam's moments at zero for every layer's weights and biases.
template <class Layers>
void zero_moments(const Layers& layers, std::vector<Moments>& mw, std::vector<Moments>& mb) {
  for (const auto& l : layers) {
    mw.push_back(
        {Eigen::MatrixXd::Zero(l.w.rows(), l.w.cols()), Eigen::MatrixXd::Zero(l.w.rows(), l.w.cols())});
    mb.push_back({Eigen::MatrixXd::Zero(l.b.size(), 1), Eigen::MatrixXd::Zero(l.b.size(), 1)});
  }
}

}  // namespace

const char* to_string(Activation a) { return a == Activation::tanh ? "tanh" : "relu"; }

Activation activation_from_string(const std::string& name) {
  if (name == "tanh") return Activation::tanh;
  if (name == "relu") return Activation::relu;
  throw icv::InputError("activation '" + name + "': expected tanh or relu");
}

Normaliser Normaliser::fit(const Eigen::MatrixXd& x) {
  Normaliser n;
  n.mean = x.colwise().mean();
  n.scale.resize(x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double var = (x.col(c).array() - n.mean(c)).square().mean();
    const double sd = std::sqrt(var);
    n.scale(c) = sd > 1e-12 * std::max(1.0, std::abs(n.mean(c))) ? sd : 1.0;
  }
  return n;
}

Eigen::MatrixXd Normaliser::apply(const Eigen::MatrixXd& x) const {
  return (x.rowwise() - mean).array().rowwise() / scale.array();
}

Eigen::MatrixXd Normaliser::invert(const Eigen::MatrixXd& z) const {
  return (z.array().rowwise() * scale.array()).matrix().rowwise() + mean;
}

Json Normaliser::to_json() const { return {{"mean", row_to_json(mean)}, {"scale", row_to_json(scale)}}; }

Normaliser Normaliser::from_json(const Json& j) { return from_json(icv::JsonValue(j, "normaliser")); }

Normaliser Normaliser::from_json(const icv::JsonValue& j) {
  Normaliser n;
  n.mean = row_from_json(j["mean"]);
  n.scale = row_from_json(j["scale"]);
  if (n.mean.size() != n.scale.size() || (n.scale.array() <= 0.0).any())
    j.fail("mean and scale differ in length or a scale is not positive");
  return n;
}

Eigen::MatrixXd Mlp::forward_normalised(const Eigen::MatrixXd& z_in) const {
  Eigen::MatrixXd a = z_in;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    Eigen::MatrixXd z = (layers_[l].w * a).colwise() + layers_[l].b;
    if (l + 1 < layers_.size()) {
      a = activation_ == Activation::tanh ? Eigen::MatrixXd(z.array().tanh())
                                          : Eigen::MatrixXd(z.cwiseMax(0.0));
    } else {
      a = std::move(z);
    }
  }
  return a;
}

TrainReport Mlp::train(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const std::vector<long>& groups_in,
                       const TrainOptions& o) {
  check_training(x, y, o);
  const std::vector<long> groups = groups_in.empty() ? one_group_per_row(x.rows()) : groups_in;
  std::mt19937_64 rng(o.seed);
  activation_ = o.activation;

  // Early-stopping split, by whole groups; the normalisation comes from the fitting rows.
  std::vector<Eigen::Index> fit_rows, val_rows;
  split_rows(groups, x.rows(), o, fit_rows, val_rows);
  const Eigen::MatrixXd xf = rows_of(x, fit_rows), yf = rows_of(y, fit_rows);
  in_norm_ = Normaliser::fit(xf);
  out_norm_ = Normaliser::fit(yf);
  const Eigen::MatrixXd zx = in_norm_.apply(xf).transpose(), zy = out_norm_.apply(yf).transpose();
  Eigen::MatrixXd vx, vy;
  if (!val_rows.empty()) {
    vx = in_norm_.apply(rows_of(x, val_rows)).transpose();
    vy = out_norm_.apply(rows_of(y, val_rows)).transpose();
  }

  // Glorot-uniform weights, zero biases.
  layers_.clear();
  const std::vector<int> sizes = layer_sizes(x.cols(), o.hidden, y.cols());
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    const double limit = std::sqrt(6.0 / (sizes[l] + sizes[l + 1]));
    std::uniform_real_distribution<double> u(-limit, limit);
    Layer layer{Eigen::MatrixXd(sizes[l + 1], sizes[l]), Eigen::VectorXd::Zero(sizes[l + 1])};
    for (Eigen::Index i = 0; i < layer.w.size(); ++i) layer.w.data()[i] = u(rng);
    layers_.push_back(std::move(layer));
  }
  std::vector<Moments> mw, mb;
  zero_moments(layers_, mw, mb);

  const Eigen::Index n = zx.cols();
  const Eigen::Index batch = o.batch == 0 ? n : std::min<Eigen::Index>(o.batch, n);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  auto mse = [&](const Eigen::MatrixXd& in, const Eigen::MatrixXd& out) {
    return (forward_normalised(in) - out).squaredNorm() / static_cast<double>(out.size());
  };

  TrainReport report;
  std::vector<Layer> best = layers_;
  double best_loss = std::numeric_limits<double>::infinity();
  int step = 0;
  const std::size_t depth = layers_.size();
  std::vector<Eigen::MatrixXd> acts(depth + 1), pre(depth);
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    for (Eigen::Index start = 0; start < n; start += batch) {
      const Eigen::Index m = std::min(batch, n - start);
      acts[0].resize(zx.rows(), m);
      Eigen::MatrixXd target(zy.rows(), m);
      for (Eigen::Index i = 0; i < m; ++i) {
        acts[0].col(i) = zx.col(order[static_cast<std::size_t>(start + i)]);
        target.col(i) = zy.col(order[static_cast<std::size_t>(start + i)]);
      }
      for (std::size_t l = 0; l < depth; ++l) {
        pre[l] = (layers_[l].w * acts[l]).colwise() + layers_[l].b;
        if (l + 1 < depth) {
          acts[l + 1] = activation_ == Activation::tanh ? Eigen::MatrixXd(pre[l].array().tanh())
                                                        : Eigen::MatrixXd(pre[l].cwiseMax(0.0));
        } else {
          acts[l + 1] = pre[l];
        }
      }
      // Loss: mean over samples of the squared error summed over outputs, halved; plus l2/2 |W|^2.
      Eigen::MatrixXd delta = (acts[depth] - target) / static_cast<double>(m);
      ++step;
      for (std::size_t l = depth; l-- > 0;) {
        const Eigen::MatrixXd gw = delta * acts[l].transpose() + o.l2 * layers_[l].w;
        const Eigen::MatrixXd gb = delta.rowwise().sum();
        if (l > 0) {
          Eigen::MatrixXd back = layers_[l].w.transpose() * delta;
          if (activation_ == Activation::tanh) {
            delta = back.array() * (1.0 - acts[l].array().square());
          } else {
            delta = back.array() * (pre[l - 1].array() > 0.0).cast<double>();
          }
        }
        adam_step(layers_[l].w, gw, mw[l], o.learning_rate, step);
        Eigen::MatrixXd b = layers_[l].b;
        adam_step(b, gb, mb[l], o.learning_rate, step);
        layers_[l].b = b.col(0);
      }
    }
    report.epochs_run = epoch;
    const double loss = val_rows.empty() ? mse(zx, zy) : mse(vx, vy);
    if (loss < best_loss) {
      best_loss = loss;
      best = layers_;
      report.best_epoch = epoch;
    } else if (!val_rows.empty() && epoch - report.best_epoch >= o.patience) {
      break;
    }
  }
  layers_ = std::move(best);
  report.train_loss = mse(zx, zy);
  report.validation_loss = val_rows.empty() ? 0.0 : mse(vx, vy);
  return report;
}

Eigen::MatrixXd Mlp::predict(const Eigen::MatrixXd& x) const {
  if (x.cols() != inputs()) {
    throw icv::InputError("network: expected " + std::to_string(inputs()) + " inputs, got " +
                          std::to_string(x.cols()));
  }
  return out_norm_.invert(forward_normalised(in_norm_.apply(x).transpose()).transpose());
}

Json Mlp::to_json() const {
  Json layers = Json::array();
  for (const auto& l : layers_) {
    layers.push_back({{"weights", matrix_to_json(l.w)}, {"bias", row_to_json(l.b.transpose())}});
  }
  return {{"activation", to_string(activation_)},
          {"input_normaliser", in_norm_.to_json()},
          {"target_normaliser", out_norm_.to_json()},
          {"layers", layers}};
}

Mlp Mlp::from_json(const Json& j, const std::string& what) { return from_json(icv::JsonValue(j, what)); }

Mlp Mlp::from_json(const icv::JsonValue& j) {
  Mlp m;
  const auto layers = j["layers"].elements(1, kMaxJsonMatrixSide);
  if (const auto activation = j.find("activation")) {
    try {
      m.activation_ = activation_from_string(activation->string());
    } catch (const icv::InputError& e) {
      activation->fail(e.what());
    }
  }
  m.in_norm_ = Normaliser::from_json(j["input_normaliser"]);
  m.out_norm_ = Normaliser::from_json(j["target_normaliser"]);
  Eigen::Index width = m.in_norm_.mean.size();
  for (const icv::JsonValue& l : layers) {
    Layer layer{matrix_from_json(l["weights"]), row_from_json(l["bias"]).transpose()};
    if (layer.w.cols() != width || layer.b.size() != layer.w.rows()) l.fail("layer sizes do not chain");
    width = layer.w.rows();
    m.layers_.push_back(std::move(layer));
  }
  if (width != m.out_norm_.mean.size()) j["layers"].fail("the last layer does not match the targets");
  return m;
}

}  // namespace icv::localisation
