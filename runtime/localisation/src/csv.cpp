#include "icv/localisation/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "icv/base/error.hpp"

namespace icv::localisation {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_number(const std::string& s, double& value) {
  if (s == "nan" || s == "NaN" || s == "NAN" || s == "-nan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* begin = s.data();
  if (!s.empty() && s[0] == '+') ++begin;  // from_chars does not take a leading '+'
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  return ec == std::errc() && ptr == end && begin != end;
}

}  // namespace

Eigen::Index Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<Eigen::Index>(i);
  }
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  throw icv::InputError(source + ": no column '" + name + "' (columns: " + all + ")");
}

Eigen::MatrixXd Table::select(const std::vector<std::string>& wanted) const {
  Eigen::MatrixXd out(rows(), static_cast<Eigen::Index>(wanted.size()));
  for (std::size_t j = 0; j < wanted.size(); ++j) {
    const Eigen::Index c = column(wanted[j]);
    for (Eigen::Index r = 0; r < rows(); ++r) {
      const double v = values(r, c);
      if (!std::isfinite(v)) {
        throw icv::InputError(source + ": line " + std::to_string(lines[static_cast<std::size_t>(r)]) +
                              ", column '" + wanted[j] + "': not a finite number");
      }
      out(r, static_cast<Eigen::Index>(j)) = v;
    }
  }
  return out;
}

Table Table::subset(const std::vector<Eigen::Index>& picked) const {
  Table t;
  t.source = source;
  t.names = names;
  t.values.resize(static_cast<Eigen::Index>(picked.size()), values.cols());
  for (std::size_t i = 0; i < picked.size(); ++i) {
    t.values.row(static_cast<Eigen::Index>(i)) = values.row(picked[i]);
    t.lines.push_back(lines[static_cast<std::size_t>(picked[i])]);
  }
  return t;
}

Table parse_csv(const std::string& text, const std::string& name) {
  Table t;
  t.source = name;
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string content = trim(line);
    // A DOS end-of-file byte (0x1A) ends some of the old capture files.
    if (content.empty() || content[0] == '#' || content == "\x1a") continue;
    const auto fields = split_fields(content);
    if (t.names.empty()) {
      for (const auto& f : fields) {
        if (f.empty())
          throw icv::InputError(name + ": line " + std::to_string(number) + ": empty column name");
      }
      t.names = fields;
      continue;
    }
    if (fields.size() != t.names.size()) {
      throw icv::InputError(name + ": line " + std::to_string(number) + " has " +
                            std::to_string(fields.size()) + " fields, the header has " +
                            std::to_string(t.names.size()));
    }
    std::vector<double> row(fields.size());
    for (std::size_t j = 0; j < fields.size(); ++j) {
      if (!parse_number(fields[j], row[j])) {
        throw icv::InputError(name + ": line " + std::to_string(number) + ", column '" + t.names[j] + "': '" +
                              fields[j] + "' is not a number");
      }
    }
    rows.push_back(std::move(row));
    t.lines.push_back(number);
  }
  if (t.names.empty()) throw icv::InputError(name + ": no header line (column names)");
  if (rows.empty()) throw icv::InputError(name + ": no data rows");
  t.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(t.names.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < t.names.size(); ++c) {
      t.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
    }
  }
  return t;
}

Table read_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file)) {
    throw icv::InputError(file.string() + ": cannot open the CSV file");
  }
  std::ostringstream s;
  s << in.rdbuf();
  return parse_csv(s.str(), file.string());
}

std::vector<std::string> split_names(const std::string& list, const std::string& flag) {
  std::vector<std::string> out = split_fields(list);
  if (out.empty()) throw icv::InputError(flag + ": no column names given");
  for (const auto& n : out) {
    if (n.empty()) throw icv::InputError(flag + ": empty column name in '" + list + "'");
  }
  return out;
}

std::string to_csv(const std::vector<std::string>& names, const Eigen::MatrixXd& values) {
  std::ostringstream out;
  out.precision(std::numeric_limits<double>::max_digits10);
  for (std::size_t j = 0; j < names.size(); ++j) out << (j ? "," : "") << names[j];
  out << "\n";
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) out << (c ? "," : "") << values(r, c);
    out << "\n";
  }
  return out.str();
}

}  // namespace icv::localisation
