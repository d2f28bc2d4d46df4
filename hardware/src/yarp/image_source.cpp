// yarp:/PORT frame sources: an InputPort whose messages are decoded into pooled frame buffers.
#include "icv/hw/yarp/image_source.hpp"

#include <chrono>
#include <utility>

#include "../detail.hpp"
#include "source_options.hpp"

namespace icv::hw::yarp {

namespace {

constexpr std::size_t kMaxPendingSkips = 32;

// Atomically, as other threads release their copies with atomic decrements (CV_XADD).
int use_count(const cv::Mat& m) { return m.u ? __atomic_load_n(&m.u->refcount, __ATOMIC_ACQUIRE) : 0; }

std::int32_t le32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::int32_t>(std::uint32_t{b[at]} | std::uint32_t{b[at + 1]} << 8 |
                                   std::uint32_t{b[at + 2]} << 16 | std::uint32_t{b[at + 3]} << 24);
}

// An image Bottle starts (list of 4) ['mat']: anything else is some other message, not a
// malformed image.
bool looks_like_image(std::span<const std::uint8_t> body, const TagSet& tags) {
  return body.size() >= 16 && le32(body, 0) == tags.list && le32(body, 4) == 4 &&
         le32(body, 8) == tags.vocab32 && static_cast<std::uint32_t>(le32(body, 12)) == make_vocab32("mat");
}

}  // namespace

// ---- FramePool ----

cv::Mat FramePool::acquire(cv::Size size, int type) {
  std::lock_guard lock(mutex_);
  cv::Mat* spare = nullptr;
  for (cv::Mat& m : mats_) {
    if (use_count(m) != 1) continue;  // a frame handed out still uses it
    if (m.size() == size && m.type() == type) return m;
    if (!spare) spare = &m;
  }
  ++allocations_;
  if (mats_.size() < capacity_) {
    mats_.emplace_back(size, type);
    return mats_.back();
  }
  if (spare) {
    spare->create(size, type);  // the stream changed size: this buffer is reshaped for good
    return *spare;
  }
  return cv::Mat(size, type);  // every buffer is in use: a frame of its own
}

std::int64_t FramePool::allocations() const {
  std::lock_guard lock(mutex_);
  return allocations_;
}

// ---- ImageSource ----

ImageSource::ImageSource(std::string spec, ImageSourceOptions options)
    : options_(std::move(options)), pool_(options_.pool) {
  info_.spec = std::move(spec);
  info_.kind = "yarp";
  info_.live = true;
  options_.image.limits = options_.input.limits;
  try {
    port_ = std::make_unique<InputPort>(
        options_.input, [this](const Payload& m, const std::string& from) { on_message(m, from); });
  } catch (const NetworkError& e) {
    throw SourceError(info_.spec + ": " + e.what());
  }
  while (!port_->wait_connected(deadline_in(std::chrono::milliseconds{50}))) {
    if (port_->ended()) throw SourceError(info_.spec + ": cannot connect: " + port_->last_error());
    if (options_.should_stop && options_.should_stop()) {
      throw SourceError(info_.spec + ": stop requested before the source connected");
    }
  }
}

ImageSource::~ImageSource() {
  if (options_.input.log) {
    const ImageSourceStats s = stats();
    options_.input.log(info_.spec + ": " + std::to_string(s.frames) + " frames, " +
                       std::to_string(s.input.dropped) + " dropped by the network or while disconnected, " +
                       std::to_string(s.overwritten) + " replaced before being read, " +
                       std::to_string(s.input.connections) + " connections");
  }
  port_.reset();  // joins the threads that call on_message
}

void ImageSource::skip(std::string reason) {
  {
    std::lock_guard lock(mutex_);
    ++skipped_;
    if (skips_.size() >= kMaxPendingSkips) skips_.pop_front();
    skips_.push_back(std::move(reason));
  }
  cv_.notify_one();
}

void ImageSource::on_message(const Payload& message, const std::string& from) {
  const double received = ::icv::hw::detail::epoch_now();
  const ImageOptions& io = options_.image;
  if (!looks_like_image(message.body, io.tags)) {
    skip(info_.spec + ": a message from " + from + " is not an image");
    return;
  }
  // Malformed image bytes throw ProtocolError here, which closes the connection.
  const ImageView view = parse_image(message.body, io);
  const cv::Size size(view.header.width, view.header.height);
  int type = 0;
  try {
    type = mat_type_for(view.header.pixel_code);
  } catch (const UnsupportedFormat& e) {
    skip(info_.spec + ": " + e.what());
    return;
  }
  if (size.area() == 0) {
    skip(info_.spec + ": an empty image from " + from);
    return;
  }
  cv::Mat frame;
  if (type == CV_8UC3 || type == CV_8UC1) {
    frame = pool_.acquire(size, type);
    decode_image(message.body, frame, io);  // into the pooled buffer: same size and type, no allocation
  } else {
    cv::Mat decoded;
    decode_image(message.body, decoded, io);
    frame = ::icv::hw::detail::to_stream_image(decoded);  // alpha dropped, 16-bit >> 8
    if (frame.empty()) {
      skip(info_.spec + ": pixel code '" + vocab_text(view.header.pixel_code) + "' has no 8-bit frame form");
      return;
    }
  }
  {
    std::lock_guard lock(mutex_);
    if (have_latest_) ++overwritten_;
    latest_ = std::move(frame);
    latest_time_ = message.envelope ? message.envelope->seconds : received;
    latest_sequence_ = message.envelope ? message.envelope->sequence : -1;
    have_latest_ = true;
  }
  cv_.notify_one();
}

ReadResult ImageSource::next() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (!skips_.empty()) {
      std::string reason = std::move(skips_.front());
      skips_.pop_front();
      return ::icv::hw::detail::make_skipped(::icv::hw::detail::epoch_now(), index_++, {}, std::move(reason));
    }
    if (have_latest_) {
      have_latest_ = false;
      ++frames_;
      return ::icv::hw::detail::make_frame(std::move(latest_), latest_time_, index_++, latest_sequence_, {});
    }
    if (port_->ended()) return {};
    if (options_.should_stop && options_.should_stop()) return {};
    cv_.wait_for(lock, std::chrono::milliseconds{50});
  }
}

ImageSourceStats ImageSource::stats() const {
  ImageSourceStats s;
  if (port_) s.input = port_->stats();
  s.buffers_allocated = pool_.allocations();
  std::lock_guard lock(mutex_);
  s.frames = frames_;
  s.overwritten = overwritten_;
  s.skipped = skipped_;
  return s;
}

std::vector<std::pair<std::string, std::int64_t>> ImageSource::counters() const {
  const ImageSourceStats s = stats();
  return {{"frames", s.frames},
          {"dropped", s.input.dropped},
          {"overwritten", s.overwritten},
          {"skipped", s.skipped},
          {"messages", s.input.messages},
          {"connections", s.input.connections},
          {"failed_attempts", s.input.failed_attempts},
          {"malformed", s.input.malformed},
          {"buffers_allocated", s.buffers_allocated}};
}

// ---- SourceOptions -> InputOptions ----

namespace detail {

TagSet tags_of(const std::string& spec, const SourceOptions& options) {
  if (options.yarp_version == 3) return TagSet::yarp3();
  if (options.yarp_version == 4) return TagSet::yarp4();
  throw SourceError(spec + ": YARP version " + std::to_string(options.yarp_version) + " (3 or 4)");
}

InputOptions input_options(const std::string& spec, const std::string& source, const SourceOptions& options) {
  InputOptions in;
  in.source = source;
  in.local_name = local_port_name(options.yarp_port_prefix, source);
  try {
    in.server = find_name_server(options.yarp_server).address;
  } catch (const std::exception& e) {
    throw SourceError(spec + ": name server: " + e.what());
  }
  if (options.yarp_connect == "add") {
    in.connect = InputOptions::Connect::add;
  } else if (options.yarp_connect == "reverse") {
    in.connect = InputOptions::Connect::reverse;
  } else {
    throw SourceError(spec + ": yarp_connect '" + options.yarp_connect + "' (add or reverse)");
  }
  in.timeout = options.yarp_timeout;
  in.initial_backoff = options.initial_backoff;
  in.max_backoff = options.max_backoff;
  in.max_reconnects = options.max_reconnects;
  if (options.log) {
    // One line at a time, whichever port thread tells it (a source has several threads, and
    // icv-run several sources).
    static std::mutex log_mutex;
    in.log = [log = options.log](const std::string& line) {
      std::lock_guard lock(log_mutex);
      log(line);
    };
  }
  return in;
}

}  // namespace detail
}  // namespace icv::hw::yarp

namespace icv::hw::detail {

std::unique_ptr<FrameSource> open_yarp(const std::string& spec, const std::string& port,
                                       const SourceOptions& options) {
  yarp::ImageSourceOptions o;
  o.input = yarp::detail::input_options(spec, port, options);
  o.image.tags = yarp::detail::tags_of(spec, options);
  o.should_stop = options.should_stop;
  return std::make_unique<yarp::ImageSource>(spec, std::move(o));
}

}  // namespace icv::hw::detail
