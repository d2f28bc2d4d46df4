#include "icv/geometry/calibration.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "icv/base/error.hpp"

namespace icv::geometry {
namespace {

using Section = std::map<std::string, std::string>;  // key -> the rest of the line
using Ini = std::map<std::string, Section>;

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// YARP's ini syntax as icubEyes.ini uses it: [SECTION] headers, "key value..." lines, comments
// from '#' or "//" to the end of the line. A key given twice keeps the last value.
Ini parse_ini(const std::string& text) {
  Ini ini;
  Section* current = nullptr;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (const auto slashes = line.find("//"); slashes != std::string::npos) line.erase(slashes);
    line = trim(line);
    if (line.empty()) continue;
    if (line.front() == '[') {
      const auto close = line.find(']');
      current = &ini[trim(line.substr(1, close == std::string::npos ? std::string::npos : close - 1))];
      continue;
    }
    if (current == nullptr) continue;  // keys before any section: not ours
    const auto space = line.find_first_of(" \t");
    const std::string key = line.substr(0, space);
    (*current)[key] = space == std::string::npos ? std::string() : trim(line.substr(space));
  }
  return ini;
}

[[noreturn]] void fail(const std::string& name, const std::string& message) {
  throw icv::InputError(name + ": " + message);
}

const Section& section_of(const Ini& ini, const std::string& name, const std::string& section) {
  const auto it = ini.find(section);
  if (it == ini.end()) fail(name, "no [" + section + "] section (an icubEyes.ini camera calibration)");
  return it->second;
}

const std::string& value_of(const Section& s, const std::string& name, const std::string& section,
                            const std::string& key) {
  const auto it = s.find(key);
  if (it == s.end() || it->second.empty()) fail(name, "[" + section + "] has no key '" + key + "'");
  return it->second;
}

template <typename T>
T number(const std::string& text, const std::string& name, const std::string& section,
         const std::string& key) {
  T value{};
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars takes no explicit plus sign
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) {
    fail(name, "[" + section + "] " + key + " = '" + text + "' is not " +
                   (std::is_integral_v<T> ? "an integer" : "a number"));
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) fail(name, "[" + section + "] " + key + " is not finite");
  }
  return value;
}

PinholeCamera camera_from(const Ini& ini, const std::string& name, const std::string& section) {
  const Section& s = section_of(ini, name, section);
  auto real = [&](const char* key) {
    return number<double>(value_of(s, name, section, key), name, section, key);
  };
  auto integer = [&](const char* key) {
    return number<int>(value_of(s, name, section, key), name, section, key);
  };
  const int w = integer("w"), h = integer("h");
  const double fx = real("fx"), fy = real("fy"), cx = real("cx"), cy = real("cy");
  const Distortion d{real("k1"), real("k2"), real("p1"), real("p2")};
  try {
    return PinholeCamera(w, h, fx, fy, cx, cy, d);
  } catch (const std::invalid_argument& e) {
    fail(name, "[" + section + "] " + e.what());
  }
}

// "HN (a b c ... p)": 16 numbers, row-major.
std::optional<Eigen::Matrix4d> hn_from(const Ini& ini, const std::string& name) {
  const auto it = ini.find("STEREO_DISPARITY");
  if (it == ini.end()) return std::nullopt;
  const auto hn = it->second.find("HN");
  if (hn == it->second.end()) return std::nullopt;
  std::string text = hn->second;
  for (char& c : text) {
    if (c == '(' || c == ')') c = ' ';
  }
  std::istringstream in(text);
  std::vector<double> values;
  std::string token;
  while (in >> token) values.push_back(number<double>(token, name, "STEREO_DISPARITY", "HN"));
  if (values.size() != 16) {
    fail(name, "[STEREO_DISPARITY] HN has " + std::to_string(values.size()) + " numbers, expected 16");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = values[static_cast<std::size_t>(4 * r + c)];
  }
  return m;
}

std::string slurp(const std::filesystem::path& file) {
  std::error_code ec;
  std::ifstream in;
  if (std::filesystem::is_regular_file(file, ec)) in.open(file, std::ios::binary);
  if (!in.is_open()) throw icv::InputError(file.string() + ": cannot open the camera calibration file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

StereoCalibration StereoCalibration::scaled_to(int width, int height) const {
  return {left.scaled_to(width, height), right.scaled_to(width, height), hn, source};
}

StereoCalibration parse_icub_eyes_ini(const std::string& text, const std::string& name,
                                      const std::string& left_section, const std::string& right_section) {
  const Ini ini = parse_ini(text);
  return {camera_from(ini, name, left_section), camera_from(ini, name, right_section), hn_from(ini, name),
          name};
}

StereoCalibration read_icub_eyes_ini(const std::filesystem::path& file, const std::string& left_section,
                                     const std::string& right_section) {
  return parse_icub_eyes_ini(slurp(file), file.string(), left_section, right_section);
}

PinholeCamera read_camera_section(const std::filesystem::path& file, const std::string& section) {
  return camera_from(parse_ini(slurp(file)), file.string(), section);
}

}  // namespace icv::geometry
