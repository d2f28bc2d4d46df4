// natural_less, open_source's spec parsing and errors, and RealtimePacer's timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/source.hpp"

namespace {

using icv::hw::natural_less;
using std::chrono::milliseconds;

TEST(NaturalLess, NumbersCompareByValue) {
  EXPECT_TRUE(natural_less("frame2", "frame10"));
  EXPECT_FALSE(natural_less("frame10", "frame2"));
  EXPECT_TRUE(natural_less("x9y", "x10a"));
  EXPECT_TRUE(natural_less("a", "a1"));
  EXPECT_FALSE(natural_less("a1", "a"));
  EXPECT_FALSE(natural_less("same", "same"));
  EXPECT_FALSE(natural_less("", ""));
  EXPECT_TRUE(natural_less("", "a"));
  // Equal values: fewer leading zeros first.
  EXPECT_TRUE(natural_less("img7", "img007"));
  EXPECT_FALSE(natural_less("img007", "img7"));
  EXPECT_TRUE(natural_less("1", "01"));
  EXPECT_TRUE(natural_less("0", "00"));
  // A later difference wins over leading zeros only when the values tie there too.
  EXPECT_TRUE(natural_less("a01b", "a1c") == false && natural_less("a1c", "a01b"));
  // Longer than any integer type.
  EXPECT_TRUE(natural_less("a99999999999999999999999", "a100000000000000000000000"));
  // Other characters by byte: upper case before lower case, '.' before digits.
  EXPECT_TRUE(natural_less("B", "a"));
  EXPECT_TRUE(natural_less("a.png", "a1.png"));
  EXPECT_TRUE(natural_less("frame_2", "frame_10"));
}

TEST(NaturalLess, SortsFileNamesAndIsAStrictOrder) {
  std::vector<std::string> names = {"frame10.png", "frame2.png", "frame1.png", "frame02.png", "frame001.png",
                                    "frame.png",   "a100b",      "a20b",       "a3b",         "a3a",
                                    "b",           "B",          "10",         "9",           "",
                                    "x1y2",        "x1y10",      "x01y1"};
  std::vector<std::string> sorted = names;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return natural_less(a, b); });
  EXPECT_EQ(sorted, (std::vector<std::string>{"", "9", "10", "B", "a3a", "a3b", "a20b", "a100b", "b",
                                              "frame.png", "frame1.png", "frame001.png", "frame2.png",
                                              "frame02.png", "frame10.png", "x1y2", "x1y10", "x01y1"}));
  for (const auto& a : names) {
    EXPECT_FALSE(natural_less(a, a)) << a;
    for (const auto& b : names) {
      if (a != b) {
        EXPECT_NE(natural_less(a, b), natural_less(b, a)) << a << " " << b;
      }
      for (const auto& c : names) {
        if (natural_less(a, b) && natural_less(b, c)) {
          EXPECT_TRUE(natural_less(a, c)) << a << " " << b << " " << c;
        }
      }
    }
  }
}

TEST(OpenSource, BadSpecsListTheAcceptedForms) {
  for (const std::string spec :
       {"", "frames", "foo:bar", "dir:", "video:", "datadumper:", "camera:", "camera:x", "camera:-1",
        "camera:1.5", "camera:2 ", "ftp://host/x", "rtsp://", "http:/x"}) {
    try {
      icv::hw::open_source(spec);
      ADD_FAILURE() << "no SourceError for '" << spec << "'";
    } catch (const icv::hw::SourceError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("'" + spec + "'"), std::string::npos) << m;
      EXPECT_NE(m.find("dir:PATH, video:PATH, datadumper:PATH, camera:N"), std::string::npos) << m;
      EXPECT_NE(m.find("rtsp://"), std::string::npos) << m;
    }
  }
}

TEST(OpenSource, KindsAndInfoFromTheSpec) {
  hw_test::TempDir tmp;
  ASSERT_TRUE(cv::imwrite((tmp / "a.png").string(), hw_test::pattern({4, 4}, CV_8UC3, 1)));
  icv::hw::SourceOptions options;
  options.dir_fps = 12.5;
  auto source = icv::hw::open_source("dir:" + tmp.path().string(), options);
  EXPECT_EQ(source->info().kind, "dir");
  EXPECT_DOUBLE_EQ(source->info().nominal_fps, 12.5);
  EXPECT_EQ(source->info().frame_count, 1);
  // The prefix is not case-sensitive, the path is taken as it is.
  EXPECT_EQ(icv::hw::open_source("DIR:" + tmp.path().string())->info().kind, "dir");
}

TEST(RealtimePacer, FramesAreDueAtTheirOffsetFromTheFirstCall) {
  using Clock = icv::hw::RealtimePacer::Clock;
  icv::hw::RealtimePacer pacer;
  const Clock::time_point origin{std::chrono::seconds(1000)};
  EXPECT_EQ(pacer.due(1000.0, origin), std::nullopt);  // the first call sets the origin
  // (Offsets exact in binary, so that the nanoseconds compare equal.)
  EXPECT_EQ(pacer.due(1000.0625, origin + milliseconds(3)), origin + std::chrono::microseconds(62500));
  // Earlier than the first, equal, NaN: not delayed.
  EXPECT_EQ(pacer.due(999.0, origin + milliseconds(90)), std::nullopt);
  EXPECT_EQ(pacer.due(1000.0, origin + milliseconds(90)), std::nullopt);
  EXPECT_EQ(pacer.due(std::nan(""), origin + milliseconds(90)), std::nullopt);
  // Measured from the first call, whenever it is asked: a frame asked for late is due in the past
  // (so wait() returns at once), and sleep overshoot does not add up.
  EXPECT_EQ(pacer.due(1000.25, origin + milliseconds(500)), origin + milliseconds(250));
  EXPECT_EQ(pacer.due(1001.0, origin + milliseconds(500)), origin + milliseconds(1000));
}

TEST(RealtimePacer, WaitSleepsAtLeastUntilTheRecordedOffset) {
  icv::hw::RealtimePacer pacer;
  const auto start = std::chrono::steady_clock::now();
  pacer.wait(1000.0);
  pacer.wait(1000.08);
  // A lower bound only: how much later the thread runs again depends on the machine's load.
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(80));
}

}  // namespace
