#include "icv/pipeline/plugin_toolchain.hpp"

#include "cgpip/json_reader.hpp"

namespace icv {

PluginToolchain plugin_toolchain_from_json(const icv::JsonValue& document) {
  PluginToolchain t;
  t.cxx = document.require<std::string>("cxx");
  if (t.cxx.empty()) document["cxx"].fail("expected a compiler, got an empty string");
  t.flags = document.require<std::vector<std::string>>("flags");
  t.include_dirs = document.require<std::vector<std::string>>("include_dirs");
  t.link = document.require<std::vector<std::string>>("link");
  t.text = document.raw().dump();
  return t;
}

}  // namespace icv
