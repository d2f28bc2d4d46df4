// Numeric CSV tables for the localisers: a header row of column names, then one row of numbers per
// example. Lines starting with '#' and blank lines are skipped.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace icv::localisation {

struct Table {
  std::string source;              // the file (or name) it was read from, for messages
  std::vector<std::string> names;  // header, in file order
  Eigen::MatrixXd values;          // rows x columns; NaN where the file said nan
  std::vector<int> lines;          // the file's line number of each row (1-based)

  Eigen::Index rows() const { return values.rows(); }
  // Index of a column; throws icv::InputError "FILE: no column 'NAME' (columns: ...)".
  Eigen::Index column(const std::string& name) const;
  // The named columns as a rows x names.size() matrix. Throws icv::InputError naming the file,
  // the line and the column of the first value that is not finite (a NaN row).
  Eigen::MatrixXd select(const std::vector<std::string>& names) const;
  // The given rows only (for folds).
  Table subset(const std::vector<Eigen::Index>& rows) const;
};

// Throws icv::InputError naming the file (and line/column) when it cannot be read, has no header
// or no rows, a row has the wrong number of fields, or a field is not a number.
Table read_csv(const std::filesystem::path& file);
Table parse_csv(const std::string& text, const std::string& name);

// "a,b,c" -> {"a","b","c"} (spaces around names trimmed); empty names are an InputError naming `flag`.
std::vector<std::string> split_names(const std::string& list, const std::string& flag);

// A CSV text with the given header and rows (full precision).
std::string to_csv(const std::vector<std::string>& names, const Eigen::MatrixXd& values);

}  // namespace icv::localisation
