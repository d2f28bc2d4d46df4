#include "icv/base/writable.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <system_error>

namespace fs = std::filesystem;

namespace icv {
namespace {

void probe_writable(const fs::path& dir, const std::string& what) {
  const fs::path probe = dir / (".icv-write-probe-" + std::to_string(::getpid()));
  {
    std::ofstream out(probe);
    if (!out) throw InputError(what + ": folder '" + dir.string() + "' is not writable");
  }
  std::error_code ec;
  fs::remove(probe, ec);
}

}  // namespace

void require_writable_file(const std::string& file, const std::string& what) {
  const fs::path p(file);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string named = what + " '" + file + "'";
  if (fs::is_directory(p)) throw InputError(named + ": is a folder, expected a file");
  if (!fs::is_directory(dir)) throw InputError(named + ": folder '" + dir.string() + "' does not exist");
  probe_writable(dir, named);
}

void require_writable_dir(const std::string& dir, const std::string& what) {
  const fs::path p(dir);
  const std::string named = what + " '" + dir + "'";
  std::error_code ec;
  if (!fs::exists(p)) {
    const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (!fs::is_directory(parent)) throw InputError(named + ": parent folder does not exist");
    fs::create_directory(p, ec);
    if (ec) throw InputError(named + ": cannot create the folder (" + ec.message() + ")");
  } else if (!fs::is_directory(p)) {
    throw InputError(named + ": is not a folder");
  }
  probe_writable(p, named);
}

}  // namespace icv
