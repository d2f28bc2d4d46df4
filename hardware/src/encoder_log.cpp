#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "icv/hw/encoders.hpp"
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
  if (!bottle)
    throw SourceError(info.string() + ": not a Bottle recording (encoders are recorded as Bottles)");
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
  std::stable_sort(readings_.begin(), readings_.end(), [](const EncoderReading& a, const EncoderReading& b) {
    return a.timestamp < b.timestamp;
  });
}

std::span<const EncoderReading> EncoderLog::span_around(double timestamp, std::size_t each_side) const {
  const auto after = std::upper_bound(readings_.begin(), readings_.end(), timestamp,
                                      [](double t, const EncoderReading& r) { return t < r.timestamp; });
  const auto before_count =
      std::min<std::ptrdiff_t>(after - readings_.begin(), static_cast<std::ptrdiff_t>(each_side));
  const auto after_count =
      std::min<std::ptrdiff_t>(readings_.end() - after, static_cast<std::ptrdiff_t>(each_side));
  return {after - before_count, after + after_count};
}

const EncoderReading* EncoderLog::nearest(double timestamp, double tolerance) const {
  return nearest_within(span_around(timestamp, 1), timestamp, tolerance);
}

std::vector<EncoderReading> EncoderLog::around(double timestamp, std::size_t each_side) const {
  const auto near = span_around(timestamp, each_side);
  return {near.begin(), near.end()};
}

std::optional<EncoderReading> EncoderHistory::reading_near(double timestamp, double tolerance) const {
  const std::vector<EncoderReading> near = around(timestamp, 1);
  const EncoderReading* r = nearest_within(near, timestamp, tolerance);
  return r ? std::optional<EncoderReading>(*r) : std::nullopt;
}

const EncoderReading* nearest_within(std::span<const EncoderReading> readings, double timestamp,
                                     double tolerance) {
  const EncoderReading* best = nullptr;
  for (const auto& r : readings) {
    if (!best || std::abs(r.timestamp - timestamp) < std::abs(best->timestamp - timestamp)) best = &r;
  }
  return best && std::abs(best->timestamp - timestamp) <= tolerance ? best : nullptr;
}

EncoderSync parse_encoder_sync(const std::string& name) {
  if (name == "linear") return EncoderSync::linear;
  if (name == "nearest") return EncoderSync::nearest;
  throw std::invalid_argument("'" + name + "': expected nearest or linear");
}

std::optional<EncoderSample> sample_encoders(const EncoderHistory& history, double timestamp,
                                             double tolerance, EncoderSync sync) {
  std::vector<EncoderReading> near = history.around(timestamp, 2);
  std::erase_if(near,
                [&](const EncoderReading& r) { return !(std::abs(r.timestamp - timestamp) <= tolerance); });
  if (near.empty()) return std::nullopt;
  // The first reading after `timestamp`, if any.
  const auto after =
      std::find_if(near.begin(), near.end(), [&](const auto& r) { return r.timestamp > timestamp; });
  const auto change = [](const EncoderReading& a, const EncoderReading& b, std::vector<double>& rate) {
    rate.resize(a.values.size());
    for (std::size_t k = 0; k < rate.size(); ++k)
      rate[k] = (b.values[k] - a.values[k]) / (b.timestamp - a.timestamp);
  };
  EncoderSample s;
  const bool bracketed = after != near.begin() && after != near.end();
  if (bracketed) {
    const EncoderReading &a = *(after - 1), &b = *after;
    change(a, b, s.rate);
    if (sync == EncoderSync::linear) {
      const double w = (timestamp - a.timestamp) / (b.timestamp - a.timestamp);
      s.values.resize(a.values.size());
      for (std::size_t k = 0; k < s.values.size(); ++k)
        s.values[k] = a.values[k] + (b.values[k] - a.values[k]) * w;
      s.interpolated = true;
      return s;
    }
  } else if (near.size() >= 2) {  // all on one side: the two nearest the moment
    const auto first = after == near.begin() ? near.begin() : near.end() - 2;
    if (first[1].timestamp > first[0].timestamp) change(first[0], first[1], s.rate);
  }
  s.values = nearest_within(near, timestamp, tolerance)->values;  // `near` is within the tolerance
  return s;
}

}  // namespace icv::hw
