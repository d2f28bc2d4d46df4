// Emitted filter sources compiled into plugins with the system compiler, cached by content hash.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cgpip/dataset.hpp>
#include <cgpip/json_reader.hpp>
#include <cgpip/version.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "icv/pipeline/filters.hpp"
#include "icv/pipeline/plugin_toolchain.hpp"

extern char** environ;

namespace icv {
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw icv::InputError(file.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// FNV-1a, 64 bits, twice with different offsets: a cache key, not a security boundary.
struct ContentHash {
  std::uint64_t a = 0xcbf29ce484222325ULL, b = 0x84222325cbf29ce4ULL;
  void add(std::string_view bytes) {
    for (const unsigned char c : bytes) {
      a = (a ^ c) * 0x100000001b3ULL;
      b = (b ^ c) * 0x100000001b3ULL;
    }
    a = (a ^ 0xff) * 0x100000001b3ULL;  // a separator, so that ("ab","c") != ("a","bc")
    b = (b ^ 0xfe) * 0x100000001b3ULL;
  }
  std::string hex() const {
    std::array<char, 33> out{};
    std::snprintf(out.data(), out.size(), "%016llx%016llx", static_cast<unsigned long long>(a),
                  static_cast<unsigned long long>(b));
    return out.data();
  }
};

// The source and every file it includes with quotes from beside it (recursively): what the
// compiled plugin depends on apart from the toolchain.
void collect_sources(const fs::path& file, std::set<fs::path>& seen, std::vector<std::string>& texts) {
  const fs::path canonical = fs::weakly_canonical(file);
  if (!seen.insert(canonical).second) return;
  texts.push_back(read_text(file));
  static const std::regex include(R"(^\s*#\s*include\s*\"([^\"]+)\")");
  std::istringstream lines(texts.back());
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, include)) {
      const fs::path local = file.parent_path() / m[1].str();
      if (fs::is_regular_file(local)) collect_sources(local, seen, texts);
    }
  }
}

std::string filter_class(const fs::path& cpp, const std::vector<std::string>& texts) {
  static const std::regex derived(
      R"((?:class|struct)\s+(\w+)\s*(?:final\s*)?:\s*(?:public\s+)?(?:::)?icv::icFilter\b)");
  static const std::regex defined(R"((\w+)::runFilter\s*\()");
  std::set<std::string> names;
  for (const std::string& text : texts) {
    for (auto it = std::sregex_iterator(text.begin(), text.end(), derived); it != std::sregex_iterator();
         ++it) {
      names.insert((*it)[1].str());
    }
  }
  if (names.empty()) {
    for (auto it = std::sregex_iterator(texts[0].begin(), texts[0].end(), defined);
         it != std::sregex_iterator(); ++it) {
      if ((*it)[1].str() != "icFilter") names.insert((*it)[1].str());
    }
  }
  if (names.empty()) throw icv::InputError(cpp.string() + ": defines no class deriving from icv::icFilter");
  if (names.size() > 1) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw icv::InputError(cpp.string() + ": defines several filter classes (" + list + "); one a file");
  }
  return *names.begin();
}

using Toolchain = PluginToolchain;

// share/icvision/plugin-toolchain.json beside the running program's bin/ folder: the build tree's
// or the installation's own compiler, flags, headers and libraries.
Toolchain find_toolchain() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path file = exe.parent_path().parent_path() / "share" / "icvision" / "plugin-toolchain.json";
  if (ec || !fs::is_regular_file(file)) {
    throw icv::InputError("cannot compile filters: " + file.string() +
                          " is missing (a broken installation?); pass a .so or a genome instead");
  }
  const nlohmann::json j = icv::read_json_file(file, "plugin toolchain");
  return plugin_toolchain_from_json(icv::JsonValue(j, "plugin toolchain '" + file.string() + "'"));
}

// Runs argv with stdout and stderr into `log`; returns the exit status (or -1 when it did not run).
int run_compiler(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// The compiler's errors, each with the source line and caret GCC and clang print under it; the
// whole tail of the log when no line looks like an error (a linker failure, say).
std::string diagnostics(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string out;
  int errors = 0;
  for (std::size_t i = 0; i < lines.size() && errors < 5; ++i) {
    if (lines[i].find("error:") == std::string::npos) continue;
    ++errors;
    out += "  " + lines[i] + "\n";
    for (std::size_t k = i + 1; k < lines.size() && k <= i + 2; ++k) {
      if (lines[k].find('|') == std::string::npos) break;
      out += "  " + lines[k] + "\n";
    }
  }
  if (out.empty()) {
    for (std::size_t i = lines.size() > 12 ? lines.size() - 12 : 0; i < lines.size(); ++i)
      out += "  " + lines[i] + "\n";
  }
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

}  // namespace

fs::path default_cache_dir() {
  if (const char* dir = std::getenv("ICV_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "icvision" / "filters";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "icvision" / "filters";
  return fs::temp_directory_path() / "icvision-filters";
}

fs::path compile_filter(const fs::path& cpp_file, const CompileOptions& options) {
  if (!fs::is_regular_file(cpp_file)) throw icv::InputError(cpp_file.string() + ": no such file");
  std::set<fs::path> seen;
  std::vector<std::string> texts;
  collect_sources(cpp_file, seen, texts);
  const std::string class_name = filter_class(cpp_file, texts);
  Toolchain toolchain = find_toolchain();
  if (!options.cxx.empty()) toolchain.cxx = options.cxx;

  const fs::path source = fs::absolute(cpp_file).lexically_normal();
  const auto glue_for = [&](const std::string& path) {
    return "// Plugin glue written by icvision " + std::string(cgpip::kVersion) + "\n#include \"" + path +
           "\"\n#include <icv/filter_plugin.hpp>\nICV_FILTER_PLUGIN(" + class_name + ")\n";
  };
  const std::string glue = glue_for(source.string());
  ContentHash hash;
  for (const auto& text : texts) hash.add(text);
  hash.add(glue_for("SOURCE"));  // not the source's path: a moved file keeps its plugin
  hash.add(toolchain.text);
  hash.add(toolchain.cxx);
  hash.add(cgpip::kVersion);
  const fs::path dir = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  const std::string stem = class_name + "-" + hash.hex();
  const fs::path plugin = dir / (stem + ".so");
  if (fs::is_regular_file(plugin)) {
    if (options.log) options.log("cached " + cpp_file.string() + " -> " + plugin.string());
    return plugin;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw icv::InputError(dir.string() + ": cannot create the filter cache folder");

  // Glue, log and output are unique to this process, so that parallel runs never clash; the
  // rename publishes the finished plugin atomically.
  const std::string unique = "." + stem + "." + std::to_string(::getpid());
  const fs::path glue_file = dir / (unique + ".glue.cpp"), log_file = dir / (unique + ".log"),
                 temp_plugin = dir / (unique + ".so");
  icv::write_file_atomically(glue_file, glue);
  std::vector<std::string> argv{toolchain.cxx};
  argv.insert(argv.end(), toolchain.flags.begin(), toolchain.flags.end());
  for (const auto& inc : toolchain.include_dirs) argv.push_back("-I" + inc);
  argv.insert(argv.end(), {glue_file.string(), "-o", temp_plugin.string()});
  argv.insert(argv.end(), toolchain.link.begin(), toolchain.link.end());
  if (options.log)
    options.log("compiling " + cpp_file.string() + " (class " + class_name + ") with " + toolchain.cxx);
  const int status = run_compiler(argv, log_file);
  const std::string log = fs::exists(log_file) ? read_text(log_file) : "";
  fs::remove(glue_file, ec);
  fs::remove(log_file, ec);
  if (status != 0) {
    fs::remove(temp_plugin, ec);
    if (status < 0) throw icv::InputError(cpp_file.string() + ": cannot run the compiler " + toolchain.cxx);
    throw icv::InputError(cpp_file.string() + ": does not compile (" + toolchain.cxx + " exit status " +
                          std::to_string(status) + "):\n" + diagnostics(log));
  }
  fs::rename(temp_plugin, plugin, ec);
  if (ec)
    throw icv::InputError(plugin.string() + ": cannot write into the filter cache (" + ec.message() + ")");
  return plugin;
}

}  // namespace icv
