// icv-make-demo: renders the project's own demo data set, so `make demo` needs no external data.
//
// Each image is a table scene seen by a camera looking down at it: a wood table top in
// perspective, a wall behind, distractor objects (cans, mugs, boxes, a yellow-green ball) and the
// target, a green tea box with a lighter label stripe. Lighting changes between images (brightness,
// colour cast, light direction, directional gradient, vignetting, soft shadows, sensor noise).
// Images 000 and 001 (training) use two typical conditions; the rest (test) use other lighting,
// poses and camera placements. The scene lives in icv/demo/scene, the renderer in icv/demo/render,
// and icv/demo/sample turns a seed into an image and its exact mask (datasets/demo, the icv_demo
// library); this file only parses flags and writes files.
//
// Everything random comes from icv::Rng (xoshiro256**, with its own mapping to numbers rather
// than std distributions, which differ between standard libraries), so a seed gives the same
// bytes from run to run.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <system_error>

#include "common/cli.hpp"
#include "icv/base/error.hpp"
#include "icv/base/files.hpp"
#include "icv/demo/sample.hpp"

namespace fs = std::filesystem;

namespace {

std::string numbered(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%03d.png", i);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Renders the demo data set (a green tea box on a table) with exact masks"};
  std::string out_dir;
  std::uint64_t seed = 1;
  int count = 8, width = 320, height = 240;
  app.add_option("--out", out_dir, "Output folder (images/, masks/, manifest.json)")->required();
  app.add_option("--seed", seed, "Random seed; the same seed gives the same bytes")->capture_default_str();
  app.add_option("--count", count, "Number of images; 000 and 001 train, the rest test")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  app.add_option("--width", width, "Image width")->check(CLI::Range(64, 4096))->capture_default_str();
  app.add_option("--height", height, "Image height")->check(CLI::Range(48, 4096))->capture_default_str();
  return icv_tools::run_tool("icv-make-demo", app, argc, argv, [&]() -> int {
    const fs::path dir(out_dir);
    std::error_code ec;
    fs::create_directories(dir / "images", ec);
    fs::create_directories(dir / "masks", ec);
    if (!fs::is_directory(dir / "images") || !fs::is_directory(dir / "masks")) {
      throw icv::InputError("'" + dir.string() + "': cannot create the output folders");
    }
    const cv::Size size(width, height);
    const icv_demo::Room room = icv_demo::random_room(seed);  // one room for the whole set

    nlohmann::json manifest = {{"format", "cgpip-dataset"},
                               {"version", 1},
                               {"name", "demo-teabox"},
                               {"train", nlohmann::json::array()},
                               {"test", nlohmann::json::array()}};
    for (int i = 0; i < count; ++i) {
      const icv_demo::Sample s = icv_demo::make_sample(seed, room, i, size);
      const std::string name = numbered(i);
      icv::write_image_atomically(dir / "images" / name, s.image);
      icv::write_image_atomically(dir / "masks" / name, s.mask);
      manifest[s.train ? "train" : "test"].push_back(
          {{"image", "images/" + name}, {"mask", "masks/" + name}});
      std::cout << name << "  " << (s.train ? "train" : "test ") << "  " << s.lighting << "\n";
    }
    icv::write_file_atomically(dir / "manifest.json", manifest.dump(2) + "\n");
    std::cout << "wrote " << count << " images to " << (dir / "manifest.json").string() << "\n";
    return icv_tools::kExitOk;
  });
}
