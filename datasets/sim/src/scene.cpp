// Scene geometry helpers, the defaults, validation and the random scene of `icv-sim --objects N`.
#include "icv/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "icv/base/error.hpp"
#include "icv/base/rng.hpp"
#include "icv/sim/motion.hpp"
#include "icv/sim/raycast.hpp"

namespace icv::sim {

namespace geo = icv::geometry;

namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& name, const std::string& message) {
  throw icv::InputError(name + ": " + message);
}

// Colours far apart in hue and lightness, so that a colour filter can tell every object apart.
struct Named {
  const char* name;
  Rgb colour;
};
constexpr std::array<Named, 12> kPalette{{{"red", {210, 30, 30}},
                                          {"green", {40, 170, 50}},
                                          {"blue", {35, 60, 200}},
                                          {"yellow", {235, 210, 40}},
                                          {"orange", {240, 120, 20}},
                                          {"purple", {120, 40, 160}},
                                          {"cyan", {40, 200, 210}},
                                          {"magenta", {220, 40, 170}},
                                          {"white", {235, 235, 235}},
                                          {"black", {30, 30, 30}},
                                          {"brown", {110, 60, 25}},
                                          {"pink", {245, 150, 180}}}};

}  // namespace

const char* to_string(Kind kind) {
  switch (kind) {
    case Kind::box:
      return "box";
    case Kind::cylinder:
      return "cylinder";
    case Kind::ball:
      return "ball";
  }
  return "?";
}

const char* to_string(Texture texture) {
  switch (texture) {
    case Texture::plain:
      return "plain";
    case Texture::stripes:
      return "stripes";
    case Texture::checker:
      return "checker";
    case Texture::dots:
      return "dots";
    case Texture::noise:
      return "noise";
    case Texture::wood:
      return "wood";
  }
  return "?";
}

double Object::half_height() const {
  switch (kind) {
    case Kind::box:
      return size.z() / 2;
    case Kind::cylinder:
      return height / 2;
    case Kind::ball:
      return radius;
  }
  return 0.0;
}

double Object::bounding_radius() const {
  switch (kind) {
    case Kind::box:
      return size.norm() / 2;
    case Kind::cylinder:
      return std::hypot(radius, height / 2);
    case Kind::ball:
      return radius;
  }
  return 0.0;
}

double Object::footprint_radius() const {
  return kind == Kind::box ? std::hypot(size.x(), size.y()) / 2 : radius;
}

Vec3 Object::centre_at(int frame) const {
  if (path.empty()) return centre;
  if (frame <= path.front().frame) return path.front().centre;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const PathKey& a = path[k];
    const PathKey& b = path[k + 1];
    if (frame < b.frame) {
      const double w = static_cast<double>(frame - a.frame) / (b.frame - a.frame);
      return a.centre + (b.centre - a.centre) * w;
    }
  }
  return path.back().centre;
}

LightKey Light::at(double t) const {
  if (t <= keys.front().t) return keys.front();
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    const LightKey& a = keys[k];
    const LightKey& b = keys[k + 1];
    if (t < b.t) {
      const double w = (t - a.t) / (b.t - a.t);
      return {t, a.intensity + (b.intensity - a.intensity) * w, a.kelvin + (b.kelvin - a.kelvin) * w};
    }
  }
  return keys.back();
}

Vec3 Light::direction() const {
  const double az = azimuth_deg * kPi / 180, el = elevation_deg * kPi / 180;
  return Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

const Object* Scene::find(const std::string& name) const {
  for (const Object& o : objects) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

geo::StereoCalibration simulator_cameras() {
  const geo::PinholeCamera camera(320, 240, 257.34, 257.34, 160.0, 120.0);
  return {camera, camera, std::nullopt, "iCub simulator cameras"};
}

void validate(const Scene& scene, const std::string& name) {
  if (scene.objects.empty()) fail(name, "the scene has no objects");
  if (scene.objects.size() > static_cast<std::size_t>(kMaxObjects)) {
    fail(name, std::to_string(scene.objects.size()) + " objects, at most " + std::to_string(kMaxObjects));
  }
  if (scene.cameras.left.width() != scene.cameras.right.width() ||
      scene.cameras.left.height() != scene.cameras.right.height()) {
    fail(name, "the left and right cameras have different image sizes");
  }
  if (!(scene.fps > 0 && scene.fps <= 1000)) fail(name, "fps must be in (0, 1000]");
  if (!std::isfinite(scene.start_time) || scene.start_time < 0) fail(name, "start_time must be a time >= 0");
  if (scene.antialias < 1 || scene.antialias > 4) fail(name, "antialias must be 1..4");
  const Table& t = scene.table;
  if (!(t.x[0] < t.x[1] && t.y[0] < t.y[1] && t.thickness > 0 && t.texture_period > 0)) {
    fail(name, "table: its extent, thickness and texture_period must be positive");
  }
  const Light& l = scene.light;
  if (l.keys.empty()) fail(name, "light: no keys");
  if (!(l.ambient >= 0 && l.ambient <= 1)) fail(name, "light: ambient must be in [0, 1]");
  for (std::size_t k = 0; k < l.keys.size(); ++k) {
    const LightKey& key = l.keys[k];
    const std::string where = "light.keys[" + std::to_string(k) + "]";
    if (!(key.intensity >= 0 && key.intensity <= 10)) fail(name, where + ": intensity must be in [0, 10]");
    if (!(key.kelvin >= 1000 && key.kelvin <= 40000)) fail(name, where + ": kelvin must be in [1000, 40000]");
    if (k > 0 && !(key.t > l.keys[k - 1].t)) fail(name, where + ": times must increase");
  }
  std::set<std::string> names;
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const Object& o = scene.objects[k];
    const std::string where = "objects[" + std::to_string(k) + "]";
    if (o.name.empty()) fail(name, where + ": no name");
    if (o.name.find_first_of("/\\ \t\n") != std::string::npos || o.name == "." || o.name == "..") {
      fail(name, where + ": name '" + o.name + "' must not contain spaces or slashes (it names a folder)");
    }
    if (!names.insert(o.name).second) fail(name, where + ": the name '" + o.name + "' is used twice");
    const bool ok = o.kind == Kind::box    ? (o.size.array() > 0).all()
                    : o.kind == Kind::ball ? o.radius > 0
                                           : o.radius > 0 && o.height > 0;
    if (!ok || !o.size.allFinite() || !std::isfinite(o.radius) || !std::isfinite(o.height)) {
      fail(name, where + " (" + o.name + "): its size must be positive");
    }
    if (!(o.texture_period > 0)) fail(name, where + " (" + o.name + "): texture_period must be positive");
    for (std::size_t p = 1; p < o.path.size(); ++p) {
      if (o.path[p].frame <= o.path[p - 1].frame)
        fail(name, where + " (" + o.name + "): path frames must increase");
    }
  }
  const Motion& m = scene.motion;
  const JointLimits limits = joint_limits(scene.head_version);
  if (m.mode == Motion::Mode::random) {
    if (m.keyframe_every < 1) fail(name, "motion.keyframe_every must be >= 1");
    const auto check = [&](const char* joint, const JointRange& r, const JointRange& lim) {
      if (!(r.min <= r.max) || r.min < lim.min || r.max > lim.max) {
        std::ostringstream message;
        message << "motion: the range of " << joint << " must lie within its limits [" << lim.min << ", "
                << lim.max << "] and have min <= max";
        fail(name, message.str());
      }
    };
    for (std::size_t k = 0; k < 6; ++k) check(kHeadJointNames[k], m.head[k], limits.head[k]);
    for (std::size_t k = 0; k < 3; ++k) check(kTorsoJointNames[k], m.torso[k], limits.torso[k]);
    // Some pose of the ranges must keep both eye pans within [-50, 50].
    const double version = std::clamp(0.0, m.head[4].min, m.head[4].max);
    const auto& pan = geo::eye_chain(scene.head_version, geo::Eye::left)[7];
    if (std::abs(version) + m.head[5].min / 2 > pan.max_deg) {
      fail(name, "motion: no version and vergence of the ranges keep the eye pans within their limits");
    }
  } else {
    if (m.keys.empty()) fail(name, "motion: scripted, but no keys");
    for (std::size_t k = 0; k < m.keys.size(); ++k) {
      const std::string where = name + ": motion.keys[" + std::to_string(k) + "]";
      if (k > 0 && m.keys[k].frame <= m.keys[k - 1].frame)
        throw icv::InputError(where + ": frames must increase");
      check_joints(m.keys[k].joints, scene.head_version, where);
    }
  }
  const Noise& n = scene.noise;
  if (!(n.pixel_sigma >= 0 && n.pixel_sigma <= 100)) fail(name, "noise.pixel_sigma must be in [0, 100]");
  if (!(n.encoder_sigma_deg >= 0 && n.encoder_sigma_deg <= 30))
    fail(name, "noise.encoder_sigma_deg must be in [0, 30]");
  for (double v : n.head_offset_deg) {
    if (!(std::abs(v) <= 90)) fail(name, "noise.head_offset_deg: offsets must be within +-90 deg");
  }
  for (double v : n.torso_offset_deg) {
    if (!(std::abs(v) <= 90)) fail(name, "noise.torso_offset_deg: offsets must be within +-90 deg");
  }
}

Scene random_scene(int count, std::uint64_t seed) {
  if (count < 1 || count > static_cast<int>(kPalette.size())) {
    throw icv::SettingError({icv::Setting{"objects"}, " " + std::to_string(count) + ": must be 1.." +
                                                          std::to_string(kPalette.size())});
  }
  icv::Rng rng(hash_combine(seed, 0x7363656e65ULL));  // "scene"
  Scene scene;
  scene.cameras = simulator_cameras();
  // The light drifts every 2 s between warm and cold, dim and bright.
  scene.light.keys.clear();
  for (int k = 0; k < 16; ++k) {
    scene.light.keys.push_back({2.0 * k, rng.uniform(0.75, 1.2), rng.uniform(3500.0, 8000.0)});
  }
  scene.light.azimuth_deg = rng.uniform(100.0, 260.0);
  scene.light.elevation_deg = rng.uniform(40.0, 70.0);
  // Colours in a random order, none twice.
  std::array<int, kPalette.size()> order{};
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  for (std::size_t k = order.size() - 1; k > 0; --k) {
    std::swap(order[k], order[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(k)))]);
  }
  constexpr std::array<Texture, 5> kTextures{Texture::plain, Texture::stripes, Texture::checker,
                                             Texture::dots, Texture::noise};
  for (int k = 0; k < count; ++k) {
    const Named& named = kPalette[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
    Object o;
    o.kind = static_cast<Kind>(rng.uniform_int(0, 2));
    o.name = std::string(named.name) + "_" + to_string(o.kind);
    o.colour = named.colour;
    // Half the objects plain; the others with a pale or dark version of their colour as accent.
    o.texture =
        rng.uniform01() < 0.5 ? Texture::plain : kTextures[static_cast<std::size_t>(rng.uniform_int(1, 4))];
    const double shade = rng.uniform01() < 0.5 ? 0.55 : 1.35;
    o.accent = {std::min(255.0, named.colour.r * shade + 20), std::min(255.0, named.colour.g * shade + 20),
                std::min(255.0, named.colour.b * shade + 20)};
    o.texture_period = rng.uniform(0.012, 0.025);
    o.yaw_deg = rng.uniform(-90.0, 90.0);
    switch (o.kind) {
      case Kind::box:
        o.size = Vec3(rng.uniform(0.04, 0.08), rng.uniform(0.04, 0.08), rng.uniform(0.04, 0.1));
        break;
      case Kind::cylinder:
        o.radius = rng.uniform(0.022, 0.035);
        o.height = rng.uniform(0.06, 0.12);
        break;
      case Kind::ball:
        o.radius = rng.uniform(0.022, 0.04);
        break;
    }
    // On the table in front of the robot, 1 cm clear of every other footprint; the area grows when
    // it is crowded (12 objects do not fit in the first one).
    for (int attempt = 0;; ++attempt) {
      const double grow = 0.02 * (attempt / 200);
      const double x = rng.uniform(-0.5 - grow, -0.28), y = rng.uniform(-0.2 - grow, 0.2 + grow);
      bool clear = true;
      for (const Object& other : scene.objects) {
        const double gap = std::hypot(other.centre.x() - x, other.centre.y() - y);
        clear = clear && gap > other.footprint_radius() + o.footprint_radius() + 0.01;
      }
      if (clear) {
        o.centre = Vec3(x, y, scene.table.height + o.half_height());
        break;
      }
    }
    scene.objects.push_back(o);
  }
  return scene;
}

}  // namespace icv::sim
