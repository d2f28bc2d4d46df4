// Where results go: detection lines, overlays, masks, and a dataDumper recording.
#pragma once

#include <functional>
#include <icv/hw/yarp/bottle.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <memory>
#include <string>
#include <vector>

namespace icv {

// One JSON object a frame (docs/icv-run.md): frame index, timestamp, and for each filter and eye
// its blobs and its run time, the localisation stage's positions ("localisation", by filter, as
// position_json), plus what other stages put in FrameData::extra.
nlohmann::json detections_json(const FrameData& frame, const std::vector<std::string>& filter_names);

// {"x", "y", "z", "frame", "source", "residual_m" | "range_m", "left_px", "right_px",
// "joint_speed_dps"} (the optional ones when known), or {"position": null, "reason": "..."}.
nlohmann::json position_json(const ObjectPosition& position);

// The frame's detections as YARP Bottle text, one list a filter:
// ((name teabox) (left (cx cy w h area)) (right (cx cy w h area)) (stamp t)) ...
// An eye without a blob has an empty list: (left ()).
std::string detections_bottle(const FrameData& frame, const std::vector<std::string>& filter_names);

// JSON lines to FILE (or "-": stdout). Each line is written whole with one write() and at once,
// so that a reader (or a killed process) never sees half a line.
std::unique_ptr<Sink> make_detections_sink(const std::string& file, std::vector<std::string> filter_names);

// The frame with each filter's mask as a coloured overlay, its largest blob boxed and labelled
// (stereo: left and right side by side). DIR gets NNNNNNNN.png a frame; FILE.mp4/.avi/.mkv a video
// at `fps`, written to a temporary file and renamed when the run ends.
std::unique_ptr<Sink> make_overlay_sink(const std::string& target, std::vector<std::string> filter_names,
                                        double fps);
bool is_video_path(const std::string& target);

// DIR/NAME/NNNNNNNN.png (stereo: DIR/NAME/EYE/NNNNNNNN.png), 0/255 at the frame's size.
std::unique_ptr<Sink> make_masks_sink(const std::string& dir, std::vector<std::string> filter_names,
                                      std::vector<std::string> eye_names);

// The processed stream as a yarpdatadumper folder: DIR/EYE/ holds the frames (as received, with
// their sequence numbers and timestamps), DIR/detections/ the detections_bottle() of every frame.
std::unique_ptr<Sink> make_record_sink(const std::string& dir, std::vector<std::string> filter_names,
                                       std::vector<std::string> eye_names);

// detections_bottle() as a YARP Bottle: one list a filter, the filter's name always a string.
hw::yarp::Bottle detections_yarp_bottle(const FrameData& frame, const std::vector<std::string>& filter_names);

// One detections_yarp_bottle() a frame on a YARP output port (docs/yarp.md), with an envelope
// holding the frame's index and timestamp: `yarp read` and `yarp connect` attach to it, and a
// reader too slow for the stream misses frames (or is dropped) instead of slowing the run.
struct YarpPublishOptions {
  std::string port;      // "/icv/detections:o"
  std::string server;    // the name server, "HOST:PORT"; empty: yarp.conf, else 127.0.0.1:10000
  int yarp_version = 3;  // 3 or 4 (Bottle tags)
  std::function<void(const std::string&)> log;  // readers coming and going, failures
  std::string label = "publish";                // what messages call the setting (icv-run: its flag)
};
// Registers the port at once; throws icv::InputError naming it when that fails.
std::unique_ptr<Sink> make_yarp_publish_sink(const YarpPublishOptions& options,
                                             std::vector<std::string> filter_names);

// The overlay image of a frame (what make_overlay_sink writes).
cv::Mat render_overlay(const FrameData& frame, const std::vector<std::string>& filter_names);

}  // namespace icv
