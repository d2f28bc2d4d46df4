#include "icv/base/error.hpp"

#include <utility>

namespace icv {

namespace {

std::string own_names(const std::vector<SettingError::Part>& parts) {
  std::string text;
  for (const auto& part : parts) {
    if (const auto* s = std::get_if<Setting>(&part))
      text += s->name;
    else
      text += std::get<std::string>(part);
  }
  return text;
}

}  // namespace

SettingError::SettingError(std::vector<Part> parts)
    : InputError(own_names(parts)), parts_(std::move(parts)) {}

std::string SettingError::naming(const std::function<std::string(const std::string&)>& name) const {
  std::string text;
  for (const auto& part : parts_) {
    if (const auto* s = std::get_if<Setting>(&part))
      text += name(s->name);
    else
      text += std::get<std::string>(part);
  }
  return text;
}

SettingError SettingError::prefixed(const std::string& text) const {
  std::vector<Part> parts{text};
  parts.insert(parts.end(), parts_.begin(), parts_.end());
  return SettingError(std::move(parts));
}

}  // namespace icv
