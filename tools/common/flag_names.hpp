// Which flag set a library setting, so that a SettingError (icv/base/error.hpp) is told in the
// tool's own terms: "nodes must be in [1, 10000]" becomes "--nodes must be in [1, 10000]".
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <utility>

#include "icv/base/error.hpp"

namespace icv_tools {

class FlagNames {
 public:
  // The flag of a setting is "--" and its name with '-' for '_', unless `exceptions` (setting ->
  // flag) say otherwise.
  FlagNames(std::initializer_list<std::pair<const std::string, std::string>> exceptions = {})
      : exceptions_(exceptions) {}

  std::string flag(const std::string& setting) const {
    if (const auto it = exceptions_.find(setting); it != exceptions_.end()) return it->second;
    std::string name = setting;
    std::replace(name.begin(), name.end(), '_', '-');
    return "--" + name;
  }
  std::string message(const icv::SettingError& e) const {
    return e.naming([this](const std::string& setting) { return flag(setting); });
  }

 private:
  std::map<std::string, std::string> exceptions_;
};

}  // namespace icv_tools
