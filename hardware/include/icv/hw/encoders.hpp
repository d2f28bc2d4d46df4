// Joint encoder readings recorded by yarpdatadumper (a Bottle recording of a port such as
// /icub/head/state:o: one line a reading, "seq [tx] [rx] v1 v2 ..."), looked up by time; and the
// interface a live port shares with them (yarp/encoder_reader.hpp).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "icv/hw/source.hpp"

namespace icv::hw {

struct EncoderReading {
  double timestamp = 0.0;      // the first time column (the sender's stamp when recorded)
  std::vector<double> values;  // in the port's order (degrees for the iCub's state ports)
};

// Encoder readings looked up by time: a recording (EncoderLog) or a live YARP port, whose
// readings arrive on another thread.
class EncoderHistory {
 public:
  virtual ~EncoderHistory() = default;
  // The reading nearest in time to `timestamp`, if one lies within `tolerance` seconds; nullptr
  // when none does. The reading stays valid until the same thread asks the same history again
  // (a recording's, as long as the recording lives).
  virtual const EncoderReading* nearest(double timestamp, double tolerance) const = 0;
  // The same as a copy, valid for ever.
  std::optional<EncoderReading> reading_near(double timestamp, double tolerance) const;
  // The readings around `timestamp`, in time order: up to `each_side` at or before it, then up to
  // `each_side` after it (fewer at the ends of the history).
  virtual std::vector<EncoderReading> around(double timestamp, std::size_t each_side) const = 0;
  virtual std::size_t width() const = 0;  // values a reading
};

// How a frame's joints come from the readings around its time. The iCub's state ports send at
// 100 Hz and its cameras at 30 Hz, so the nearest reading can be 5 ms off the frame: a few tenths
// of a degree while the head turns. Interpolating between the readings either side removes that.
enum class EncoderSync { nearest, linear };
// "nearest" or "linear"; throws std::invalid_argument otherwise.
EncoderSync parse_encoder_sync(const std::string& name);

// Of readings in time order, the one nearest `timestamp` (on a tie, the earlier) if it lies within
// `tolerance` seconds; nullptr otherwise. The one rule of every lookup by time.
const EncoderReading* nearest_within(std::span<const EncoderReading> readings, double timestamp,
                                     double tolerance);

struct EncoderSample {
  std::vector<double> values;  // at the asked time
  // Change per second of each value, from the readings either side when both lie within the
  // tolerance, else from the two nearest on one side (a live port's newest frame may have no reading
  // after it yet); empty when fewer than two readings lie within it.
  std::vector<double> rate;
  bool interpolated = false;  // values lie between two readings (false: the nearest reading's)
};
// The values at `timestamp`: with `linear`, interpolated between the readings either side when both
// lie within `tolerance`; otherwise (or with `nearest`) the nearest reading within `tolerance`.
// nullopt when no reading lies within it.
std::optional<EncoderSample> sample_encoders(const EncoderHistory& history, double timestamp,
                                             double tolerance, EncoderSync sync);

class EncoderLog : public EncoderHistory {
 public:
  // Reads DIR/info.log and DIR/data.log. Throws SourceError naming the file and line for a missing
  // file, an image recording, a malformed line or readings of different lengths.
  static EncoderLog read(const std::filesystem::path& dir);
  explicit EncoderLog(std::vector<EncoderReading> readings);  // sorted by time here

  // The reading nearest in time to `timestamp`, if one lies within `tolerance` seconds.
  const EncoderReading* nearest(double timestamp, double tolerance) const override;
  std::vector<EncoderReading> around(double timestamp, std::size_t each_side) const override;
  std::size_t size() const { return readings_.size(); }
  std::size_t width() const override { return readings_.empty() ? 0 : readings_.front().values.size(); }

 private:
  // The stored readings of around().
  std::span<const EncoderReading> span_around(double timestamp, std::size_t each_side) const;

  std::vector<EncoderReading> readings_;
};

// "datadumper:DIR" (or a plain DIR): the recording; "yarp:/PORT": the live port, read by a
// background thread (SourceOptions' yarp_* settings and back-off), once its first reading has
// arrived. Throws SourceError naming the spec (no recording, no reading before the reconnect
// attempts ran out).
std::shared_ptr<const EncoderHistory> open_encoders(const std::string& spec,
                                                    const SourceOptions& options = {});

}  // namespace icv::hw
