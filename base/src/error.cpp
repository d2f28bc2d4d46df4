#include "icv/base/error.hpp"

#include <utility>

namespace icv {

namespace {

std::string render(const std::vector<SettingError::Part>& parts,
                   const std::function<std::string(const std::string&)>& name) {
  std::string text;
  for (const auto& part : parts) {
    if (const auto* s = std::get_if<Setting>(&part))
      text += name(s->name);
    else
      text += std::get<std::string>(part);
  }
  return text;
}

std::string own_name(const std::string& setting) { return setting; }

}  // namespace

SettingError::SettingError(std::vector<Part> parts)
    : InputError(render(parts, own_name)), parts_(std::move(parts)) {}

std::string SettingError::naming(const std::function<std::string(const std::string&)>& name) const {
  return render(parts_, name);
}

SettingError SettingError::prefixed(const std::string& text) const {
  std::vector<Part> parts{text};
  parts.insert(parts.end(), parts_.begin(), parts_.end());
  return SettingError(std::move(parts));
}

}  // namespace icv
