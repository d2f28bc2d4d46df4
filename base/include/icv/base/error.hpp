// The error every library throws for input a user can fix: a bad file, a bad value. The message
// names the file or the value and the problem; tools print what() (adding the flag's name where
// the value came from one) and exit 2.
#pragma once

#include <functional>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace icv {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A setting's name in a SettingError's message: the library's name for it ("nodes",
// "mutation_rate"), which a tool replaces with the flag that set it ("--mutation-rate").
struct Setting {
  std::string name;
};

// An InputError about one or more settings, e.g. {Setting{"nodes"}, " must be in [1, 10000]"}.
// what() names the settings as the library does; naming() lets a tool name them its own way, so
// that library code never knows flag names.
class SettingError : public InputError {
 public:
  using Part = std::variant<std::string, Setting>;
  explicit SettingError(std::vector<Part> parts);
  SettingError(std::initializer_list<Part> parts) : SettingError(std::vector<Part>(parts)) {}

  // The message with each setting named by `name` (what() uses the setting's own name).
  std::string naming(const std::function<std::string(const std::string&)>& name) const;
  // The same error with `text` before it ("'model.json': method: "), for readers that add where.
  SettingError prefixed(const std::string& text) const;
  const std::vector<Part>& parts() const { return parts_; }

 private:
  std::vector<Part> parts_;
};

}  // namespace icv
