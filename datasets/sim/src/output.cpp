#include "icv/sim/output.hpp"

#include <tbb/parallel_pipeline.h>

#include <atomic>
#include <charconv>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <icv/hw/source.hpp>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <system_error>

#include "icv/base/error.hpp"
#include "icv/base/files.hpp"
#include "icv/sim/motion.hpp"
#include "icv/sim/raycast.hpp"

namespace icv::sim {

namespace fs = std::filesystem;
namespace geo = icv::geometry;
using nlohmann::json;

namespace {

constexpr const char* kEyeNames[2] = {"left", "right"};

std::string shortest(double v) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string frame_name(int frame, const char* extension) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%08d.%s", frame, extension);
  return buffer;
}

template <typename Vector>
std::string bottle(const Vector& values, int n) {
  std::string s;
  for (int k = 0; k < n; ++k) s += (k ? " " : "") + fixed(values[k], 6);
  return s;
}

json rect_json(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

json eye_json(const EyeTruth& e) {
  json j{{"projected", e.projected ? json{e.projected->x(), e.projected->y()} : json()},
         {"centre_in_image", e.centre_in_image},
         {"visible_px", e.area},
         {"centroid", e.area > 0 ? json{e.centroid.x(), e.centroid.y()} : json()},
         {"bbox", e.area > 0 ? rect_json(e.box) : json()},
         {"full_px", e.full_area},
         {"full_bbox", e.full_area > 0 ? rect_json(e.full_box) : json()},
         {"truncated", e.truncated},
         {"occluded", e.occluded()}};
  return j;
}

json joints_json(const Joints& j) {
  return {{"head", std::vector<double>(j.head.data(), j.head.data() + 6)},
          {"torso", std::vector<double>(j.torso.data(), j.torso.data() + 3)}};
}

// yarpdatadumper stamps info.log with the wall clock; a simulated recording carries its own
// times there too, so that the same seed gives the same bytes.
void restamp_info_log(const fs::path& dir, double connected, double disconnected) {
  std::ifstream in(dir / "info.log");
  std::string out, line;
  bool first = true;
  while (std::getline(in, line)) {
    const auto close = line.find(']');
    if (!line.empty() && line.front() == '[' && close != std::string::npos) {
      line = "[" + fixed(first ? connected : disconnected, 6) + line.substr(close);
      first = false;
    }
    out += line + "\n";
  }
  in.close();
  std::ofstream(dir / "info.log", std::ios::binary | std::ios::trunc) << out;
}

// A frame rendered and encoded, ready to be written in order.
struct Prepared {
  int frame = 0;
  SimFrame sim;
  std::vector<std::array<std::vector<uchar>, 2>> masks;  // per object, per eye: PNG bytes
};

// The folder a path names: absolute, without "." or ".." parts or a trailing slash ("sim/" is sim).
fs::path folder_of(const fs::path& p) {
  fs::path a = fs::absolute(p).lexically_normal();
  return a.has_filename() ? a : a.parent_path();
}

}  // namespace

void check_output(const OutputOptions& options) {
  const fs::path& out = options.out;
  // "out 'PATH': PROBLEM", a tool naming the setting by its flag.
  const auto bad = [](const char* setting, const fs::path& path, const std::string& problem) {
    return icv::SettingError({icv::Setting{setting}, " '" + path.string() + "': " + problem});
  };
  std::error_code ec;
  if (out.empty()) throw icv::SettingError({icv::Setting{"out"}, ": a folder is needed"});
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out)) throw bad("out", out, "exists and is not a folder");
    if (!fs::is_empty(out, ec)) throw bad("out", out, "exists and is not empty");
  }
  const fs::path parent = folder_of(out).parent_path();
  if (!fs::is_directory(parent)) throw bad("out", out, "no such folder " + parent.string());
  if (::access(parent.c_str(), W_OK) != 0)
    throw bad("out", out, "the folder " + parent.string() + " is not writable");
  if (options.teacher_csv) {
    const fs::path& csv = *options.teacher_csv;
    const fs::path csv_dir = fs::absolute(csv).parent_path();
    if (fs::is_directory(csv)) throw bad("teacher", csv, "is a folder");
    if (!fs::is_directory(csv_dir)) throw bad("teacher", csv, "no such folder " + csv_dir.string());
    if (::access(csv_dir.c_str(), W_OK) != 0) throw bad("teacher", csv, "the folder is not writable");
  }
  if (!(options.teacher_noise_px >= 0 && options.teacher_noise_px <= 50)) {
    throw icv::SettingError({icv::Setting{"teacher_noise"}, ": must be in [0, 50] px"});
  }
}

json truth_json(const FrameTruth& t, const Scene& scene) {
  json eyes = json::object();
  for (int e = 0; e < 2; ++e) {
    const Eigen::Isometry3d& pose = t.eye_poses[static_cast<std::size_t>(e)];
    std::vector<double> rotation;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rotation.push_back(pose.linear()(r, c));
    }
    const Vec3 p = pose.translation();
    eyes[kEyeNames[e]] = {{"position", {p.x(), p.y(), p.z()}}, {"rotation", rotation}};
  }
  json objects = json::array();
  for (std::size_t k = 0; k < t.objects.size(); ++k) {
    const Object& o = scene.objects[k];
    const ObjectTruth& ot = t.objects[k];
    objects.push_back({{"name", o.name},
                       {"kind", to_string(o.kind)},
                       {"colour", {o.colour.r, o.colour.g, o.colour.b}},
                       {"texture", to_string(o.texture)},
                       {"centre", {ot.centre.x(), ot.centre.y(), ot.centre.z()}},
                       {"distance_m", ot.distance},
                       {"left", eye_json(ot.eyes[0])},
                       {"right", eye_json(ot.eyes[1])}});
  }
  json j{{"frame", t.frame},
         {"stamp", t.stamp},
         {"joints", joints_json(t.joints)},
         {"reported", joints_json(t.reported)},
         {"light", {{"intensity", t.light.intensity}, {"kelvin", t.light.kelvin}}},
         {"eyes", eyes},
         {"objects", objects}};
  if (t.target >= 0) j["target"] = t.target;
  return j;
}

std::string icub_eyes_ini(const geo::StereoCalibration& cameras) {
  std::string s = "# The cameras an icv-sim recording was rendered with (pinhole + distortion, pixels).\n";
  for (int e = 0; e < 2; ++e) {
    const geo::PinholeCamera& c = e == 0 ? cameras.left : cameras.right;
    s += std::string(e ? "\n" : "") + "[CAMERA_CALIBRATION_" + (e ? "RIGHT" : "LEFT") + "]\n";
    s += "w " + std::to_string(c.width()) + "\nh " + std::to_string(c.height()) + "\n";
    s += "fx " + shortest(c.fx()) + "\nfy " + shortest(c.fy()) + "\ncx " + shortest(c.cx()) + "\ncy " +
         shortest(c.cy()) + "\n";
    s += "k1 " + shortest(c.distortion().k1) + "\nk2 " + shortest(c.distortion().k2) + "\np1 " +
         shortest(c.distortion().p1) + "\np2 " + shortest(c.distortion().p2) + "\n";
  }
  return s;
}

std::string teacher_header() {
  return "img1_cx_px,img1_cy_px,img2_cx_px,img2_cy_px,head0_neck_pitch_deg,head1_neck_roll_deg,head2_neck_"
         "yaw_deg,"
         "head3_eyes_tilt_deg,head4_eyes_version_deg,head5_eyes_vergence_deg,torso0_yaw_deg,torso1_roll_deg,"
         "torso2_pitch_deg,target_x_mm,target_y_mm,target_z_mm,target_id,frame\n";
}

std::string teacher_row(const FrameTruth& t, int object, double noise_px, std::uint64_t seed,
                        OutputOptions::Centres centres) {
  const ObjectTruth& o = t.objects[static_cast<std::size_t>(object)];
  const std::uint64_t base =
      hash_combine(hash_combine(seed, 0x626c6f62ULL), static_cast<std::uint64_t>(t.frame));
  std::string row;
  for (int e = 0; e < 2; ++e) {
    for (int axis = 0; axis < 2; ++axis) {
      const double noise =
          noise_px > 0 ? noise_px * hash_normal(hash_combine(base, static_cast<std::uint64_t>(2 * e + axis)))
                       : 0.0;
      const EyeTruth& eye = o.eyes[static_cast<std::size_t>(e)];
      const double centre =
          centres == OutputOptions::Centres::projected ? (*eye.projected)[axis] : eye.centroid[axis];
      row += fixed(centre + noise, 6) + ",";
    }
  }
  for (int k = 0; k < 6; ++k) row += fixed(t.reported.head[k], 6) + ",";
  for (int k = 0; k < 3; ++k) row += fixed(t.reported.torso[k], 6) + ",";
  for (int k = 0; k < 3; ++k) row += fixed(o.centre[k] * 1000.0, 6) + ",";
  return row + std::to_string(t.target) + "," + std::to_string(t.frame) + "\n";
}

namespace {

// Renders a frame and encodes its object masks (the parallel stage of write_output).
void render_frame(const Simulator& sim, Prepared& p) {
  const Scene& scene = sim.scene();
  p.sim = sim.render(p.frame);
  p.masks.resize(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    for (int e = 0; e < 2; ++e) {
      const cv::Mat mask = p.sim.eyes[static_cast<std::size_t>(e)].ids == static_cast<int>(k + 1);
      cv::imencode(".png", mask, p.masks[k][static_cast<std::size_t>(e)]);
    }
  }
}

// Renders the frames in parallel (and each one's rows too) and hands them to `write` in order. A
// failure is kept and rethrown after the pipeline: an exception through TBB would leak the frames
// in flight.
void render_in_order(const Simulator& sim, const std::function<void(const Prepared&)>& write) {
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::atomic<bool> failed{false};
  const auto record = [&] {
    const std::lock_guard<std::mutex> lock(failure_mutex);
    if (!failure) failure = std::current_exception();
    failed = true;
  };
  int next = 0;
  using Frame = std::shared_ptr<Prepared>;
  tbb::parallel_pipeline(4,
                         tbb::make_filter<void, Frame>(tbb::filter_mode::serial_in_order,
                                                       [&](tbb::flow_control& control) -> Frame {
                                                         if (next >= sim.frames() || failed) {
                                                           control.stop();
                                                           return nullptr;
                                                         }
                                                         auto p = std::make_shared<Prepared>();
                                                         p->frame = next++;
                                                         return p;
                                                       }) &
                             tbb::make_filter<Frame, Frame>(tbb::filter_mode::parallel,
                                                            [&](Frame p) {
                                                              if (failed) return p;
                                                              try {
                                                                render_frame(sim, *p);
                                                              } catch (...) {
                                                                record();
                                                              }
                                                              return p;
                                                            }) &
                             tbb::make_filter<Frame, void>(tbb::filter_mode::serial_in_order, [&](Frame p) {
                               if (failed) return;
                               try {
                                 write(*p);
                               } catch (...) {
                                 record();
                               }
                             }));
  if (failure) std::rethrow_exception(failure);
}

// The recording's streams in the temporary folder: the cameras, the encoders, the masks and
// truth.jsonl, written frame by frame; the teacher rows and the summary are counted alongside.
class Recording {
 public:
  using Writer = hw::DataDumperWriter;
  Recording(const fs::path& dir, const Simulator& sim, const OutputOptions& options, OutputSummary& summary,
            std::string& csv)
      : dir_(dir),
        sim_(sim),
        options_(options),
        summary_(summary),
        csv_(csv),
        left_(dir / "left", Writer::Type::Image, "/icub/cam/left"),
        right_(dir / "right", Writer::Type::Image, "/icub/cam/right"),
        head_(dir / "head", Writer::Type::Bottle, "/icub/head/state:o"),
        torso_(dir / "torso", Writer::Type::Bottle, "/icub/torso/state:o") {
    for (const Object& o : sim.scene().objects) {
      for (const char* eye : kEyeNames) fs::create_directories(dir / "masks" / o.name / eye);
    }
    truth_.open(dir / "truth.jsonl", std::ios::binary);
  }

  void write_frame(const Prepared& p) {
    const Scene& scene = sim_.scene();
    const FrameTruth& t = p.sim.truth;
    const double shown = t.stamp + options_.camera_latency_s;
    left_.write_image(t.frame, shown, shown + 0.001, p.sim.eyes[0].image);
    right_.write_image(t.frame, shown, shown + 0.001, p.sim.eyes[1].image);
    if (!options_.encoder_rate_hz) {
      head_.write_bottle(t.frame, t.stamp, t.stamp + 0.001, bottle(t.reported.head, 6));
      torso_.write_bottle(t.frame, t.stamp, t.stamp + 0.001, bottle(t.reported.torso, 3));
    }
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      for (int e = 0; e < 2; ++e) {
        const auto& bytes = p.masks[k][static_cast<std::size_t>(e)];
        std::ofstream(dir_ / "masks" / scene.objects[k].name / kEyeNames[e] / frame_name(t.frame, "png"),
                      std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      }
      summary_.frames_seen[k] += t.objects[k].eyes[0].area > 0 && t.objects[k].eyes[1].area > 0;
    }
    truth_ << truth_json(t, scene).dump() << "\n";
    if (sim_.teacher_object() >= 0) {
      csv_ += teacher_row(t, sim_.teacher_object(), options_.teacher_noise_px, sim_.seed(),
                          options_.teacher_centres);
      ++summary_.teacher_rows;
    }
    if (options_.progress) options_.progress(t.frame + 1, sim_.frames());
  }

  // With --encoder-rate: the encoders at their own rate, after the frames.
  void write_encoders(const std::vector<Simulator::EncoderSample>& samples) {
    int seq = 0;
    for (const auto& r : samples) {
      head_.write_bottle(seq, r.stamp, r.stamp + 0.001, bottle(r.reported.head, 6));
      torso_.write_bottle(seq, r.stamp, r.stamp + 0.001, bottle(r.reported.torso, 3));
      ++seq;
    }
  }

  void close() {
    truth_.close();
    if (!truth_) throw std::runtime_error("cannot write " + (dir_ / "truth.jsonl").string());
    for (Writer* w : {&left_, &right_, &head_, &torso_}) w->close();
  }

 private:
  fs::path dir_;
  const Simulator& sim_;
  const OutputOptions& options_;
  OutputSummary& summary_;
  std::string& csv_;
  Writer left_, right_, head_, torso_;
  std::ofstream truth_;
};

// scene.json: the scene as read, and how this run rendered it.
json run_scene_json(const Simulator& sim, const OutputOptions& options) {
  const Scene& scene = sim.scene();
  json scene_json = scene_to_json(scene);
  scene_json["run"] = {{"seed", sim.seed()}, {"frames", sim.frames()}};
  if (options.encoder_rate_hz) scene_json["run"]["encoder_rate_hz"] = *options.encoder_rate_hz;
  if (options.camera_latency_s != 0) scene_json["run"]["camera_latency_s"] = options.camera_latency_s;
  if (const auto& teacher = sim.teacher()) {
    scene_json["run"]["teacher"] = {
        {"object", scene.objects[static_cast<std::size_t>(sim.teacher_object())].name},
        {"poses_per_target", teacher->poses_per_target},
        {"distance", {teacher->min_distance, teacher->max_distance}},
        {"noise_px", options.teacher_noise_px},
        {"centres", options.teacher_centres == OutputOptions::Centres::projected ? "projected" : "centroid"}};
  }
  return scene_json;
}

}  // namespace

OutputSummary write_output(const Simulator& sim, const OutputOptions& options) {
  check_output(options);
  const Scene& scene = sim.scene();
  const fs::path out = folder_of(options.out);
  icv::AtomicFolder temp(out, "icv-sim");
  const fs::path& dir = temp.path();
  OutputSummary summary;
  summary.frames = sim.frames();
  summary.frames_seen.assign(scene.objects.size(), 0);
  std::string csv = teacher_header();
  // Before any rendering: teacher mode refuses a rate.
  const auto encoder_stream = options.encoder_rate_hz ? sim.encoder_stream(*options.encoder_rate_hz)
                                                      : std::vector<Simulator::EncoderSample>{};
  {
    Recording recording(dir, sim, options, summary, csv);
    render_in_order(sim, [&](const Prepared& p) { recording.write_frame(p); });
    if (options.encoder_rate_hz) recording.write_encoders(encoder_stream);
    recording.close();
  }
  const double last = sim.stamp(sim.frames() - 1) + 1.0 / scene.fps;
  for (const char* folder : {"left", "right"})
    restamp_info_log(dir / folder, sim.stamp(0), last + options.camera_latency_s);
  for (const char* folder : {"head", "torso"}) restamp_info_log(dir / folder, sim.stamp(0), last);
  std::ofstream(dir / "icubEyes.ini", std::ios::binary) << icub_eyes_ini(scene.cameras);
  std::ofstream(dir / "scene.json", std::ios::binary) << run_scene_json(sim, options).dump(2) << "\n";
  temp.commit();
  if (options.teacher_csv) icv::write_file_atomically(*options.teacher_csv, csv);
  return summary;
}

}  // namespace icv::sim
