#include "icv/localisation/folds.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "icv/base/error.hpp"

namespace icv::localisation {
namespace {

// Each distinct group id with its row count, in order of first appearance.
std::vector<std::pair<long, long>> group_sizes(const std::vector<long>& groups) {
  std::map<long, std::size_t> index;
  std::vector<std::pair<long, long>> sizes;
  for (long g : groups) {
    auto [it, fresh] = index.emplace(g, sizes.size());
    if (fresh) sizes.emplace_back(g, 0);
    ++sizes[it->second].second;
  }
  return sizes;
}

}  // namespace

std::vector<long> group_ids(const Eigen::MatrixXd& columns) {
  std::map<std::vector<double>, long> ids;
  std::vector<long> out;
  out.reserve(static_cast<std::size_t>(columns.rows()));
  for (Eigen::Index r = 0; r < columns.rows(); ++r) {
    std::vector<double> key(static_cast<std::size_t>(columns.cols()));
    for (Eigen::Index c = 0; c < columns.cols(); ++c) key[static_cast<std::size_t>(c)] = columns(r, c);
    auto [it, fresh] = ids.emplace(std::move(key), static_cast<long>(ids.size()));
    out.push_back(it->second);
  }
  return out;
}

std::vector<long> one_group_per_row(Eigen::Index rows) {
  std::vector<long> out(static_cast<std::size_t>(rows));
  std::iota(out.begin(), out.end(), 0L);
  return out;
}

std::vector<int> grouped_folds(const std::vector<long>& groups, int k, std::uint64_t seed) {
  auto sizes = group_sizes(groups);
  if (k < 2) throw icv::SettingError({icv::Setting{"cv"}, ": need at least 2 folds"});
  if (static_cast<long>(sizes.size()) < k) {
    throw icv::SettingError({icv::Setting{"cv"}, " " + std::to_string(k) + ": only " +
                                                     std::to_string(sizes.size()) +
                                                     " groups to deal into the folds"});
  }
  std::mt19937_64 rng(seed);
  std::shuffle(sizes.begin(), sizes.end(), rng);
  // Largest groups first, each to the fold with the fewest rows: folds of similar size.
  std::stable_sort(sizes.begin(), sizes.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<long> fill(static_cast<std::size_t>(k), 0);
  std::map<long, int> fold_of;
  for (const auto& [g, n] : sizes) {
    const auto f = static_cast<int>(std::min_element(fill.begin(), fill.end()) - fill.begin());
    fold_of[g] = f;
    fill[static_cast<std::size_t>(f)] += n;
  }
  std::vector<int> out;
  out.reserve(groups.size());
  for (long g : groups) out.push_back(fold_of[g]);
  return out;
}

std::vector<bool> grouped_holdout(const std::vector<long>& groups, double share, std::uint64_t seed) {
  auto sizes = group_sizes(groups);
  std::mt19937_64 rng(seed);
  std::shuffle(sizes.begin(), sizes.end(), rng);
  const auto wanted = static_cast<long>(std::lround(share * static_cast<double>(groups.size())));
  std::map<long, bool> held;
  long taken = 0;
  // Whole groups until about the share is held out; always leave at least one group to fit.
  for (std::size_t i = 0; i + 1 < sizes.size() && taken < wanted; ++i) {
    if (taken + sizes[i].second > wanted + wanted / 2 && taken > 0) continue;
    held[sizes[i].first] = true;
    taken += sizes[i].second;
  }
  std::vector<bool> out;
  out.reserve(groups.size());
  for (long g : groups) out.push_back(held.count(g) > 0);
  return out;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

nlohmann::json ErrorReport::to_json() const {
  nlohmann::json a = nlohmann::json::object();
  for (const auto& e : axes) a[e.name] = {{"mean", e.mean}, {"median", e.median}, {"p90", e.p90}};
  const long all = rows + missing;
  return {{"rows", rows},
          {"missing", missing},
          {"coverage", all > 0 ? static_cast<double>(rows) / static_cast<double>(all) : 0.0},
          {"abs_error", a}};
}

ErrorReport error_report(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth,
                         const std::vector<std::string>& names) {
  ErrorReport r;
  const Eigen::Index cols = truth.cols();
  std::vector<std::vector<double>> errs(static_cast<std::size_t>(cols) + (cols == 3 ? 1 : 0));
  for (Eigen::Index i = 0; i < truth.rows(); ++i) {
    if (!predicted.row(i).allFinite()) {
      ++r.missing;
      continue;
    }
    ++r.rows;
    const Eigen::RowVectorXd d = predicted.row(i) - truth.row(i);
    for (Eigen::Index c = 0; c < cols; ++c) errs[static_cast<std::size_t>(c)].push_back(std::abs(d(c)));
    if (cols == 3) errs[3].push_back(d.norm());
  }
  for (std::size_t c = 0; c < errs.size(); ++c) {
    const auto& e = errs[c];
    AxisErrors a;
    a.name = c < names.size() ? names[c] : "3d";
    a.mean =
        e.empty() ? std::nan("") : std::accumulate(e.begin(), e.end(), 0.0) / static_cast<double>(e.size());
    a.median = quantile(e, 0.5);
    a.p90 = quantile(e, 0.9);
    r.axes.push_back(a);
  }
  return r;
}

}  // namespace icv::localisation
