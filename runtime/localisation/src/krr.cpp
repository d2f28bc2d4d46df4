#include "icv/localisation/krr.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "icv/base/error.hpp"
#include "icv/base/json_reader.hpp"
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

Eigen::MatrixXd ard_kernel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const std::vector<double>& scales) {
  const Eigen::ArrayXd inv =
      Eigen::Map<const Eigen::ArrayXd>(scales.data(), static_cast<Eigen::Index>(scales.size())).inverse();
  const Eigen::MatrixXd sa = (a.array().rowwise() * inv.transpose()).matrix();
  const Eigen::MatrixXd sb = (b.array().rowwise() * inv.transpose()).matrix();
  return (-0.5 * squared_distances(sa, sb).array()).exp().matrix();
}

// The kernel of a choice between the rows of a and those of b.
Eigen::MatrixXd kernel_of(const KrrChoice& c, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (!c.length_scales.empty()) return ard_kernel(a, b, c.length_scales);
  return kernel(squared_distances(a, b), c.length_scale, a.cols());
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

struct InnerFolds {
  std::vector<std::vector<Eigen::Index>> train, test;
};

// The summed absolute inner-fold error of one target under a kernel, at the best of the ridges.
double inner_error(const Eigen::MatrixXd& kern, const Eigen::VectorXd& y, const InnerFolds& folds,
                   const std::vector<double>& ridges, double& best_ridge) {
  std::vector<double> err(ridges.size(), 0.0);
  for (std::size_t f = 0; f < folds.train.size(); ++f) {
    const auto& tr = folds.train[f];
    const auto& te = folds.test[f];
    const Eigen::MatrixXd ktr = block(kern, tr, tr), kte = block(kern, te, tr);
    const Eigen::MatrixXd ytr = rows_of(y, tr), yte = rows_of(y, te);
    const double mean = ytr.mean();
    const Eigen::MatrixXd centred = ytr.array() - mean;
    for (std::size_t ri = 0; ri < ridges.size(); ++ri)
      err[ri] += ((kte * solve(ktr, ridges[ri], centred)).array() + mean - yte.array()).abs().sum();
  }
  const auto best = std::min_element(err.begin(), err.end());
  best_ridge = ridges[static_cast<std::size_t>(best - err.begin())];
  return *best;
}

// Automatic relevance determination by coordinate search: from the isotropic choice, each group of
// inputs in turn has its length scale doubled or halved (and again, while that helps) when that
// lowers the grouped inner cross-validation error (the ridge re-chosen from the grid each time),
// until a sweep over the groups changes nothing. The inner folds hold target positions out whole,
// as the outer ones do, so an input that only helps to recognise a training position is not
// rewarded; the multipliers are bounded (1/8 to 64: at 64 an input is as good as switched off).
void ard_search(const Eigen::MatrixXd& centres, const Eigen::VectorXd& y, const InnerFolds& folds,
                const std::vector<int>& input_groups, const std::vector<double>& ridges, KrrChoice& c) {
  constexpr int kMaxSweeps = 4;
  constexpr double kMinMultiplier = 0.125, kMaxMultiplier = 64.0, kGain = 1e-3;
  const auto d = static_cast<std::size_t>(centres.cols());
  const double base = c.length_scale * std::sqrt(static_cast<double>(d));
  std::vector<int> ids(input_groups);
  if (ids.empty()) {
    for (std::size_t i = 0; i < d; ++i) ids.push_back(static_cast<int>(i));
  }
  std::vector<int> distinct(ids);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::vector<double> mult(distinct.size(), 1.0);
  auto scales_of = [&](const std::vector<double>& m) {
    std::vector<double> out(d);
    for (std::size_t i = 0; i < d; ++i) {
      const auto g = std::lower_bound(distinct.begin(), distinct.end(), ids[i]) - distinct.begin();
      out[i] = base * m[static_cast<std::size_t>(g)];
    }
    return out;
  };
  KrrChoice trial = c;
  trial.length_scales = scales_of(mult);
  double ridge = c.ridge;
  double best = inner_error(kernel_of(trial, centres, centres), y, folds, ridges, ridge);
  c.ridge = ridge;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool moved = false;
    for (std::size_t g = 0; g < mult.size(); ++g) {
      for (double factor : {2.0, 0.5}) {
        bool improved = true, any = false;
        while (improved) {
          improved = false;
          std::vector<double> m = mult;
          m[g] *= factor;
          if (m[g] < kMinMultiplier || m[g] > kMaxMultiplier) break;
          trial.length_scales = scales_of(m);
          const double e = inner_error(kernel_of(trial, centres, centres), y, folds, ridges, ridge);
          if (e < best * (1.0 - kGain)) {
            best = e;
            mult = m;
            c.ridge = ridge;
            improved = any = moved = true;
          }
        }
        if (any) break;  // doubling helped: do not try halving straight back
      }
    }
    if (!moved) break;
  }
  c.length_scales = scales_of(mult);
  c.inner_mae = best / static_cast<double>(y.size());
}

Json numbers(const Eigen::MatrixXd& m) {
  return Json(std::vector<double>(m.data(), m.data() + m.size()));  // column-major
}

Eigen::MatrixXd numbers_from(const icv::JsonValue& j, Eigen::Index rows, Eigen::Index cols) {
  const auto n = static_cast<std::size_t>(rows * cols);
  const auto values = j.elements(n, n);
  Eigen::MatrixXd m(rows, cols);
  for (std::size_t i = 0; i < n; ++i) m.data()[i] = values[i].number();
  return m;
}

}  // namespace

const char* to_string(KrrKernel k) { return k == KrrKernel::ard ? "ard" : "iso"; }

KrrKernel krr_kernel_from_string(const std::string& name) {
  if (name == "iso") return KrrKernel::iso;
  if (name == "ard") return KrrKernel::ard;
  throw icv::SettingError({icv::Setting{"krr_kernel"}, " '" + name + "': expected iso or ard"});
}

std::vector<KrrChoice> KernelRidge::train(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y,
                                          const std::vector<long>& groups, const KrrOptions& o) {
  if (x.rows() < 2 || y.rows() != x.rows() || x.cols() < 1 || y.cols() < 1)
    throw icv::InputError("kernel ridge: need at least 2 rows of inputs and targets, the same number");
  if (!x.allFinite() || !y.allFinite()) throw icv::InputError("kernel ridge: inputs or targets not finite");
  if (!groups.empty() && static_cast<Eigen::Index>(groups.size()) != x.rows())
    throw icv::InputError("kernel ridge: one group id a row expected");
  if (o.length_scales.empty() || o.ridges.empty())
    throw icv::SettingError({icv::Setting{"krr_length_scales"}, ", ", icv::Setting{"krr_ridges"},
                             ": give at least one value each"});
  for (double l : o.length_scales) {
    if (!(l > 0.0) || !std::isfinite(l))
      throw icv::SettingError({icv::Setting{"krr_length_scales"}, ": must be > 0"});
  }
  for (double r : o.ridges) {
    if (!(r > 0.0) || !std::isfinite(r))
      throw icv::SettingError({icv::Setting{"krr_ridges"}, ": must be > 0"});
  }
  const bool ard = o.kernel == KrrKernel::ard;
  if (ard && !o.input_groups.empty() && static_cast<Eigen::Index>(o.input_groups.size()) != x.cols())
    throw icv::InputError("kernel ridge: one relevance group an input expected");
  huber_ = o.huber;
  in_norm_ = Normaliser::fit(x);
  centres_ = in_norm_.apply(x);
  y_mean_ = y.colwise().mean();
  const Eigen::Index n = x.rows(), d = x.cols(), m = y.cols();
  const Eigen::MatrixXd d2 = squared_distances(centres_, centres_);
  choices_.assign(static_cast<std::size_t>(m), KrrChoice{o.length_scales[0], o.ridges[0], 0.0, {}});

  const std::vector<long> g = groups.empty() ? one_group_per_row(n) : groups;
  long distinct = 0;
  {
    std::vector<long> seen(g);
    std::sort(seen.begin(), seen.end());
    distinct = std::unique(seen.begin(), seen.end()) - seen.begin();
  }
  const int k = static_cast<int>(std::min<long>(o.inner_folds, distinct));
  const bool search = (o.length_scales.size() > 1 || o.ridges.size() > 1) && k >= 2;
  InnerFolds inner;
  if (k >= 2) {
    const std::vector<int> folds = grouped_folds(g, k, o.seed);
    inner.train.resize(static_cast<std::size_t>(k));
    inner.test.resize(static_cast<std::size_t>(k));
    for (Eigen::Index r = 0; r < n; ++r) {
      for (int f = 0; f < k; ++f)
        (f == folds[static_cast<std::size_t>(r)] ? inner.test : inner.train)[static_cast<std::size_t>(f)]
            .push_back(r);
    }
  }
  const auto& train_rows = inner.train;
  const auto& test_rows = inner.test;
  if (search) {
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
            choices_[static_cast<std::size_t>(t)] = {o.length_scales[li], o.ridges[ri], e, {}};
          }
        }
      }
    }
  }
  if (ard && k >= 2) {
    for (Eigen::Index t = 0; t < m; ++t)
      ard_search(centres_, y.col(t), inner, o.input_groups, o.ridges, choices_[static_cast<std::size_t>(t)]);
  }
  // The final weights on every row, one solve for each distinct choice.
  alpha_.resize(n, m);
  const Eigen::MatrixXd centred = y.rowwise() - y_mean_;
  for (Eigen::Index t = 0; t < m; ++t) {
    const KrrChoice& c = choices_[static_cast<std::size_t>(t)];
    const Eigen::MatrixXd kern =
        c.length_scales.empty() ? kernel(d2, c.length_scale, d) : kernel_of(c, centres_, centres_);
    alpha_.col(t) = solve(kern, c.ridge, centred.col(t));
    if (o.huber) alpha_.col(t) = huber_refit(kern, c.ridge, centred.col(t), alpha_.col(t));
  }
  return choices_;
}

Eigen::MatrixXd KernelRidge::predict(const Eigen::MatrixXd& x) const {
  if (x.cols() != inputs()) {
    throw icv::InputError("kernel ridge: " + std::to_string(x.cols()) + " input columns, the model has " +
                          std::to_string(inputs()));
  }
  const Eigen::MatrixXd xn = in_norm_.apply(x);
  const Eigen::MatrixXd d2 = squared_distances(xn, centres_);
  Eigen::MatrixXd out(x.rows(), outputs());
  for (Eigen::Index t = 0; t < outputs(); ++t) {
    const KrrChoice& c = choices_[static_cast<std::size_t>(t)];
    const Eigen::MatrixXd kern =
        c.length_scales.empty() ? kernel(d2, c.length_scale, inputs()) : kernel_of(c, xn, centres_);
    out.col(t) = (kern * alpha_.col(t)).array() + y_mean_(t);
  }
  return out;
}

Json KernelRidge::to_json() const {
  Json choices = Json::array();
  bool ard = false;
  for (const auto& c : choices_) {
    Json cj{{"length_scale", c.length_scale}, {"ridge", c.ridge}, {"inner_mae", c.inner_mae}};
    if (!c.length_scales.empty()) {
      cj["length_scales"] = c.length_scales;
      ard = true;
    }
    choices.push_back(std::move(cj));
  }
  // "rbf-ard", not "rbf": a reader that knows only one length scale a target rejects the model.
  return {{"kernel", ard ? "rbf-ard" : "rbf"},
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
  return from_json(icv::JsonValue(j, what + ": kernel ridge"));
}

KernelRidge KernelRidge::from_json(const icv::JsonValue& j) {
  const std::string kind = j.raw().is_object() ? j.optional<std::string>("kernel", "") : std::string();
  if (kind != "rbf" && kind != "rbf-ard") j.fail("no rbf kernel");
  KernelRidge k;
  k.huber_ = j.optional<std::string>("loss", "squared") == "huber";
  // Each count is the length of an array below, so the arrays bound them; the limit keeps the
  // products rows * inputs from overflowing before that check.
  constexpr Eigen::Index kMax = Eigen::Index{1} << 24;
  const auto rows = j.require<Eigen::Index>("rows", 1, kMax), in = j.require<Eigen::Index>("inputs", 1, 4096),
             out = j.require<Eigen::Index>("outputs", 1, 4096);
  const icv::JsonValue norm = j["input_normaliser"];
  k.in_norm_ = Normaliser::from_json(norm);
  if (k.in_norm_.mean.size() != in || k.in_norm_.scale.size() != in)
    norm.fail("the normaliser does not match the inputs");
  k.y_mean_ = numbers_from(j["target_mean"], 1, out);
  k.centres_ = numbers_from(j["centres"], rows, in);
  k.alpha_ = numbers_from(j["alpha"], rows, out);
  const auto choices = j["choices"].elements(static_cast<std::size_t>(out), static_cast<std::size_t>(out));
  for (const icv::JsonValue& c : choices) {
    KrrChoice kc;
    kc.length_scale = c.require<double>("length_scale");
    kc.ridge = c.require<double>("ridge");
    kc.inner_mae = c.optional<double>("inner_mae", 0.0);
    if (!(kc.length_scale > 0.0)) c["length_scale"].fail("length scale must be > 0");
    if (kind == "rbf-ard") {
      const icv::JsonValue scales = c["length_scales"];
      for (const icv::JsonValue& l :
           scales.elements(static_cast<std::size_t>(in), static_cast<std::size_t>(in))) {
        kc.length_scales.push_back(l.number());
        if (!(kc.length_scales.back() > 0.0)) l.fail("length scale must be > 0");
      }
    }
    k.choices_.push_back(kc);
  }
  return k;
}

}  // namespace icv::localisation
