// Reading JSON documents and writing files atomically (a temporary file beside the target, then
// rename), so that an interrupted run never leaves a partial output.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "icv/base/error.hpp"

namespace icv {

// Reads a whole JSON document. Throws InputError "[WHAT ]'FILE': cannot open" or "... not valid
// JSON (...)"; `what` (a flag name, say) prefixes the message when given.
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what = "");

// The name of the JSON file read last by read_json_file on this thread ("" before any): what the
// tools' last-resort handler names when a json::exception escapes a reader.
const std::string& last_json_file_read();

// Writes bytes to `file` atomically: a temporary file beside it, then rename. Throws InputError
// naming the file when it cannot be written.
void write_file_atomically(const std::filesystem::path& file, const std::string& bytes);
// Encodes an image (format from the extension) and writes it atomically. Throws InputError.
void write_image_atomically(const std::filesystem::path& file, const cv::Mat& image);

// A folder written whole or not at all: the content goes into a temporary folder beside `target`
// (".NAME.TAG-PID"), which commit() renames into place, replacing an empty folder there; without
// commit() the temporary folder is removed. Throws std::filesystem::filesystem_error.
class AtomicFolder {
 public:
  AtomicFolder(const std::filesystem::path& target, const std::string& tag);
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  const std::filesystem::path& path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

}  // namespace icv
