// Joint encoder readings recorded by yarpdatadumper (a Bottle recording of a port such as
// /icub/head/state:o: one line a reading, "seq [tx] [rx] v1 v2 ..."), looked up by time.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

namespace icv::hw {

struct EncoderReading {
  double timestamp = 0.0;      // the first time column (the sender's stamp when recorded)
  std::vector<double> values;  // in the port's order (degrees for the iCub's state ports)
};

class EncoderLog {
 public:
  // Reads DIR/info.log and DIR/data.log. Throws SourceError naming the file and line for a missing
  // file, an image recording, a malformed line or readings of different lengths.
  static EncoderLog read(const std::filesystem::path& dir);
  explicit EncoderLog(std::vector<EncoderReading> readings);  // sorted by time here

  // The reading nearest in time to `timestamp`, if one lies within `tolerance` seconds.
  const EncoderReading* nearest(double timestamp, double tolerance) const;
  std::size_t size() const { return readings_.size(); }
  std::size_t width() const { return readings_.empty() ? 0 : readings_.front().values.size(); }

 private:
  std::vector<EncoderReading> readings_;
};

}  // namespace icv::hw
