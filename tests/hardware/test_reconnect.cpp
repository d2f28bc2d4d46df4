// ReconnectingSource with an opener that fails on demand: attempts, back-off, give-up, stop requests.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/reconnect.hpp"

namespace {

using icv::hw::ReconnectingSource;
using Kind = icv::hw::ReadResult::Kind;
using std::chrono::milliseconds;

// A camera that cannot be opened while `plan` says so: each opener call takes the next entry;
// -1 fails the open, n >= 0 opens a connection that delivers n frames and then drops.
struct FlakyCamera {
  std::vector<int> plan;
  int calls = 0;
  int frames = 0;  // delivered over all connections, numbered in the frames' value

  ReconnectingSource::Opener opener() {
    return [this]() -> std::unique_ptr<icv::hw::FrameSource> {
      const int step = calls < static_cast<int>(plan.size()) ? plan[static_cast<std::size_t>(calls)] : -1;
      ++calls;
      if (step < 0) return nullptr;
      std::vector<icv::hw::ReadResult> script;
      for (int i = 0; i < step; ++i) {
        auto r = hw_test::frame_at(0.0, i, frames++);
        r.frame.origin.clear();
        script.push_back(r);
      }
      return std::make_unique<hw_test::ScriptedSource>(script, true);
    };
  }
};

icv::hw::SourceInfo live(const std::string& spec) {
  icv::hw::SourceInfo info;
  info.spec = spec;
  info.kind = "camera";
  info.live = true;
  return info;
}

icv::hw::SourceOptions fast(int max_reconnects, std::vector<std::string>* log = nullptr) {
  icv::hw::SourceOptions options;
  options.initial_backoff = milliseconds(1);
  options.max_backoff = milliseconds(4);
  options.max_reconnects = max_reconnects;
  if (log) options.log = [log](const std::string& line) { log->push_back(line); };
  return options;
}

TEST(Backoff, DoublesUpToTheCap) {
  EXPECT_EQ(icv::hw::backoff_delay(1, milliseconds(100), milliseconds(2000)), milliseconds(100));
  EXPECT_EQ(icv::hw::backoff_delay(2, milliseconds(100), milliseconds(2000)), milliseconds(200));
  EXPECT_EQ(icv::hw::backoff_delay(5, milliseconds(100), milliseconds(2000)), milliseconds(1600));
  EXPECT_EQ(icv::hw::backoff_delay(6, milliseconds(100), milliseconds(2000)), milliseconds(2000));
  EXPECT_EQ(icv::hw::backoff_delay(1000, milliseconds(100), milliseconds(2000)), milliseconds(2000));
  EXPECT_EQ(icv::hw::backoff_delay(1, milliseconds(500), milliseconds(300)), milliseconds(300));
  EXPECT_EQ(icv::hw::backoff_delay(3, milliseconds(0), milliseconds(300)), milliseconds(0));
}

TEST(Reconnecting, RetriesTheFirstOpenThenStreams) {
  FlakyCamera camera{{-1, -1, -1, 2}};
  std::vector<std::string> log;
  ReconnectingSource source(live("camera:0"), camera.opener(), fast(5, &log));
  EXPECT_EQ(camera.calls, 4);
  EXPECT_EQ(source.open_calls(), 4);
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[0], "camera:0: cannot open, reconnect attempt 1 of 5 in 1 ms");
  EXPECT_EQ(log[1], "camera:0: cannot open, reconnect attempt 2 of 5 in 2 ms");
  EXPECT_EQ(log[2], "camera:0: cannot open, reconnect attempt 3 of 5 in 4 ms");
  EXPECT_EQ(log[3], "camera:0: reconnected");
  const auto a = source.next();
  const auto b = source.next();
  ASSERT_EQ(a.kind, Kind::Frame);
  ASSERT_EQ(b.kind, Kind::Frame);
  EXPECT_EQ(a.frame.index, 0);
  EXPECT_EQ(b.frame.index, 1);
  EXPECT_EQ(a.frame.origin, "camera:0#0");
  EXPECT_EQ(b.frame.origin, "camera:0#1");
}

TEST(Reconnecting, GivesUpAtConstructionAfterMaxReconnects) {
  FlakyCamera camera;  // never opens
  std::vector<std::string> log;
  try {
    ReconnectingSource source(live("camera:3"), camera.opener(), fast(3, &log));
    FAIL() << "no SourceError";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_EQ(std::string(e.what()), "camera:3: cannot open");
  }
  EXPECT_EQ(camera.calls, 4);  // the first open and 3 reconnects
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back(), "camera:3: giving up after 3 reconnect attempts in a row");

  FlakyCamera never;
  EXPECT_THROW(ReconnectingSource(live("camera:4"), never.opener(), fast(0)), icv::hw::SourceError);
  EXPECT_EQ(never.calls, 1);
}

TEST(Reconnecting, ReconnectsAfterALossAndCountsOnlyConsecutiveFailures) {
  // 3 frames, drop, 2 failed opens, 2 frames, drop, then nothing opens again.
  FlakyCamera camera{{3, -1, -1, 2}};
  std::vector<std::string> log;
  ReconnectingSource source(live("url"), camera.opener(), fast(3, &log));
  std::vector<int> values;
  std::vector<std::int64_t> indices;
  for (auto r = source.next(); r.kind != Kind::End; r = source.next()) {
    ASSERT_EQ(r.kind, Kind::Frame);
    values.push_back(r.frame.image.at<uchar>(0, 0));
    indices.push_back(r.frame.index);
  }
  EXPECT_EQ(values, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));  // on across connections
  // 1 + (2 failed + 1 good) + 3 failed after the second loss: the count restarted with the frames.
  EXPECT_EQ(camera.calls, 7);
  EXPECT_EQ(source.next().kind, Kind::End);
  EXPECT_EQ(camera.calls, 7);  // ended for good
  EXPECT_EQ(log.front(), "url: stream lost, reconnect attempt 1 of 3 in 1 ms");
  EXPECT_EQ(log.back(), "url: giving up after 3 reconnect attempts in a row");
}

TEST(Reconnecting, ConnectionsThatDeliverNothingCountAsFailures) {
  FlakyCamera camera{{0, 0, 0, 0, 0, 5}};
  ReconnectingSource source(live("camera:1"), camera.opener(), fast(2));
  EXPECT_EQ(source.next().kind, Kind::End);
  EXPECT_EQ(camera.calls, 3);
}

TEST(Reconnecting, OpenerExceptionsAreFailuresAndLogged) {
  int calls = 0;
  std::vector<std::string> log;
  auto opener = [&calls]() -> std::unique_ptr<icv::hw::FrameSource> {
    if (++calls == 1) throw icv::hw::SourceError("device busy");
    return std::make_unique<hw_test::ScriptedSource>(
        std::vector<icv::hw::ReadResult>{hw_test::frame_at(1.0, 0)}, true);
  };
  ReconnectingSource source(live("camera:2"), opener, fast(2, &log));
  EXPECT_EQ(calls, 2);
  ASSERT_GE(log.size(), 1u);
  EXPECT_EQ(log[0], "camera:2: open failed: device busy");
  EXPECT_EQ(source.next().kind, Kind::Frame);
}

TEST(Reconnecting, BackoffTimesAddUp) {
  FlakyCamera camera{{-1, -1, -1, 1}};
  icv::hw::SourceOptions options;
  options.initial_backoff = milliseconds(20);
  options.max_backoff = milliseconds(40);
  options.max_reconnects = 10;
  std::vector<std::string> log;
  options.log = [&log](const std::string& line) { log.push_back(line); };
  const auto start = std::chrono::steady_clock::now();
  ReconnectingSource source(live("camera:0"), camera.opener(), options);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(camera.calls, 4);
  // The delays it chose (doubling, capped), then a lower bound on the time: an upper bound would
  // measure the machine's load, not the code.
  std::vector<std::string> delays;
  for (const auto& line : log) {
    if (const auto at = line.find(" in ");
        line.find("reconnect attempt") != std::string::npos && at != std::string::npos)
      delays.push_back(line.substr(at + 4));
  }
  EXPECT_EQ(delays, (std::vector<std::string>{"20 ms", "40 ms", "40 ms"}));
  EXPECT_GE(elapsed, milliseconds(20 + 40 + 40));
}

TEST(Reconnecting, StopRequestEndsALongBackoffPromptly) {
  FlakyCamera camera;
  icv::hw::SourceOptions options;
  options.initial_backoff = milliseconds(10000);
  options.max_backoff = milliseconds(10000);
  // The stop is asked for on the third look, during the 10 s back-off: it ends at the next slice
  // of its sleep, not after the 10 s (the bound below is far from both, whatever the load).
  int looks = 0;
  options.should_stop = [&looks] { return ++looks >= 3; };
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(ReconnectingSource(live("camera:0"), camera.opener(), options), icv::hw::SourceError);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_LT(elapsed, milliseconds(5000));
  EXPECT_GE(looks, 3);
  EXPECT_EQ(camera.calls, 1);  // no retry happened

  // While streaming: the loss is not retried once a stop is asked for.
  FlakyCamera streaming{{1, 1}};
  std::atomic<bool> stop{false};
  std::vector<std::string> log;
  icv::hw::SourceOptions stoppable = fast(5, &log);
  stoppable.should_stop = [&stop] { return stop.load(); };
  ReconnectingSource source(live("camera:0"), streaming.opener(), stoppable);
  EXPECT_EQ(source.next().kind, Kind::Frame);
  stop = true;
  EXPECT_EQ(source.next().kind, Kind::End);
  EXPECT_EQ(streaming.calls, 1);
  EXPECT_EQ(log.back(), "camera:0: stop requested, no more reconnect attempts");
}

TEST(Reconnecting, PassesSkippedFramesOnAndKeepsTheRealOrigin) {
  auto opener = []() -> std::unique_ptr<icv::hw::FrameSource> {
    auto good = hw_test::frame_at(2.0, 1);
    good.frame.origin = "dev#a";
    return std::make_unique<hw_test::ScriptedSource>(
        std::vector<icv::hw::ReadResult>{hw_test::skipped_at(1.0, 0, "bad pixels"), good}, true);
  };
  ReconnectingSource source(live("camera:5"), opener, fast(0));
  const auto s = source.next();
  ASSERT_EQ(s.kind, Kind::Skipped);
  EXPECT_EQ(s.reason, "bad pixels");
  EXPECT_EQ(s.frame.index, 0);
  const auto f = source.next();
  ASSERT_EQ(f.kind, Kind::Frame);
  EXPECT_EQ(f.frame.origin, "dev#a");
  EXPECT_EQ(source.next().kind, Kind::End);  // max_reconnects 0: a loss ends at once
  EXPECT_TRUE(source.info().live);
  EXPECT_EQ(source.info().spec, "camera:5");
}

}  // namespace
