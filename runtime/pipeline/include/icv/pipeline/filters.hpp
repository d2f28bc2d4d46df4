// Filters as the runtime runs them: from a genome (interpreted), an emitted .cpp (compiled into a
// plugin, cached by content hash) or a plugin built earlier (.so).
#pragma once

#include <cgpip/channels.hpp>
#include <cgpip/genome.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace icv {

// A loaded filter. run() is const and thread-safe: all filters of a frame, on both eyes, run at
// once on shared channels.
class Filter {
 public:
  virtual ~Filter() = default;
  // The working scale (longer side in pixels, 0: native): channels are made at that scale.
  virtual int max_side() const = 0;
  // 7 channels at the working scale in, the 0/255 CV_8U mask at that scale out.
  virtual cv::Mat run(const cgpip::Channels& channels) const = 0;
  // "genome", "cpp" or "plugin", for reports.
  virtual std::string kind() const = 0;
};

std::unique_ptr<Filter> make_genome_filter(cgpip::LoadedGenome genome);
// Loads a plugin (.so) and checks its ABI; throws icv::InputError naming the file otherwise.
std::unique_ptr<Filter> load_plugin(const std::filesystem::path& so_file, const std::string& kind = "plugin");

struct CompileOptions {
  std::filesystem::path cache_dir;              // where compiled plugins are kept (default_cache_dir())
  std::string cxx;                              // the compiler; empty: the toolchain's (then $CXX, then c++)
  std::function<void(const std::string&)> log;  // progress lines ("compiling ...", "cached ...")
};

// $ICV_CACHE_DIR, else $XDG_CACHE_HOME/icvision/filters, else ~/.cache/icvision/filters.
std::filesystem::path default_cache_dir();

// Compiles an emitted (or hand-written) filter .cpp into a plugin and returns its path. The file
// must define exactly one class deriving from icv::icFilter. The plugin is cached under
// options.cache_dir by a hash of the source, the files it includes from its own folder, the
// toolchain and the icvision version: an unchanged filter is compiled once. Compiler errors throw
// icv::InputError whose first line names the file and whose next lines are the compiler's
// diagnostics with their source lines.
std::filesystem::path compile_filter(const std::filesystem::path& cpp_file, const CompileOptions& options);

struct NamedFilter {
  std::string name;
  std::filesystem::path path;
  std::shared_ptr<const Filter> filter;
  std::filesystem::path plugin;  // a .cpp's compiled plugin (in the cache); empty otherwise
};

// "NAME=PATH": PATH ending in .json (genome), .cpp/.cc/.cxx (compiled), .so (plugin).
NamedFilter load_named_filter(const std::string& spec, const CompileOptions& options);

// The mask of a frame as cgpip::apply_filter gives it: at the working scale `filter` needs, then
// back at the frame's size (nearest neighbour).
cv::Mat apply_to_frame(const Filter& filter, const cv::Mat& bgr8);

}  // namespace icv
