// How icv-run compiles an emitted .cpp into a plugin: share/icvision/plugin-toolchain.json, written
// by the build (runtime/CMakeLists.txt) beside bin/.
#pragma once

#include <string>
#include <vector>

namespace icv {

class JsonValue;

struct PluginToolchain {
  std::string cxx;
  std::vector<std::string> flags, include_dirs, link;
  std::string text;  // the file's content, part of the plugin cache key
};

// Reads {"cxx", "flags", "include_dirs", "link"}; throws icv::InputError naming the file and field.
PluginToolchain plugin_toolchain_from_json(const icv::JsonValue& document);

}  // namespace icv
