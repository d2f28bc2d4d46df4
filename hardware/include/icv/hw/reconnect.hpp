// The reconnect policy of live sources (cameras, stream URLs), on its own so that it can be tested
// without a camera: the source is made by an "opener", and a lost or unopenable stream is reopened
// with exponential back-off as SourceOptions describes.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "icv/hw/source.hpp"

namespace icv::hw {

class ReconnectingSource : public FrameSource {
 public:
  // Returns the opened source, or nullptr (or throws) when it cannot open. A source that opens but
  // whose first next() is End counts as a failed attempt too.
  using Opener = std::function<std::unique_ptr<FrameSource>()>;

  // Opens at once. When the first open fails it retries, waiting initial_backoff, doubling up to
  // max_backoff, at most max_reconnects times; throws SourceError "<spec>: cannot open" when every
  // attempt failed or should_stop asked to give up.
  ReconnectingSource(SourceInfo info, Opener open, SourceOptions options);

  // Frames of the current connection, renumbered across reconnects. When the stream ends it is
  // reopened the same way; End once max_reconnects attempts in a row failed (the count restarts
  // at every delivered frame) or should_stop returned true.
  ReadResult next() override;
  const SourceInfo& info() const override { return info_; }

  int open_calls() const { return open_calls_; }  // calls of the opener so far, for diagnostics

 private:
  bool try_open();
  bool reopen(std::string why);
  bool sleep_unless_stopped(std::chrono::milliseconds duration) const;
  bool stop_requested() const;
  void log(const std::string& line) const;

  SourceInfo info_;
  Opener open_;
  SourceOptions options_;
  std::unique_ptr<FrameSource> source_;
  int failures_ = 0;  // reconnect attempts since the last delivered frame
  int open_calls_ = 0;
  std::int64_t index_ = 0;
  bool ended_ = false;
};

// The wait before reconnect attempt `attempt` (1-based): initial doubled attempt-1 times, at most
// `max` (and never negative).
std::chrono::milliseconds backoff_delay(int attempt, std::chrono::milliseconds initial,
                                        std::chrono::milliseconds max);

}  // namespace icv::hw
