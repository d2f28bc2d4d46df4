#include "icv/demo/scene.hpp"

#include <algorithm>

namespace icv_demo {

Camera::Camera(cv::Size size, double height, double pitch_deg, double yaw_deg, double x_offset) {
  const double p = pitch_deg * kPi / 180, y = yaw_deg * kPi / 180;
  auto yawed = [&](V3 v) {
    return V3(v[0] * std::cos(y) - v[1] * std::sin(y), v[0] * std::sin(y) + v[1] * std::cos(y), v[2]);
  };
  pos = V3(x_offset, 0, height);
  fwd = yawed(V3(0, std::cos(p), -std::sin(p)));
  up = yawed(V3(0, std::sin(p), std::cos(p)));
  right = yawed(V3(1, 0, 0));
  f = 0.95 * size.width;  // a moderately wide lens, like a phone camera
  cx = size.width / 2.0;
  cy = size.height / 2.0;
}

cv::Point2d Camera::project(const V3& p) const {
  const V3 v = p - pos;
  const double z = v.dot(fwd);
  return {cx + f * v.dot(right) / z, cy - f * v.dot(up) / z};
}

V3 Camera::ray(double px, double py) const { return fwd + right * ((px - cx) / f) - up * ((py - cy) / f); }

V3 Lighting::light_dir() const {
  const double a = azimuth * kPi / 180, e = elevation * kPi / 180;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

double Lighting::shade(const V3& n) const {
  const V3 l = light_dir();
  const double direct = std::max(0.0, n.dot(l)) / std::max(0.2, l[2]);
  return std::min(1.5, ambient + (1 - ambient) * direct);
}

Lighting daylight_lighting() { return {}; }

Lighting office_lighting() {
  Lighting l;
  l.name = "office";
  l.brightness = 0.92;
  l.cast = {0.92, 1.0, 1.06};
  l.azimuth = 60;
  l.elevation = 65;
  l.ambient = 0.55;
  l.gradient = 0.15;
  l.gradient_angle = 200;
  l.vignette = 0.2;
  l.shadow = 0.3;
  l.shadow_blur = 0.02;
  l.noise = 3;
  return l;
}

Lighting test_lighting(int k, icv::Rng& rng) {
  // One row per condition, columns in the field order of Lighting: name, brightness, cast (BGR),
  // azimuth, elevation, ambient, gradient, gradient angle, vignette, vignette centre, shadow,
  // shadow blur, noise.
  // clang-format off
  static const std::array<Lighting, 6> kConditions = {{
    {"dim-tungsten",  0.55, {0.68, 0.92, 1.22}, 100, 45, 0.5,  0.25, 30,  0.35, {0.1, 0},     0.4,  0.015, 6},
    {"cool-overcast", 0.95, {1.15, 1.02, 0.86}, 200, 70, 0.75, 0.1,  90,  0.2,  {0, 0},       0.15, 0.04,  3},
    {"low-sun",       1.1,  {0.88, 1.0, 1.12},  20,  22, 0.35, 0.45, 0,   0.15, {0, 0},       0.55, 0.006, 3},
    {"overexposed",   1.35, {1.0, 1.0, 1.0},    150, 60, 0.5,  0.1,  120, 0.1,  {0, 0},       0.3,  0.012, 2},
    {"dusk-vignette", 0.7,  {1.12, 0.95, 1.02}, 250, 40, 0.45, 0.2,  270, 0.6,  {-0.1, 0.05}, 0.35, 0.02,  8},
    {"spot-lamp",     0.85, {0.95, 1.0, 1.04},  300, 50, 0.3,  0.3,  315, 0.5,  {0.2, -0.1},  0.45, 0.01,  4},
  }};
  // clang-format on
  Lighting l = kConditions[static_cast<std::size_t>(k % 6)];
  // Jitter, so two images of one condition are not lit identically.
  l.brightness *= rng.uniform(0.92, 1.08);
  l.azimuth += rng.uniform(-25, 25);
  l.elevation = std::clamp(l.elevation + rng.uniform(-6, 6), 15.0, 80.0);
  l.gradient_angle += rng.uniform(-40, 40);
  for (int c = 0; c < 3; ++c) l.cast[c] *= rng.uniform(0.97, 1.03);
  l.noise *= rng.uniform(0.85, 1.15);
  return l;
}

double Object::radius() const {
  if (kind == Kind::kBox) return 0.5 * std::hypot(w, d);
  return kind == Kind::kCylinder && style == 2 ? r + 0.025 : r;  // a mug's handle sticks out
}

std::array<V3, 8> Object::corners() const {
  const V3 a(std::cos(yaw), std::sin(yaw), 0), b(-std::sin(yaw), std::cos(yaw), 0);
  std::array<V3, 8> c;
  for (int k = 0; k < 8; ++k) {
    c[k] = base + a * ((k & 1 ? 0.5 : -0.5) * w) + b * ((k & 2 ? 0.5 : -0.5) * d) + V3(0, 0, k & 4 ? h : 0);
  }
  return c;
}

std::vector<V3> Object::rim(double z, double radius_scale, int n) const {
  std::vector<V3> p;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * k / n;
    p.push_back(base + V3(r * radius_scale * std::cos(t), r * radius_scale * std::sin(t), z));
  }
  return p;
}

std::vector<V3> Object::hull_points() const {
  if (kind == Kind::kBox) {
    const auto c = corners();
    return {c.begin(), c.end()};
  }
  if (kind == Kind::kCylinder) {
    auto p = rim(0);
    const auto top = rim(h);
    p.insert(p.end(), top.begin(), top.end());
    return p;
  }
  std::vector<V3> p;  // ball: a coarse latitude-longitude grid on the sphere
  for (int i = 0; i <= 6; ++i) {
    for (int j = 0; j < 12; ++j) {
      const double el = kPi * i / 6 - kPi / 2, az = 2 * kPi * j / 12;
      p.push_back(base + V3(0, 0, r) +
                  V3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)) * r);
    }
  }
  return p;
}

namespace {

// Distractor catalogue; the ball is always present (yellow-green, a trap for "G > t").
Object distractor(int kind, icv::Rng& rng) {
  Object o;
  auto jitter = [&](V3 c) {
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] * rng.uniform(0.9, 1.1), 0.0, 1.0);
    return c;
  };
  o.yaw = rng.uniform(0, kPi);
  switch (kind) {
    case 0:  // tennis ball
      o.kind = Object::Kind::kBall;
      o.r = rng.uniform(0.032, 0.04);
      o.colour = jitter(bgr(178, 214, 48));
      o.accent = bgr(235, 235, 220);
      break;
    case 1:  // red can with a white band
      o.kind = Object::Kind::kCylinder;
      o.style = 1;
      o.r = 0.033;
      o.h = rng.uniform(0.11, 0.125);
      o.colour = jitter(bgr(190, 30, 35));
      o.accent = bgr(235, 230, 225);
      break;
    case 2:  // blue mug
    case 3:  // teal mug: green-ish hue, wrong shape
    case 4:  // white cup
      o.kind = Object::Kind::kCylinder;
      o.style = 2;
      o.r = rng.uniform(0.036, 0.043);
      o.h = rng.uniform(0.08, 0.095);
      o.handle = rng.uniform(0, 2 * kPi);
      o.colour = jitter(kind == 2 ? bgr(40, 80, 170) : kind == 3 ? bgr(30, 150, 140) : bgr(228, 228, 222));
      break;
    case 5:   // orange cereal-like box
    case 6:   // brown cardboard box
    default:  // yellow sponge-like box
      o.kind = Object::Kind::kBox;
      o.style = kind == 5 ? 2 : 0;
      o.w = kind == 5 ? rng.uniform(0.11, 0.13) : rng.uniform(0.08, 0.14);
      o.d = kind == 5 ? 0.05 : rng.uniform(0.06, 0.09);
      o.h = kind == 5 ? rng.uniform(0.12, 0.15) : kind == 6 ? rng.uniform(0.05, 0.08) : 0.035;
      o.colour = jitter(kind == 5 ? bgr(225, 120, 30) : kind == 6 ? bgr(160, 120, 80) : bgr(230, 200, 50));
      o.accent = bgr(240, 225, 200);
      break;
  }
  return o;
}

bool inside(const Camera& cam, const Object& o, cv::Size size, double margin) {
  for (const V3& p : o.hull_points()) {
    const cv::Point2d q = cam.project(p);
    if (q.x < margin || q.y < margin || q.x > size.width - margin || q.y > size.height - margin) {
      return false;
    }
  }
  return true;
}

}  // namespace

Scene random_scene(icv::Rng& rng, bool typical, cv::Size size) {
  // Every draw is its own statement: argument evaluation order differs between compilers.
  const double cam_height = typical ? rng.uniform(0.54, 0.56) : rng.uniform(0.45, 0.65);
  const double cam_pitch = typical ? rng.uniform(37, 39) : rng.uniform(32, 46);
  const double cam_yaw = typical ? 0.0 : rng.uniform(-10, 10);
  const double cam_x = typical ? 0.0 : rng.uniform(-0.08, 0.08);
  const Camera cam(size, cam_height, cam_pitch, cam_yaw, cam_x);
  Object target;
  target.target = true;
  target.kind = Object::Kind::kBox;
  target.style = 1;
  const int green_r = rng.uniform_int(30, 50), green_g = rng.uniform_int(125, 150);
  const int green_b = rng.uniform_int(55, 75);
  target.colour = bgr(green_r, green_g, green_b);
  const int label_r = rng.uniform_int(190, 215), label_g = rng.uniform_int(225, 240);
  const int label_b = rng.uniform_int(180, 200);
  target.accent = bgr(label_r, label_g, label_b);
  do {  // re-draw the pose until the whole box is in the frame
    const double s = typical ? rng.uniform(0.95, 1.05) : rng.uniform(0.8, 1.25);
    target.w = 0.15 * s;
    target.d = 0.075 * s;
    target.h = 0.068 * s;
    target.yaw = typical ? rng.uniform(0.35, 1.2) : rng.uniform(0, kPi);
    const double bx = typical ? rng.uniform(-0.08, 0.08) : rng.uniform(-0.25, 0.25);
    const double by = typical ? rng.uniform(0.55, 0.68) : rng.uniform(0.42, 0.95);
    target.base = V3(bx, by, 0);
  } while (!inside(cam, target, size, size.width * 0.02));
  Scene scene{cam, {target}};
  std::vector<int> kinds = {0};  // distinct distractor kinds; the ball (0) always
  const int extra = typical ? 4 : rng.uniform_int(3, 6);
  while (static_cast<int>(kinds.size()) <= extra) {
    const int k = rng.uniform_int(1, 7);
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  }
  for (int k : kinds) {
    Object o = distractor(k, rng);
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double bx = rng.uniform(-0.45, 0.45);
      const double by = rng.uniform(0.35, 1.2);
      o.base = V3(bx, by, 0);
      bool clear = true;
      for (const auto& other : scene.objects) {
        const V3 gap = o.base - other.base;
        clear &= std::sqrt(gap.dot(gap)) > o.radius() + other.radius() + 0.02;
      }
      // Keep it in view, at least mostly: a distractor nobody sees teaches nothing.
      if (clear && cam.project(o.base).x > 0 && cam.project(o.base).x < size.width &&
          cam.project(o.base).y < size.height) {
        scene.objects.push_back(o);
        break;
      }
    }
  }
  return scene;
}

}  // namespace icv_demo
