// icv-sim's world: a table in front of the iCub with boxes, cylinders and balls on it, a light that
// changes over time, the robot's cameras and head version, how the head and torso move, and the
// noise put on what the recording reports. Read from and written to a scene JSON (docs/sim.md).
//
// Frames: the iCub's root frame (x backward, y right, z up, metres), as in icv_geometry. Colours
// are sRGB 0..255 as given in the JSON; the renderer works on their linear values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "icv/geometry/calibration.hpp"
#include "icv/geometry/kinematics.hpp"

namespace icv::sim {

using Vec3 = Eigen::Vector3d;

struct Rgb {
  double r = 0, g = 0, b = 0;  // sRGB, 0..255
};

enum class Kind { box, cylinder, ball };
enum class Texture { plain, stripes, checker, dots, noise, wood };

const char* to_string(Kind kind);
const char* to_string(Texture texture);

// A position at a frame; between keyframes an object moves in a straight line, before the first
// and after the last it stays put.
struct PathKey {
  int frame = 0;
  Vec3 centre = Vec3::Zero();
};

struct Object {
  std::string name;  // unique; names the mask folders and the truth records
  Kind kind = Kind::ball;
  Vec3 centre = Vec3::Zero();  // centre of the solid (not of its footprint), root frame
  double yaw_deg = 0.0;        // about the vertical axis (boxes, and textures of the others)
  Vec3 size = Vec3::Zero();    // box: full extents along its own x, y, z
  double radius = 0.0;         // cylinder, ball
  double height = 0.0;         // cylinder
  Rgb colour;
  Rgb accent{255, 255, 255};  // the texture's second colour
  Texture texture = Texture::plain;
  double texture_period = 0.02;  // metres
  std::vector<PathKey> path;     // optional motion; empty: always at `centre`

  // Half the height of the solid: how far its centre sits above a surface it stands on.
  double half_height() const;
  // Radius of a sphere around `centre` holding the whole solid.
  double bounding_radius() const;
  // Radius of a vertical cylinder around `centre` holding its footprint.
  double footprint_radius() const;
  Vec3 centre_at(int frame) const;
};

struct Table {
  double height = -0.05;  // z of the top surface
  double thickness = 0.03;
  std::array<double, 2> x{-0.85, -0.15};  // extent of the top, root frame
  std::array<double, 2> y{-0.55, 0.55};
  Rgb colour{172, 128, 88};
  Rgb accent{128, 88, 56};
  Texture texture = Texture::wood;
  double texture_period = 0.04;
};

// The light at a time: intensity (1 = the colours as given, under the sun's direction) and colour
// temperature in kelvin (6500 = white).
struct LightKey {
  double t = 0.0;  // seconds from the first frame
  double intensity = 1.0;
  double kelvin = 6500.0;
};

struct Light {
  double azimuth_deg = 150.0;   // where the light comes from, about z from the root's +x
  double elevation_deg = 55.0;  // above the horizon
  double ambient = 0.4;         // share of light that reaches every surface
  bool shadows = true;
  std::vector<LightKey> keys{{0.0, 1.0, 6500.0}};  // interpolated linearly, held beyond the ends

  LightKey at(double t) const;
  Vec3 direction() const;  // unit vector towards the light
};

// Joint values in degrees, in the iCub's state port order: head = neck pitch, roll, yaw, eyes
// tilt, version, vergence; torso = yaw, roll, pitch.
struct Joints {
  Eigen::Matrix<double, 6, 1> head = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d torso = Eigen::Vector3d::Zero();
};

struct JointRange {
  double min = 0.0, max = 0.0;
};

// How the robot moves. random: a pose drawn uniformly from the ranges every `keyframe_every`
// frames, joints interpolated linearly between draws; scripted: the keyframes, interpolated.
struct Motion {
  enum class Mode { random, scripted } mode = Mode::random;
  std::array<JointRange, 6> head{{{-35, -12}, {-4, 4}, {-15, 15}, {-20, 0}, {-12, 12}, {2, 20}}};
  std::array<JointRange, 3> torso{{{-10, 10}, {-4, 4}, {0, 15}}};
  int keyframe_every = 1;
  struct Key {
    int frame = 0;
    Joints joints;
  };
  std::vector<Key> keys;  // scripted
};

// What the recording reports differs from the truth by these (the truth keeps the exact values).
struct Noise {
  double pixel_sigma = 0.0;                 // Gaussian, 8-bit units, per channel and pixel
  double encoder_sigma_deg = 0.0;           // Gaussian, per joint and reading
  std::array<double, 6> head_offset_deg{};  // reported = true + offset (+ noise)
  std::array<double, 3> torso_offset_deg{};
};

// The iCub simulator's cameras: fx = fy = 257.34, centre (160, 120), 320x240, no distortion.
geometry::StereoCalibration simulator_cameras();

struct Scene {
  geometry::HeadVersion head_version = geometry::HeadVersion::v2;  // as icv-run assumes
  geometry::StereoCalibration cameras = simulator_cameras();       // both at one resolution: the images'
  double fps = 30.0;
  double start_time = 1700000000.0;  // stamp of frame 0, epoch seconds
  int antialias = 1;                 // samples per pixel side (colour only; masks use the centre)
  Table table;
  Light light;
  std::vector<Object> objects;
  Motion motion;
  Noise noise;

  int width() const { return cameras.left.width(); }
  int height() const { return cameras.left.height(); }
  const Object* find(const std::string& name) const;
};

inline constexpr int kMaxObjects = 32;

// A scene from its JSON; `name` (the file) prefixes messages and relative calibration paths are
// resolved against `base_dir`. Missing fields take the defaults above. Throws icv::InputError
// naming the file and the field for an unknown kind or texture, a bad value, a duplicate name,
// joints outside their limits, or too many objects.
Scene scene_from_json(const nlohmann::json& j, const std::string& name,
                      const std::filesystem::path& base_dir = {});
// A scene file; `what` (where the name came from, "--scene" say) goes before it in messages.
Scene read_scene(const std::filesystem::path& file, const std::string& what = "");
// The whole scene, cameras included, so that reading it back gives the same scene.
nlohmann::json scene_to_json(const Scene& scene);

// A table with `count` objects (1..12) of distinct colours, kinds, sizes and textures, placed on
// the table without touching, in reach of the eyes; a light that changes every few seconds.
Scene random_scene(int count, std::uint64_t seed);

// Checks what JSON reading cannot: unique names, positive sizes, joint ranges within the limits,
// cameras of one size. Throws icv::InputError prefixed with `name`.
void validate(const Scene& scene, const std::string& name);

}  // namespace icv::sim
