// StereoPairer by index and by timestamp, with scripted sources: pairs, skips and unmatched counts.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/source.hpp"

namespace {

using icv::hw::ReadResult;
using icv::hw::StereoOptions;
using icv::hw::StereoPairer;
using icv::hw::StereoResult;

std::unique_ptr<icv::hw::FrameSource> frames(const std::vector<double>& times, bool live = false) {
  std::vector<ReadResult> script;
  for (std::size_t i = 0; i < times.size(); ++i) {
    script.push_back(hw_test::frame_at(times[i], static_cast<std::int64_t>(i), static_cast<int>(i)));
  }
  return std::make_unique<hw_test::ScriptedSource>(script, live);
}

// "L<index>/R<index>" for pairs, "skip:<reason>" for skips: the whole run as one comparable list.
std::vector<std::string> run(StereoPairer& pairer) {
  std::vector<std::string> out;
  for (StereoResult r = pairer.next(); r.kind != StereoResult::Kind::End; r = pairer.next()) {
    if (r.kind == StereoResult::Kind::Skipped) {
      out.push_back("skip:" + r.reason);
    } else {
      out.push_back("L" + std::to_string(r.pair.left.index) + "/R" + std::to_string(r.pair.right.index));
    }
  }
  EXPECT_EQ(pairer.next().kind, StereoResult::Kind::End);
  return out;
}

StereoOptions by_index() { return {StereoOptions::Mode::Index, 0.0}; }
StereoOptions by_time(double tolerance) { return {StereoOptions::Mode::Timestamp, tolerance}; }

TEST(StereoIndex, PairsTheKthDeliveredFramesAndPassesSkipsOn) {
  std::vector<ReadResult> left = {hw_test::frame_at(0, 0), hw_test::frame_at(1, 1),
                                  hw_test::skipped_at(2, 2, "cannot decode image"), hw_test::frame_at(3, 3),
                                  hw_test::frame_at(4, 4)};
  StereoPairer pairer(std::make_unique<hw_test::ScriptedSource>(left), frames({10, 11, 12, 13, 14, 15}),
                      by_index());
  EXPECT_EQ(run(pairer),
            (std::vector<std::string>{"L0/R0", "L1/R1", "skip:left: cannot decode image", "L3/R2", "L4/R3"}));
  EXPECT_EQ(pairer.unmatched_left(), 0);
  EXPECT_EQ(pairer.unmatched_right(), 2);  // R4, R5 after the left ended
}

TEST(StereoIndex, RightSkipsArePrefixedAndLeftRemaindersCounted) {
  std::vector<ReadResult> right = {hw_test::skipped_at(0, 0, "frame x is 2x2"), hw_test::frame_at(1, 1)};
  StereoPairer pairer(frames({0, 1, 2, 3}), std::make_unique<hw_test::ScriptedSource>(right), by_index());
  EXPECT_EQ(run(pairer), (std::vector<std::string>{"skip:right: frame x is 2x2", "L0/R1"}));
  EXPECT_EQ(pairer.unmatched_left(), 3);
  EXPECT_EQ(pairer.unmatched_right(), 0);
}

TEST(StereoTimestamp, MergesWithinToleranceAndDropsTheOlderFrame) {
  StereoPairer pairer(frames({0.00, 0.10, 0.20, 0.30, 0.40}), frames({0.005, 0.13, 0.205, 0.31, 0.50, 0.60}),
                      by_time(0.02));
  // L1 (0.10) vs R1 (0.13): too far, the left is older -> dropped; then R1 is older than L2.
  EXPECT_EQ(run(pairer), (std::vector<std::string>{"L0/R0", "L2/R2", "L3/R3"}));
  EXPECT_EQ(pairer.unmatched_left(), 2);   // L1, L4
  EXPECT_EQ(pairer.unmatched_right(), 3);  // R1, R4, R5
}

TEST(StereoTimestamp, ToleranceIsInclusiveAndResultsAreDeterministic) {
  const auto once = [] {
    StereoPairer pairer(frames({1.0, 2.0, 3.0}), frames({1.25, 2.5, 3.75}), by_time(0.5));
    auto out = run(pairer);
    out.push_back(std::to_string(pairer.unmatched_left()) + "," + std::to_string(pairer.unmatched_right()));
    return out;
  };
  const auto first = once();
  EXPECT_EQ(first, (std::vector<std::string>{"L0/R0", "L1/R1", "1,1"}));
  EXPECT_EQ(once(), first);
}

TEST(StereoTimestamp, SkippedFramesOfEitherSideArePassedOn) {
  std::vector<ReadResult> right = {hw_test::frame_at(0.0, 0), hw_test::skipped_at(0.1, 1, "missing file"),
                                   hw_test::frame_at(0.2, 2)};
  StereoPairer pairer(frames({0.0, 0.1, 0.2}), std::make_unique<hw_test::ScriptedSource>(right),
                      by_time(0.01));
  EXPECT_EQ(run(pairer), (std::vector<std::string>{"L0/R0", "skip:right: missing file", "L2/R2"}));
  EXPECT_EQ(pairer.unmatched_left(), 1);
  EXPECT_EQ(pairer.unmatched_right(), 0);
}

TEST(StereoPairing, EmptySideLeavesTheOtherUnmatchedAndLiveSidesAreNotDrained) {
  StereoPairer empty_left(frames({}), frames({0, 1, 2}), by_time(0.1));
  EXPECT_TRUE(run(empty_left).empty());
  EXPECT_EQ(empty_left.unmatched_right(), 3);

  // A live right eye never ends: when the left ends, only the frame already read is counted.
  StereoPairer live_right(frames({0.0}), frames({0.0, 1.0, 2.0, 3.0}, true), by_time(0.1));
  EXPECT_EQ(run(live_right), (std::vector<std::string>{"L0/R0"}));
  EXPECT_EQ(live_right.unmatched_right(), 1);
  EXPECT_TRUE(live_right.right_info().live);
  EXPECT_FALSE(live_right.left_info().live);
}

}  // namespace
