// Detection lines (JSON) and Bottles, and the JSON-lines sink.
#include <cgpip/dataset.hpp>
#include <cstdio>

#include "icv/pipeline/sinks.hpp"
#include "line_writer.hpp"

namespace icv {
namespace {

nlohmann::json blob_json(const Blob& b) {
  return {{"cx", b.centroid.x}, {"cy", b.centroid.y}, {"x", b.box.x},  {"y", b.box.y},
          {"w", b.box.width},   {"h", b.box.height},  {"area", b.area}};
}

class DetectionsSink final : public Sink {
 public:
  DetectionsSink(const std::string& file, std::vector<std::string> names)
      : writer_(file), names_(std::move(names)) {}
  std::string name() const override { return "detections"; }
  std::any prepare(const FrameData& frame) override { return detections_json(frame, names_); }
  void write(const FrameData& frame, const std::any& prepared) override {
    nlohmann::json line = std::any_cast<const nlohmann::json&>(prepared);
    // The latency so far: from arrival to this line (the sinks after this one are not counted).
    line["latency_ms"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frame.arrival).count();
    writer_.write_line(line.dump());
  }

 private:
  LineWriter writer_;
  std::vector<std::string> names_;
};

std::string format_number(double v, const char* format) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

}  // namespace

nlohmann::json detections_json(const FrameData& frame, const std::vector<std::string>& filter_names) {
  nlohmann::json filters = nlohmann::json::object();
  for (std::size_t f = 0; f < filter_names.size(); ++f) {
    nlohmann::json per_eye = nlohmann::json::object();
    for (const auto& eye : frame.eyes) {
      if (f >= eye.detections.size()) continue;
      const Detection& d = eye.detections[f];
      nlohmann::json blobs = nlohmann::json::array();
      for (const auto& b : d.blobs) blobs.push_back(blob_json(b));
      per_eye[eye.eye] = {{"blobs", std::move(blobs)}, {"ms", d.run_ms}};
    }
    filters[filter_names[f]] = std::move(per_eye);
  }
  nlohmann::json line = {{"frame", frame.index}, {"timestamp", frame.timestamp}};
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& eye : frame.eyes) {
    sources[eye.eye] = {{"index", eye.frame.index}, {"timestamp", eye.frame.timestamp}};
    if (eye.frame.sequence >= 0) sources[eye.eye]["sequence"] = eye.frame.sequence;
    if (!eye.frame.origin.empty()) sources[eye.eye]["origin"] = eye.frame.origin;
  }
  line["eyes"] = std::move(sources);
  line["filters"] = std::move(filters);
  if (frame.localisation) {
    nlohmann::json positions = nlohmann::json::object();
    for (const auto& [name, position] : *frame.localisation) positions[name] = position_json(position);
    line["localisation"] = std::move(positions);
  }
  for (const auto& [key, value] : frame.extra.items()) line[key] = value;
  return line;
}

nlohmann::json position_json(const ObjectPosition& position) {
  if (!position.point) return {{"position", nullptr}, {"reason", position.reason}};
  const cv::Point3d& p = *position.point;
  nlohmann::json out = {
      {"x", p.x}, {"y", p.y}, {"z", p.z}, {"frame", position.frame}, {"source", position.source}};
  if (position.residual_m) out["residual_m"] = *position.residual_m;
  if (position.range_m) out["range_m"] = *position.range_m;
  if (position.left_px) out["left_px"] = {position.left_px->x, position.left_px->y};
  if (position.right_px) out["right_px"] = {position.right_px->x, position.right_px->y};
  if (position.joint_speed_dps) out["joint_speed_dps"] = *position.joint_speed_dps;
  return out;
}

std::string detections_bottle(const FrameData& frame, const std::vector<std::string>& filter_names) {
  std::string out;
  for (std::size_t f = 0; f < filter_names.size(); ++f) {
    if (!out.empty()) out += ' ';
    out += "((name " + filter_names[f] + ")";
    for (const auto& eye : frame.eyes) {
      out += " (" + eye.eye + " (";
      if (f < eye.detections.size() && !eye.detections[f].blobs.empty()) {
        const Blob& b = eye.detections[f].blobs.front();
        out += format_number(b.centroid.x, "%.3f") + " " + format_number(b.centroid.y, "%.3f") + " " +
               std::to_string(b.box.width) + " " + std::to_string(b.box.height) + " " +
               std::to_string(b.area);
      }
      out += "))";
    }
    out += " (stamp " + format_number(frame.timestamp, "%.6f") + "))";
  }
  return out;
}

std::unique_ptr<Sink> make_detections_sink(const std::string& file, std::vector<std::string> filter_names) {
  return std::make_unique<DetectionsSink>(file, std::move(filter_names));
}

}  // namespace icv
