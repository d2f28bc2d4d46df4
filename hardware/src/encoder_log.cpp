#include "icv/hw/encoders.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "icv/hw/source.hpp"

namespace icv::hw {
namespace fs = std::filesystem;
namespace {

bool parse_double(const std::string& token, double& out) {
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

// The number of time columns after the sequence number, from info.log's "Stamp:" line.
int time_columns(const fs::path& info) {
  std::ifstream in(info);
  if (!in) throw SourceError(info.string() + ": cannot read");
  std::string line;
  bool bottle = false;
  int columns = 1;
  while (std::getline(in, line)) {
    if (line.rfind("Type:", 0) == 0) bottle = line.find("Bottle") != std::string::npos;
    if (line.rfind("Stamp:", 0) == 0) columns = line.find("tx+rx") != std::string::npos ? 2 : 1;
  }
  if (!bottle) throw SourceError(info.string() + ": not a Bottle recording (encoders are recorded as Bottles)");
  return columns;
}

}  // namespace

EncoderLog EncoderLog::read(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw SourceError(dir.string() + ": no such folder");
  const int times = time_columns(dir / "info.log");
  const fs::path data = dir / "data.log";
  std::ifstream in(data);
  if (!in) throw SourceError(data.string() + ": cannot read");
  std::vector<EncoderReading> readings;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    for (char& c : line) {
      if (c == '(' || c == ')') c = ' ';  // a nested list prints in parentheses; the values are what count
    }
    std::istringstream tokens(line);
    std::vector<std::string> fields;
    for (std::string t; tokens >> t;) fields.push_back(t);
    if (fields.empty()) continue;
    const std::string where = data.string() + ":" + std::to_string(number);
    if (fields.size() < static_cast<std::size_t>(2 + times)) throw SourceError(where + ": too few columns");
    EncoderReading r;
    double ignored = 0.0;
    if (!parse_double(fields[0], ignored) || !parse_double(fields[1], r.timestamp)) {
      throw SourceError(where + ": expected a sequence number and a time");
    }
    for (std::size_t k = 1 + static_cast<std::size_t>(times); k < fields.size(); ++k) {
      double v = 0.0;
      if (!parse_double(fields[k], v)) throw SourceError(where + ": '" + fields[k] + "' is not a number");
      r.values.push_back(v);
    }
    if (!readings.empty() && r.values.size() != readings.front().values.size()) {
      throw SourceError(where + ": " + std::to_string(r.values.size()) + " values, earlier lines have " +
                        std::to_string(readings.front().values.size()));
    }
    readings.push_back(std::move(r));
  }
  if (readings.empty()) throw SourceError(data.string() + ": no readings");
  return EncoderLog(std::move(readings));
}

EncoderLog::EncoderLog(std::vector<EncoderReading> readings) : readings_(std::move(readings)) {
  std::stable_sort(readings_.begin(), readings_.end(),
                   [](const EncoderReading& a, const EncoderReading& b) { return a.timestamp < b.timestamp; });
}

const EncoderReading* EncoderLog::nearest(double timestamp, double tolerance) const {
  if (readings_.empty()) return nullptr;
  const auto later = std::lower_bound(readings_.begin(), readings_.end(), timestamp,
                                      [](const EncoderReading& r, double t) { return r.timestamp < t; });
  const EncoderReading* best = nullptr;
  if (later != readings_.end()) best = &*later;
  if (later != readings_.begin()) {
    const EncoderReading* before = &*(later - 1);
    if (!best || timestamp - before->timestamp <= best->timestamp - timestamp) best = before;
  }
  return std::abs(best->timestamp - timestamp) <= tolerance ? best : nullptr;
}

}  // namespace icv::hw
