// A live YARP camera as a FrameSource: open_source("yarp:/icub/cam/left", options) returns one.
//
// A connection thread decodes every image message as it arrives (rgb/rgba are converted to BGR
// straight from the received bytes into the frame, bgr/mono copied row by row; row padding
// dropped) into a frame buffer taken from a pool, and keeps only the newest: next() returns it
// (waiting for one newer than the last), so a slow consumer gets the latest frame, not a backlog
// (YARP's BufferedPort semantics; older undelivered frames are counted as overwritten). Frame
// buffers come back to the pool when every copy of the cv::Mat is released: once running,
// nothing is allocated per frame. Timestamps and sequence numbers are the sender's envelope
// (the receive time when a message has none); Frame::origin is left empty (a string a frame
// would be an allocation a frame), the sequence says which frame it was.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icv/hw/source.hpp"
#include "icv/hw/yarp/image.hpp"
#include "icv/hw/yarp/input_port.hpp"

namespace icv::hw::yarp {

struct ImageSourceOptions {
  InputOptions input;
  ImageOptions image;                 // tags, pixel limit, which top_is_low flips rows
  std::size_t pool = 16;              // frame buffers kept for reuse
  std::function<bool()> should_stop;  // polled while next() waits (e.g. SIGINT seen)
};

struct ImageSourceStats {
  InputStats input;
  std::int64_t frames = 0;             // returned by next()
  std::int64_t overwritten = 0;        // decoded, then replaced by a newer frame before next() took it
  std::int64_t skipped = 0;            // messages that were not images, or of an unsupported pixel code
  std::int64_t buffers_allocated = 0;  // frame buffers made so far: constant once running
};

// Frame buffers reused once nobody holds them any more (cv::Mat reference counts).
class FramePool {
 public:
  explicit FramePool(std::size_t capacity) : capacity_(capacity) {}
  // A buffer of this size and type that no frame handed out still uses (allocated only when
  // there is none). The returned header counts as a use until it is released.
  cv::Mat acquire(cv::Size size, int type);
  std::int64_t allocations() const;

 private:
  mutable std::mutex mutex_;
  std::vector<cv::Mat> mats_;
  std::size_t capacity_;
  std::int64_t allocations_ = 0;
};

class ImageSource final : public FrameSource {
 public:
  // Opens our port and waits until the source is connected. Throws SourceError naming the spec
  // when the name server cannot be reached, or the reconnect attempts ran out (or should_stop
  // asked to give up) before the source connected.
  ImageSource(std::string spec, ImageSourceOptions options);
  ~ImageSource() override;

  // The newest frame not yet returned (waits for one); Skipped for a message that is not a
  // usable image; End once the port gave up reconnecting or should_stop returned true.
  ReadResult next() override;
  const SourceInfo& info() const override { return info_; }
  ImageSourceStats stats() const;
  // stats() by name: frames, dropped, overwritten, skipped, messages, connections,
  // failed_attempts, malformed, buffers_allocated.
  std::vector<std::pair<std::string, std::int64_t>> counters() const override;

 private:
  void on_message(const Payload& message, const std::string& from);
  void skip(std::string reason);

  SourceInfo info_;
  ImageSourceOptions options_;
  FramePool pool_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  cv::Mat latest_;  // the newest decoded frame, until next() takes it
  double latest_time_ = 0.0;
  std::int64_t latest_sequence_ = -1;
  bool have_latest_ = false;
  std::deque<std::string> skips_;  // reasons not yet reported by next()
  std::int64_t index_ = 0;
  std::int64_t frames_ = 0, overwritten_ = 0, skipped_ = 0;
  std::unique_ptr<InputPort> port_;  // last: its threads stop before the members above go
};

}  // namespace icv::hw::yarp
