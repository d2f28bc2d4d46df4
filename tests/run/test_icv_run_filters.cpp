// icv-run's filters: genomes, emitted C++ compiled and cached, plugins, and compiler errors.
#include <gtest/gtest.h>

#include <fstream>

#include "run_support.hpp"

namespace {

using namespace icv_run_test;
using icv_test::run_tool;
using icv_test::TempDir;

// A genome on the synthetic pairs, emitted as C++.
struct EmittedFilter {
  fs::path genome, cpp;
};

EmittedFilter emitted(const TempDir& dir) {
  icv_test::write_synthetic_pair(dir, "a", 1);
  icv_test::write_synthetic_pair(dir, "b", 7);
  EmittedFilter f;
  f.genome =
      evolved_genome("synthetic-box", "--train " + q(dir / "a.png") + ":" + q(dir / "a_mask.png") +
                                          " --train " + q(dir / "b.png") + ":" + q(dir / "b_mask.png") +
                                          " --max-evals 1500 --seed 3 --threads 2");
  const auto r =
      run_tool("cgpip-emit", q(f.genome.string()) + " --name BoxFinder --out " + q(dir / "emitted"), dir);
  if (r.status != 0) throw std::runtime_error("cgpip-emit failed: " + r.err);
  f.cpp = dir / "emitted/BoxFinder.cpp";
  return f;
}

void write_frames(const TempDir& dir, const std::string& sub, int count) {
  fs::create_directories(dir / sub);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(60, 80, CV_8UC3);
    cv::RNG rng(static_cast<std::uint64_t>(100 + i));
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(50), cv::Scalar::all(140));
    cv::rectangle(image, cv::Rect(5 + 3 * i, 10 + i, 24, 18), cv::Scalar(40, 40, 210), cv::FILLED);
    cv::imwrite(dir / cv::format("%s/frame%d.png", sub.c_str(), i), image);
  }
}

TEST(IcvRunFilters, EmittedCppGenomeAndPluginGiveTheSameMasksAndBlobs) {
  TempDir dir;
  const EmittedFilter f = emitted(dir);
  write_frames(dir, "frames", 12);
  const std::string common = " --source dir:" + q(dir / "frames") + " --cache " + q(dir / "cache");
  const auto genome = run_tool("icv-run",
                               "--filter box=" + q(f.genome.string()) + common + " --masks " +
                                   q(dir / "m_genome") + " --detections - --quiet",
                               dir);
  ASSERT_EQ(genome.status, 0) << genome.err;
  const auto cpp = run_tool("icv-run",
                            "--filter box=" + q(f.cpp.string()) + common + " --masks " + q(dir / "m_cpp") +
                                " --detections - --verbose",
                            dir);
  ASSERT_EQ(cpp.status, 0) << cpp.err;
  EXPECT_NE(cpp.err.find("compiling"), std::string::npos) << cpp.err;
  // The compiled plugin, named by --compile-only, loads as a .so.
  const auto compiled = run_tool(
      "icv-run",
      "--filter box=" + q(f.cpp.string()) + " --cache " + q(dir / "cache") + " --compile-only --verbose",
      dir);
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  EXPECT_NE(compiled.err.find("cached"), std::string::npos) << "an unchanged source is not compiled again";
  EXPECT_EQ(compiled.err.find("compiling"), std::string::npos) << compiled.err;
  ASSERT_EQ(compiled.out.rfind("box ", 0), 0u) << compiled.out;
  const std::string so = compiled.out.substr(4, compiled.out.size() - 5);
  EXPECT_TRUE(fs::is_regular_file(so)) << so;
  const auto plugin = run_tool(
      "icv-run", "--filter box=" + q(so) + common + " --masks " + q(dir / "m_so") + " --detections - --quiet",
      dir);
  ASSERT_EQ(plugin.status, 0) << plugin.err;

  const auto a = json_lines(genome.out), b = json_lines(cpp.out), c = json_lines(plugin.out);
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(b.size(), 12u);
  ASSERT_EQ(c.size(), 12u);
  int found = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["filters"]["box"]["left"]["blobs"], b[i]["filters"]["box"]["left"]["blobs"]) << i;
    EXPECT_EQ(a[i]["filters"]["box"]["left"]["blobs"], c[i]["filters"]["box"]["left"]["blobs"]) << i;
    const cv::Mat mg = cv::imread(dir / cv::format("m_genome/box/%08zu.png", i), cv::IMREAD_UNCHANGED);
    const cv::Mat mc = cv::imread(dir / cv::format("m_cpp/box/%08zu.png", i), cv::IMREAD_UNCHANGED);
    const cv::Mat ms = cv::imread(dir / cv::format("m_so/box/%08zu.png", i), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mg.empty());
    ASSERT_EQ(mg.size(), mc.size());
    EXPECT_EQ(cv::countNonZero(mg != mc), 0) << i;
    EXPECT_EQ(cv::countNonZero(mg != ms), 0) << i;
    found += !a[i]["filters"]["box"]["left"]["blobs"].empty();
  }
  EXPECT_GE(found, 10) << "the box is found in most frames";
}

TEST(IcvRunFilters, SeveralFiltersRunOnEveryFrame) {
  TempDir dir;
  const EmittedFilter f = emitted(dir);
  write_frames(dir, "frames", 4);
  // A hand-written filter: red above 200 is exactly the box (the noise stays below 140).
  std::ofstream(dir / "RedBox.cpp")
      << "#include <icv/icimage.hpp>\nstruct RedBox : icv::icFilter {\n"
         "  icv::icImage runFilter() override { return InputImages[Red].threshold(200.0f); }\n};\n";
  const auto r = run_tool("icv-run",
                          "--filter box=" + q(f.genome.string()) + " --filter box_cpp=" + q(f.cpp.string()) +
                              " --filter red=" + q(dir / "RedBox.cpp") + " --cache " + q(dir / "cache") +
                              " --source dir:" + q(dir / "frames") + " --detections - --quiet --threads 2",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const auto& line = lines[i];
    ASSERT_EQ(line["filters"].size(), 3u);
    EXPECT_EQ(line["filters"]["box"]["left"]["blobs"], line["filters"]["box_cpp"]["left"]["blobs"]);
    const auto& red = line["filters"]["red"]["left"]["blobs"];
    ASSERT_EQ(red.size(), 1u) << line.dump();
    EXPECT_EQ(red[0]["x"], 5 + 3 * i);
    EXPECT_EQ(red[0]["y"], 10 + i);
    EXPECT_EQ(red[0]["w"], 24);
    EXPECT_EQ(red[0]["h"], 18);
    EXPECT_EQ(red[0]["area"], 24 * 18);
    EXPECT_GE(line["filters"]["red"]["left"]["ms"].get<double>(), 0.0);
  }
}

TEST(IcvRunFilters, CompilerErrorsNameTheFileAndShowTheSourceLine) {
  TempDir dir;
  std::ofstream(dir / "Broken.cpp")
      << "#include <icv/icimage.hpp>\n\nstruct Broken : icv::icFilter {\n"
         "  icv::icImage runFilter() override { return InputImages[Green].nosuchMethod(1); }\n};\n";
  const auto r =
      run_tool("icv-run",
               "--filter broken=" + q(dir / "Broken.cpp") + " --cache " + q(dir / "cache") +
                   " --source dir:" + q(dir.path().string()) + " --detections " + q(dir / "d.jsonl"),
               dir);
  EXPECT_EQ(r.status, 2) << r.err;
  const std::string first_line = r.err.substr(0, r.err.find('\n'));
  EXPECT_NE(first_line.find("Broken.cpp"), std::string::npos) << r.err;
  EXPECT_NE(first_line.find("does not compile"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Broken.cpp:4"), std::string::npos) << "the error's line: " << r.err;
  EXPECT_NE(r.err.find("nosuchMethod(1)"), std::string::npos) << "the source line itself: " << r.err;
  EXPECT_FALSE(fs::exists(dir / "d.jsonl")) << "no output before the filters load";
  // Nothing half-built is left in the cache.
  for (const auto& entry : fs::directory_iterator(dir / "cache")) ADD_FAILURE() << entry.path();
}

TEST(IcvRunFilters, SourcesWithoutAFilterClassOrWithTwoAreRejected) {
  TempDir dir;
  std::ofstream(dir / "None.cpp") << "int f() { return 1; }\n";
  std::ofstream(dir / "Two.cpp")
      << "#include <icv/icimage.hpp>\nstruct A : icv::icFilter { icv::icImage runFilter() "
         "override { return InputImages[0]; } };\nstruct B : public icv::icFilter { "
         "icv::icImage runFilter() override { return InputImages[1]; } };\n";
  for (const char* file : {"None.cpp", "Two.cpp"}) {
    const auto r = run_tool("icv-run",
                            std::string("--filter x=") + q(dir / file) + " --cache " + q(dir / "cache") +
                                " --source dir:" + q(dir.path().string()),
                            dir);
    EXPECT_EQ(r.status, 2) << file << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  }
}

TEST(IcvRunFilters, ASharedLibraryThatIsNoPluginIsRejected) {
  TempDir dir;
  const fs::path libm = "/lib/x86_64-linux-gnu/libm.so.6";
  if (!fs::exists(libm)) GTEST_SKIP() << "no " << libm;
  fs::copy_file(libm, dir / "libm.so");
  const auto r = run_tool(
      "icv-run", "--filter x=" + q(dir / "libm.so") + " --source dir:" + q(dir.path().string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not an icvision filter plugin"), std::string::npos) << r.err;
  EXPECT_EQ(icv_test::count_lines(r.err), 1) << r.err;
}

}  // namespace
