// Live encoder readings: Bottles of numbers into a ring of reused readings; and open_encoders().
#include "icv/hw/yarp/encoder_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "../detail.hpp"
#include "source_options.hpp"

namespace icv::hw::yarp {

namespace {

// The numbers of a Bottle in order, nested lists flattened (as EncoderLog reads a recorded
// line); false when it holds anything else.
bool flatten(const Bottle& b, std::vector<double>& out) {
  for (const Value& v : b) {
    if (v.is_number()) {
      out.push_back(v.to_number());
    } else if (v.is(Type::list)) {
      if (!flatten(v.as_list(), out)) return false;
    } else {
      return false;
    }
  }
  return true;
}

bool worth_logging(std::int64_t n) {  // 1, 10, 100, ...: a steady fault is told, not repeated
  while (n >= 10 && n % 10 == 0) n /= 10;
  return n == 1;
}

}  // namespace

EncoderReader::EncoderReader(EncoderReaderOptions options)
    : options_(std::move(options)), ring_(std::max<std::size_t>(options_.history, 1)) {
  port_ = std::make_unique<InputPort>(
      options_.input, [this](const Payload& m, const std::string& from) { on_message(m, from); });
}

EncoderReader::~EncoderReader() { port_.reset(); }

void EncoderReader::reject(const std::string& why) {
  std::int64_t n = 0;
  {
    std::lock_guard lock(mutex_);
    n = ++rejected_;
  }
  if (options_.input.log && worth_logging(n)) {
    options_.input.log(options_.input.source + ": reading rejected (" + std::to_string(n) +
                       " so far): " + why);
  }
}

void EncoderReader::on_message(const Payload& message, const std::string& from) {
  const double received = ::icv::hw::detail::epoch_now();
  // Malformed Bottle bytes throw ProtocolError, which closes the connection.
  const Bottle bottle = decode_bottle(message.body, options_.tags, options_.input.limits);
  std::vector<double> values;
  values.reserve(bottle.size());
  if (!flatten(bottle, values) || values.empty()) {
    reject("a message from " + from + " is not a list of numbers");
    return;
  }
  for (const double v : values) {
    if (!std::isfinite(v)) {
      reject("a message from " + from + " holds a value that is not finite");
      return;
    }
  }
  const double t = message.envelope ? message.envelope->seconds : received;
  std::size_t first_width = 0;
  {
    std::lock_guard lock(mutex_);
    if (width_ == 0) width_ = values.size();
    first_width = width_;
  }
  if (values.size() != first_width) {
    reject(std::to_string(values.size()) + " values, the first reading had " + std::to_string(first_width));
    return;
  }
  {
    std::lock_guard lock(mutex_);
    const std::size_t capacity = ring_.size();
    if (count_ > 0 && t < ring_[(start_ + count_ - 1) % capacity].timestamp) {
      // The sender's clock went back (a restart): earlier readings are not comparable.
      start_ = 0;
      count_ = 0;
    }
    EncoderReading* slot = nullptr;
    if (count_ < capacity) {
      slot = &ring_[(start_ + count_) % capacity];
      ++count_;
    } else {
      slot = &ring_[start_];
      start_ = (start_ + 1) % capacity;
    }
    slot->timestamp = t;
    slot->values.assign(values.begin(), values.end());
    ++readings_;
  }
  cv_.notify_all();
}

std::vector<EncoderReading> EncoderReader::around(double timestamp, std::size_t each_side) const {
  std::lock_guard lock(mutex_);
  const std::size_t capacity = ring_.size();
  const auto at = [&](std::size_t i) -> const EncoderReading& { return ring_[(start_ + i) % capacity]; };
  std::size_t lo = 0, hi = count_;  // first reading after `timestamp`
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (at(mid).timestamp <= timestamp) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  std::vector<EncoderReading> out;
  const std::size_t from = lo - std::min(lo, each_side), to = lo + std::min(count_ - lo, each_side);
  for (std::size_t i = from; i < to; ++i) out.push_back(at(i));
  return out;
}

const EncoderReading* EncoderReader::nearest(double timestamp, double tolerance) const {
  // One reading per thread and reader, so that a caller can hold the head's and the torso's
  // readings at once; a deque, so that adding a reader's slot moves no other.
  thread_local std::deque<std::pair<const EncoderReader*, EncoderReading>> slots;
  std::optional<EncoderReading> r = reading_near(timestamp, tolerance);
  if (!r) return nullptr;
  auto it = std::find_if(slots.begin(), slots.end(), [&](const auto& s) { return s.first == this; });
  if (it == slots.end()) {
    slots.emplace_back(this, EncoderReading{});
    it = std::prev(slots.end());
  }
  it->second = std::move(*r);
  return &it->second;
}

std::size_t EncoderReader::width() const {
  std::lock_guard lock(mutex_);
  return width_;
}

std::optional<EncoderReading> EncoderReader::latest() const {
  std::lock_guard lock(mutex_);
  if (count_ == 0) return std::nullopt;
  return ring_[(start_ + count_ - 1) % ring_.size()];
}

bool EncoderReader::wait_first_reading(Deadline deadline) const {
  std::unique_lock lock(mutex_);
  cv_.wait_until(lock, deadline, [&] { return readings_ > 0 || port_->ended(); });
  return readings_ > 0;
}

std::int64_t EncoderReader::readings() const {
  std::lock_guard lock(mutex_);
  return readings_;
}

std::int64_t EncoderReader::rejected() const {
  std::lock_guard lock(mutex_);
  return rejected_;
}

}  // namespace icv::hw::yarp

namespace icv::hw {

std::shared_ptr<const EncoderHistory> open_encoders(const std::string& spec, const SourceOptions& options) {
  if (spec.rfind("yarp:", 0) != 0) {
    const std::string dir = spec.rfind("datadumper:", 0) == 0 ? spec.substr(11) : spec;
    return std::make_shared<const EncoderLog>(EncoderLog::read(dir));
  }
  const std::string port = spec.substr(5);
  if (port.size() < 2 || port.front() != '/')
    throw SourceError(spec + ": yarp needs a port name, yarp:/PORT");
  yarp::EncoderReaderOptions o;
  o.input = yarp::detail::input_options(spec, port, options);
  o.tags = yarp::detail::tags_of(spec, options);
  std::shared_ptr<yarp::EncoderReader> reader;
  try {
    reader = std::make_shared<yarp::EncoderReader>(std::move(o));
  } catch (const yarp::NetworkError& e) {
    throw SourceError(spec + ": " + e.what());
  }
  // A state port sends every 10 ms; one that is connected and silent this long is not one.
  constexpr auto kSilence = std::chrono::seconds{5};
  yarp::Deadline silent_until = yarp::kNoDeadline;  // while connected
  while (!reader->wait_first_reading(yarp::deadline_in(std::chrono::milliseconds{50}))) {
    if (reader->input().ended()) throw SourceError(spec + ": no reading: " + reader->input().last_error());
    if (options.should_stop && options.should_stop()) {
      throw SourceError(spec + ": stop requested before the first reading");
    }
    if (!reader->input().connected()) {
      silent_until = yarp::kNoDeadline;
    } else if (silent_until == yarp::kNoDeadline) {
      silent_until = yarp::Clock::now() + kSilence;
    } else if (yarp::Clock::now() > silent_until) {
      throw SourceError(spec + ": connected, but no reading within 5 s");
    }
  }
  return reader;
}

}  // namespace icv::hw
