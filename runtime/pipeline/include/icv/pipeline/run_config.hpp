// What icv-run runs: the filters, the camera streams, the stages and the outputs of one run
// (RunConfig), checked and assembled into a Pipeline ready to run (build_pipeline). Every input is
// checked, and every remote port reached, before any output file or folder is made.
#pragma once

#include <tbb/global_control.h>

#include <cstdint>
#include <functional>
#include <icv/pipeline/blobs.hpp>
#include <icv/pipeline/filters.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <icv/pipeline/stages.hpp>
#include <icv/world/world_model.hpp>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace icv {

// The settings of a run, as docs/icv-run.md describes them by icv-run's flags. "" means "not
// given".
struct RunConfig {
  std::vector<std::string> filters;  // NAME=PATH: a genome .json, an emitted .cpp or a plugin .so

  // The input: one camera (source) or two (left and right); hw::open_source's specs.
  std::string source, left, right;
  std::string pair_mode = "timestamp";  // stereo pairing: "timestamp" (within pair_tolerance) or "index"
  double pair_tolerance = 0.02;         // seconds
  bool realtime = false;                // paced by the recorded timestamps
  std::int64_t max_frames = -1;         // -1: all
  double dir_fps = 30.0;                // the frame rate of dir: sources
  int reconnects = 10;                  // live sources: reconnect attempts

  // The outputs: detections, world and gaze are JSON lines to a file or "-" (stdout).
  std::string detections, overlay, record, masks, stats;
  BlobOptions blobs{20, 5, 0, 0};
  int threads = 0;                // worker threads (0: all cores)
  std::size_t max_in_flight = 0;  // frames at once (0: twice the workers)
  std::string cache_dir, cxx;     // compiling .cpp filters (defaults: default_cache_dir, the build's)

  // Localisation: "geometric" or "model:MODEL.json", with the encoders HEAD[,TORSO].
  std::string localiser, calibration, encoders;
  int head_version = 2;  // 1 or 2
  double encoder_tolerance = 0.05;
  std::string encoder_sync = "linear";  // or "nearest"
  double camera_latency = 0.0;
  double max_joint_speed = std::numeric_limits<double>::infinity();
  std::string working_range = "0.15,2";  // MIN,MAX metres, or "off"

  // The world model (needs a localiser): to a file and/or mirrored into KIND:/PORT remotes.
  std::string world;
  std::vector<std::string> world_ports;
  world::Options world_options;

  // Gaze targets: to a file and/or to the gaze controller's ports (yarp:/BASE).
  std::string gaze, gaze_track;
  double gaze_dwell = 1.0, gaze_prior = 0.0, gaze_floor = 0.05, gaze_ior_decay = 5.0;
  std::string gaze_port;
  double gaze_depth = 1.0;

  // YARP: the name server, how yarp: sources connect, our ports' prefix, the detections' port.
  std::string yarp_server, yarp_connect = "add", yarp_prefix = "/icv", publish;
  int yarp_version = 3;

  // Messages for the user (compiling, skipped frames, readers and remotes coming and going); empty:
  // none. Copied into live ports, which call it from their own threads.
  std::function<void(const std::string&)> log;
  bool verbose = false;                        // log compiling and caching filters, too
  std::function<bool()> should_stop;           // polled between frames and by reconnecting sources
  std::function<void(std::int64_t)> on_frame;  // after each written frame (progress)
  // Errors name a setting by flag_prefix and its label: the member's name with dashes, in the
  // singular (working-range, world-port, filter). icv-run's flags for them are "--" and the label,
  // so it sets "--" and its users see the flag they gave.
  std::string flag_prefix;

  std::string label(const std::string& setting) const { return flag_prefix + setting; }
};

// A built run: the pipeline and what the run's report names. Members are destroyed in reverse
// order: the pipeline (and the encoder ports its stages read) before the thread limit.
struct PreparedRun {
  std::unique_ptr<tbb::global_control> thread_limit;  // RunConfig::threads, while the run lasts
  FilterSet filters;
  int workers = 0;  // the worker threads the run uses
  std::unique_ptr<Pipeline> pipeline;
};

// The filters (a .cpp compiled, or found in the cache), their names checked to be unique. Throws
// icv::InputError.
FilterSet load_run_filters(const RunConfig& config);

// Checks the settings, loads the filters, opens the input, reaches the remote ports, checks and
// makes the outputs, and assembles the stages and sinks. Throws icv::InputError naming the setting
// and the value when one is wrong (and std::runtime_error when a part fails for other reasons).
PreparedRun build_pipeline(const RunConfig& config);

// The statistics file of a run: RunStats::to_json, the filters ("filter_list": name, path, kind,
// max_side) and the worker threads ("threads").
nlohmann::json run_report(const RunStats& stats, const PreparedRun& run);

// "MIN,MAX" (metres, 0 < MIN <= MAX) or "off" (nullopt). Throws icv::InputError naming the text.
// `label` names the setting in the message.
std::optional<std::pair<double, double>> parse_working_range(const std::string& text,
                                                             const std::string& label);

}  // namespace icv
