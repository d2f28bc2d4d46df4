// The scene JSON (docs/sim.md): every field optional but "objects"; unknown fields are errors, so
// that a misspelt key never passes silently.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "icv/base/error.hpp"
#include "icv/base/files.hpp"
#include "icv/base/json_reader.hpp"
#include "icv/sim/scene.hpp"

namespace icv::sim {

namespace geo = icv::geometry;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "icv-sim scene";
// A camera's image side; the renderer allocates width x height per frame.
constexpr int kMaxImageSide = 8192;

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& message) const {
    throw icv::InputError(name_ + ": " + (where.empty() ? "" : where + ": ") + message);
  }

  // The checked accessor at `where` (a JSON path) in this scene.
  icv::JsonValue at(const json& j, const std::string& where) const { return {j, name_, where}; }

  void only(const json& j, const std::string& where, std::initializer_list<std::string_view> keys) const {
    at(j, where).only(keys);
  }

  double number(const json& j, const std::string& where) const { return at(j, where).number(); }

  int integer(const json& j, const std::string& where) const { return at(j, where).as<int>(); }

  std::vector<double> numbers(const json& j, const std::string& where, std::size_t n) const {
    std::vector<double> v;
    for (const icv::JsonValue& e : at(j, where).elements(n, n)) v.push_back(e.number());
    return v;
  }

  std::string text(const json& j, const std::string& where) const { return at(j, where).string(); }

  Rgb colour(const json& j, const std::string& where) const {
    if (j.is_string()) {
      const std::string s = j.get<std::string>();
      unsigned r = 0, g = 0, b = 0;
      char tail = 0;
      if (s.size() == 7 && std::sscanf(s.c_str(), "#%2x%2x%2x%c", &r, &g, &b, &tail) == 3) {
        return {static_cast<double>(r), static_cast<double>(g), static_cast<double>(b)};
      }
      fail(where, "colour '" + s + "' is not #rrggbb");
    }
    const auto v = numbers(j, where, 3);
    for (double c : v) {
      if (c < 0 || c > 255) fail(where, "colour values must be in 0..255");
    }
    return {v[0], v[1], v[2]};
  }

  Texture texture(const json& j, const std::string& where) const {
    const std::string t = text(j, where);
    for (const Texture k :
         {Texture::plain, Texture::stripes, Texture::checker, Texture::dots, Texture::noise, Texture::wood}) {
      if (t == to_string(k)) return k;
    }
    fail(where, "unknown texture '" + t + "' (plain, stripes, checker, dots, noise, wood)");
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

geo::PinholeCamera camera_from(const Reader& r, const json& j, const std::string& where) {
  r.only(j, where, {"w", "h", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"});
  const auto get = [&](const char* key) {
    if (!j.contains(key)) r.fail(where, std::string("no '") + key + "'");
    return r.number(j[key], where + "." + key);
  };
  const auto opt = [&](const char* key) {
    return j.contains(key) ? r.number(j[key], where + "." + key) : 0.0;
  };
  try {
    const icv::JsonValue camera = r.at(j, where);
    return geo::PinholeCamera(camera.require<int>("w", 1, kMaxImageSide),
                              camera.require<int>("h", 1, kMaxImageSide), get("fx"), get("fy"), get("cx"),
                              get("cy"), geo::Distortion{opt("k1"), opt("k2"), opt("p1"), opt("p2")});
  } catch (const std::invalid_argument& e) {
    r.fail(where, e.what());
  }
}

json camera_json(const geo::PinholeCamera& c) {
  return {{"w", c.width()},
          {"h", c.height()},
          {"fx", c.fx()},
          {"fy", c.fy()},
          {"cx", c.cx()},
          {"cy", c.cy()},
          {"k1", c.distortion().k1},
          {"k2", c.distortion().k2},
          {"p1", c.distortion().p1},
          {"p2", c.distortion().p2}};
}

geo::StereoCalibration cameras_from(const Reader& r, const json& j, const std::filesystem::path& base) {
  r.only(j, "cameras", {"calibration", "left", "right", "image_size"});
  geo::StereoCalibration cams = simulator_cameras();
  if (j.contains("calibration")) {
    if (j.contains("left") || j.contains("right"))
      r.fail("cameras", "give either 'calibration' or 'left' and 'right'");
    std::filesystem::path file = r.text(j["calibration"], "cameras.calibration");
    if (file.is_relative() && !base.empty()) file = base / file;
    cams = geo::read_icub_eyes_ini(file);
  } else if (j.contains("left") && j.contains("right")) {
    cams = {camera_from(r, j["left"], "cameras.left"), camera_from(r, j["right"], "cameras.right"),
            std::nullopt, r.name()};
  } else if (j.contains("left") || j.contains("right")) {
    r.fail("cameras", "both 'left' and 'right' are needed");
  }
  if (j.contains("image_size")) {
    const auto size = r.numbers(j["image_size"], "cameras.image_size", 2);
    if (size[0] < 16 || size[0] > 4096 || size[1] < 16 || size[1] > 4096 || size[0] != std::floor(size[0]) ||
        size[1] != std::floor(size[1])) {
      r.fail("cameras.image_size", "expected [width, height], whole numbers in 16..4096");
    }
    cams = cams.scaled_to(static_cast<int>(size[0]), static_cast<int>(size[1]));
  }
  return cams;
}

Vec3 position(const Reader& r, const json& j, const std::string& where, double on_table_z) {
  if (!j.is_array() || (j.size() != 2 && j.size() != 3)) {
    r.fail(where,
           "expected [x, y] (standing on the table) or [x, y, z] (its centre), got " + icv::json_kind(j));
  }
  const auto v = r.numbers(j, where, j.size());
  return Vec3(v[0], v[1], v.size() == 3 ? v[2] : on_table_z);
}

Object object_from(const Reader& r, const json& j, const std::string& where, const Table& table) {
  r.only(j, where,
         {"name", "kind", "position", "yaw_deg", "size", "radius", "height", "colour", "accent", "texture",
          "texture_period", "path"});
  Object o;
  if (!j.contains("name")) r.fail(where, "no 'name'");
  o.name = r.text(j["name"], where + ".name");
  const std::string at = where + " (" + o.name + ")";
  if (!j.contains("kind")) r.fail(at, "no 'kind'");
  const std::string kind = r.text(j["kind"], at + ".kind");
  if (kind == "box") {
    o.kind = Kind::box;
  } else if (kind == "cylinder") {
    o.kind = Kind::cylinder;
  } else if (kind == "ball") {
    o.kind = Kind::ball;
  } else {
    r.fail(at, "unknown kind '" + kind + "' (box, cylinder, ball)");
  }
  const auto need = [&](const char* key) {
    if (!j.contains(key)) r.fail(at, std::string("a ") + kind + " needs '" + key + "'");
    return j[key];
  };
  if (o.kind == Kind::box) {
    const auto s = r.numbers(need("size"), at + ".size", 3);
    o.size = Vec3(s[0], s[1], s[2]);
  } else {
    o.radius = r.number(need("radius"), at + ".radius");
    if (o.kind == Kind::cylinder) o.height = r.number(need("height"), at + ".height");
  }
  if (j.contains("yaw_deg")) o.yaw_deg = r.number(j["yaw_deg"], at + ".yaw_deg");
  if (j.contains("colour")) o.colour = r.colour(j["colour"], at + ".colour");
  if (j.contains("accent")) o.accent = r.colour(j["accent"], at + ".accent");
  if (j.contains("texture")) o.texture = r.texture(j["texture"], at + ".texture");
  if (j.contains("texture_period")) o.texture_period = r.number(j["texture_period"], at + ".texture_period");
  const double on_table = table.height + o.half_height();
  if (j.contains("position")) {
    o.centre = position(r, j["position"], at + ".position", on_table);
  } else if (!j.contains("path")) {
    r.fail(at, "no 'position'");
  }
  if (j.contains("path")) {
    if (!j["path"].is_array() || j["path"].empty())
      r.fail(at + ".path", "expected a list of {frame, position}");
    for (std::size_t k = 0; k < j["path"].size(); ++k) {
      const std::string w = at + ".path[" + std::to_string(k) + "]";
      const json& key = j["path"][k];
      r.only(key, w, {"frame", "position"});
      if (!key.contains("frame") || !key.contains("position")) r.fail(w, "needs 'frame' and 'position'");
      o.path.push_back(
          {r.integer(key["frame"], w + ".frame"), position(r, key["position"], w + ".position", on_table)});
    }
    if (!j.contains("position")) o.centre = o.path.front().centre;
  }
  return o;
}

Joints joints_from(const Reader& r, const json& j, const std::string& where) {
  r.only(j, where, {"frame", "head", "torso"});
  Joints joints;
  const auto head = r.numbers(r.at(j, where)["head"].raw(), where + ".head", 6);
  for (int k = 0; k < 6; ++k) joints.head[k] = head[static_cast<std::size_t>(k)];
  if (j.contains("torso")) {
    const auto torso = r.numbers(j["torso"], where + ".torso", 3);
    for (int k = 0; k < 3; ++k) joints.torso[k] = torso[static_cast<std::size_t>(k)];
  }
  return joints;
}

template <std::size_t N>
void ranges_from(const Reader& r, const json& j, const std::string& where, std::array<JointRange, N>& out) {
  if (!j.is_array() || j.size() != N) r.fail(where, "expected " + std::to_string(N) + " [min, max] pairs");
  for (std::size_t k = 0; k < N; ++k) {
    const auto v = r.numbers(j[k], where + "[" + std::to_string(k) + "]", 2);
    out[k] = {v[0], v[1]};
  }
}

template <std::size_t N>
json ranges_json(const std::array<JointRange, N>& ranges) {
  json a = json::array();
  for (const auto& r : ranges) a.push_back({r.min, r.max});
  return a;
}

json rgb_json(const Rgb& c) { return {c.r, c.g, c.b}; }
json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// "table": the fields given replace the defaults.
void table_from(const Reader& r, const json& t, Table& table) {
  r.only(t, "table", {"height", "thickness", "x", "y", "colour", "accent", "texture", "texture_period"});
  if (t.contains("height")) table.height = r.number(t["height"], "table.height");
  if (t.contains("thickness")) table.thickness = r.number(t["thickness"], "table.thickness");
  for (const char* axis : {"x", "y"}) {
    if (!t.contains(axis)) continue;
    const auto v = r.numbers(t[axis], std::string("table.") + axis, 2);
    (axis[0] == 'x' ? table.x : table.y) = {v[0], v[1]};
  }
  if (t.contains("colour")) table.colour = r.colour(t["colour"], "table.colour");
  if (t.contains("accent")) table.accent = r.colour(t["accent"], "table.accent");
  if (t.contains("texture")) table.texture = r.texture(t["texture"], "table.texture");
  if (t.contains("texture_period"))
    table.texture_period = r.number(t["texture_period"], "table.texture_period");
}

// "light": the fields given replace the defaults; "keys" replaces all the keys.
void light_from(const Reader& r, const json& l, Light& light) {
  r.only(l, "light", {"azimuth_deg", "elevation_deg", "ambient", "shadows", "keys"});
  if (l.contains("azimuth_deg")) light.azimuth_deg = r.number(l["azimuth_deg"], "light.azimuth_deg");
  if (l.contains("elevation_deg")) light.elevation_deg = r.number(l["elevation_deg"], "light.elevation_deg");
  if (l.contains("ambient")) light.ambient = r.number(l["ambient"], "light.ambient");
  if (l.contains("shadows")) {
    if (!l["shadows"].is_boolean()) r.fail("light.shadows", "expected true or false");
    light.shadows = l["shadows"].get<bool>();
  }
  if (l.contains("keys")) {
    if (!l["keys"].is_array()) r.fail("light.keys", "expected a list of {t, intensity, kelvin}");
    light.keys.clear();
    for (std::size_t k = 0; k < l["keys"].size(); ++k) {
      const std::string w = "light.keys[" + std::to_string(k) + "]";
      const json& key = l["keys"][k];
      r.only(key, w, {"t", "intensity", "kelvin"});
      LightKey lk;
      if (key.contains("t")) lk.t = r.number(key["t"], w + ".t");
      if (key.contains("intensity")) lk.intensity = r.number(key["intensity"], w + ".intensity");
      if (key.contains("kelvin")) lk.kelvin = r.number(key["kelvin"], w + ".kelvin");
      light.keys.push_back(lk);
    }
  }
}

// "motion": random (the default) or scripted keys, and the joints' ranges.
void motion_from(const Reader& r, const json& m, Motion& motion) {
  r.only(m, "motion", {"mode", "head", "torso", "keyframe_every", "keys"});
  const std::string mode = m.contains("mode") ? r.text(m["mode"], "motion.mode") : "random";
  if (mode == "scripted") {
    motion.mode = Motion::Mode::scripted;
    if (!m.contains("keys") || !m["keys"].is_array())
      r.fail("motion.keys", "expected a list of {frame, head, torso}");
    for (std::size_t k = 0; k < m["keys"].size(); ++k) {
      const std::string w = "motion.keys[" + std::to_string(k) + "]";
      const json& key = m["keys"][k];
      if (!key.is_object() || !key.contains("frame")) r.fail(w, "needs 'frame' and 'head'");
      motion.keys.push_back({r.integer(key["frame"], w + ".frame"), joints_from(r, key, w)});
    }
  } else if (mode != "random") {
    r.fail("motion.mode", "unknown mode '" + mode + "' (random, scripted)");
  }
  if (m.contains("head")) ranges_from(r, m["head"], "motion.head", motion.head);
  if (m.contains("torso")) ranges_from(r, m["torso"], "motion.torso", motion.torso);
  if (m.contains("keyframe_every"))
    motion.keyframe_every = r.integer(m["keyframe_every"], "motion.keyframe_every");
}

// "noise": the fields given replace the defaults.
void noise_from(const Reader& r, const json& n, Noise& noise) {
  r.only(n, "noise", {"pixel_sigma", "encoder_sigma_deg", "head_offset_deg", "torso_offset_deg"});
  if (n.contains("pixel_sigma")) noise.pixel_sigma = r.number(n["pixel_sigma"], "noise.pixel_sigma");
  if (n.contains("encoder_sigma_deg"))
    noise.encoder_sigma_deg = r.number(n["encoder_sigma_deg"], "noise.encoder_sigma_deg");
  if (n.contains("head_offset_deg")) {
    const auto v = r.numbers(n["head_offset_deg"], "noise.head_offset_deg", 6);
    std::copy(v.begin(), v.end(), noise.head_offset_deg.begin());
  }
  if (n.contains("torso_offset_deg")) {
    const auto v = r.numbers(n["torso_offset_deg"], "noise.torso_offset_deg", 3);
    std::copy(v.begin(), v.end(), noise.torso_offset_deg.begin());
  }
}

}  // namespace

Scene scene_from_json(const json& j, const std::string& name, const std::filesystem::path& base_dir) {
  const Reader r(name);
  r.only(j, "",
         {"format", "version", "head_version", "cameras", "fps", "start_time", "antialias", "table", "light",
          "objects", "motion", "noise", "run"});
  // "run" (what icv-sim writes: the seed, frame count, teacher settings) is informative only.
  if (j.contains("format") && j["format"] != kFormat)
    r.fail("format", std::string("expected \"") + kFormat + "\"");
  if (j.contains("version") && j["version"] != 1) r.fail("version", "only version 1 is known");
  Scene s;
  if (j.contains("head_version")) {
    const int v = r.integer(j["head_version"], "head_version");
    if (v != 1 && v != 2) r.fail("head_version", "must be 1 or 2");
    s.head_version = v == 1 ? geo::HeadVersion::v1 : geo::HeadVersion::v2;
  }
  s.cameras = cameras_from(r, j.value("cameras", json::object()), base_dir);
  if (j.contains("fps")) s.fps = r.number(j["fps"], "fps");
  if (j.contains("start_time")) s.start_time = r.number(j["start_time"], "start_time");
  if (j.contains("antialias")) s.antialias = r.integer(j["antialias"], "antialias");
  if (j.contains("table")) table_from(r, j["table"], s.table);
  if (j.contains("light")) light_from(r, j["light"], s.light);
  if (!j.contains("objects") || !j["objects"].is_array()) r.fail("objects", "expected a list of objects");
  for (std::size_t k = 0; k < j["objects"].size(); ++k) {
    s.objects.push_back(object_from(r, j["objects"][k], "objects[" + std::to_string(k) + "]", s.table));
  }
  if (j.contains("motion")) motion_from(r, j["motion"], s.motion);
  if (j.contains("noise")) noise_from(r, j["noise"], s.noise);
  validate(s, name);
  return s;
}

Scene read_scene(const std::filesystem::path& file, const std::string& what) {
  const json j = icv::read_json_file(file, what);
  return scene_from_json(j, file.string(), file.parent_path());
}

json scene_to_json(const Scene& s) {
  json objects = json::array();
  for (const Object& o : s.objects) {
    json j{{"name", o.name},
           {"kind", to_string(o.kind)},
           {"position", vec_json(o.centre)},
           {"yaw_deg", o.yaw_deg},
           {"colour", rgb_json(o.colour)},
           {"accent", rgb_json(o.accent)},
           {"texture", to_string(o.texture)},
           {"texture_period", o.texture_period}};
    if (o.kind == Kind::box) j["size"] = vec_json(o.size);
    if (o.kind != Kind::box) j["radius"] = o.radius;
    if (o.kind == Kind::cylinder) j["height"] = o.height;
    if (!o.path.empty()) {
      j["path"] = json::array();
      for (const PathKey& k : o.path)
        j["path"].push_back({{"frame", k.frame}, {"position", vec_json(k.centre)}});
    }
    objects.push_back(j);
  }
  json keys = json::array();
  for (const LightKey& k : s.light.keys)
    keys.push_back({{"t", k.t}, {"intensity", k.intensity}, {"kelvin", k.kelvin}});
  json motion{{"mode", s.motion.mode == Motion::Mode::random ? "random" : "scripted"}};
  if (s.motion.mode == Motion::Mode::random) {
    motion["head"] = ranges_json(s.motion.head);
    motion["torso"] = ranges_json(s.motion.torso);
    motion["keyframe_every"] = s.motion.keyframe_every;
  } else {
    motion["keys"] = json::array();
    for (const auto& k : s.motion.keys) {
      motion["keys"].push_back(
          {{"frame", k.frame},
           {"head", std::vector<double>(k.joints.head.data(), k.joints.head.data() + 6)},
           {"torso", std::vector<double>(k.joints.torso.data(), k.joints.torso.data() + 3)}});
    }
  }
  return {{"format", kFormat},
          {"version", 1},
          {"head_version", s.head_version == geo::HeadVersion::v1 ? 1 : 2},
          {"cameras", {{"left", camera_json(s.cameras.left)}, {"right", camera_json(s.cameras.right)}}},
          {"fps", s.fps},
          {"start_time", s.start_time},
          {"antialias", s.antialias},
          {"table",
           {{"height", s.table.height},
            {"thickness", s.table.thickness},
            {"x", {s.table.x[0], s.table.x[1]}},
            {"y", {s.table.y[0], s.table.y[1]}},
            {"colour", rgb_json(s.table.colour)},
            {"accent", rgb_json(s.table.accent)},
            {"texture", to_string(s.table.texture)},
            {"texture_period", s.table.texture_period}}},
          {"light",
           {{"azimuth_deg", s.light.azimuth_deg},
            {"elevation_deg", s.light.elevation_deg},
            {"ambient", s.light.ambient},
            {"shadows", s.light.shadows},
            {"keys", keys}}},
          {"objects", objects},
          {"motion", motion},
          {"noise",
           {{"pixel_sigma", s.noise.pixel_sigma},
            {"encoder_sigma_deg", s.noise.encoder_sigma_deg},
            {"head_offset_deg", s.noise.head_offset_deg},
            {"torso_offset_deg", s.noise.torso_offset_deg}}}};
}

}  // namespace icv::sim
