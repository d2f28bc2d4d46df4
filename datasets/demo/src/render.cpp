#include "icv/demo/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "icv/demo/noise.hpp"

namespace icv_demo {

namespace {

// Fills the convex hull of `pts` with 1 (shadow masks); sub-pixel accurate like fill_polygon.
void fill_hull(cv::Mat1f& target, const std::vector<cv::Point2f>& pts) {
  if (pts.size() < 3) return;
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  std::vector<cv::Point> fixed;
  for (const auto& p : hull) fixed.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
  cv::fillConvexPoly(target, fixed, cv::Scalar(1.0), cv::LINE_8, 4);
}

}  // namespace

Renderer::Renderer(cv::Size size, const Camera& cam, const Lighting& light, std::uint64_t texture_seed)
    : colour_(size, cv::Vec3f(0, 0, 0)),
      id_(size, 0),
      table_(size, 0),
      cam_(cam),
      light_(light),
      seed_(texture_seed) {}

// Rasterises a shape (drawn by `paint` into a local 8-bit mask) and colours its pixels.
template <class Paint, class Shader>
void Renderer::paint_region(cv::Rect box, Paint&& paint, std::uint8_t id, Shader&& shader) {
  box &= cv::Rect(0, 0, colour_.cols, colour_.rows);
  if (box.empty()) return;
  cv::Mat1b local(box.size(), 0);
  paint(local, box.tl());
  for (int y = 0; y < local.rows; ++y) {
    for (int x = 0; x < local.cols; ++x) {
      if (!local(y, x)) continue;
      const int gx = x + box.x, gy = y + box.y;
      const V3 c = shader(gx + 0.5, gy + 0.5);
      colour_(gy, gx) =
          cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      id_(gy, gx) = id;
    }
  }
}

template <class Shader>
void Renderer::fill_polygon(const std::vector<cv::Point2d>& poly, std::uint8_t id, Shader&& shader) {
  if (poly.size() < 3) return;
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& p : poly) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  x0 = std::clamp(x0, -1.0, colour_.cols + 1.0);
  x1 = std::clamp(x1, -1.0, colour_.cols + 1.0);
  y0 = std::clamp(y0, -1.0, colour_.rows + 1.0);
  y1 = std::clamp(y1, -1.0, colour_.rows + 1.0);
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                     cv::Point(static_cast<int>(std::ceil(x1)) + 1, static_cast<int>(std::ceil(y1)) + 1));
  auto paint = [&](cv::Mat1b& local, cv::Point origin) {
    std::vector<cv::Point> fixed;  // 4 fractional bits: sub-pixel accurate edges
    for (const auto& p : poly) {
      fixed.emplace_back(cvRound((p.x - origin.x) * 16), cvRound((p.y - origin.y) * 16));
    }
    cv::fillPoly(local, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(255), cv::LINE_8, 4);
  };
  paint_region(box, paint, id, shader);
}

V3 Renderer::wood_at(double u, double v, const V3& base, double plank_width) const {
  const double q = u / plank_width + 0.37;
  const double plank = std::floor(q), local = q - plank;
  const auto pk = static_cast<std::int64_t>(plank);
  const double tone = 0.86 + 0.2 * lattice(seed_, pk, 7);
  const double warp = fbm(seed_ + 1, u * 3, v * 0.6 + static_cast<double>(pk) * 5, 3);
  const double grain = 0.5 + 0.5 * std::sin(2 * kPi * (u * 38 + warp * 4 + plank * 0.37));
  const double fine = fbm(seed_ + 5, u * 60, v * 6, 2);
  double k = tone * (0.8 + 0.13 * grain + 0.12 * fine);
  if (local < 0.006 / plank_width || local > 1 - 0.003 / plank_width) k *= 0.6;  // gaps
  return base * k;
}

// Low-frequency grime on every surface, so no face is a perfectly flat colour (a detector should
// not get away with keying on that).
V3 Renderer::textured(const V3& albedo, double shade, double px, double py, double amount) const {
  return albedo * (shade * (1 + amount * (fbm(seed_ + 21, px * 0.08, py * 0.08, 2) - 0.5)));
}

std::vector<cv::Point2d> Renderer::project(const std::vector<V3>& pts) const {
  std::vector<cv::Point2d> out;
  for (const auto& p : pts) out.push_back(cam_.project(p));
  return out;
}

// One ray per pixel against the table plane, else the wall plane behind it.
void Renderer::background(const V3& wood, const V3& wall, double plank_width) {
  for (int y = 0; y < colour_.rows; ++y) {
    for (int x = 0; x < colour_.cols; ++x) {
      const V3 d = cam_.ray(x + 0.5, y + 0.5);
      double t = d[2] < 0 ? -cam_.pos[2] / d[2] : 1e9;
      V3 p = cam_.pos + d * t;
      V3 c;
      if (p[1] < kWallY) {
        table_(y, x) = 1;
        c = wood_at(p[0], p[1], wood, plank_width) * light_.shade(V3(0, 0, 1));
        if (kWallY - p[1] < 0.012) c *= 0.55;  // the table's back edge
      } else {
        t = (kWallY - cam_.pos[1]) / d[1];
        p = cam_.pos + d * t;
        const double plaster = 0.93 + 0.07 * fbm(seed_ + 11, p[0] * 9, p[2] * 9, 3);
        const double corner = 1 - 0.3 * std::exp(-std::max(0.0, p[2]) / 0.06);  // occlusion
        c = wall * (plaster * corner * std::max(0.55, light_.shade(V3(0, -1, 0))));
      }
      colour_(y, x) = cv::Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    }
  }
}

// Shadows are projected hulls filled into float masks and blurred: cheap soft shadows, good enough
// for what matters here (dark, low-contrast regions next to the target).
void Renderer::shadows(const std::vector<Object>& objects) {
  cv::Mat1f cast(colour_.size(), 0.0f), contact(colour_.size(), 0.0f);
  const V3 l = light_.light_dir();
  for (const auto& o : objects) {
    std::vector<cv::Point2f> shadow_pts, foot_pts;
    for (const V3& p : o.hull_points()) {
      shadow_pts.push_back(cv::Point2f(cam_.project(p - l * (p[2] / l[2]))));
      if (p[2] < 1e-9 || o.kind == Object::Kind::kBall) {
        const V3 q = o.kind == Object::Kind::kBall ? o.base + (p - o.base) * 0.6 : p;
        foot_pts.push_back(cv::Point2f(cam_.project(V3(q[0], q[1], 0))));
      }
    }
    fill_hull(cast, shadow_pts);
    fill_hull(contact, foot_pts);
  }
  const double w = colour_.cols;
  cv::GaussianBlur(cast, cast, cv::Size(), std::max(0.5, light_.shadow_blur * w));
  cv::GaussianBlur(contact, contact, cv::Size(), 0.008 * w);
  for (int y = 0; y < colour_.rows; ++y) {
    for (int x = 0; x < colour_.cols; ++x) {
      if (!table_(y, x)) continue;
      const double s = std::min(0.85, light_.shadow * cast(y, x) + 0.35 * contact(y, x));
      colour_(y, x) *= static_cast<float>(1 - s);
    }
  }
}

void Renderer::draw(const Object& o, std::uint8_t id) {
  switch (o.kind) {
    case Object::Kind::kBox:
      return draw_box(o, id);
    case Object::Kind::kCylinder:
      return draw_cylinder(o, id);
    case Object::Kind::kBall:
      return draw_ball(o, id);
  }
}

// Visible faces of the box, each a textured quad with the label decorations on top.
void Renderer::draw_box(const Object& o, std::uint8_t id) {
  const auto c = o.corners();
  // Faces as (corner s0t0, s1t0, s1t1, s0t1): t runs bottom to top on the sides.
  const std::array<std::array<int, 4>, 5> faces = {
      {{0, 2, 6, 4}, {3, 1, 5, 7}, {1, 0, 4, 5}, {2, 3, 7, 6}, {4, 5, 7, 6}}};
  for (std::size_t fi = 0; fi < faces.size(); ++fi) {
    const auto& f = faces[fi];
    const V3 centre = (c[f[0]] + c[f[1]] + c[f[2]] + c[f[3]]) * 0.25;
    const V3 n = normalized(centre - (o.base + V3(0, 0, o.h / 2)));  // box is convex
    if ((cam_.pos - centre).dot(n) <= 0) continue;                   // back face
    const double shade = light_.shade(n);
    auto quad = [&](double s0, double s1, double t0, double t1) {
      auto at = [&](double s, double t) {
        return c[f[0]] * ((1 - s) * (1 - t)) + c[f[1]] * (s * (1 - t)) + c[f[2]] * (s * t) +
               c[f[3]] * ((1 - s) * t);
      };
      return project({at(s0, t0), at(s1, t0), at(s1, t1), at(s0, t1)});
    };
    auto flat = [&](const V3& albedo, double texture) {
      return [&, albedo, texture](double px, double py) { return textured(albedo, shade, px, py, texture); };
    };
    fill_polygon(quad(0, 1, 0, 1), id, flat(o.colour, 0.08));
    const bool top = fi == 4, long_side = fi == 2 || fi == 3;
    if (o.style == 1) {  // tea box: label stripe round the sides, a label and marks on top
      if (!top) {
        fill_polygon(quad(0, 1, 0.36, 0.64), id, flat(o.accent, 0.04));
        if (long_side) {
          for (double s : {0.12, 0.42, 0.7}) {
            fill_polygon(quad(s, s + 0.16, 0.45, 0.55), id, flat(o.colour * 0.55, 0.1));
          }
        }
      } else {
        fill_polygon(quad(0.22, 0.78, 0.25, 0.75), id, flat(o.accent, 0.04));
        fill_polygon(quad(0.35, 0.65, 0.42, 0.58), id, flat(o.colour * 0.8, 0.1));
      }
    } else if (o.style == 2 && !top) {  // product box: a big panel of another colour
      fill_polygon(quad(0.1, 0.9, 0.15, 0.7), id, flat(o.accent, 0.06));
    }
  }
}

// Cans and mugs: the body as the hull of both rims, shaded per pixel as a true cylinder.
void Renderer::draw_cylinder(const Object& o, std::uint8_t id) {
  V3 toward = cam_.pos - o.base;
  toward[2] = 0;
  toward = normalized(toward);
  const V3 side(-toward[1], toward[0], 0);
  const cv::Point2d a0 = cam_.project(o.base), a1 = cam_.project(o.base + V3(0, 0, o.h));
  auto body_shader = [&](const V3& albedo) {
    return [&, albedo](double px, double py) {
      const double t = std::clamp((py - a0.y) / (a1.y - a0.y), 0.0, 1.0);
      const double ax = a0.x + t * (a1.x - a0.x);
      const double half = cam_.f * o.r / cam_.depth(o.base + V3(0, 0, o.h * t));
      const double s = std::clamp((px - ax) / half, -1.0, 1.0);
      const V3 n = toward * std::sqrt(1 - s * s) + side * s;
      return textured(albedo, light_.shade(n) * (0.85 + 0.15 * std::sqrt(1 - s * s)), px, py, 0.04);
    };
  };
  auto front_band = [&](double z0, double z1) {  // the visible part of a ring of the side
    std::vector<V3> pts;
    for (int k = 0; k <= 24; ++k) {
      const double phi = -kPi / 2 + kPi * k / 24;
      pts.push_back(o.base + (toward * std::cos(phi) + side * std::sin(phi)) * o.r + V3(0, 0, z1));
    }
    for (int k = 24; k >= 0; --k) {
      const double phi = -kPi / 2 + kPi * k / 24;
      pts.push_back(o.base + (toward * std::cos(phi) + side * std::sin(phi)) * o.r + V3(0, 0, z0));
    }
    return project(pts);
  };
  const V3 hdir(std::cos(o.handle), std::sin(o.handle), 0);
  const bool handle_behind = hdir.dot(toward) < 0;
  if (o.style == 2 && handle_behind) draw_handle(o, id, hdir, side);
  auto rims = o.rim(0);
  const auto top = o.rim(o.h);
  rims.insert(rims.end(), top.begin(), top.end());
  std::vector<cv::Point2f> pts;
  for (const auto& p : project(rims)) pts.emplace_back(p);
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  std::vector<cv::Point2d> hull_d(hull.begin(), hull.end());
  fill_polygon(hull_d, id, body_shader(o.colour));
  if (o.style == 1) fill_polygon(front_band(o.h * 0.3, o.h * 0.7), id, body_shader(o.accent));
  const double top_shade = light_.shade(V3(0, 0, 1));
  auto flat = [&](const V3& albedo) {
    return [&, albedo](double px, double py) { return textured(albedo, top_shade, px, py, 0.05); };
  };
  if (o.style == 2) {  // mug: rim, then the darker inside
    fill_polygon(project(o.rim(o.h)), id, flat(o.colour));
    fill_polygon(project(o.rim(o.h, 0.86)), id, flat(o.colour * 0.45));
    if (!handle_behind) draw_handle(o, id, hdir, side);
  } else {  // can: metal lid
    fill_polygon(project(o.rim(o.h)), id, flat(V3(0.72, 0.72, 0.74)));
    fill_polygon(project(o.rim(o.h, 0.8)), id, flat(V3(0.6, 0.6, 0.62)));
  }
}

// A mug handle: an elliptical ring, drawn before or after the body depending on its side.
void Renderer::draw_handle(const Object& o, std::uint8_t id, const V3& dir, const V3& side) {
  const V3 centre = o.base + dir * (o.r + 0.013) + V3(0, 0, 0.55 * o.h);
  const cv::Point2d c = cam_.project(centre);
  const double scale = cam_.f / cam_.depth(centre);
  const double hw = std::max(1.5, scale * 0.016 * std::abs(dir.dot(side))), hh = scale * 0.022;
  const int thick = std::max(2, static_cast<int>(std::lround(scale * 0.007)));
  const int ext = static_cast<int>(std::ceil(std::max(hw, hh))) + thick + 2;
  const cv::Rect box(static_cast<int>(c.x) - ext, static_cast<int>(c.y) - ext, 2 * ext, 2 * ext);
  auto paint = [&](cv::Mat1b& local, cv::Point origin) {
    cv::ellipse(local, cv::Point(cvRound((c.x - origin.x) * 16), cvRound((c.y - origin.y) * 16)),
                cv::Size(cvRound(hw * 16), cvRound(hh * 16)), 0, 0, 360, cv::Scalar(255), thick, cv::LINE_8,
                4);
  };
  const double shade = light_.shade(dir);
  paint_region(box, paint, id,
               [&](double px, double py) { return textured(o.colour * 0.9, shade, px, py, 0.04); });
}

// A sphere's silhouette is (nearly) a circle; normals are rebuilt per pixel for shading.
void Renderer::draw_ball(const Object& o, std::uint8_t id) {
  const V3 centre = o.base + V3(0, 0, o.r);
  const cv::Point2d c = cam_.project(centre);
  const double rho = cam_.f * o.r / cam_.depth(centre);
  std::vector<cv::Point2d> circle;
  for (int k = 0; k < 64; ++k) {
    circle.push_back(c + cv::Point2d(rho * std::cos(2 * kPi * k / 64), rho * std::sin(2 * kPi * k / 64)));
  }
  const V3 half = normalized(light_.light_dir() - cam_.fwd);
  const double ca = std::cos(o.yaw), sa = std::sin(o.yaw);
  fill_polygon(circle, id, [&](double px, double py) {
    const double dx = std::clamp((px - c.x) / rho, -1.0, 1.0), dy = std::clamp((py - c.y) / rho, -1.0, 1.0);
    const double nz = std::sqrt(std::max(0.0, 1 - dx * dx - dy * dy));
    const V3 n = cam_.right * dx - cam_.up * dy - cam_.fwd * nz;
    // A tennis-ball seam: a curve fixed to the (rotated) ball.
    const V3 nl(n[0] * ca - n[1] * sa, n[0] * sa + n[1] * ca, n[2]);
    const bool seam = std::abs(nl[2] - 0.45 * std::cos(2 * std::atan2(nl[1], nl[0]))) < 0.07;
    const double spec = std::pow(std::max(0.0, n.dot(half)), 30) * 0.25;
    const V3 albedo = seam ? o.accent : o.colour;
    return textured(albedo, light_.shade(n), px, py, 0.12) + V3(spec, spec, spec);
  });
}

}  // namespace icv_demo
