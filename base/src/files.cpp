#include "icv/base/files.hpp"

#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace icv {

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

thread_local std::string last_json_file;

}  // namespace

nlohmann::json read_json_file(const fs::path& file, const std::string& what) {
  const std::string where = (what.empty() ? "" : what + " ") + quoted(file);
  last_json_file = where;
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw InputError(where + ": is a folder, not a JSON file");
  std::ifstream in(file);
  if (!in) throw InputError(where + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + std::string(e.what()) + ")");
  } catch (const std::ios_base::failure& e) {
    throw InputError(where + ": cannot read (" + std::string(e.what()) + ")");
  }
}

const std::string& last_json_file_read() { return last_json_file; }

void write_file_atomically(const fs::path& file, const std::string& bytes) {
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (!fs::is_directory(dir)) throw InputError(quoted(file) + ": folder " + quoted(dir) + " does not exist");
  const fs::path temp = dir / ("." + file.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(quoted(file) + ": cannot write (" + quoted(dir) + " is not writable)");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw InputError(quoted(file) + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(temp, file, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw InputError(quoted(file) + ": cannot replace the file (" + ec.message() + ")");
  }
}

void write_image_atomically(const fs::path& file, const cv::Mat& image) {
  std::vector<unsigned char> buffer;
  bool ok = false;
  try {
    ok = cv::imencode(file.extension().string(), image, buffer);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(quoted(file) + ": cannot encode an image with this file extension");
  write_file_atomically(file, std::string(buffer.begin(), buffer.end()));
}

AtomicFolder::AtomicFolder(const fs::path& target, const std::string& tag)
    : target_(target),
      temp_(target.parent_path() /
            ("." + target.filename().string() + "." + tag + "-" + std::to_string(::getpid()))) {
  fs::remove_all(temp_);  // left by a killed run of the same process id
  fs::create_directories(temp_);
}

AtomicFolder::~AtomicFolder() {
  std::error_code ignored;
  if (!committed_) fs::remove_all(temp_, ignored);
}

void AtomicFolder::commit() {
  fs::rename(temp_, target_);  // an empty folder at the target is replaced (rename(2))
  committed_ = true;
}

}  // namespace icv
