// What the icv-run tests share: evolved genomes cached per build, JSON lines, mask scores.
#pragma once

#include <cgpip/fitness.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "tool_runner.hpp"

namespace icv_run_test {

namespace fs = std::filesystem;

// Cameras calibrated at 320x240 (icubEyes.ini form); the icv-run tests stream at 640x480, so
// the stages scale them.
inline constexpr const char* kTestCamerasIni = R"([CAMERA_CALIBRATION_LEFT]
w 320
h 240
fx 257.34
fy 257.34
cx 160.5
cy 120.5
k1 -0.38
k2 0.15
p1 0.0012
p2 -0.0008

[CAMERA_CALIBRATION_RIGHT]
w 320
h 240
fx 255.1
fy 255.1
cx 158.2
cy 121.7
k1 -0.37
k2 0.14
p1 -0.0006
p2 0.0009
)";

// Polls `condition` every 10 ms until it holds (true) or `within` has passed (false).
template <typename F>
bool eventually(F condition, std::chrono::milliseconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// A genome evolved once per build folder (evolution is deterministic for a seed, so every test
// process that asks gets the same one; cgpip-evolve writes it atomically).
inline fs::path evolved_genome(const std::string& name, const std::string& evolve_args) {
  const fs::path dir = icv_test::bin_dir().parent_path() / "test-fixtures";
  fs::create_directories(dir);
  const fs::path genome = dir / (name + ".json");
  if (!fs::exists(genome)) {
    icv_test::TempDir scratch;
    const auto r =
        icv_test::run_tool("cgpip-evolve", evolve_args + " --quiet --out '" + genome.string() + "'", scratch);
    if (r.status != 0) throw std::runtime_error("cgpip-evolve failed: " + r.err);
  }
  return genome;
}

inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

inline double pooled_mcc(const std::vector<std::pair<cv::Mat, cv::Mat>>& predicted_and_truth) {
  cgpip::Counts total;
  for (const auto& [p, t] : predicted_and_truth) {
    total += cgpip::count_binary(p, t);
  }
  return cgpip::mcc(total);
}

inline std::string q(const std::string& s) { return "'" + s + "'"; }

// A hand-written filter: the green channel above 100 (the ball of the dataDumper sample).
inline const char* kGreenBallCpp = R"(#include <icv/icimage.hpp>

struct GreenBall : icv::icFilter {
  icv::icImage runFilter() override { return InputImages[Green].threshold(100.0f); }
};
)";

}  // namespace icv_run_test
