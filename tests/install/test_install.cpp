// Installation: a staged `cmake --install`, then a user's own CMake project that builds an emitted
// filter with two lines (find_package + target_link_libraries), and pkg-config.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "tool_runner.hpp"

namespace {

using icv_test::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

int shell(const std::string& cmd, const TempDir& dir, std::string& log) {
  const int raw = std::system((cmd + " >" + q(dir / ".log") + " 2>&1 </dev/null").c_str());
  log = cmd + "\n" + icv_test::slurp(dir / ".log");
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
}

TEST(Install, ExternalProjectBuildsAnEmittedFilter) {
  TempDir dir;
  const std::string prefix = dir / "prefix";
  std::string log;
  ASSERT_EQ(shell(q(ICV_CMAKE) + " --install " + q(ICV_BUILD_DIR) + " --prefix " + q(prefix), dir, log), 0)
      << log;
  for (const char* f :
       {"include/icv/icimage.hpp", "include/cgpip/version.hpp", "lib/libicv_runtime.a", "lib/libcgpip.a",
        "lib/cmake/icvision/icvisionConfig.cmake", "lib/pkgconfig/icvision.pc", "bin/cgpip-emit",
        "bin/cgpip-prune", "bin/cgpip-evolve", "bin/cgpip-apply", "bin/icv-run", "include/icv/hw/source.hpp",
        "include/icv/filter_plugin.hpp", "lib/libicv_pipeline.a", "lib/libicv_hardware.a"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / ("prefix/" + std::string(f)))) << f;
  }
  // The installed tools: evolve, emit --standalone.
  icv_test::write_synthetic_pair(dir, "pair", 1);
  const std::string bin = prefix + "/bin/";
  ASSERT_EQ(
      shell(q(bin + "cgpip-evolve") + " --train " + q(dir / "pair.png") + ":" + q(dir / "pair_mask.png") +
                " --max-evals 300 --threads 1 --seed 4 --out " + q(dir / "g.json"),
            dir, log),
      0)
      << log;
  const std::string project = dir / "project";
  ASSERT_EQ(shell(q(bin + "cgpip-emit") + " " + q(dir / "g.json") + " --name BoxFinder --standalone --out " +
                      q(project),
                  dir, log),
            0)
      << log;
  std::ofstream(project + "/CMakeLists.txt")
      << "cmake_minimum_required(VERSION 3.22)\n"
         "project(consumer CXX)\n"
         "set(CMAKE_CXX_STANDARD 20)\n"
         "add_compile_options(-Wall -Wextra -Wconversion -Werror)\n"
         "add_executable(box_finder BoxFinder.cpp BoxFinder_main.cpp)\n"
         "find_package(icvision REQUIRED)\n"
         "target_link_libraries(box_finder PRIVATE icvision::runtime)\n";
  const std::string build = dir / "project-build";
  ASSERT_EQ(shell(q(ICV_CMAKE) + " -S " + q(project) + " -B " + q(build) +
                      " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + q(prefix),
                  dir, log),
            0)
      << log;
  ASSERT_EQ(shell(q(ICV_CMAKE) + " --build " + q(build), dir, log), 0) << log;
  ASSERT_EQ(shell(q(build + "/box_finder") + " " + q(dir / "pair.png") + " " + q(dir / "mine.png"), dir, log),
            0)
      << log;
  ASSERT_EQ(shell(q(bin + "cgpip-apply") + " " + q(dir / "g.json") + " " + q(dir / "pair.png") + " --out " +
                      q(dir / "applied"),
                  dir, log),
            0)
      << log;
  const cv::Mat a = cv::imread(dir / "mine.png", cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(dir / "applied/pair.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::countNonZero(a != b), 0);

  // The installed icv-run compiles the emitted .cpp against the installed headers and libraries
  // (the plugin toolchain file of share/icvision) and gives the same mask.
  std::filesystem::create_directories(dir / "frames");
  std::filesystem::copy_file(dir / "pair.png", dir / "frames/pair.png");
  ASSERT_EQ(
      shell(q(bin + "icv-run") + " --filter box=" + q(project + "/BoxFinder.cpp") + " --cache " +
                q(dir / "cache") + " --source dir:" + q(dir / "frames") + " --masks " + q(dir / "run_masks"),
            dir, log),
      0)
      << log;
  const std::string toolchain = icv_test::slurp(dir / "prefix/share/icvision/plugin-toolchain.json");
  EXPECT_NE(toolchain.find(prefix + "/lib"), std::string::npos) << toolchain;
  const cv::Mat c = cv::imread(dir / "run_masks/box/00000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(c.size(), b.size());
  EXPECT_EQ(cv::countNonZero(c != b), 0);

  // pkg-config: the hand-written two-line filter of docs/filters.md.
  if (std::system("command -v pkg-config >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "pkg-config is not installed";
  std::ofstream(dir / "blue.cpp")
      << "#include <icv/icimage.hpp>\n#include <opencv2/imgcodecs.hpp>\n"
         "struct BlueAbove150 : icv::icFilter {\n"
         "  icv::icImage runFilter() override { return InputImages[Blue].threshold(150.0f); }\n"
         "};\n"
         "int main(int, char** argv) {\n"
         "  cv::imwrite(argv[2], BlueAbove150().apply(cv::imread(argv[1])));\n}\n";
  const std::string pc = "PKG_CONFIG_PATH=" + q(prefix + "/lib/pkgconfig") + " pkg-config";
  ASSERT_EQ(shell("c++ -O2 -Wall -Wextra -Wconversion -Werror " + q(dir / "blue.cpp") + " -o " +
                      q(dir / "blue") + " $(" + pc + " --cflags --libs --static icvision)",
                  dir, log),
            0)
      << log;
  ASSERT_EQ(shell(q(dir / "blue") + " " + q(dir / "pair.png") + " " + q(dir / "blue.png"), dir, log), 0)
      << log;
  const cv::Mat image = cv::imread(dir / "pair.png"),
                blue = cv::imread(dir / "blue.png", cv::IMREAD_UNCHANGED);
  std::vector<cv::Mat> planes;
  cv::split(image, planes);
  EXPECT_EQ(cv::countNonZero(blue != (planes[0] > 150)), 0);
}

}  // namespace
