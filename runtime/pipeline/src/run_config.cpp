// build_pipeline (run_config.hpp): the order of the steps is the order in which bad inputs are
// reported, and no output exists until every input has been checked.
#include "icv/pipeline/run_config.hpp"

#include <tbb/info.h>

#include <algorithm>
#include <filesystem>
#include <icv/base/writable.hpp>
#include <icv/hw/encoders.hpp>
#include <icv/hw/source.hpp>
#include <icv/pipeline/sinks.hpp>
#include <icv/pipeline/world_sink.hpp>
#include <icv/world/remote_port.hpp>
#include <map>

#include "run_parts.hpp"

namespace icv {
namespace {

using Log = std::function<void(const std::string&)>;

bool is_stereo(const RunConfig& c) { return !c.left.empty() || !c.right.empty(); }

void check_input_choice(const RunConfig& c) {
  const bool stereo = is_stereo(c);
  if (stereo && !c.source.empty())
    throw InputError("give either " + c.label("source") + " or " + c.label("left") + "/" + c.label("right") +
                     ", not both");
  if (stereo && (c.left.empty() || c.right.empty()))
    throw InputError("stereo needs both " + c.label("left") + " and " + c.label("right"));
  if (!stereo && c.source.empty()) {
    throw InputError("no input: give " + c.label("source") + " SRC or " + c.label("left") + " SRC " +
                     c.label("right") + " SRC");
  }
  if (c.pair_mode != "timestamp" && c.pair_mode != "index")
    throw InputError("stereo pairing '" + c.pair_mode + "': expected timestamp or index");
}

// RunConfig::log, or one that tells nobody: live ports call theirs without asking.
Log user_log(const RunConfig& c) {
  if (c.log) return c.log;
  return [](const std::string&) {};
}

hw::SourceOptions source_options(const RunConfig& c) {
  hw::SourceOptions o;
  o.dir_fps = c.dir_fps;
  o.max_reconnects = c.reconnects;
  o.should_stop = c.should_stop;
  o.log = user_log(c);
  o.yarp_server = c.yarp_server;
  o.yarp_connect = c.yarp_connect;
  o.yarp_port_prefix = c.yarp_prefix;
  o.yarp_version = c.yarp_version;
  return o;
}

std::unique_ptr<hw::FrameSource> open(const std::string& spec, const std::string& label,
                                      const hw::SourceOptions& options) {
  try {
    return hw::open_source(spec, options);
  } catch (const hw::SourceError& e) {
    throw InputError(label + " " + e.what());
  }
}

std::unique_ptr<Input> open_input(const RunConfig& c, const hw::SourceOptions& options) {
  if (!is_stereo(c)) return make_mono_input(open(c.source, c.label("source"), options));
  hw::StereoOptions pairing;
  pairing.mode = c.pair_mode == "index" ? hw::StereoOptions::Mode::Index : hw::StereoOptions::Mode::Timestamp;
  pairing.tolerance = c.pair_tolerance;
  return make_stereo_input(std::make_unique<hw::StereoPairer>(
      open(c.left, c.label("left"), options), open(c.right, c.label("right"), options), pairing));
}

// Encoder recordings and live ports (datadumper:DIR or yarp:/PORT) by spec, for the duration of
// the build: a port that the localiser and the gaze sink both read is opened once, and the stages
// that hold it close it.
class EncoderCache {
 public:
  EncoderCache(std::string label, hw::SourceOptions options)
      : label_(std::move(label)), options_(std::move(options)) {}
  std::shared_ptr<const hw::EncoderHistory> open(const std::string& spec) {
    if (const auto it = opened_.find(spec); it != opened_.end()) return it->second;
    try {
      auto history = hw::open_encoders(spec, options_);
      opened_.emplace(spec, history);
      return history;
    } catch (const hw::SourceError& e) {
      throw InputError(label_ + ": " + e.what());
    }
  }

 private:
  std::string label_;
  hw::SourceOptions options_;
  std::map<std::string, std::shared_ptr<const hw::EncoderHistory>> opened_;
};

// RunConfig::world_ports, connected and probed now, so that a missing or refusing remote is an
// input error before any output exists.
std::vector<std::unique_ptr<world::RemoteWorld>> remote_worlds(const RunConfig& c) {
  std::vector<std::unique_ptr<world::RemoteWorld>> remotes;
  for (const auto& spec : c.world_ports) {
    world::RemotePortOptions o;
    o.server = c.yarp_server;
    o.local_name = c.yarp_prefix + "/world/rpc";
    try {
      remotes.push_back(world::open_remote_world(spec, o));
    } catch (const std::exception& e) {
      throw InputError(c.label("world-port") + " " + e.what());
    }
  }
  return remotes;
}

std::unique_ptr<Sink> publish_sink(const RunConfig& c, const std::vector<std::string>& names) {
  if (c.publish.rfind("yarp:/", 0) != 0 || c.publish.size() < 7) {
    throw InputError(c.label("publish") + " '" + c.publish +
                     "': expected yarp:/PORT, e.g. yarp:/icv/detections:o");
  }
  return make_yarp_publish_sink(
      {c.publish.substr(5), c.yarp_server, c.yarp_version, user_log(c), c.label("publish")}, names);
}

// The output files, and who gets stdout; nothing is made yet.
void check_output_files(const RunConfig& c, const std::vector<std::string>& names) {
  namespace fs = std::filesystem;
  if (!c.record.empty() && fs::exists(c.record) && !fs::is_empty(c.record))
    throw InputError(c.label("record") + " '" + c.record + "': the folder exists and is not empty");
  if (!c.detections.empty() && c.detections != "-")
    require_writable_file(c.detections, c.label("detections"));
  if (!c.stats.empty()) require_writable_file(c.stats, c.label("stats"));
  if (c.world == "-" && c.detections == "-") {
    throw InputError(c.label("world") + " - and " + c.label("detections") +
                     " -: only one of them can write to stdout");
  }
  if (!c.world.empty() && c.world != "-") require_writable_file(c.world, c.label("world"));
  if (c.gaze == "-" && (c.detections == "-" || c.world == "-"))
    throw InputError(c.label("gaze") + " -: stdout is taken by another output already");
  if (!c.gaze.empty() && c.gaze != "-") require_writable_file(c.gaze, c.label("gaze"));
  if (c.gaze.empty() && c.gaze_port.empty() && !c.gaze_track.empty())
    throw InputError(c.label("gaze-track") + " needs " + c.label("gaze"));
  if (!c.gaze_track.empty() && std::find(names.begin(), names.end(), c.gaze_track) == names.end())
    throw InputError(c.label("gaze-track") + " " + c.gaze_track + ": no filter of that name");
}

// The output folders (made when missing): the last checks.
void make_output_folders(const RunConfig& c) {
  if (!c.overlay.empty()) {
    if (is_video_path(c.overlay)) {
      require_writable_file(c.overlay, c.label("overlay"));
    } else {
      require_writable_dir(c.overlay, c.label("overlay"));
    }
  }
  if (!c.masks.empty()) require_writable_dir(c.masks, c.label("masks"));
  if (!c.record.empty()) require_writable_dir(c.record, c.label("record"));
}

std::vector<std::string> names_of(const FilterSet& filters) {
  std::vector<std::string> names;
  for (const auto& nf : *filters) names.push_back(nf.name);
  return names;
}

// What the stages leave to the sinks: the extra sinks made during the checks, in the order of
// the sinks.
struct CheckedSinks {
  std::vector<std::unique_ptr<world::RemoteWorld>> remotes;
  std::unique_ptr<Sink> gaze, publish;
};

std::vector<std::unique_ptr<Sink>> make_sinks(const RunConfig& c, const std::vector<std::string>& names,
                                              const Input& input, CheckedSinks checked) {
  std::vector<std::unique_ptr<Sink>> sinks;
  const std::vector<std::string> eyes = input.eye_names();
  if (!c.detections.empty()) sinks.push_back(make_detections_sink(c.detections, names));
  if (!c.masks.empty()) sinks.push_back(make_masks_sink(c.masks, names, eyes));
  if (!c.overlay.empty())
    sinks.push_back(
        make_overlay_sink(c.overlay, names, input.nominal_fps() > 0 ? input.nominal_fps() : c.dir_fps));
  if (!c.record.empty()) sinks.push_back(make_record_sink(c.record, names, eyes));
  if (!c.world.empty() || !checked.remotes.empty()) {
    WorldSinkConfig world;
    world.file = c.world;
    world.options = c.world_options;
    world.filter_names = names;
    world.remotes = std::move(checked.remotes);
    world.log = user_log(c);
    sinks.push_back(make_world_sink(std::move(world)));
  }
  if (checked.gaze) sinks.push_back(std::move(checked.gaze));
  if (checked.publish) sinks.push_back(std::move(checked.publish));
  return sinks;
}

PipelineOptions pipeline_options(const RunConfig& c, const std::vector<std::string>& names, int workers) {
  PipelineOptions options;
  options.max_in_flight = c.max_in_flight > 0 ? c.max_in_flight : static_cast<std::size_t>(2 * workers);
  options.realtime = c.realtime;
  options.max_frames = c.max_frames;
  options.should_stop = c.should_stop;
  options.filter_names = names;
  if (c.log) options.on_skip = [log = c.log](const std::string& reason) { log("skipped " + reason); };
  options.on_frame = c.on_frame;
  return options;
}

}  // namespace

FilterSet load_run_filters(const RunConfig& c) {
  CompileOptions compile;
  compile.cache_dir = c.cache_dir.empty() ? default_cache_dir() : std::filesystem::path(c.cache_dir);
  compile.cxx = c.cxx;
  if (c.verbose && c.log) compile.log = c.log;
  auto filters = std::make_shared<std::vector<NamedFilter>>();
  for (const auto& spec : c.filters) {
    NamedFilter filter = load_named_filter(spec, compile);
    for (const auto& earlier : *filters) {
      if (earlier.name == filter.name)
        throw InputError(c.label("filter") + " " + filter.name + ": the name is given twice");
    }
    filters->push_back(std::move(filter));
  }
  return filters;
}

PreparedRun build_pipeline(const RunConfig& c) {
  check_input_choice(c);
  const bool stereo = is_stereo(c);
  PreparedRun run;
  if (c.threads > 0) {
    run.thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                             static_cast<std::size_t>(c.threads));
  }
  // Filters first: a filter that does not compile fails before any output exists.
  run.filters = load_run_filters(c);
  const std::vector<std::string> names = names_of(run.filters);
  const hw::SourceOptions sources = source_options(c);
  std::unique_ptr<Input> input = open_input(c, sources);

  EncoderCache encoders(c.label("encoders"), sources);
  const EncoderOpener open_encoders = [&encoders](const std::string& spec) { return encoders.open(spec); };
  // The localiser's inputs are checked before any output folder is made.
  std::unique_ptr<Stage> localisation;
  if (!c.localiser.empty()) localisation = run_parts::make_localisation(c, stereo, names, open_encoders);
  if (!c.world.empty() && !localisation)
    throw InputError(c.label("world") + " needs " + c.label("localiser") + " (positions to model)");
  if (!c.world_ports.empty() && !localisation)
    throw InputError(c.label("world-port") + " needs " + c.label("localiser") + " (positions to model)");
  // Remote world models and the published ports are reached before any output folder is made.
  CheckedSinks checked;
  checked.remotes = remote_worlds(c);
  if (!c.publish.empty()) checked.publish = publish_sink(c, names);
  check_output_files(c, names);
  // The gaze sink (and its ports) before any folder is made; a port alone needs no gaze file.
  if (!c.gaze.empty() || !c.gaze_port.empty())
    checked.gaze = run_parts::make_gaze(c, stereo, names, open_encoders, user_log(c));
  make_output_folders(c);

  std::vector<std::unique_ptr<Stage>> stages;
  stages.push_back(make_channels_stage(run.filters));
  stages.push_back(make_filters_stage(run.filters));
  stages.push_back(make_blobs_stage(c.blobs));
  if (localisation) stages.push_back(std::move(localisation));
  auto sinks = make_sinks(c, names, *input, std::move(checked));
  run.workers = c.threads > 0 ? c.threads : tbb::info::default_concurrency();
  run.pipeline = std::make_unique<Pipeline>(std::move(input), std::move(stages), std::move(sinks),
                                            pipeline_options(c, names, run.workers));
  return run;
}

nlohmann::json run_report(const RunStats& stats, const PreparedRun& run) {
  nlohmann::json j = stats.to_json();
  nlohmann::json filter_list = nlohmann::json::array();
  for (const auto& nf : *run.filters) {
    filter_list.push_back({{"name", nf.name},
                           {"path", nf.path.string()},
                           {"kind", nf.filter->kind()},
                           {"max_side", nf.filter->max_side()}});
  }
  j["filter_list"] = std::move(filter_list);
  j["threads"] = run.workers;
  return j;
}

}  // namespace icv
