// Runs a built command-line tool in a shell and captures its exit status and output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace icv_test {

struct ToolResult {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh temporary folder, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("icv-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Runs a program (absolute path) with a shell-quoted argument string.
inline ToolResult run_program(const std::string& program, const std::string& args, const TempDir& scratch) {
  const std::string out = scratch / ".stdout", err = scratch / ".stderr";
  const std::string cmd = "'" + program + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  ToolResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Runs `tool` (a name in the build's bin folder) with a shell-quoted argument string.
inline ToolResult run_tool(const std::string& tool, const std::string& args, const TempDir& scratch) {
  return run_program((bin_dir() / tool).string(), args, scratch);
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A labelled synthetic pair written to `dir`: a red box on a noisy table.
inline void write_synthetic_pair(const TempDir& dir, const std::string& stem, int shift) {
  cv::Mat image(60, 80, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(17 + shift));
  rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(50), cv::Scalar::all(140));
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
  const cv::Rect box(10 + shift, 12, 24, 18);
  cv::rectangle(image, box, cv::Scalar(40, 40, 210), cv::FILLED);
  cv::rectangle(mask, box, cv::Scalar(255), cv::FILLED);
  cv::imwrite(dir / (stem + ".png"), image);
  cv::imwrite(dir / (stem + "_mask.png"), mask);
}

// Two synthetic pairs a.png and b.png in `dir`, as --train flags: `train` (solvable) and
// `unsolvable` (masks swapped, so no filter is perfect and a run never stops at the target).
struct TrainingPairs {
  explicit TrainingPairs(const TempDir& dir) {
    write_synthetic_pair(dir, "a", 0);
    write_synthetic_pair(dir, "b", 30);
    const auto pair = [&](const char* image, const char* mask) {
      return "--train '" + dir / image + ":" + dir / mask + "'";
    };
    train = pair("a.png", "a_mask.png") + " " + pair("b.png", "b_mask.png");
    unsolvable = pair("a.png", "b_mask.png") + " " + pair("b.png", "a_mask.png");
  }
  std::string train, unsolvable;
};

}  // namespace icv_test
