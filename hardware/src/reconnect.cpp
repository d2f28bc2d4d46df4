// ReconnectingSource: exponential back-off around an opener, stoppable between short sleeps.
#include "icv/hw/reconnect.hpp"

#include <algorithm>
#include <exception>
#include <string>
#include <thread>
#include <utility>

namespace icv::hw {
namespace {

// Sleeps are cut into slices this long so that a stop request is seen promptly.
constexpr std::chrono::milliseconds kSleepSlice{50};

}  // namespace

std::chrono::milliseconds backoff_delay(int attempt, std::chrono::milliseconds initial,
                                        std::chrono::milliseconds max) {
  const auto cap = std::max(max, std::chrono::milliseconds{0});
  auto delay = std::clamp(initial, std::chrono::milliseconds{0}, cap);
  // Doubling stops at the cap, so large attempt numbers cannot overflow.
  for (int i = 1; i < attempt && delay < cap; ++i) delay = std::min(delay * 2, cap);
  return delay;
}

ReconnectingSource::ReconnectingSource(SourceInfo info, Opener open, SourceOptions options)
    : info_(std::move(info)), open_(std::move(open)), options_(std::move(options)) {
  if (try_open()) return;
  if (!reopen("cannot open")) throw SourceError(info_.spec + ": cannot open");
}

ReadResult ReconnectingSource::next() {
  while (!ended_) {
    if (!source_) {
      ended_ = true;
      break;
    }
    ReadResult r = source_->next();
    if (r.kind == ReadResult::Kind::End) {
      source_.reset();
      if (!reopen("stream lost")) {
        ended_ = true;
        break;
      }
      continue;
    }
    if (r.kind == ReadResult::Kind::Frame) failures_ = 0;
    // Each connection counts from 0; the stream as a whole counts on.
    r.frame.index = index_++;
    if (r.frame.origin.empty()) r.frame.origin = info_.spec + "#" + std::to_string(r.frame.index);
    return r;
  }
  return {};
}

bool ReconnectingSource::try_open() {
  ++open_calls_;
  std::string error;
  try {
    source_ = open_();
  } catch (const std::exception& e) {
    source_.reset();
    error = e.what();
  }
  if (!source_) {
    if (!error.empty()) log(info_.spec + ": open failed: " + error);
    return false;
  }
  if (info_.nominal_fps <= 0.0) info_.nominal_fps = source_->info().nominal_fps;
  return true;
}

bool ReconnectingSource::reopen(std::string why) {
  while (failures_ < options_.max_reconnects) {
    ++failures_;
    const auto delay = backoff_delay(failures_, options_.initial_backoff, options_.max_backoff);
    log(info_.spec + ": " + why + ", reconnect attempt " + std::to_string(failures_) + " of " +
        std::to_string(options_.max_reconnects) + " in " + std::to_string(delay.count()) + " ms");
    if (!sleep_unless_stopped(delay)) {
      log(info_.spec + ": stop requested, no more reconnect attempts");
      return false;
    }
    if (try_open()) {
      log(info_.spec + ": reconnected");
      return true;
    }
    why = "cannot open";
  }
  log(info_.spec + ": giving up after " + std::to_string(options_.max_reconnects) +
      " reconnect attempts in a row");
  return false;
}

bool ReconnectingSource::sleep_unless_stopped(std::chrono::milliseconds duration) const {
  const auto until = std::chrono::steady_clock::now() + duration;
  for (;;) {
    if (stop_requested()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now >= until) return true;
    std::this_thread::sleep_until(std::min(until, now + kSleepSlice));
  }
}

bool ReconnectingSource::stop_requested() const { return options_.should_stop && options_.should_stop(); }

void ReconnectingSource::log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

}  // namespace icv::hw
