// icv-run: runs filters (genomes, emitted C++, plugins) on every frame of one or two camera
// streams, finds each object's blobs and reports them as they happen.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <icv/geometry/calibration.hpp>
#include <icv/hw/encoders.hpp>
#include <icv/hw/source.hpp>
#include <icv/pipeline/filters.hpp>
#include <icv/pipeline/gaze_port.hpp>
#include <icv/pipeline/gaze_sink.hpp>
#include <icv/pipeline/localisation_stage.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <icv/pipeline/sinks.hpp>
#include <icv/pipeline/stages.hpp>
#include <icv/pipeline/world_sink.hpp>
#include <icv/world/remote_port.hpp>
#include <limits>
#include <map>
#include <optional>

#include "common/cli.hpp"
#include "icv/base/interrupt.hpp"

namespace {

struct Flags {
  std::vector<std::string> filters;
  std::string source, left, right;
  std::string pair_mode = "timestamp";
  double pair_tolerance = 0.02;
  bool realtime = false;
  std::int64_t max_frames = -1;
  double dir_fps = 30.0;
  std::string detections, overlay, record, masks, stats;
  int min_area = 20, max_blobs = 5, open_radius = 0, close_radius = 0;
  int threads = 0;
  std::size_t max_in_flight = 0;
  std::string cache_dir, cxx;
  int reconnects = 10;
  bool compile_only = false, quiet = false, verbose = false;
  std::string localiser, calibration, encoders;
  int head_version = 2;
  double encoder_tolerance = 0.05;
  std::string encoder_sync = "linear";
  double camera_latency = 0.0;
  double max_joint_speed = std::numeric_limits<double>::infinity();
  std::string working_range = "0.15,2";
  std::string world;
  std::vector<std::string> world_ports;
  icv::world::Options world_options;
  std::string gaze, gaze_track;
  double gaze_dwell = 1.0, gaze_prior = 0.0, gaze_floor = 0.05;
  double gaze_ior_decay = 5.0;
  std::string gaze_port;
  double gaze_depth = 1.0;
  std::string yarp_server, yarp_connect = "add", yarp_prefix = "/icv", publish;
  int yarp_version = 3;
};

void add_flags(CLI::App& app, Flags& f) {
  app.add_option(
         "--filter", f.filters,
         "NAME=PATH (repeatable): a genome .json, an emitted .cpp (compiled and cached) or a plugin .so")
      ->required();
  app.add_option("--source", f.source,
                 "One camera: dir:PATH, video:PATH, datadumper:PATH, camera:N, yarp:/PORT or a stream URL");
  app.add_option("--left", f.left, "Stereo: the left eye's source (with --right)");
  app.add_option("--right", f.right, "Stereo: the right eye's source (with --left)");
  app.add_option("--pair", f.pair_mode,
                 "Stereo pairing: timestamp (nearest within --pair-tolerance) or index")
      ->check(CLI::IsMember({"timestamp", "index"}));
  app.add_option("--pair-tolerance", f.pair_tolerance, "Stereo: seconds two frames may differ and still pair")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--realtime", f.realtime,
               "Play recordings at their recorded rate (default: as fast as possible)");
  app.add_option("--max-frames", f.max_frames, "Stop after N frames")
      ->check(CLI::Range(std::int64_t{0}, INT64_MAX));
  app.add_option("--fps", f.dir_fps, "Frame rate of dir: sources (their timestamps are index / fps)")
      ->check(CLI::Range(0.001, 10000.0));
  app.add_option("--detections", f.detections, "JSON lines, one a frame, to FILE (- for stdout)");
  app.add_option("--overlay", f.overlay, "Overlays to DIR (one PNG a frame) or to FILE.mp4/.avi/.mkv");
  app.add_option("--record", f.record, "Write the processed stream as a dataDumper folder DIR");
  app.add_option("--masks", f.masks, "Each filter's mask to DIR/NAME[/EYE]/NNNNNNNN.png");
  app.add_option("--stats", f.stats, "Per-stage timing, latency and counts to FILE.json at exit");
  app.add_option("--min-area", f.min_area, "Ignore blobs smaller than PX pixels")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--max-blobs", f.max_blobs, "Report at most N blobs a filter and eye (0: all)")
      ->check(CLI::Range(0, 1 << 20));
  app.add_option("--open", f.open_radius, "Clean masks with an opening of radius R before blobs")
      ->check(CLI::Range(0, 64));
  app.add_option("--close", f.close_radius, "Clean masks with a closing of radius R before blobs")
      ->check(CLI::Range(0, 64));
  app.add_option("--threads", f.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--max-in-flight", f.max_in_flight, "Frames processed at once (0: twice the threads)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--cache", f.cache_dir,
                 "Compiled-filter cache (default $ICV_CACHE_DIR or ~/.cache/icvision/filters)");
  app.add_option("--cxx", f.cxx, "C++ compiler for .cpp filters (default: the one icvision was built with)");
  app.add_option("--reconnect", f.reconnects, "Live sources: reconnect attempts before giving up")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--localiser", f.localiser,
                 "Stereo: 3D position of every blob pair: geometric, or model:MODEL.json (icv-learn-loc)");
  app.add_option("--calibration", f.calibration, "The cameras (an icubEyes.ini) for --localiser");
  app.add_option("--head-version", f.head_version, "The iCub head version for --localiser (1 or 2)")
      ->check(CLI::IsMember({1, 2}));
  app.add_option("--encoders", f.encoders,
                 "Encoders for --localiser: datadumper:HEAD[,datadumper:TORSO] recordings or live YARP ports "
                 "yarp:/icub/head/state:o[,yarp:/icub/torso/state:o] (head: 6 values, torso: 3)");
  app.add_option("--encoder-tolerance", f.encoder_tolerance,
                 "Seconds a frame and its encoder reading may differ")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--encoder-sync", f.encoder_sync,
                 "A frame's joints: linear (interpolated between the readings either side of its time) or "
                 "nearest (the nearest reading)")
      ->capture_default_str();
  app.add_option("--camera-latency", f.camera_latency,
                 "Seconds by which the cameras' stamps are later than the instant the images were taken; "
                 "the joints are looked up that much earlier")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  app.add_option("--max-joint-speed", f.max_joint_speed,
                 "No position for frames taken while a joint turns faster than this, deg/s, or at an "
                 "unknown speed (the pose of a moving head is uncertain); default: no limit")
      ->check(CLI::PositiveNumber);
  app.add_option("--working-range", f.working_range,
                 "MIN,MAX metres from the eyes at which objects can be, for --localiser geometric: rays "
                 "that do not meet within it (parallel eyes, say) give the point at the clamped range "
                 "(\"source\": \"clamped\"); off: no position for them")
      ->capture_default_str();
  app.add_option("--world", f.world,
                 "World model (needs --localiser): every object's smoothed position, as JSON lines to FILE "
                 "(- for stdout)");
  app.add_option("--world-port", f.world_ports,
                 "World model mirrored into the robot's (repeatable): mobee:/MoBeE/world (MoBeE) or "
                 "opc:/NAME/rpc (objectsPropertiesCollector), over YARP RPC");
  app.add_option("--world-smoothing", f.world_options.time_constant_s,
                 "World model: time constant of the smoothing, seconds")
      ->check(CLI::Range(1e-6, 3600.0));
  app.add_option("--world-gate", f.world_options.gate_m,
                 "World model: metres an observation may jump before it counts as an outlier")
      ->check(CLI::Range(1e-6, 1000.0));
  app.add_option("--world-reacquire", f.world_options.reacquire,
                 "World model: outliers in a row that agree move the object to them")
      ->check(CLI::Range(1, 1000));
  app.add_option("--world-forget", f.world_options.forget_s,
                 "World model: seconds unseen before an object is lost")
      ->check(CLI::Range(1e-6, 1e6));
  app.add_option("--gaze", f.gaze,
                 "Fixation targets from saliency and detections, as JSON lines to FILE (- for stdout)");
  app.add_option("--gaze-track", f.gaze_track, "Gaze: follow this filter's object while it is seen");
  app.add_option("--gaze-dwell", f.gaze_dwell, "Gaze: seconds a saliency target is held")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--gaze-prior", f.gaze_prior, "Gaze: weight of the centre prior (0..1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--gaze-floor", f.gaze_floor, "Gaze: no target unless the saliency exceeds this (0..1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--gaze-ior-decay", f.gaze_ior_decay, "Gaze: seconds until a visited place may win again")
      ->check(CLI::Range(1e-3, 1e6));
  app.add_option("--gaze-port", f.gaze_port,
                 "Gaze targets for iKinGazeCtrl on yarp:/BASE: 3D points (x y z) on BASE/xd:o, pixels "
                 "(left u v z) on BASE/mono:o");
  app.add_option("--gaze-depth", f.gaze_depth, "Gaze: depth z (metres) sent with pixel-only targets")
      ->check(CLI::Range(1e-3, 100.0));
  app.add_option("--yarp-server", f.yarp_server,
                 "YARP name server HOST:PORT (default: $YARP_CONFIG_HOME/yarp.conf, else 127.0.0.1:10000)");
  app.add_option("--yarp-connect", f.yarp_connect,
                 "yarp: sources: add (the source connects to our port, as yarp read) or reverse ('r')")
      ->check(CLI::IsMember({"add", "reverse"}));
  app.add_option("--yarp-prefix", f.yarp_prefix, "yarp: our port for /SRC is PREFIX/SRC:i");
  app.add_option("--yarp-version", f.yarp_version, "YARP wire generation: 3 (default) or 4")
      ->check(CLI::IsMember({3, 4}));
  app.add_option(
      "--publish", f.publish,
      "Detections as one YARP Bottle a frame on the output port yarp:/PORT (e.g. yarp:/icv/detections:o)");
  app.add_flag("--compile-only", f.compile_only,
               "Compile the .cpp filters, print NAME PLUGIN.so for each, exit");
  app.add_flag("--quiet,-q", f.quiet, "No progress, skip messages or summary on stderr");
  app.add_flag("--verbose,-v", f.verbose, "Tell about compiling and caching filters");
}

std::unique_ptr<icv::hw::FrameSource> open(const std::string& spec, const std::string& flag,
                                           const icv::hw::SourceOptions& options) {
  try {
    return icv::hw::open_source(spec, options);
  } catch (const icv::hw::SourceError& e) {
    throw cgpip::InputError(flag + " " + e.what());
  }
}

// What live sources and encoder ports are opened with (set by run() before either is opened).
icv::hw::SourceOptions g_live_options;

// Encoder recordings and live ports by spec: a port read by several stages is opened once; run()
// closes them when it ends (EncoderCacheGuard).
std::map<std::string, std::shared_ptr<const icv::hw::EncoderHistory>>& encoder_cache() {
  static std::map<std::string, std::shared_ptr<const icv::hw::EncoderHistory>> cache;
  return cache;
}
struct EncoderCacheGuard {
  ~EncoderCacheGuard() { encoder_cache().clear(); }
};

// datadumper:DIR (or DIR) is a recording; yarp:/PORT a live port such as /icub/head/state:o.
std::shared_ptr<const icv::hw::EncoderHistory> encoder_log(const std::string& spec) {
  auto& cache = encoder_cache();
  if (const auto it = cache.find(spec); it != cache.end()) return it->second;
  try {
    auto history = icv::hw::open_encoders(spec, g_live_options);
    cache.emplace(spec, history);
    return history;
  } catch (const icv::hw::SourceError& e) {
    throw cgpip::InputError(std::string("--encoders: ") + e.what());
  }
}

// --encoders HEAD[,TORSO] and the head version, as the localiser and the gaze stage use them.
// --working-range MIN,MAX (metres) or off.
std::optional<std::pair<double, double>> working_range(const std::string& text) {
  if (text == "off") return std::nullopt;
  const auto bad = [&] {
    return cgpip::InputError("--working-range '" + text +
                             "': expected MIN,MAX metres with 0 < MIN <= MAX, or off");
  };
  const auto comma = text.find(',');
  if (comma == std::string::npos) throw bad();
  double lo = 0, hi = 0;
  try {
    std::size_t used_lo = 0, used_hi = 0;
    lo = std::stod(text.substr(0, comma), &used_lo);
    hi = std::stod(text.substr(comma + 1), &used_hi);
    if (used_lo != comma || used_hi != text.size() - comma - 1) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!(lo > 0.0 && lo <= hi && std::isfinite(hi))) throw bad();
  return std::make_pair(lo, hi);
}

icv::LocalisationConfig encoder_config(const Flags& f) {
  icv::LocalisationConfig config = icv::encoder_config(
      f.encoders, f.head_version == 1 ? icv::geometry::HeadVersion::v1 : icv::geometry::HeadVersion::v2,
      f.encoder_tolerance, encoder_log);
  try {
    config.encoder_sync = icv::hw::parse_encoder_sync(f.encoder_sync);
  } catch (const std::invalid_argument& e) {
    throw cgpip::InputError(std::string("--encoder-sync ") + e.what());
  }
  config.max_joint_speed = f.max_joint_speed;
  config.camera_latency = f.camera_latency;
  config.working_range_m = working_range(f.working_range);
  return config;
}

std::unique_ptr<icv::Stage> localisation_stage(const Flags& f, bool stereo,
                                               const std::vector<std::string>& names) {
  const bool geometric = f.localiser == "geometric";
  if (!geometric && f.localiser.rfind("model:", 0) != 0) {
    throw cgpip::InputError("--localiser '" + f.localiser + "': expected geometric or model:MODEL.json");
  }
  if (!stereo) throw cgpip::InputError("--localiser needs both eyes (--left and --right)");
  // A model carries its cameras; it is read first so that a bad model is the error reported.
  std::optional<icv::localisation::Localiser> model;
  const std::string model_file = geometric ? "" : f.localiser.substr(6);
  if (!geometric) {
    if (model_file.empty()) throw cgpip::InputError("--localiser model: needs a file, model:MODEL.json");
    model = icv::localisation::Localiser::from_json(cgpip::read_json_file(model_file, "--localiser"),
                                                    "--localiser " + model_file);
  }
  if (geometric && f.calibration.empty())
    throw cgpip::InputError("--localiser geometric needs --calibration icubEyes.ini");
  if (f.encoders.empty())
    throw cgpip::InputError("--localiser needs --encoders datadumper:HEAD[,datadumper:TORSO]");
  icv::LocalisationConfig config = encoder_config(f);
  config.filter_names = names;
  if (model) {
    return icv::make_model_localisation_stage(std::move(*model), std::move(config),
                                              "--localiser " + model_file);
  }
  return icv::make_localisation_stage(icv::geometry::read_icub_eyes_ini(f.calibration), std::move(config));
}

std::unique_ptr<icv::Sink> gaze_sink(const Flags& f, const std::vector<std::string>& names, bool stereo,
                                     const std::function<void(const std::string&)>& log) {
  icv::GazeConfig gaze;
  gaze.file = f.gaze;
  gaze.filter_names = names;
  gaze.track = f.gaze_track;
  gaze.dwell_s = f.gaze_dwell;
  gaze.centre_prior = f.gaze_prior;
  gaze.attention.min_saliency = f.gaze_floor;
  gaze.attention.ior_decay_s = f.gaze_ior_decay;
  // With the robot's pose, visited places are remembered in its root frame.
  if (stereo && !f.calibration.empty() && !f.encoders.empty()) {
    gaze.pose = icv::left_eye_pose(icv::geometry::read_icub_eyes_ini(f.calibration), encoder_config(f));
  }
  if (!f.gaze_port.empty()) {
    if (f.gaze_port.rfind("yarp:/", 0) != 0 || f.gaze_port.size() < 7) {
      throw cgpip::InputError("--gaze-port '" + f.gaze_port + "': expected yarp:/PORT, e.g. yarp:/icv/gaze");
    }
    gaze.publish =
        icv::make_gaze_publisher({f.gaze_port.substr(5), f.yarp_server, f.yarp_version, f.gaze_depth, log});
  }
  return icv::make_gaze_sink(std::move(gaze));
}

// --world-port KIND:/PORT: connected and probed now, so that a missing or refusing remote is an
// input error before any output exists.
std::vector<std::unique_ptr<icv::world::RemoteWorld>> remote_worlds(const Flags& f) {
  std::vector<std::unique_ptr<icv::world::RemoteWorld>> remotes;
  for (const auto& spec : f.world_ports) {
    icv::world::RemotePortOptions o;
    o.server = f.yarp_server;
    o.local_name = f.yarp_prefix + "/world/rpc";
    try {
      remotes.push_back(icv::world::open_remote_world(spec, o));
    } catch (const std::exception& e) {
      throw cgpip::InputError(std::string("--world-port ") + e.what());
    }
  }
  return remotes;
}

int run(const Flags& f) {
  const EncoderCacheGuard close_encoders;  // destroyed last: after the pipeline that uses them
  const bool stereo = !f.left.empty() || !f.right.empty();
  if (!f.compile_only) {
    if (stereo && !f.source.empty())
      throw cgpip::InputError("give either --source or --left/--right, not both");
    if (stereo && (f.left.empty() || f.right.empty()))
      throw cgpip::InputError("stereo needs both --left and --right");
    if (!stereo && f.source.empty())
      throw cgpip::InputError("no input: give --source SRC or --left SRC --right SRC");
  }
  const auto log = [&](const std::string& line) {
    if (!f.quiet) std::cerr << "icv-run: " << line << "\n";
  };
  std::optional<tbb::global_control> threads;
  if (f.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, f.threads);

  // Filters first: a filter that does not compile fails before any output exists.
  icv::CompileOptions compile;
  compile.cache_dir = f.cache_dir.empty() ? icv::default_cache_dir() : std::filesystem::path(f.cache_dir);
  compile.cxx = f.cxx;
  if (f.verbose && !f.quiet) compile.log = log;
  auto filters = std::make_shared<std::vector<icv::NamedFilter>>();
  std::vector<std::string> names;
  for (const auto& spec : f.filters) {
    filters->push_back(icv::load_named_filter(spec, compile));
    for (const auto& n : names) {
      if (n == filters->back().name) throw cgpip::InputError("--filter " + n + ": the name is given twice");
    }
    names.push_back(filters->back().name);
  }
  if (f.compile_only) {
    // load_named_filter compiled them already: print where each plugin is.
    for (const auto& nf : *filters) {
      if (!nf.plugin.empty()) std::cout << nf.name << " " << nf.plugin.string() << "\n";
    }
    return icv_tools::kExitOk;
  }

  icv::hw::SourceOptions source_options;
  source_options.dir_fps = f.dir_fps;
  source_options.max_reconnects = f.reconnects;
  source_options.should_stop = [] { return icv::stop_requested().load(); };
  // By value: live YARP ports log from their own threads until they are closed.
  source_options.log = [quiet = f.quiet](const std::string& line) {
    if (!quiet) std::cerr << "icv-run: " << line << "\n";
  };
  source_options.yarp_server = f.yarp_server;
  source_options.yarp_connect = f.yarp_connect;
  source_options.yarp_port_prefix = f.yarp_prefix;
  source_options.yarp_version = f.yarp_version;
  g_live_options = source_options;
  std::unique_ptr<icv::Input> input;
  if (stereo) {
    icv::hw::StereoOptions so;
    so.mode = f.pair_mode == "index" ? icv::hw::StereoOptions::Mode::Index
                                     : icv::hw::StereoOptions::Mode::Timestamp;
    so.tolerance = f.pair_tolerance;
    input = icv::make_stereo_input(std::make_unique<icv::hw::StereoPairer>(
        open(f.left, "--left", source_options), open(f.right, "--right", source_options), so));
  } else {
    input = icv::make_mono_input(open(f.source, "--source", source_options));
  }

  // The localiser's inputs are checked before any output folder is made.
  std::unique_ptr<icv::Stage> localisation;
  if (!f.localiser.empty()) localisation = localisation_stage(f, stereo, names);
  if (!f.world.empty() && !localisation)
    throw cgpip::InputError("--world needs --localiser (positions to model)");
  if (!f.world_ports.empty() && !localisation)
    throw cgpip::InputError("--world-port needs --localiser (positions to model)");
  // Remote world models and the published ports are reached before any output folder is made.
  auto remotes = remote_worlds(f);
  // The published port is registered before any output folder is made, too.
  std::unique_ptr<icv::Sink> publish;
  if (!f.publish.empty()) {
    if (f.publish.rfind("yarp:/", 0) != 0 || f.publish.size() < 7) {
      throw cgpip::InputError("--publish '" + f.publish +
                              "': expected yarp:/PORT, e.g. yarp:/icv/detections:o");
    }
    publish = icv::make_yarp_publish_sink(
        {f.publish.substr(5), f.yarp_server, f.yarp_version, source_options.log}, names);
  }

  // Every output is checked before the first frame; the checks that make folders come last.
  if (!f.record.empty() && std::filesystem::exists(f.record) && !std::filesystem::is_empty(f.record)) {
    throw cgpip::InputError("--record '" + f.record + "': the folder exists and is not empty");
  }
  if (!f.detections.empty() && f.detections != "-")
    icv_tools::require_writable_file(f.detections, "--detections");
  if (!f.stats.empty()) icv_tools::require_writable_file(f.stats, "--stats");
  if (f.world == "-" && f.detections == "-")
    throw cgpip::InputError("--world - and --detections -: only one of them can write to stdout");
  if (!f.world.empty() && f.world != "-") icv_tools::require_writable_file(f.world, "--world");
  if (f.gaze == "-" && (f.detections == "-" || f.world == "-"))
    throw cgpip::InputError("--gaze -: stdout is taken by another output already");
  if (!f.gaze.empty() && f.gaze != "-") icv_tools::require_writable_file(f.gaze, "--gaze");
  if (f.gaze.empty() && f.gaze_port.empty() && !f.gaze_track.empty())
    throw cgpip::InputError("--gaze-track needs --gaze");
  if (!f.gaze_track.empty() && std::find(names.begin(), names.end(), f.gaze_track) == names.end())
    throw cgpip::InputError("--gaze-track " + f.gaze_track + ": no filter of that name");
  // The gaze sink (and its ports) before any folder is made; a port alone needs no --gaze file.
  std::unique_ptr<icv::Sink> gaze;
  if (!f.gaze.empty() || !f.gaze_port.empty()) gaze = gaze_sink(f, names, stereo, source_options.log);
  if (!f.overlay.empty()) {
    if (icv::is_video_path(f.overlay)) {
      icv_tools::require_writable_file(f.overlay, "--overlay");
    } else {
      icv_tools::require_writable_dir(f.overlay, "--overlay");
    }
  }
  if (!f.masks.empty()) icv_tools::require_writable_dir(f.masks, "--masks");
  if (!f.record.empty()) {
    icv_tools::require_writable_dir(f.record, "--record");
  }

  const std::vector<std::string> eyes = input->eye_names();
  std::vector<std::unique_ptr<icv::Stage>> stages;
  stages.push_back(icv::make_channels_stage(filters));
  stages.push_back(icv::make_filters_stage(filters));
  stages.push_back(icv::make_blobs_stage({f.min_area, f.max_blobs, f.open_radius, f.close_radius}));
  if (localisation) stages.push_back(std::move(localisation));
  std::vector<std::unique_ptr<icv::Sink>> sinks;
  if (!f.detections.empty()) sinks.push_back(icv::make_detections_sink(f.detections, names));
  if (!f.masks.empty()) sinks.push_back(icv::make_masks_sink(f.masks, names, eyes));
  if (!f.overlay.empty()) {
    sinks.push_back(icv::make_overlay_sink(f.overlay, names,
                                           input->nominal_fps() > 0 ? input->nominal_fps() : f.dir_fps));
  }
  if (!f.record.empty()) sinks.push_back(icv::make_record_sink(f.record, names, eyes));
  if (!f.world.empty() || !remotes.empty()) {
    icv::WorldSinkConfig world;
    world.file = f.world;
    world.options = f.world_options;
    world.filter_names = names;
    world.remotes = std::move(remotes);
    world.log = source_options.log;
    sinks.push_back(icv::make_world_sink(std::move(world)));
  }
  if (gaze) sinks.push_back(std::move(gaze));
  if (publish) sinks.push_back(std::move(publish));

  const int workers = f.threads > 0 ? f.threads : tbb::info::default_concurrency();
  icv::PipelineOptions options;
  options.max_in_flight = f.max_in_flight > 0 ? f.max_in_flight : static_cast<std::size_t>(2 * workers);
  options.realtime = f.realtime;
  options.max_frames = f.max_frames;
  options.should_stop = [] { return icv::stop_requested().load(); };
  options.filter_names = names;
  if (!f.quiet) options.on_skip = [&](const std::string& reason) { log("skipped " + reason); };
  const bool progress = !f.quiet && icv_tools::stderr_is_terminal();
  if (progress) {
    options.on_frame = [](std::int64_t n) {
      if (n % 10 == 0) std::cerr << "\ricv-run: frame " << n << std::flush;
    };
  }
  icv::install_stop_handler({SIGINT, SIGTERM});
  icv::Pipeline pipeline(std::move(input), std::move(stages), std::move(sinks), std::move(options));
  const icv::RunStats stats = pipeline.run();
  if (progress) std::cerr << "\r\033[K";
  if (!f.quiet) std::cerr << "icv-run: " << stats.to_text() << "\n";
  if (!f.stats.empty()) {
    nlohmann::json j = stats.to_json();
    j["tool"] = std::string("icv-run ") + cgpip::kVersion;
    j["written"] = cgpip::utc_timestamp();
    nlohmann::json filter_list = nlohmann::json::array();
    for (const auto& nf : *filters) {
      filter_list.push_back({{"name", nf.name},
                             {"path", nf.path.string()},
                             {"kind", nf.filter->kind()},
                             {"max_side", nf.filter->max_side()}});
    }
    j["filter_list"] = filter_list;
    j["threads"] = workers;
    cgpip::write_file_atomically(f.stats, j.dump(2) + "\n");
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
