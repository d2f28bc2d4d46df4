// dir:PATH: the image files of one folder (no recursion) in natural order, at SourceOptions::dir_fps.
#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "detail.hpp"

namespace icv::hw::detail {
namespace {

class DirSource final : public FrameSource {
 public:
  DirSource(SourceInfo info, std::vector<std::filesystem::path> files, double fps)
      : info_(std::move(info)), files_(std::move(files)), fps_(fps) {}

  ReadResult next() override {
    if (next_ >= files_.size()) return {};
    const std::filesystem::path& path = files_[next_];
    const auto index = static_cast<std::int64_t>(next_++);
    const double timestamp = static_cast<double>(index) / fps_;
    LoadedImage loaded = load_image_file(path);
    if (!loaded.error.empty()) {
      return make_skipped(timestamp, index, path.string(), path.string() + ": " + loaded.error);
    }
    return make_frame(std::move(loaded.image), timestamp, index, -1, path.string());
  }

  const SourceInfo& info() const override { return info_; }

 private:
  SourceInfo info_;
  std::vector<std::filesystem::path> files_;
  double fps_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_dir(const std::string& spec, const std::filesystem::path& dir,
                                      const SourceOptions& options) {
  if (!(options.dir_fps > 0.0)) throw SourceError(spec + ": dir_fps must be > 0");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw SourceError(spec + ": no such folder");

  // Sorted by file name alone, so that the order does not depend on how the folder was spelt.
  std::vector<std::pair<std::string, std::filesystem::path>> named;
  std::filesystem::directory_iterator it(dir, ec), end;
  if (ec) throw SourceError(spec + ": cannot list folder (" + ec.message() + ")");
  for (; it != end; it.increment(ec)) {
    if (ec) throw SourceError(spec + ": cannot list folder (" + ec.message() + ")");
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;  // sub-folders are not frames (no recursion)
    const std::filesystem::path& path = it->path();
    if (!is_image_extension(path.extension().string())) continue;
    named.emplace_back(path.filename().string(), path);
  }
  if (named.empty()) throw SourceError(spec + ": no image files");
  std::sort(named.begin(), named.end(),
            [](const auto& a, const auto& b) { return natural_less(a.first, b.first); });

  std::vector<std::filesystem::path> files;
  files.reserve(named.size());
  for (auto& entry : named) files.push_back(std::move(entry.second));

  SourceInfo info;
  info.spec = spec;
  info.kind = "dir";
  info.nominal_fps = options.dir_fps;
  info.frame_count = static_cast<std::int64_t>(files.size());
  return std::make_unique<DirSource>(std::move(info), std::move(files), options.dir_fps);
}

}  // namespace icv::hw::detail
