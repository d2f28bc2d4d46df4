// DataDumperWriter: a recording in yarpdatadumper's layout, safe to read while (or after) a killed
// process wrote it: frames appear by rename, data.log lines by one O_APPEND write each.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "detail.hpp"
#include "icv/hw/source.hpp"

namespace icv::hw {
namespace {

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      reset();
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

Fd open_file(const std::filesystem::path& path, int flags) {
  Fd fd(::open(path.c_str(), flags | O_CLOEXEC, 0644));
  if (fd.get() < 0) throw_errno("cannot open " + path.string());
  return fd;
}

// One write() in the normal case; the loop only covers signals and short writes on a full disk.
void write_all(int fd, const void* data, std::size_t size, const std::string& what) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno("cannot write " + what);
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

std::string format_time(double seconds) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6f", seconds);
  return buffer;
}

std::string frame_name(std::int64_t counter, const char* extension) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%08lld.%s", static_cast<long long>(counter), extension);
  return buffer;
}

}  // namespace

struct DataDumperWriter::Impl {
  std::filesystem::path dir;
  Type type;
  std::string port;
  Fd info;
  Fd data;
  std::int64_t frames = 0;
  bool closed = false;

  void append(int fd, const std::string& line, const char* name) const {
    write_all(fd, line.data(), line.size(), (dir / name).string());
  }
};

DataDumperWriter::DataDumperWriter(const std::filesystem::path& dir, Type type, const std::string& port)
    : impl_(std::make_unique<Impl>()) {
  // "rec/" names the folder rec: drop the empty last component before asking for the parent.
  const std::filesystem::path folder = dir.has_filename() ? dir : dir.parent_path();
  const std::filesystem::path parent = folder.parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw SourceError("recording " + folder.string() + ": no such folder " + parent.string());
  }
  std::filesystem::create_directory(folder, ec);
  if (ec || !std::filesystem::is_directory(folder)) {
    throw SourceError("recording " + folder.string() + ": cannot create the folder" +
                      (ec ? " (" + ec.message() + ")" : std::string()));
  }
  // Appending to another recording would renumber its frames from 0 over the old files.
  if (std::filesystem::exists(folder / "info.log") || std::filesystem::exists(folder / "data.log")) {
    throw SourceError("recording " + folder.string() + ": the folder already holds a recording");
  }
  impl_->dir = folder;
  impl_->type = type;
  impl_->port = port;
  constexpr int kAppend = O_WRONLY | O_CREAT | O_APPEND;
  impl_->info = open_file(folder / "info.log", kAppend);
  impl_->data = open_file(folder / "data.log", kAppend);
  const std::string header = std::string("Type: ") + (type == Type::Image ? "Image" : "Bottle") +
                             ";\nStamp: tx+rx;\n[" + format_time(detail::epoch_now()) + "] " + port +
                             " [connected]\n";
  impl_->append(impl_->info.get(), header, "info.log");
}

DataDumperWriter::~DataDumperWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; the recording stays readable without the last info.log line.
  }
}

void DataDumperWriter::write_image(std::int64_t sequence, double tx, double rx, const cv::Mat& image) {
  if (impl_->closed) throw std::logic_error("DataDumperWriter: write_image after close");
  if (impl_->type != Type::Image) throw std::logic_error("DataDumperWriter: a Bottle recording");
  const bool grey = image.type() == CV_8UC1;
  if (image.empty() || (!grey && image.type() != CV_8UC3)) {
    throw std::invalid_argument("DataDumperWriter: images must be CV_8UC3 (BGR) or CV_8UC1");
  }
  std::vector<uchar> bytes;
  if (!cv::imencode(grey ? ".pgm" : ".ppm", image, bytes)) {
    throw std::runtime_error("DataDumperWriter: cannot encode frame");
  }
  const std::string name = frame_name(impl_->frames, grey ? "pgm" : "ppm");
  const std::filesystem::path final_path = impl_->dir / name;
  const std::filesystem::path temp_path = impl_->dir / ("." + name + ".tmp");
  {
    Fd out = open_file(temp_path, O_WRONLY | O_CREAT | O_TRUNC);
    write_all(out.get(), bytes.data(), bytes.size(), temp_path.string());
  }
  // The line comes after the rename, so no data.log line ever names a partly written file.
  std::filesystem::rename(temp_path, final_path);
  ++impl_->frames;
  impl_->append(impl_->data.get(),
                std::to_string(sequence) + " " + format_time(tx) + " " + format_time(rx) + " " + name +
                    (grey ? " [mono]\n" : " [rgb]\n"),
                "data.log");
}

void DataDumperWriter::write_bottle(std::int64_t sequence, double tx, double rx,
                                    const std::string& bottle_text) {
  if (impl_->closed) throw std::logic_error("DataDumperWriter: write_bottle after close");
  if (impl_->type != Type::Bottle) throw std::logic_error("DataDumperWriter: an Image recording");
  if (bottle_text.find_first_of("\r\n") != std::string::npos) {
    throw std::invalid_argument("DataDumperWriter: a Bottle's text must be one line");
  }
  impl_->append(
      impl_->data.get(),
      std::to_string(sequence) + " " + format_time(tx) + " " + format_time(rx) + " " + bottle_text + "\n",
      "data.log");
}

void DataDumperWriter::close() {
  if (!impl_ || impl_->closed) return;
  impl_->closed = true;
  impl_->data.reset();
  impl_->append(impl_->info.get(),
                "[" + format_time(detail::epoch_now()) + "] " + impl_->port + " [disconnected]\n",
                "info.log");
  impl_->info.reset();
}

}  // namespace icv::hw
