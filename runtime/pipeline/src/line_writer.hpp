// JSON-lines output shared by the sinks: each line goes out whole, with one write(), at once.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cgpip/dataset.hpp>
#include <cstring>
#include <stdexcept>
#include <string>

namespace icv {

// A file descriptor that closes itself; writes retry until the whole buffer is out.
class LineWriter {
 public:
  explicit LineWriter(const std::string& file) : name_(file == "-" ? "stdout" : file) {
    if (file == "-") {
      fd_ = STDOUT_FILENO;
      owned_ = false;
    } else {
      fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd_ < 0) throw icv::InputError(file + ": cannot write (" + std::strerror(errno) + ")");
    }
  }
  ~LineWriter() {
    if (owned_ && fd_ >= 0) ::close(fd_);
  }
  LineWriter(const LineWriter&) = delete;
  LineWriter& operator=(const LineWriter&) = delete;
  void write_line(std::string line) {
    line += '\n';
    std::size_t done = 0;
    while (done < line.size()) {
      const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw std::runtime_error(name_ + ": write failed (" + std::strerror(errno) + ")");
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool owned_ = true;
};

}  // namespace icv
