// Joint encoders from a live YARP port such as /icub/head/state:o (one Bottle of numbers a
// message, stamped by the sender's envelope), kept as a time-ordered history that frames are
// paired with: reading_near(frame time) is the reading nearest in time, like EncoderLog's.
// A background connection thread fills the history; lookups from any thread get copies.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "icv/hw/encoders.hpp"
#include "icv/hw/yarp/input_port.hpp"

namespace icv::hw::yarp {

struct EncoderReaderOptions {
  InputOptions input;
  TagSet tags = TagSet::yarp3();
  std::size_t history = 4096;  // readings kept: 40 s of the iCub's 100 Hz state ports
};

class EncoderReader final : public EncoderHistory {
 public:
  // Opens our port and starts reading; throws NetworkError when the name server cannot be
  // reached (add mode). Readings arrive from then on.
  explicit EncoderReader(EncoderReaderOptions options);
  ~EncoderReader() override;

  std::vector<EncoderReading> around(double timestamp, std::size_t each_side) const override;
  // A copy kept for the calling thread (see EncoderHistory::nearest).
  const EncoderReading* nearest(double timestamp, double tolerance) const override;
  // Values a reading: those of the first one (later readings of another width are rejected);
  // 0 before the first reading.
  std::size_t width() const override;
  std::optional<EncoderReading> latest() const;
  // Waits for the first reading: true once there is one, false when the port gave up
  // reconnecting or the deadline passed.
  bool wait_first_reading(Deadline deadline) const;

  std::int64_t readings() const;  // accepted so far
  std::int64_t rejected() const;  // not all numbers, or another width than the first
  const InputPort& input() const { return *port_; }

 private:
  void on_message(const Payload& message, const std::string& from);
  void reject(const std::string& why);

  EncoderReaderOptions options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::vector<EncoderReading> ring_;   // history slots, reused
  std::size_t start_ = 0, count_ = 0;  // oldest slot, readings held
  std::size_t width_ = 0;
  std::int64_t readings_ = 0, rejected_ = 0;
  std::unique_ptr<InputPort> port_;  // last: its threads stop before the members above go
};

}  // namespace icv::hw::yarp
