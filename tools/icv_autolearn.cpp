// icv-autolearn: learns one detector per object of a scene without a human mask: saliency picks a
// point, the object there is segmented (stereo features or a dense region, whichever agrees across
// the eyes and views), CGP-IP learns from that rough segmentation,
// inhibition of return moves on to the next object (runtime/autolearn/include/icv/autolearn/autolearn.hpp).
#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <icv/autolearn/autolearn.hpp>
#include <icv/autolearn/negatives.hpp>
#include <icv/autolearn/results.hpp>
#include <icv/geometry/calibration.hpp>
#include <icv/geometry/stereo.hpp>
#include <icv/hw/encoders.hpp>
#include <icv/hw/source.hpp>
#include <icv/pipeline/gaze_sink.hpp>
#include <map>
#include <opencv2/imgproc.hpp>

#include "common/cli.hpp"
#include "icv/base/interrupt.hpp"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct Flags {
  std::string left, right, out, encoders, calibration;
  std::vector<int> frames{0};
  std::string pair_mode = "timestamp";
  int head_version = 2, threads = 0;
  double encoder_tolerance = 0.05;
  icv::autolearn::Options options;
  std::int64_t max_evals = 20000;
  double time_budget = 0.0;
  bool json = false, quiet = false;
  std::string pooling = cgpip::to_string(icv::autolearn::Options{}.pooling),
              shape = cgpip::to_string(icv::autolearn::Options{}.shape);
};

void add_input_flags(CLI::App& app, Flags& f) {
  app.add_option("--left", f.left, "The left eye: dir:PATH, video:PATH, datadumper:PATH, camera:N, URL")
      ->required();
  app.add_option("--right", f.right, "The right eye (same kinds)")->required();
  app.add_option("--out", f.out, "Folder for the results (must not exist, or be empty)")->required();
  app.add_option(
         "--frames", f.frames,
         "Stereo pairs to learn from, by number (0: the first): attention runs on the first, the others "
         "add training images of the same objects")
      ->delimiter(',')
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  app.add_option("--pair", f.pair_mode, "Pairing of the two streams: timestamp or index")
      ->check(CLI::IsMember({"timestamp", "index"}))
      ->capture_default_str();
}

void add_evolution_flags(CLI::App& app, Flags& f) {
  auto& o = f.options;
  app.add_option("--objects", o.objects, "Detectors to learn")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--max-attempts", o.max_attempts, "Fixations to try in all (0: 3 per object)")
      ->check(CLI::Range(0, 10000));
  app.add_option("--max-evals", f.max_evals, "Evolution budget per object, evaluations (-1: no limit)")
      ->check(CLI::Range(std::int64_t{-1}, std::int64_t{1} << 40))
      ->capture_default_str();
  app.add_option("--time-budget", f.time_budget, "Evolution budget per object, seconds (0: no limit)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--seed", o.evolve.seed, "Seed of the evolutions")->capture_default_str();
  app.add_option("--threads", f.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--nodes", o.evolve.nodes, "CGP nodes")->check(CLI::Range(1, 10000));
  app.add_option("--max-side", o.max_side, "Working scale of the evolution (longer side, px; 0: native)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--augment", o.augment.copies, "Photometrically augmented copies of each training image")
      ->check(CLI::Range(0, 64));
  app.add_option("--pooling", f.pooling,
                 "How the training images' counts become the fitness: pooled (one MCC over all pixels), mean "
                 "(of the images' MCCs) or min (the worst image's), as cgpip-evolve --pooling")
      ->capture_default_str();
  app.add_option("--committee", o.committee,
                 "Members of each detector's committee, sharing its budget and voting (1: one genome; "
                 "cgpip-evolve --committee)")
      ->capture_default_str();
  app.add_option("--votes", o.votes, "Votes a pixel needs in a committee (0: more than half the members)")
      ->capture_default_str();
  app.add_option(
         "--oversized-negatives", o.oversized_negatives,
         "Evolve a detector again with the views it was not segmented in, where it marks blobs over " +
             cv::format("%.0f", icv::autolearn::kOversizedBlob) +
             " times the object's area, those blobs as background (true or false)")
      ->capture_default_str();
  app.add_option("--committee-floor", o.committee_floor,
                 "A committee whose training MCC is under this is set against one genome evolved with the "
                 "whole budget, kept instead if it fits better by more than " +
                     cv::format("%.2f", icv::autolearn::kOneGenomeMargin) + " (and at least " +
                     cv::format("%.2f", icv::autolearn::kOneGenomeFit) +
                     " where the committee fails --min-mcc) (0..1; 0: never)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--shape", f.shape,
                 "off: every blob; auto: a detector keeps only its blobs of the object's size in the rough "
                 "masks when that raises its training score (cgpip-evolve --shape)")
      ->capture_default_str();
}

// How an object is found and segmented at a fixation, and which detectors are kept.
void add_segmentation_flags(CLI::App& app, Flags& f) {
  auto& o = f.options;
  app.add_option("--segmentation", o.segmentation,
                 "How the object at a fixation is segmented: auto (the dense region when it agrees across "
                 "the eyes and views, else the stereo-feature cluster), features, dense")
      ->check(CLI::IsMember({"auto", "features", "dense"}))
      ->capture_default_str();
  app.add_option("--margin", o.segment.margin,
                 "Pixels around the object left as don't care (half of it around a dense region)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  app.add_option("--min-matches", o.segment.min_cluster_matches, "Fewest stereo matches an object needs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--fixation-distance", o.segment.max_fixation_distance,
                 "Pixels from the fixation to the nearest matched cluster, at most")
      ->check(CLI::Range(0.0, 100000.0));
  app.add_option("--saliency-floor", o.attention.min_saliency,
                 "No fixation where the saliency is under this (0..1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--min-mcc", o.min_training_mcc,
                 "Keep a detector only if its training MCC reaches this (0..1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option(
         "--max-overlap", o.max_overlap,
         "One object, one detector: skip a region more than this share of which lies in an object "
         "learnt already (its rough mask, or its detector's blobs around it); a larger region holding "
         "more than this share of one earlier rough mask replaces that object (0..1; 1: off)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--min-relief", o.region.min_relief,
                 "Skip a region less than this share of which stands nearer than the plane of the surface "
                 "around it in depth (a patch of table or wall; 0..1, 0: off)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--join", o.region.join,
                 "Join the region chosen at a fixation with the colour regions that meet it at its depth "
                 "(a lid and its body; true or false)")
      ->capture_default_str();
  app.add_option("--suppress-surface", o.suppress_surface,
                 "Scale the saliency down on the pixels of the table's plane in depth before fixating "
                 "(true or false)")
      ->capture_default_str();
  app.add_option("--centre-prior", o.centre_prior, "Weight of a centre prior on the saliency (0..1)")
      ->check(CLI::Range(0.0, 1.0));
}

// The pose, and the output.
void add_pose_flags(CLI::App& app, Flags& f) {
  app.add_option("--encoders", f.encoders,
                 "datadumper:HEAD[,datadumper:TORSO]: the pose, so that attention works in the root frame");
  app.add_option("--calibration", f.calibration, "The cameras (icubEyes.ini), with --encoders");
  app.add_option("--head-version", f.head_version, "iCub head version (1 or 2)")
      ->check(CLI::IsMember({1, 2}));
  app.add_option("--encoder-tolerance", f.encoder_tolerance,
                 "Seconds between the frame and its encoder reading")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--json", f.json, "The summary as JSON on stdout");
  app.add_flag("--quiet,-q", f.quiet, "No progress on stderr");
}

std::unique_ptr<icv::hw::FrameSource> open(const std::string& spec, const std::string& flag) {
  try {
    icv::hw::SourceOptions o;
    o.should_stop = [] { return icv::stop_requested().load(); };
    return icv::hw::open_source(spec, o);
  } catch (const icv::hw::SourceError& e) {
    throw cgpip::InputError(flag + " " + e.what());
  }
}

// The stereo pairs numbered in --frames, in that order.
std::vector<icv::hw::StereoPair> read_pairs(const Flags& f) {
  icv::hw::StereoOptions so;
  so.mode =
      f.pair_mode == "index" ? icv::hw::StereoOptions::Mode::Index : icv::hw::StereoOptions::Mode::Timestamp;
  icv::hw::StereoPairer pairer(open(f.left, "--left"), open(f.right, "--right"), so);
  const int last = *std::max_element(f.frames.begin(), f.frames.end());
  std::map<int, icv::hw::StereoPair> wanted;
  int seen = 0;
  while (seen <= last) {
    icv::hw::StereoResult r = pairer.next();
    if (r.kind == icv::hw::StereoResult::Kind::End) break;
    if (r.kind == icv::hw::StereoResult::Kind::Skipped) continue;
    if (std::find(f.frames.begin(), f.frames.end(), seen) != f.frames.end()) wanted[seen] = std::move(r.pair);
    ++seen;
  }
  std::vector<icv::hw::StereoPair> pairs;
  for (int n : f.frames) {
    const auto it = wanted.find(n);
    if (it == wanted.end()) {
      throw cgpip::InputError("--frames " + std::to_string(n) + ": the streams have only " +
                              std::to_string(seen) + " stereo pairs");
    }
    pairs.push_back(it->second);
  }
  return pairs;
}

// The recordings (or ports) of --encoders, opened once; nullopt without --encoders/--calibration.
std::optional<icv::LocalisationConfig> encoder_config(const Flags& f) {
  if (f.encoders.empty() && f.calibration.empty()) return std::nullopt;
  if (f.encoders.empty() || f.calibration.empty())
    throw cgpip::InputError("--encoders and --calibration go together (the pose needs both)");
  const auto open = [](const std::string& spec) {
    try {
      return icv::hw::open_encoders(spec);
    } catch (const icv::hw::SourceError& e) {
      throw cgpip::InputError(std::string("--encoders: ") + e.what());
    }
  };
  return icv::encoder_config(
      f.encoders, f.head_version == 1 ? icv::geometry::HeadVersion::v1 : icv::geometry::HeadVersion::v2,
      f.encoder_tolerance, open);
}

// The left eye's camera and pose when the view was taken.
std::optional<icv::saliency::ViewPose> view_pose(
    const std::optional<icv::LocalisationConfig>& config,
    const std::optional<icv::geometry::StereoCalibration>& cameras, const icv::hw::StereoPair& pair) {
  if (!config || !cameras) return std::nullopt;
  const auto joints = icv::joints_at(*config, pair.left.timestamp);
  if (const auto* reason = std::get_if<std::string>(&joints))
    throw cgpip::InputError("--encoders: " + *reason);
  const icv::geometry::EyeKinematics kinematics(config->head_version);
  return icv::left_eye_view(*cameras, kinematics, std::get<icv::Joints>(joints), pair.left.image.size());
}

cv::Mat bgr(const cv::Mat& image) {
  if (image.type() == CV_8UC3) return image;
  cv::Mat out;
  cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  return out;
}

int run(const Flags& f) {
  if (fs::exists(f.out) && !(fs::is_directory(f.out) && fs::is_empty(f.out)))
    throw cgpip::InputError("--out '" + f.out + "': exists and is not an empty folder");
  const fs::path out = fs::absolute(f.out);
  if (!fs::is_directory(out.parent_path()))
    throw cgpip::InputError("--out '" + f.out + "': the folder it would be made in does not exist");
  auto options = f.options;
  options.evolve.max_evals = f.max_evals;
  options.evolve.time_budget = f.time_budget;
  options.evolve.threads = f.threads;
  options.pooling = cgpip::pooling_from_string(f.pooling, "--pooling");
  options.shape = cgpip::shape_mode_from_string(f.shape, "--shape");
  if (f.max_evals < 0 && f.time_budget <= 0)
    throw cgpip::InputError("--max-evals -1 needs a --time-budget (the evolution must stop)");
  std::optional<tbb::global_control> threads;
  if (f.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, f.threads);

  const auto encoders = encoder_config(f);
  std::optional<icv::geometry::StereoCalibration> cameras;
  if (encoders) cameras = icv::geometry::read_icub_eyes_ini(f.calibration);
  std::vector<icv::autolearn::View> views;
  for (const auto& pair : read_pairs(f)) {
    views.push_back({bgr(pair.left.image), bgr(pair.right.image), pair.left.timestamp,
                     view_pose(encoders, cameras, pair)});
  }
  icv::install_stop_handler({SIGINT});
  const auto progress = [&](const std::string& line) {
    if (!f.quiet) std::cerr << "icv-autolearn: " << line << "\n";
  };
  const icv::autolearn::Report report =
      icv::autolearn::learn(views, options, progress, &icv::stop_requested());

  const Json summary =
      icv::autolearn::write_results(out, report, views, options, {f.left, f.right, f.frames});
  if (f.json) std::cout << summary.dump(2) << "\n";
  if (!f.quiet) std::cerr << "icv-autolearn: " << report.stopped << "; results in " << f.out << "\n";
  return icv::stop_requested().load() ? icv_tools::kExitFailure : icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Learn one detector per object of a scene, without a human mask: saliency, segmentation at the "
      "fixation (stereo features, colour regions, grabCut on disparity), CGP-IP."};
  Flags flags;
  add_input_flags(app, flags);
  add_evolution_flags(app, flags);
  add_segmentation_flags(app, flags);
  add_pose_flags(app, flags);
  return icv_tools::run_tool(
      "icv-autolearn", app, argc, argv, [&] { return run(flags); },
      icv_tools::FlagNames{{"min_training_mcc", "--min-mcc"}, {"committee_floor", "--committee-floor"}});
}
