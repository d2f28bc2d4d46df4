// Frame sources: image folders, videos, YARP dataDumper recordings, live cameras and stream URLs.
//
// A source yields frames one at a time, in order. A frame that cannot be used (unreadable, corrupt,
// missing, or of another size than the stream's first frame) is not fatal: next() reports it as
// skipped, with the reason, and the stream goes on. The hardware layer knows nothing of filters.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace icv::hw {

// Bad source specifications, missing folders, unreadable logs: the caller's input is wrong.
struct SourceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Frame {
  cv::Mat image;               // 8-bit BGR (CV_8UC3) or grey (CV_8UC1), as decoded
  double timestamp = 0.0;      // seconds; epoch seconds for recordings and live cameras
  std::int64_t index = 0;      // position in the stream, counting skipped frames too
  std::int64_t sequence = -1;  // the sender's counter (dataDumper seq), -1 when unknown
  std::string origin;          // the file (or "camera:0#12") the frame came from, for messages
};

struct ReadResult {
  enum class Kind { Frame, Skipped, End };
  Kind kind = Kind::End;
  Frame frame;         // Kind::Frame: the frame; Kind::Skipped: index/timestamp/origin only
  std::string reason;  // Kind::Skipped: why, e.g. "cannot decode image"
};

struct SourceInfo {
  std::string spec;               // as given, e.g. "dir:frames/"
  std::string kind;               // "dir", "video", "datadumper", "camera", "url"
  bool live = false;              // cameras and URLs: no end, may disconnect
  double nominal_fps = 0.0;       // recorded or reported rate, 0 when unknown
  std::int64_t frame_count = -1;  // known length, -1 when unknown (live, some videos)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual ReadResult next() = 0;
  virtual const SourceInfo& info() const = 0;
  // What a live source counts as it runs (frames dropped by the network, reconnections ...), by
  // name; empty for recordings. Safe to call while another thread is in next().
  virtual std::vector<std::pair<std::string, std::int64_t>> counters() const { return {}; }
};

struct SourceOptions {
  double dir_fps = 30.0;  // timestamps of image folders: index / dir_fps
  // Live sources that fail to open or stop delivering are reopened with exponential back-off,
  // from initial_backoff doubling up to max_backoff, at most max_reconnects times in a row.
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{2000};
  int max_reconnects = 10;
  // Asked between retries; returning true abandons the retry (e.g. SIGINT seen).
  std::function<bool()> should_stop;
  // Receives one line per event worth telling the user (reconnect attempts), may be empty.
  std::function<void(const std::string&)> log;
  // yarp:/PORT sources (docs/yarp.md). The name server as "HOST:PORT"; empty: the yarp.conf of
  // $YARP_CONFIG_HOME (else ~/.config/yarp), else 127.0.0.1:10000.
  std::string yarp_server;
  // Our own port for reading /SRC is yarp_port_prefix + /SRC + ":i" (a trailing ":o" dropped).
  std::string yarp_port_prefix = "/icv";
  // "add": our port is registered and the source is asked to connect to it (what `yarp read`
  // does); "reverse": we connect to the source and turn the connection around ('r').
  std::string yarp_connect = "add";
  int yarp_version = 3;                          // the Bottle tags and image header of YARP 3 (default) or 4
  std::chrono::milliseconds yarp_timeout{2000};  // name server, handshakes, admin exchanges
};

// Opens "dir:PATH", "video:PATH", "datadumper:PATH", "camera:N", "yarp:/PORT" (a live YARP image
// port) or a stream URL ("rtsp://...", "http://...", "https://...", "udp://...", "tcp://..."). Throws
// SourceError naming the spec and the problem (unknown kind, missing folder, no frames, unreadable data.log,
// ...). Every source enforces one frame size: frames of another size than the first are skipped.
std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options = {});

// Natural sort order of file names: "frame2" before "frame10".
bool natural_less(const std::string& a, const std::string& b);

// Stereo: pairs frames of two sources.
struct StereoOptions {
  enum class Mode { Timestamp, Index };
  Mode mode = Mode::Timestamp;
  double tolerance = 0.02;  // seconds; Timestamp mode: nearest frame within this is a match
};

struct StereoPair {
  Frame left, right;
};

struct StereoResult {
  enum class Kind { Pair, Skipped, End };
  Kind kind = Kind::End;
  StereoPair pair;
  std::string reason;  // Kind::Skipped: which eye and why (a skipped frame of either source)
};

class StereoPairer {
 public:
  StereoPairer(std::unique_ptr<FrameSource> left, std::unique_ptr<FrameSource> right, StereoOptions options);
  StereoResult next();
  std::int64_t unmatched_left() const { return unmatched_left_; }
  std::int64_t unmatched_right() const { return unmatched_right_; }
  const SourceInfo& left_info() const { return left_->info(); }
  const SourceInfo& right_info() const { return right_->info(); }
  const FrameSource& left() const { return *left_; }
  const FrameSource& right() const { return *right_; }

 private:
  // implementation detail members are up to the implementation
  std::unique_ptr<FrameSource> left_, right_;
  StereoOptions options_;
  std::int64_t unmatched_left_ = 0, unmatched_right_ = 0;
  std::optional<Frame> pending_left_, pending_right_;
  bool left_done_ = false, right_done_ = false;
};

// Plays a recording at its recorded rate: wait(t) sleeps until t - t_first has elapsed since the
// first call (a frame late already is not delayed further).
class RealtimePacer {
 public:
  using Clock = std::chrono::steady_clock;
  void wait(double timestamp);
  // What wait() sleeps until for the frame stamped `timestamp` when called at `now`: t - t_first
  // after the first call's `now` (which sets the origin), or nullopt when the frame is not delayed
  // (the first, one stamped no later than the first, a NaN).
  std::optional<Clock::time_point> due(double timestamp, Clock::time_point now);

 private:
  std::optional<double> first_timestamp_;
  Clock::time_point start_;
};

// Writes a stream as a yarpdatadumper folder (info.log, data.log, 8-digit numbered frames), so that
// "datadumper:DIR" reads it back. Images: `--type image` layout (ppm colour, pgm grey) with tx and
// rx stamps; Bottles: data.log lines with the Bottle's text. Every data.log line is written whole
// and flushed, so a killed process leaves a readable recording.
class DataDumperWriter {
 public:
  enum class Type { Image, Bottle };
  // Creates `dir` (its parent must exist); `port` is the recorded port's name for info.log.
  DataDumperWriter(const std::filesystem::path& dir, Type type, const std::string& port);
  ~DataDumperWriter();
  DataDumperWriter(const DataDumperWriter&) = delete;
  DataDumperWriter& operator=(const DataDumperWriter&) = delete;
  void write_image(std::int64_t sequence, double tx, double rx, const cv::Mat& image);
  void write_bottle(std::int64_t sequence, double tx, double rx, const std::string& bottle_text);
  void close();  // writes the [disconnected] line; also done by the destructor

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace icv::hw
