#include "icv/localisation/krr.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpip/dataset.hpp"
#include "icv/localisation/folds.hpp"

namespace icv::localisation {
namespace {

using Json = nlohmann::json;

// Squared Euclidean distances between the rows of a and those of b.
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::VectorXd na = a.rowwise().squaredNorm(), nb = b.rowwise().squaredNorm();
  Eigen::MatrixXd d = (-2.0 * a * b.transpose()).colwise() + na;
  d.rowwise() += nb.transpose();
  return d.cwiseMax(0.0);  // rounding can make a distance slightly negative
}

Eigen::MatrixXd kernel(const Eigen::MatrixXd& d2, double length_scale, Eigen::Index dims) {
  const double s = 2.0 * length_scale * length_scale * static_cast<double>(std::max<Eigen::Index>(dims, 1));
  return (-d2.array() / s).exp().matrix();
}

Eigen::MatrixXd block(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows,
                      const std::vector<Eigen::Index>& cols) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < cols.size(); ++j)
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m(rows[i], cols[j]);
  }
  return out;
}

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), m.cols());
  for (std::size_t i = 0; i < idx.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(idx[i]);
  return out;
}

// Dual weights of the ridge system (K + ridge I) alpha = y.
Eigen::MatrixXd solve(Eigen::MatrixXd k, double ridge, const Eigen::MatrixXd& y) {
  k.diagonal().array() += ridge;
  return k.llt().solve(y);
}

// Huber loss by iteratively reweighted least squares: minimising sum w_i (y_i - f_i)^2 + ridge |f|^2
// gives (K + ridge W^-1) alpha = y. A row whose residual is beyond delta (1.345 robust standard
// deviations, from the median absolute residual) gets the weight delta / |r|, so a few wild rows
// (a blob mistaken in one eye) do not bend the fit for their neighbours.
Eigen::VectorXd huber_refit(const Eigen::MatrixXd& k, double ridge, const Eigen::VectorXd& y,
                            Eigen::VectorXd alpha) {
  constexpr int kIterations = 4;
  for (int it = 0; it < kIterations; ++it) {
    const Eigen::VectorXd r = y - k * alpha;
    const Eigen::VectorXd a = r.cwiseAbs();
    const double delta = 1.345 * 1.4826 * quantile(std::vector<double>(a.data(), a.data() + a.size()), 0.5);
    if (!(delta > 0.0)) break;
    Eigen::MatrixXd kw = k;
    kw.diagonal().array() += ridge * (a.array() / delta).max(1.0);
    alpha = kw.llt().solve(y);
  }
  return alpha;
}

Json numbers(const Eigen::MatrixXd& m) {
  return Json(std::vector<double>(m.data(), m.data() + m.size()));  // column-major
}

Eigen::MatrixXd numbers_from(const Json& j, Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != rows * cols)
    throw cgpip::InputError(what + ": expected " + std::to_string(rows * cols) + " numbers");
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows * cols; ++i) {
    const Json& v = j[static_cast<std::size_t>(i)];
    if (!v.is_number()) throw cgpip::InputError(what + ": not a number");
    m.data()[i] = v.get<double>();
  }
  return m;
}

}  // namespace

std::vector<KrrChoice> KernelRidge::train(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                                          const std::vector<long>& groups, const KrrOptions& o) {
  if (x.rows() < 2 || y.rows() != x.rows() || x.cols() < 1 || y.cols() < 1)
    throw cgpip::InputError("kernel ridge: need at least 2 rows of inputs and targets, the same number");
  if (!x.allFinite() || !y.allFinite()) throw cgpip::InputError("kernel ridge: inputs or targets not finite");
  if (!groups.empty() && static_cast<Eigen::Index>(groups.size()) != x.rows())
    throw cgpip::InputError("kernel ridge: one group id a row expected");
  if (o.length_scales.empty() || o.ridges.empty())
    throw cgpip::InputError("--krr-length-scales, --krr-ridges: give at least one value each");
  for (double l : o.length_scales) {
    if (!(l > 0.0) || !std::isfinite(l)) throw cgpip::InputError("--krr-length-scales: must be > 0");
  }
  for (double r : o.ridges) {
    if (!(r > 0.0) || !std::isfinite(r)) throw cgpip::InputError("--krr-ridges: must be > 0");
  }
  huber_ = o.huber;
  in_norm_ = Normaliser::fit(x);
  centres_ = in_norm_.apply(x);
  y_mean_ = y.colwise().mean();
  const Eigen::Index n = x.rows(), d = x.cols(), m = y.cols();
  const Eigen::MatrixXd d2 = squared_distances(centres_, centres_);
  choices_.assign(static_cast<std::size_t>(m), KrrChoice{o.length_scales[0], o.ridges[0], 0.0});

  const std::vector<long> g = groups.empty() ? one_group_per_row(n) : groups;
  long distinct = 0;
  {
    std::vector<long> seen(g);
    std::sort(seen.begin(), seen.end());
    distinct = std::unique(seen.begin(), seen.end()) - seen.begin();
  }
  const int k = static_cast<int>(std::min<long>(o.inner_folds, distinct));
  const bool search = (o.length_scales.size() > 1 || o.ridges.size() > 1) && k >= 2;
  if (search) {
    const std::vector<int> folds = grouped_folds(g, k, o.seed);
    std::vector<std::vector<Eigen::Index>> train_rows(static_cast<std::size_t>(k)),
        test_rows(static_cast<std::size_t>(k));
    for (Eigen::Index r = 0; r < n; ++r) {
      for (int f = 0; f < k; ++f)
        (f == folds[static_cast<std::size_t>(r)] ? test_rows : train_rows)[f].push_back(r);
    }
    // err(l, r) per target: the summed absolute error over every held-out row.
    const auto nl = o.length_scales.size(), nr = o.ridges.size();
    std::vector<Eigen::RowVectorXd> err(nl * nr, Eigen::RowVectorXd::Zero(m));
    for (std::size_t li = 0; li < nl; ++li) {
      const Eigen::MatrixXd kern = kernel(d2, o.length_scales[li], d);
      for (int f = 0; f < k; ++f) {
        const auto& tr = train_rows[static_cast<std::size_t>(f)];
        const auto& te = test_rows[static_cast<std::size_t>(f)];
        const Eigen::MatrixXd ktr = block(kern, tr, tr), kte = block(kern, te, tr);
        const Eigen::MatrixXd ytr = rows_of(y, tr), yte = rows_of(y, te);
        const Eigen::RowVectorXd mean = ytr.colwise().mean();
        const Eigen::MatrixXd centred = ytr.rowwise() - mean;
        for (std::size_t ri = 0; ri < nr; ++ri) {
          const Eigen::MatrixXd p = (kte * solve(ktr, o.ridges[ri], centred)).rowwise() + mean;
          err[li * nr + ri] += (p - yte).cwiseAbs().colwise().sum();
        }
      }
    }
    for (Eigen::Index t = 0; t < m; ++t) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t li = 0; li < nl; ++li) {
        for (std::size_t ri = 0; ri < nr; ++ri) {
          const double e = err[li * nr + ri](t) / static_cast<double>(n);
          if (e < best) {
            best = e;
            choices_[static_cast<std::size_t>(t)] = {o.length_scales[li], o.ridges[ri], e};
          }
        }
      }
    }
  }
  // The final weights on every row, one solve for each distinct choice.
  alpha_.resize(n, m);
  const Eigen::MatrixXd centred = y.rowwise() - y_mean_;
  for (Eigen::Index t = 0; t < m; ++t) {
    const KrrChoice& c = choices_[static_cast<std::size_t>(t)];
    const Eigen::MatrixXd kern = kernel(d2, c.length_scale, d);
    alpha_.col(t) = solve(kern, c.ridge, centred.col(t));
    if (o.huber) alpha_.col(t) = huber_refit(kern, c.ridge, centred.col(t), alpha_.col(t));
  }
  return choices_;
}

Eigen::MatrixXd KernelRidge::predict(const Eigen::MatrixXd& x) const {
  if (x.cols() != inputs()) {
    throw cgpip::InputError("kernel ridge: " + std::to_string(x.cols()) + " input columns, the model has " +
                            std::to_string(inputs()));
  }
  const Eigen::MatrixXd d2 = squared_distances(in_norm_.apply(x), centres_);
  Eigen::MatrixXd out(x.rows(), outputs());
  for (Eigen::Index t = 0; t < outputs(); ++t) {
    const KrrChoice& c = choices_[static_cast<std::size_t>(t)];
    out.col(t) = (kernel(d2, c.length_scale, inputs()) * alpha_.col(t)).array() + y_mean_(t);
  }
  return out;
}

Json KernelRidge::to_json() const {
  Json choices = Json::array();
  for (const auto& c : choices_)
    choices.push_back({{"length_scale", c.length_scale}, {"ridge", c.ridge}, {"inner_mae", c.inner_mae}});
  return {{"kernel", "rbf"},
          {"loss", huber_ ? "huber" : "squared"},
          {"rows", centres_.rows()},
          {"inputs", inputs()},
          {"outputs", outputs()},
          {"input_normaliser", in_norm_.to_json()},
          {"target_mean", numbers(y_mean_)},
          {"choices", choices},
          {"centres", numbers(centres_)},
          {"alpha", numbers(alpha_)}};
}

KernelRidge KernelRidge::from_json(const Json& j, const std::string& what) {
  const std::string w = what + ": kernel ridge";
  try {
    if (!j.is_object() || j.value("kernel", std::string()) != "rbf")
      throw cgpip::InputError(w + ": no rbf kernel");
    KernelRidge k;
    k.huber_ = j.value("loss", std::string("squared")) == "huber";
    const auto rows = j.at("rows").get<Eigen::Index>(), in = j.at("inputs").get<Eigen::Index>(),
               out = j.at("outputs").get<Eigen::Index>();
    if (rows < 1 || in < 1 || out < 1) throw cgpip::InputError(w + ": empty");
    k.in_norm_ = Normaliser::from_json(j.at("input_normaliser"));
    if (k.in_norm_.mean.size() != in || k.in_norm_.scale.size() != in)
      throw cgpip::InputError(w + ": the normaliser does not match the inputs");
    k.y_mean_ = numbers_from(j.at("target_mean"), 1, out, w);
    k.centres_ = numbers_from(j.at("centres"), rows, in, w);
    k.alpha_ = numbers_from(j.at("alpha"), rows, out, w);
    const Json& ch = j.at("choices");
    if (!ch.is_array() || static_cast<Eigen::Index>(ch.size()) != out)
      throw cgpip::InputError(w + ": one choice a target expected");
    for (const auto& c : ch) {
      KrrChoice kc{c.at("length_scale").get<double>(), c.at("ridge").get<double>(),
                   c.value("inner_mae", 0.0)};
      if (!(kc.length_scale > 0.0)) throw cgpip::InputError(w + ": length scale must be > 0");
      k.choices_.push_back(kc);
    }
    return k;
  } catch (const Json::exception& e) {
    throw cgpip::InputError(w + ": " + e.what());
  }
}

}  // namespace icv::localisation
