// Grouped splits (every row of one group on the same side: a target position seen in training is
// never scored) and the error figures of a localiser.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace icv::localisation {

// Group ids from one or more columns: rows with equal values in all of them share an id (0, 1, ...
// in order of first appearance).
std::vector<long> group_ids(const Eigen::MatrixXd& columns);
// One group a row (no --group).
std::vector<long> one_group_per_row(Eigen::Index rows);

// The fold (0..k-1) of each row: groups are shuffled with the seed and dealt, largest first, to the
// fold with the fewest rows so far. Throws icv::InputError when there are fewer groups than folds.
std::vector<int> grouped_folds(const std::vector<long>& groups, int k, std::uint64_t seed);

// Rows held out (true) for validation: whole groups, about `share` of the rows, seeded.
std::vector<bool> grouped_holdout(const std::vector<long>& groups, double share, std::uint64_t seed);

// The quantile q (0..1) of the values, linear between order statistics.
double quantile(std::vector<double> values, double q);

struct AxisErrors {
  std::string name;
  double mean = 0.0;  // mean absolute error
  double median = 0.0;
  double p90 = 0.0;
};

struct ErrorReport {
  std::vector<AxisErrors> axes;  // one per target, then "3d" (Euclidean) when there are 3 targets
  long rows = 0;                 // rows scored
  long missing = 0;              // rows without a prediction (NaN), left out of the figures
  // {"rows", "missing", "coverage" (rows / (rows + missing)), "abs_error": {NAME: {mean, median, p90}}}
  nlohmann::json to_json() const;
};

// Absolute errors of predictions against truth (same shape); rows with a NaN prediction are
// counted as missing.
ErrorReport error_report(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth,
                         const std::vector<std::string>& names);

}  // namespace icv::localisation
