// A tiny software renderer for the demo scene: ray-cast background (wood table, plaster wall),
// soft shadows, and objects drawn as shaded, textured 2-D polygons in painter's order. It writes
// linear colour plus an object-id buffer; the id buffer is what the exact masks come from.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "icv/demo/scene.hpp"

namespace icv_demo {

class Renderer {
 public:
  // `texture_seed` fixes the procedural textures (wood, plaster, grime) of the room.
  Renderer(cv::Size size, const Camera& cam, const Lighting& light, std::uint64_t texture_seed);

  const cv::Mat3f& colour() const { return colour_; }
  const cv::Mat1b& ids() const { return id_; }  // 0: background, otherwise the drawn id

  // Table top (planks of `plank_width` metres) and wall; call first.
  void background(const V3& wood, const V3& wall, double plank_width);
  // Soft cast shadows and contact shadows of all objects, darkening the table only.
  void shadows(const std::vector<Object>& objects);
  // Paints one object over what is there, writing `id` into the id buffer.
  void draw(const Object& o, std::uint8_t id);

 private:
  V3 wood_at(double u, double v, const V3& base, double plank_width) const;
  V3 textured(const V3& albedo, double shade, double px, double py, double amount) const;
  std::vector<cv::Point2d> project(const std::vector<V3>& pts) const;

  // Shader: (px, py) -> BGR colour. Defined and instantiated only in render.cpp.
  template <class Paint, class Shader>
  void paint_region(cv::Rect box, Paint&& paint, std::uint8_t id, Shader&& shader);
  template <class Shader>
  void fill_polygon(const std::vector<cv::Point2d>& poly, std::uint8_t id, Shader&& shader);

  void draw_box(const Object& o, std::uint8_t id);
  void draw_cylinder(const Object& o, std::uint8_t id);
  void draw_handle(const Object& o, std::uint8_t id, const V3& dir, const V3& side);
  void draw_ball(const Object& o, std::uint8_t id);

  cv::Mat3f colour_;
  cv::Mat1b id_, table_;  // table_: 1 where the table top is seen (shadows fall only there)
  Camera cam_;
  Lighting light_;
  std::uint64_t seed_;
};

}  // namespace icv_demo
