// icv-run: runs filters (genomes, emitted C++, plugins) on every frame of one or two camera
// streams, finds each object's blobs and reports them as they happen. The flags fill an
// icv::RunConfig (icv/pipeline/run_config.hpp), which the pipeline library checks and builds.
#include <csignal>
#include <cstdint>
#include <icv/pipeline/run_config.hpp>
#include <iostream>

#include "common/cli.hpp"
#include "icv/base/interrupt.hpp"

namespace {

struct Flags {
  icv::RunConfig config;
  bool compile_only = false, quiet = false;
};

// The filters and the camera streams.
void add_input_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option(
         "--filter", c.filters,
         "NAME=PATH (repeatable): a genome .json, an emitted .cpp (compiled and cached) or a plugin .so")
      ->required();
  app.add_option("--source", c.source,
                 "One camera: dir:PATH, video:PATH, datadumper:PATH, camera:N, yarp:/PORT or a stream URL");
  app.add_option("--left", c.left, "Stereo: the left eye's source (with --right)");
  app.add_option("--right", c.right, "Stereo: the right eye's source (with --left)");
  app.add_option("--pair", c.pair_mode,
                 "Stereo pairing: timestamp (nearest within --pair-tolerance) or index")
      ->check(CLI::IsMember({"timestamp", "index"}));
  app.add_option("--pair-tolerance", c.pair_tolerance, "Stereo: seconds two frames may differ and still pair")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--realtime", c.realtime,
               "Play recordings at their recorded rate (default: as fast as possible)");
  app.add_option("--max-frames", c.max_frames, "Stop after N frames")
      ->check(CLI::Range(std::int64_t{0}, INT64_MAX));
  app.add_option("--fps", c.dir_fps, "Frame rate of dir: sources (their timestamps are index / fps)")
      ->check(CLI::Range(0.001, 10000.0));
}

// Where the results go.
void add_output_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--detections", c.detections, "JSON lines, one a frame, to FILE (- for stdout)");
  app.add_option("--overlay", c.overlay, "Overlays to DIR (one PNG a frame) or to FILE.mp4/.avi/.mkv");
  app.add_option("--record", c.record, "Write the processed stream as a dataDumper folder DIR");
  app.add_option("--masks", c.masks, "Each filter's mask to DIR/NAME[/EYE]/NNNNNNNN.png");
  app.add_option("--stats", c.stats, "Per-stage timing, latency and counts to FILE.json at exit");
}

// Blobs, threads, compiling filters, reconnecting live sources.
void add_processing_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--min-area", c.blobs.min_area, "Ignore blobs smaller than PX pixels")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--max-blobs", c.blobs.max_blobs, "Report at most N blobs a filter and eye (0: all)")
      ->check(CLI::Range(0, 1 << 20));
  app.add_option("--open", c.blobs.open_radius, "Clean masks with an opening of radius R before blobs")
      ->check(CLI::Range(0, 64));
  app.add_option("--close", c.blobs.close_radius, "Clean masks with a closing of radius R before blobs")
      ->check(CLI::Range(0, 64));
  app.add_option("--threads", c.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--max-in-flight", c.max_in_flight, "Frames processed at once (0: twice the threads)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--cache", c.cache_dir,
                 "Compiled-filter cache (default $ICV_CACHE_DIR or ~/.cache/icvision/filters)");
  app.add_option("--cxx", c.cxx, "C++ compiler for .cpp filters (default: the one icvision was built with)");
  app.add_option("--reconnect", c.reconnects, "Live sources: reconnect attempts before giving up")
      ->check(CLI::Range(0, 1000000));
}

// 3D positions from both eyes and the encoders.
void add_localisation_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--localiser", c.localiser,
                 "Stereo: 3D position of every blob pair: geometric, or model:MODEL.json (icv-learn-loc)");
  app.add_option("--calibration", c.calibration, "The cameras (an icubEyes.ini) for --localiser");
  app.add_option("--head-version", c.head_version, "The iCub head version for --localiser (1 or 2)")
      ->check(CLI::IsMember({1, 2}));
  app.add_option("--encoders", c.encoders,
                 "Encoders for --localiser: datadumper:HEAD[,datadumper:TORSO] recordings or live YARP ports "
                 "yarp:/icub/head/state:o[,yarp:/icub/torso/state:o] (head: 6 values, torso: 3)");
  app.add_option("--encoder-tolerance", c.encoder_tolerance,
                 "Seconds a frame and its encoder reading may differ")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--encoder-sync", c.encoder_sync,
                 "A frame's joints: linear (interpolated between the readings either side of its time) or "
                 "nearest (the nearest reading)")
      ->capture_default_str();
  app.add_option("--camera-latency", c.camera_latency,
                 "Seconds by which the cameras' stamps are later than the instant the images were taken; "
                 "the joints are looked up that much earlier")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  app.add_option("--max-joint-speed", c.max_joint_speed,
                 "No position for frames taken while a joint turns faster than this, deg/s, or at an "
                 "unknown speed (the pose of a moving head is uncertain); default: no limit")
      ->check(CLI::PositiveNumber);
  app.add_option("--working-range", c.working_range,
                 "MIN,MAX metres from the eyes at which objects can be, for --localiser geometric: rays "
                 "that do not meet within it (parallel eyes, say) give the point at the clamped range "
                 "(\"source\": \"clamped\"); off: no position for them")
      ->capture_default_str();
}

// The world model.
void add_world_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--world", c.world,
                 "World model (needs --localiser): every object's smoothed position, as JSON lines to FILE "
                 "(- for stdout)");
  app.add_option("--world-port", c.world_ports,
                 "World model mirrored into the robot's (repeatable): mobee:/MoBeE/world (MoBeE) or "
                 "opc:/NAME/rpc (objectsPropertiesCollector), over YARP RPC");
  app.add_option("--world-smoothing", c.world_options.time_constant_s,
                 "World model: time constant of the smoothing, seconds")
      ->check(CLI::Range(1e-6, 3600.0));
  app.add_option("--world-gate", c.world_options.gate_m,
                 "World model: metres an observation may jump before it counts as an outlier")
      ->check(CLI::Range(1e-6, 1000.0));
  app.add_option("--world-reacquire", c.world_options.reacquire,
                 "World model: outliers in a row that agree move the object to them")
      ->check(CLI::Range(1, 1000));
  app.add_option("--world-forget", c.world_options.forget_s,
                 "World model: seconds unseen before an object is lost")
      ->check(CLI::Range(1e-6, 1e6));
}

// Gaze targets.
void add_gaze_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--gaze", c.gaze,
                 "Fixation targets from saliency and detections, as JSON lines to FILE (- for stdout)");
  app.add_option("--gaze-track", c.gaze_track, "Gaze: follow this filter's object while it is seen");
  app.add_option("--gaze-dwell", c.gaze_dwell, "Gaze: seconds a saliency target is held")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--gaze-prior", c.gaze_prior, "Gaze: weight of the centre prior (0..1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--gaze-floor", c.gaze_floor, "Gaze: no target unless the saliency exceeds this (0..1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--gaze-ior-decay", c.gaze_ior_decay, "Gaze: seconds until a visited place may win again")
      ->check(CLI::Range(1e-3, 1e6));
  app.add_option("--gaze-port", c.gaze_port,
                 "Gaze targets for iKinGazeCtrl on yarp:/BASE: 3D points (x y z) on BASE/xd:o, pixels "
                 "(left u v z) on BASE/mono:o");
  app.add_option("--gaze-depth", c.gaze_depth, "Gaze: depth z (metres) sent with pixel-only targets")
      ->check(CLI::Range(1e-3, 100.0));
}

// YARP: the name server, yarp: sources, the detections port.
void add_yarp_flags(CLI::App& app, icv::RunConfig& c) {
  app.add_option("--yarp-server", c.yarp_server,
                 "YARP name server HOST:PORT (default: $YARP_CONFIG_HOME/yarp.conf, else 127.0.0.1:10000)");
  app.add_option("--yarp-connect", c.yarp_connect,
                 "yarp: sources: add (the source connects to our port, as yarp read) or reverse ('r')")
      ->check(CLI::IsMember({"add", "reverse"}));
  app.add_option("--yarp-prefix", c.yarp_prefix, "yarp: our port for /SRC is PREFIX/SRC:i");
  app.add_option("--yarp-version", c.yarp_version, "YARP wire generation: 3 (default) or 4")
      ->check(CLI::IsMember({3, 4}));
  app.add_option(
      "--publish", c.publish,
      "Detections as one YARP Bottle a frame on the output port yarp:/PORT (e.g. yarp:/icv/detections:o)");
}

// What the tool itself does.
void add_tool_flags(CLI::App& app, Flags& f) {
  app.add_flag("--compile-only", f.compile_only,
               "Compile the .cpp filters, print NAME PLUGIN.so for each, exit");
  app.add_flag("--quiet,-q", f.quiet, "No progress, skip messages or summary on stderr");
  app.add_flag("--verbose,-v", f.config.verbose, "Tell about compiling and caching filters");
}

void add_flags(CLI::App& app, Flags& f) {
  add_input_flags(app, f.config);
  add_output_flags(app, f.config);
  add_processing_flags(app, f.config);
  add_localisation_flags(app, f.config);
  add_world_flags(app, f.config);
  add_gaze_flags(app, f.config);
  add_yarp_flags(app, f.config);
  add_tool_flags(app, f);
}

// What the library needs from the tool: its messages, the stop request, progress, and errors
// that name the flags.
icv::RunConfig run_config(const Flags& f, bool progress) {
  icv::RunConfig c = f.config;
  c.flag_prefix = "--";
  if (!f.quiet) c.log = [](const std::string& line) { std::cerr << "icv-run: " << line << "\n"; };
  c.should_stop = [] { return icv::stop_requested().load(); };
  if (progress) {
    c.on_frame = [](std::int64_t n) {
      if (n % 10 == 0) std::cerr << "\ricv-run: frame " << n << std::flush;
    };
  }
  return c;
}

// --compile-only: the filters are compiled (or found in the cache) by loading them.
int compile_only(const icv::RunConfig& config) {
  const icv::FilterSet filters = icv::load_run_filters(config);
  for (const auto& nf : *filters) {
    if (!nf.plugin.empty()) std::cout << nf.name << " " << nf.plugin.string() << "\n";
  }
  return icv_tools::kExitOk;
}

int run(const Flags& f) {
  const bool progress = !f.quiet && icv_tools::stderr_is_terminal();
  const icv::RunConfig config = run_config(f, progress);
  if (f.compile_only) return compile_only(config);
  icv::PreparedRun prepared = icv::build_pipeline(config);
  icv::install_stop_handler({SIGINT, SIGTERM});
  const icv::RunStats stats = prepared.pipeline->run();
  if (progress) std::cerr << "\r\033[K";
  if (!f.quiet) std::cerr << "icv-run: " << stats.to_text() << "\n";
  if (!config.stats.empty()) {
    nlohmann::json report = icv::run_report(stats, prepared);
    report["tool"] = std::string("icv-run ") + cgpip::kVersion;
    report["written"] = cgpip::utc_timestamp();
    cgpip::write_file_atomically(config.stats, report.dump(2) + "\n");
  }
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run CGP-IP filters on camera streams: blobs of every filter, every frame, as they happen."};
  Flags flags;
  add_flags(app, flags);
  return icv_tools::run_tool("icv-run", app, argc, argv, [&] { return run(flags); });
}
