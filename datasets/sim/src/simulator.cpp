#include "icv/sim/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "icv/base/error.hpp"
#include "icv/base/rng.hpp"
#include "icv/sim/motion.hpp"

namespace icv::sim {

namespace geo = icv::geometry;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::uint64_t kPixelsTag = 0x706978656c73ULL;     // "pixels"
constexpr std::uint64_t kTeacherTag = 0x74656163686572ULL;  // "teacher"

}  // namespace

std::vector<EyeTruth> mask_truth(const EyeRender& render, std::size_t objects) {
  std::vector<EyeTruth> out(objects);
  std::vector<double> sum_u(objects, 0.0), sum_v(objects, 0.0);
  std::vector<cv::Point> lo(objects, cv::Point(INT32_MAX, INT32_MAX)), hi(objects, cv::Point(-1, -1));
  std::vector<cv::Point> full_lo = lo, full_hi = hi;
  const int w = render.ids.cols, h = render.ids.rows;
  for (int v = 0; v < h; ++v) {
    const auto* ids = render.ids.ptr<std::uint8_t>(v);
    const auto* cover = render.cover.ptr<std::int32_t>(v);
    for (int u = 0; u < w; ++u) {
      if (ids[u] > 0) {
        const std::size_t k = ids[u] - 1u;
        ++out[k].area;
        sum_u[k] += u, sum_v[k] += v;
        lo[k] = {std::min(lo[k].x, u), std::min(lo[k].y, v)};
        hi[k] = {std::max(hi[k].x, u), std::max(hi[k].y, v)};
      }
      for (auto bits = static_cast<std::uint32_t>(cover[u]); bits != 0; bits &= bits - 1) {
        const auto k = static_cast<std::size_t>(__builtin_ctz(bits));
        ++out[k].full_area;
        full_lo[k] = {std::min(full_lo[k].x, u), std::min(full_lo[k].y, v)};
        full_hi[k] = {std::max(full_hi[k].x, u), std::max(full_hi[k].y, v)};
      }
    }
  }
  for (std::size_t k = 0; k < objects; ++k) {
    EyeTruth& t = out[k];
    if (t.area > 0) {
      t.centroid = Eigen::Vector2d(sum_u[k] / t.area, sum_v[k] / t.area);
      t.box = cv::Rect(lo[k], hi[k] + cv::Point(1, 1));
    }
    if (t.full_area > 0) {
      t.full_box = cv::Rect(full_lo[k], full_hi[k] + cv::Point(1, 1));
      t.truncated = full_lo[k].x == 0 || full_lo[k].y == 0 || full_hi[k].x == w - 1 || full_hi[k].y == h - 1;
    }
  }
  return out;
}

Simulator::Simulator(Scene scene, int frames, std::uint64_t seed, std::optional<TeacherOptions> teacher)
    : scene_(std::move(scene)), frames_(frames), seed_(seed), kinematics_(scene_.head_version) {
  if (frames_ < 1) throw icv::InputError("frames: at least 1");
  validate(scene_, "the scene");
  renderer_ = std::make_unique<Renderer>(scene_);
  centres_.assign(static_cast<std::size_t>(frames_), {});
  for (int f = 0; f < frames_; ++f) {
    for (const Object& o : scene_.objects) centres_[static_cast<std::size_t>(f)].push_back(o.centre_at(f));
  }
  if (teacher) {
    teacher_ = teacher;
    plan_teacher(*teacher);
  } else {
    joints_ = plan_motion(scene_.motion, scene_.head_version, frames_, seed_);
  }
}

double Simulator::stamp(int frame) const { return recorded_value(scene_.start_time + frame / scene_.fps); }

std::vector<Simulator::EncoderSample> Simulator::encoder_stream(double rate_hz) const {
  if (teacher_)
    throw icv::SettingError(
        {icv::Setting{"encoder_rate"}, ": not in teacher mode (its poses jump between frames)"});
  if (!(rate_hz > 0))
    throw icv::SettingError({icv::Setting{"encoder_rate"}, ": expected a positive rate in Hz"});
  std::vector<EncoderSample> out;
  const double duration = frames_ / scene_.fps;
  // The motion one frame on, for the readings after the last frame (the keys drawn so far are
  // the same: frames 0..frames_-1 are those rendered).
  const std::vector<Joints> joints = plan_motion(scene_.motion, scene_.head_version, frames_ + 1, seed_);
  // Noise of its own: readings are not frames.
  const std::uint64_t noise_seed = hash_combine(seed_, 0x72617465ULL);  // "rate"
  for (int k = 0;; ++k) {
    const double t = (k + 0.5) / rate_hz;  // seconds after frame 0
    if (t >= duration) break;
    const double at = std::min(t * scene_.fps, static_cast<double>(frames_));
    const auto a = static_cast<std::size_t>(std::floor(at));
    const std::size_t b = std::min(a + 1, joints.size() - 1);
    const double w = at - static_cast<double>(a);
    Joints j;
    for (int i = 0; i < 6; ++i) j.head[i] = joints[a].head[i] + (joints[b].head[i] - joints[a].head[i]) * w;
    for (int i = 0; i < 3; ++i)
      j.torso[i] = joints[a].torso[i] + (joints[b].torso[i] - joints[a].torso[i]) * w;
    out.push_back({recorded_value(scene_.start_time + t), reported_joints(j, scene_.noise, noise_seed, k)});
  }
  return out;
}

std::vector<Solid> Simulator::solids(int frame) const {
  std::vector<Solid> out;
  const auto& centres = centres_[static_cast<std::size_t>(frame)];
  for (std::size_t k = 0; k < scene_.objects.size(); ++k) out.emplace_back(scene_.objects[k], centres[k]);
  return out;
}

FrameTruth Simulator::pose_truth(int frame) const {
  FrameTruth t;
  t.frame = frame;
  t.stamp = stamp(frame);
  t.joints = joints_[static_cast<std::size_t>(frame)];
  t.reported = reported_joints(t.joints, scene_.noise, seed_, frame);
  t.light = scene_.light.at(frame / scene_.fps);
  geo::Encoders enc;
  enc.head_deg = t.joints.head;
  enc.torso_deg = t.joints.torso;
  const geo::EyePoses poses = kinematics_.eye_poses(enc);
  t.eye_poses = {poses.left, poses.right};
  if (!targets_.empty()) t.target = targets_[static_cast<std::size_t>(frame)];
  return t;
}

SimFrame Simulator::render(int frame, bool shade) const {
  if (frame < 0 || frame >= frames_)
    throw std::out_of_range("Simulator::render: no frame " + std::to_string(frame));
  SimFrame out;
  out.truth = pose_truth(frame);
  FrameTruth& t = out.truth;
  const std::vector<Solid> placed = solids(frame);
  const geo::StereoView view(t.eye_poses[0], t.eye_poses[1], scene_.cameras.left, scene_.cameras.right);
  const Vec3 middle = (t.eye_poses[0].translation() + t.eye_poses[1].translation()) / 2;
  t.objects.resize(scene_.objects.size());
  for (int e = 0; e < 2; ++e) {
    const geo::Eye eye = e == 0 ? geo::Eye::left : geo::Eye::right;
    const std::uint64_t noise_seed =
        hash_combine(hash_combine(hash_combine(seed_, kPixelsTag), static_cast<std::uint64_t>(frame)), e);
    out.eyes[static_cast<std::size_t>(e)] =
        renderer_->render(eye, t.eye_poses[static_cast<std::size_t>(e)], placed, t.light, noise_seed, shade);
    const std::vector<EyeTruth> masks =
        mask_truth(out.eyes[static_cast<std::size_t>(e)], scene_.objects.size());
    for (std::size_t k = 0; k < masks.size(); ++k) {
      EyeTruth& et = t.objects[k].eyes[static_cast<std::size_t>(e)];
      et = masks[k];
      et.projected = view.project(eye, placed[k].centre);
      et.centre_in_image = et.projected && scene_.cameras[eye].contains(*et.projected);
    }
  }
  for (std::size_t k = 0; k < placed.size(); ++k) {
    t.objects[k].centre = placed[k].centre;
    t.objects[k].distance = (placed[k].centre - middle).norm();
  }
  return out;
}

bool Simulator::seen_whole(int frame, int object, const std::array<cv::Rect, 2>& regions) const {
  const FrameTruth t = pose_truth(frame);
  const std::vector<Solid> placed = solids(frame);
  for (int e = 0; e < 2; ++e) {
    const geo::Eye eye = e == 0 ? geo::Eye::left : geo::Eye::right;
    const EyeRender r = renderer_->render(eye, t.eye_poses[static_cast<std::size_t>(e)], placed, t.light, 0,
                                          false, regions[static_cast<std::size_t>(e)]);
    const EyeTruth m = mask_truth(r, scene_.objects.size())[static_cast<std::size_t>(object)];
    if (m.area == 0 || m.area != m.full_area || m.truncated) return false;
    // The region must have held all of it (distortion can stretch an image beyond the estimate).
    const cv::Rect& region = regions[static_cast<std::size_t>(e)];
    const cv::Rect inner(region.x + 1, region.y + 1, region.width - 2, region.height - 2);
    if ((m.full_box & inner) != m.full_box) return false;
  }
  return true;
}

void Simulator::plan_teacher(const TeacherOptions& options) {
  if (options.poses_per_target < 1)
    throw icv::SettingError({icv::Setting{"poses_per_target"}, ": at least 1"});
  if (!(options.min_distance > 0 && options.min_distance <= options.max_distance)) {
    throw icv::SettingError({icv::Setting{"distance"}, ": expected 0 < MIN <= MAX"});
  }
  if (options.object.empty()) {
    teacher_object_ = 0;
    for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
      if (scene_.objects[k].kind == Kind::ball) {
        teacher_object_ = static_cast<int>(k);
        break;
      }
    }
  } else {
    for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
      if (scene_.objects[k].name == options.object) teacher_object_ = static_cast<int>(k);
    }
    if (teacher_object_ < 0)
      throw icv::SettingError(
          {icv::Setting{"teacher_object"}, ": the scene has no object '" + options.object + "'"});
  }
  const Object& object = scene_.objects[static_cast<std::size_t>(teacher_object_)];
  const double r = object.bounding_radius();
  icv::Rng rng(hash_combine(seed_, kTeacherTag));
  joints_.assign(static_cast<std::size_t>(frames_), Joints{});
  targets_.assign(static_cast<std::size_t>(frames_), -1);
  const geo::EyePoses zero = kinematics_.eye_poses(geo::Encoders{});
  const Vec3 rest = (zero.left.translation() + zero.right.translation()) / 2;
  int frame = 0, target = 0, fruitless = 0;
  while (frame < frames_) {
    // A position at the wanted distance in front of the eyes (as they are at the zero pose), above
    // the table and clear of the other objects.
    const double d = rng.uniform(options.min_distance, options.max_distance);
    const double az = rng.uniform(-35.0, 35.0) * kDeg, el = rng.uniform(-65.0, -10.0) * kDeg;
    const Vec3 p = rest + d * Vec3(-std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Table& table = scene_.table;
    bool usable = p.z() >= table.height + object.half_height() + 0.005 && p.x() > table.x[0] &&
                  p.x() < table.x[1] && p.y() > table.y[0] && p.y() < table.y[1];
    for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
      if (static_cast<int>(k) == teacher_object_) continue;
      const Object& other = scene_.objects[k];
      usable = usable && std::hypot(other.centre.x() - p.x(), other.centre.y() - p.y()) >
                             other.footprint_radius() + object.footprint_radius() + 0.01;
    }
    int rows = 0;
    while (usable && rows < options.poses_per_target && frame < frames_) {
      bool found = false;
      for (int attempt = 0; !found && attempt < 300; ++attempt) {
        const Joints j = sample_joints(scene_.motion, scene_.head_version, rng);
        geo::Encoders enc;
        enc.head_deg = j.head;
        enc.torso_deg = j.torso;
        const geo::EyePoses poses = kinematics_.eye_poses(enc);
        const double distance = (p - (poses.left.translation() + poses.right.translation()) / 2).norm();
        if (distance < options.min_distance || distance > options.max_distance) continue;
        // Cheap test first: the bounding sphere's projection inside both images with a margin.
        bool inside = true;
        std::array<cv::Rect, 2> regions;
        for (int e = 0; e < 2; ++e) {
          const geo::Eye eye = e == 0 ? geo::Eye::left : geo::Eye::right;
          const Vec3 c = poses[eye].inverse() * p;
          const auto& cam = scene_.cameras[eye];
          const auto px = cam.project(c);
          // Off the axis a ball's image stretches radially, by up to 1 / cos^2 of the angle.
          const double cos_angle = c.z() / c.norm();
          const double radius_px = std::max(cam.fx(), cam.fy()) * r / std::max(c.z() - r, 1e-3) /
                                       std::max(cos_angle * cos_angle, 0.1) +
                                   3;
          inside = inside && px && px->x() - radius_px > 0 && px->x() + radius_px < cam.width() &&
                   px->y() - radius_px > 0 && px->y() + radius_px < cam.height();
          if (inside) {
            regions[static_cast<std::size_t>(e)] = cv::Rect(
                cv::Point(static_cast<int>(px->x() - radius_px), static_cast<int>(px->y() - radius_px)),
                cv::Point(static_cast<int>(px->x() + radius_px) + 2,
                          static_cast<int>(px->y() + radius_px) + 2));
          }
        }
        if (!inside) continue;
        // Then the real test, rays cast around it: whole and unoccluded in both eyes.
        joints_[static_cast<std::size_t>(frame)] = j;
        centres_[static_cast<std::size_t>(frame)][static_cast<std::size_t>(teacher_object_)] = p;
        found = seen_whole(frame, teacher_object_, regions);
      }
      if (!found) break;  // a hard position: on to the next
      targets_[static_cast<std::size_t>(frame)] = target;
      ++frame, ++rows;
    }
    if (rows > 0) {
      ++target, fruitless = 0;
    } else if (++fruitless > 200) {
      throw icv::InputError("teacher mode: no pose within the motion ranges sees '" + object.name +
                            "' whole in both eyes at " + std::to_string(options.min_distance) + "-" +
                            std::to_string(options.max_distance) + " m");
    }
  }
}

}  // namespace icv::sim
