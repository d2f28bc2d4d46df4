// icv-sim: simulated stereo recordings with exact ground truth. A table scene (boxes, cylinders and
// balls under a changing light) is ray-cast through the iCub's eye chains and calibrated cameras
// for random or scripted head and torso poses, and written as dataDumper recordings (both eyes,
// head and torso encoders) with per-frame truth, per-object masks and, in teacher mode, training
// rows for icv-learn-loc. See docs/sim.md.
#include <tbb/global_control.h>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "common/cli.hpp"
#include "icv/sim/output.hpp"
#include "icv/sim/scene.hpp"
#include "icv/sim/simulator.hpp"

namespace fs = std::filesystem;
namespace sim = icv::sim;
namespace geo = icv::geometry;

namespace {

struct Flags {
  std::string scene, out, calibration, image_size, teacher, teacher_object, head_offsets, torso_offsets,
      distance;
  std::string teacher_centres = "centroid";
  int objects = 0, frames = 30, head_version = 0, antialias = 0, poses_per_target = 10, threads = 0;
  unsigned long long seed = 1;
  std::optional<double> fps, pixel_noise, encoder_noise, vergence_offset, encoder_rate, vergence;
  double teacher_noise = 0.0, camera_latency = 0.0;
  bool json = false, quiet = false;
};

std::vector<double> numbers(const std::string& text, const std::string& flag, std::size_t n) {
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw cgpip::InputError(flag + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != n)
    throw cgpip::InputError(flag + ": expected " + std::to_string(n) + " comma-separated numbers");
  return v;
}

// The scene of the flags: a file or a random one, then the flags that override it.
sim::Scene build_scene(const Flags& f) {
  if (!f.scene.empty() && f.objects != 0) throw cgpip::InputError("--scene and --objects: give one of them");
  sim::Scene s = f.scene.empty() ? sim::random_scene(f.objects == 0 ? 4 : f.objects, f.seed)
                                 : sim::read_scene(f.scene, "--scene");
  if (f.head_version != 0) s.head_version = f.head_version == 1 ? geo::HeadVersion::v1 : geo::HeadVersion::v2;
  if (!f.calibration.empty()) s.cameras = geo::read_icub_eyes_ini(f.calibration);
  if (!f.image_size.empty()) {
    int w = 0, h = 0;
    char x = 0, tail = 0;
    std::istringstream in(f.image_size);
    if (!(in >> w >> x >> h) || x != 'x' || in >> tail || w < 16 || h < 16 || w > 4096 || h > 4096) {
      throw cgpip::InputError("--image-size '" + f.image_size + "': expected WIDTHxHEIGHT, 16..4096 each");
    }
    s.cameras = s.cameras.scaled_to(w, h);
  }
  if (f.fps) s.fps = *f.fps;
  if (f.antialias != 0) s.antialias = f.antialias;
  if (f.pixel_noise) s.noise.pixel_sigma = *f.pixel_noise;
  if (f.encoder_noise) s.noise.encoder_sigma_deg = *f.encoder_noise;
  if (!f.head_offsets.empty()) {
    const auto v = numbers(f.head_offsets, "--head-offsets", 6);
    std::copy(v.begin(), v.end(), s.noise.head_offset_deg.begin());
  }
  if (!f.torso_offsets.empty()) {
    const auto v = numbers(f.torso_offsets, "--torso-offsets", 3);
    std::copy(v.begin(), v.end(), s.noise.torso_offset_deg.begin());
  }
  if (f.vergence_offset) s.noise.head_offset_deg[5] = *f.vergence_offset;
  if (f.vergence) {
    if (s.motion.mode != sim::Motion::Mode::random)
      throw cgpip::InputError("--vergence: only for a random motion (the scene's motion is scripted)");
    s.motion.head[5] = {*f.vergence, *f.vergence};
  }
  sim::validate(s, f.scene.empty() ? "the scene" : f.scene);
  return s;
}

void add_scene_flags(CLI::App& app, Flags& f) {
  app.add_option("--scene", f.scene, "Scene JSON (objects, table, light, cameras, motion, noise)")
      ->check(CLI::ExistingFile);
  app.add_option("--objects", f.objects, "A random scene of N objects (1..12; 4 without --scene)")
      ->check(CLI::Range(1, 12));
  app.add_option("--frames", f.frames, "Frames to render")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--seed", f.seed, "Seed; the same seed gives the same bytes")->capture_default_str();
  app.add_option("--out", f.out, "Output folder (must not exist or be empty)")->required();
  app.add_option("--fps", f.fps, "Frame rate of the recording (default 30, or the scene's)")
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--head-version", f.head_version, "iCub head version, 1 or 2 (default: the scene's, 2)")
      ->check(CLI::IsMember({1, 2}));
  app.add_option("--calibration", f.calibration, "icubEyes.ini of the cameras (default: the simulator's)")
      ->check(CLI::ExistingFile);
  app.add_option("--image-size", f.image_size, "Render at WIDTHxHEIGHT (the cameras are scaled)");
  app.add_option("--antialias", f.antialias, "Colour samples per pixel side, 1..4 (masks: the centre)")
      ->check(CLI::Range(1, 4));
}

// The errors of the recording: image noise, encoder noise and offsets, clocks.
void add_noise_flags(CLI::App& app, Flags& f) {
  app.add_option("--pixel-noise", f.pixel_noise, "Gaussian image noise, sigma in 8-bit units")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--encoder-noise", f.encoder_noise,
                 "Gaussian noise on the reported joints, sigma in degrees")
      ->check(CLI::Range(0.0, 30.0));
  app.add_option("--encoder-rate", f.encoder_rate,
                 "Encoder readings at this rate, Hz, between the frames as the iCub's state ports send "
                 "them (e.g. 100; default: one at each frame)")
      ->check(CLI::Range(0.1, 10000.0));
  app.add_option("--camera-latency", f.camera_latency,
                 "The images' stamps are this many seconds later than the instant they show (the encoders "
                 "and truth.jsonl keep the true instants)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--vergence-offset", f.vergence_offset, "Reported vergence = true + this (degrees)")
      ->check(CLI::Range(-90.0, 90.0));
  app.add_option("--vergence", f.vergence,
                 "Hold the true vergence at DEG in every pose (0: parallel eyes); random motion only")
      ->check(CLI::Range(0.0, 50.0));
  app.add_option("--head-offsets", f.head_offsets,
                 "Offsets of the 6 reported head joints, degrees, comma-separated");
  app.add_option("--torso-offsets", f.torso_offsets,
                 "Offsets of the 3 reported torso joints (yaw, roll, pitch)");
}

void add_teacher_flags(CLI::App& app, Flags& f) {
  app.add_option("--teacher", f.teacher, "Teacher mode: write training rows (CSV) for icv-learn-loc");
  app.add_option("--teacher-object", f.teacher_object,
                 "The object the teacher moves (default: the first ball)");
  app.add_option("--poses-per-target", f.poses_per_target, "Teacher: frames (poses) at each target position")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--distance", f.distance, "Teacher: MIN,MAX metres from the eyes (default 0.4,0.6)");
  app.add_option("--teacher-noise", f.teacher_noise,
                 "Teacher: Gaussian noise on the blob centres, sigma in px")
      ->check(CLI::Range(0.0, 50.0))
      ->capture_default_str();
  app.add_option("--teacher-centres", f.teacher_centres,
                 "Teacher: blob centres from the mask (centroid) or the object's centre (projected)")
      ->check(CLI::IsMember({"centroid", "projected"}))
      ->capture_default_str();
}

void add_output_flags(CLI::App& app, Flags& f) {
  app.add_option("--threads", f.threads, "Worker threads (0: all cores); the output does not depend on it")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  app.add_flag("--json", f.json, "Print the summary as JSON");
  app.add_flag("--quiet", f.quiet, "No progress on stderr");
}

// The output's options, checked before any work: nothing is written on bad input.
sim::OutputOptions output_options(const Flags& f) {
  const bool teaching = !f.teacher.empty();
  sim::OutputOptions output;
  output.out = f.out;
  if (teaching) output.teacher_csv = fs::path(f.teacher);
  output.teacher_noise_px = f.teacher_noise;
  output.encoder_rate_hz = f.encoder_rate;
  output.camera_latency_s = f.camera_latency;
  if (teaching && f.encoder_rate)
    throw cgpip::InputError("--encoder-rate: not in teacher mode (its poses jump between frames)");
  if (f.teacher_centres == "projected") output.teacher_centres = sim::OutputOptions::Centres::projected;
  sim::check_output(output);
  return output;
}

std::optional<sim::TeacherOptions> teacher_options(const Flags& f) {
  if (f.teacher.empty()) return std::nullopt;
  sim::TeacherOptions teacher;
  teacher.object = f.teacher_object;
  teacher.poses_per_target = f.poses_per_target;
  if (!f.distance.empty()) {
    const auto d = numbers(f.distance, "--distance", 2);
    teacher.min_distance = d[0];
    teacher.max_distance = d[1];
  }
  return teacher;
}

void print_summary(const Flags& f, const sim::Simulator& simulator, const sim::OutputSummary& summary,
                   double seconds) {
  const bool teaching = !f.teacher.empty();
  const sim::Scene& s = simulator.scene();
  if (f.json) {
    nlohmann::json objects = nlohmann::json::array();
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      objects.push_back({{"name", s.objects[k].name},
                         {"kind", sim::to_string(s.objects[k].kind)},
                         {"frames_seen_by_both_eyes", summary.frames_seen[k]}});
    }
    nlohmann::json j{{"out", f.out},       {"frames", summary.frames}, {"objects", objects},
                     {"width", s.width()}, {"height", s.height()},     {"seconds", seconds}};
    if (teaching) j["teacher"] = {{"csv", f.teacher}, {"rows", summary.teacher_rows}};
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "icv-sim: " << summary.frames << " frames of " << s.width() << "x" << s.height() << ", "
              << s.objects.size() << " objects, written to " << f.out;
    if (teaching) std::cout << "; " << summary.teacher_rows << " teacher rows in " << f.teacher;
    std::cout << " (" << std::fixed << std::setprecision(1) << seconds << " s)\n";
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
      std::cout << "  " << s.objects[k].name << ": seen by both eyes in " << summary.frames_seen[k]
                << " frames\n";
    }
  }
}

int run(const CLI::App& app, const Flags& f) {
  const auto start = std::chrono::steady_clock::now();
  const bool teaching = !f.teacher.empty();
  if (!teaching && (!f.teacher_object.empty() || !f.distance.empty() || f.teacher_noise != 0 ||
                    app.count("--poses-per-target") > 0 || app.count("--teacher-centres") > 0)) {
    throw cgpip::InputError(
        "--teacher-object, --distance, --poses-per-target, --teacher-noise, --teacher-centres: need "
        "--teacher CSV");
  }
  sim::OutputOptions output = output_options(f);
  std::unique_ptr<tbb::global_control> threads;
  if (f.threads > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<std::size_t>(f.threads));
  }
  sim::Scene scene = build_scene(f);
  const sim::Simulator simulator(std::move(scene), f.frames, f.seed, teacher_options(f));
  if (!f.quiet && icv_tools::stderr_is_terminal()) {
    output.progress = [](int done, int total) {
      std::cerr << "\ricv-sim: frame " << done << " / " << total << std::flush;
      if (done == total) std::cerr << "\n";
    };
  }
  const sim::OutputSummary summary = sim::write_output(simulator, output);
  print_summary(f, simulator, summary,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulated iCub stereo recordings with exact ground truth (docs/sim.md)"};
  Flags f;
  add_scene_flags(app, f);
  add_noise_flags(app, f);
  add_teacher_flags(app, f);
  add_output_flags(app, f);
  return icv_tools::run_tool("icv-sim", app, argc, argv, [&] { return run(app, f); });
}
