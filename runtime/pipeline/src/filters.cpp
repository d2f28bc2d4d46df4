// Genome and plugin filters, and "NAME=PATH" loading.
#include "icv/pipeline/filters.hpp"

#include <dlfcn.h>

#include <cgpip/apply.hpp>
#include <cgpip/dataset.hpp>
#include <cgpip/evaluate.hpp>
#include <cgpip/version.hpp>

#include "icv/icimage/filter_plugin.hpp"

namespace icv {
namespace fs = std::filesystem;

namespace {

class GenomeFilter final : public Filter {
 public:
  explicit GenomeFilter(const cgpip::LoadedGenome& genome) : filter_(genome) {}
  int max_side() const override { return filter_.max_side(); }
  cv::Mat run(const cgpip::Channels& channels) const override { return filter_.run(channels); }
  std::string kind() const override { return "genome"; }

 private:
  cgpip::DecodedFilter filter_;
};

struct DlCloser {
  void operator()(void* handle) const { ::dlclose(handle); }
};
using LibraryHandle = std::unique_ptr<void, DlCloser>;

class PluginFilter final : public Filter {
 public:
  PluginFilter(LibraryHandle library, const FilterPluginV1* descriptor, std::string kind)
      : library_(std::move(library)), descriptor_(descriptor), kind_(std::move(kind)) {}
  int max_side() const override { return descriptor_->max_side; }
  cv::Mat run(const cgpip::Channels& channels) const override {
    cv::Mat mask;
    descriptor_->run(channels.data(), &mask);
    if (mask.size() != channels[0].size() || mask.type() != CV_8UC1) {
      throw std::runtime_error(std::string("filter ") + descriptor_->class_name +
                               " returned a mask of another size or type than its input");
    }
    return mask;
  }
  std::string kind() const override { return kind_; }

 private:
  LibraryHandle library_;
  const FilterPluginV1* descriptor_;
  std::string kind_;
};

bool has_extension(const fs::path& path, std::initializer_list<const char*> extensions) {
  const std::string ext = path.extension().string();
  for (const char* e : extensions) {
    if (ext == e) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<Filter> make_genome_filter(cgpip::LoadedGenome genome) {
  return std::make_unique<GenomeFilter>(std::move(genome));
}

std::unique_ptr<Filter> load_plugin(const fs::path& so_file, const std::string& kind) {
  const std::string name = so_file.string();
  if (!fs::is_regular_file(so_file)) throw icv::InputError(name + ": no such file");
  // An absolute path, so that dlopen never searches the library path for a relative one.
  LibraryHandle library(::dlopen(fs::absolute(so_file).c_str(), RTLD_NOW | RTLD_LOCAL));
  if (!library) {
    const char* why = ::dlerror();
    throw icv::InputError(name + ": cannot load plugin (" + (why ? why : "unknown error") + ")");
  }
  using Entry = const FilterPluginV1* (*)();
  void* symbol = ::dlsym(library.get(), "icv_filter_plugin_v1");
  if (!symbol) {
    throw icv::InputError(name +
                          ": not an icvision filter plugin (no icv_filter_plugin_v1; add "
                          "ICV_FILTER_PLUGIN(YourFilter) to its source)");
  }
  const FilterPluginV1* descriptor = reinterpret_cast<Entry>(symbol)();
  if (!descriptor || descriptor->abi != kFilterPluginAbi) {
    throw icv::InputError(name + ": plugin ABI " + std::to_string(descriptor ? descriptor->abi : -1) +
                          ", this icvision " + cgpip::kVersion + " loads ABI " +
                          std::to_string(kFilterPluginAbi) + ": rebuild the plugin");
  }
  if (descriptor->max_side < 0 || !descriptor->run) {
    throw icv::InputError(name + ": plugin descriptor is malformed");
  }
  return std::make_unique<PluginFilter>(std::move(library), descriptor, kind);
}

NamedFilter load_named_filter(const std::string& spec, const CompileOptions& options) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
    throw icv::SettingError({icv::Setting{"filter"}, " " + spec + ": expected NAME=PATH"});
  }
  NamedFilter named{spec.substr(0, eq), spec.substr(eq + 1), nullptr, {}};
  for (const char c : named.name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') {
      throw icv::SettingError(
          {icv::Setting{"filter"}, " " + spec + ": the name may hold letters, digits, '_', '-', '.'"});
    }
  }
  try {
    if (has_extension(named.path, {".json"})) {
      named.filter = make_genome_filter(cgpip::load_genome(named.path.string()));
    } else if (has_extension(named.path, {".cpp", ".cc", ".cxx"})) {
      named.plugin = compile_filter(named.path, options);
      named.filter = load_plugin(named.plugin, "cpp");
    } else if (has_extension(named.path, {".so"})) {
      named.filter = load_plugin(named.path);
    } else {
      throw icv::InputError(named.path.string() + ": unknown filter type (expected .json, .cpp or .so)");
    }
  } catch (const icv::InputError& e) {
    throw icv::SettingError({icv::Setting{"filter"}, " " + named.name + ": " + e.what()});
  }
  return named;
}

cv::Mat apply_to_frame(const Filter& filter, const cv::Mat& bgr8) {
  return cgpip::apply_at_working_scale(bgr8, filter.max_side(),
                                       [&](const cgpip::Channels& channels) { return filter.run(channels); });
}

}  // namespace icv
