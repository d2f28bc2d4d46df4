// cgpip-apply: run an evolved genome on images and write their masks (and overlays).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "cgpip/evaluate.hpp"
#include "cgpip/overlay.hpp"
#include "common/cli.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"Apply an evolved filter (genome JSON) to images: writes 0/255 masks, optionally overlays."};
  std::string genome_file, out_dir;
  std::vector<std::string> images;
  bool overlay = false, json = false;
  int max_side = -1;
  app.add_option("genome", genome_file, "The genome (BEST.json from cgpip-evolve)")->required();
  app.add_option("images", images, "Images to run the filter on")->required();
  app.add_option("--out", out_dir, "Folder for the masks (same base name, .png)")->required();
  app.add_flag("--overlay", overlay, "Also write NAME_overlay.png: the image with the detection in red");
  app.add_option("--max-side", max_side, "Override the genome's working scale (0: native size)")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--json", json, "Print one JSON line per image (object pixels, share) on stdout");

  return icv_tools::run_tool("cgpip-apply", app, argc, argv, [&]() -> int {
    cgpip::LoadedGenome genome = cgpip::load_genome(genome_file);
    if (max_side >= 0) genome.max_side = max_side;
    std::set<std::string> stems;
    for (const auto& image : images) {
      if (!stems.insert(fs::path(image).stem().string()).second) {
        throw cgpip::InputError("'" + image +
                                "': another input has the same base name; its mask would be overwritten");
      }
    }
    // Read and run everything first, so that bad input leaves no partial output.
    struct Result {
      fs::path image;
      cv::Mat mask, overlay;
    };
    std::vector<Result> results;
    for (const auto& image : images) {
      const cv::Mat bgr = cgpip::read_image(image);
      Result r{image, cgpip::apply_filter(genome, bgr), {}};
      if (overlay) r.overlay = cgpip::red_overlay(bgr, r.mask);
      results.push_back(std::move(r));
    }
    icv_tools::require_writable_dir(out_dir, "--out");
    for (const auto& r : results) {
      const std::string stem = r.image.stem().string();
      cgpip::write_image_atomically(fs::path(out_dir) / (stem + ".png"), r.mask);
      if (overlay) cgpip::write_image_atomically(fs::path(out_dir) / (stem + "_overlay.png"), r.overlay);
      if (json) {
        const int object = cv::countNonZero(r.mask);
        std::cout << nlohmann::json{{"image", r.image.string()},
                                    {"mask", (fs::path(out_dir) / (stem + ".png")).string()},
                                    {"object_pixels", object},
                                    {"object_share",
                                     static_cast<double>(object) / static_cast<double>(r.mask.total())}}
                         .dump()
                  << "\n";
      }
    }
    return icv_tools::kExitOk;
  });
}
