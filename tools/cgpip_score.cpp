// cgpip-score: a genome's MCC on labelled images (a dataset's test pairs by default).
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cgpip/evaluate.hpp"
#include "cgpip/overlay.hpp"
#include "common/cli.hpp"

namespace fs = std::filesystem;

namespace {

// The manifest's test (or training) pairs, then the --pair ones.
std::vector<cgpip::PairPath> pairs_to_score(const std::string& dataset, bool train_split,
                                            const std::vector<std::string>& pairs_args) {
  std::vector<cgpip::PairPath> pairs;
  if (!dataset.empty()) {
    const cgpip::Manifest m = cgpip::load_manifest(dataset);
    pairs = train_split ? m.train : m.test;
    if (pairs.empty())
      throw cgpip::InputError("'" + dataset + "': the manifest has no " +
                              (train_split ? "training" : "test") + " pair");
  }
  for (const auto& p : pairs_args) pairs.push_back(cgpip::parse_pair_argument(p));
  if (pairs.empty()) throw cgpip::InputError("nothing to score: give --dataset or --pair IMAGE:MASK");
  return pairs;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Score an evolved filter on labelled images: MCC per image and pooled."};
  std::string genome_file, dataset, overlay_dir;
  std::vector<std::string> pairs_args;
  bool json = false, train_split = false;
  app.add_option("genome", genome_file, "The genome (JSON from cgpip-evolve)")->required();
  app.add_option("--dataset", dataset, "A dataset manifest; its test pairs are scored");
  app.add_flag("--train-split", train_split, "With --dataset: score the training pairs instead");
  app.add_option("--pair", pairs_args, "An IMAGE:MASK pair to score (repeatable)");
  app.add_option("--overlay", overlay_dir, "Write each image with its detection in red to this folder");
  app.add_flag("--json", json, "Print the result as JSON");

  return icv_tools::run_tool("cgpip-score", app, argc, argv, [&]() -> int {
    const cgpip::LoadedGenome genome = cgpip::load_genome(genome_file);
    const std::vector<cgpip::PairPath> pairs = pairs_to_score(dataset, train_split, pairs_args);
    const auto images = cgpip::load_pairs(pairs, 0);  // scored at their own size, as a user sees them
    if (!overlay_dir.empty()) icv_tools::require_writable_dir(overlay_dir, "--overlay");

    cgpip::Counts pooled;
    nlohmann::json per_image = nlohmann::json::array();
    for (const auto& li : images) {
      const cv::Mat mask = cgpip::apply_filter(genome, li.image);
      const cgpip::Counts c = cgpip::count_binary(mask, li.mask);
      pooled += c;
      per_image.push_back({{"image", li.name},
                           {"mcc", cgpip::mcc(c)},
                           {"tp", c.tp},
                           {"fp", c.fp},
                           {"tn", c.tn},
                           {"fn", c.fn}});
      if (!overlay_dir.empty()) {
        const cv::Mat overlay = cgpip::red_overlay(li.image, mask);
        cgpip::write_image_atomically(
            fs::path(overlay_dir) / (fs::path(li.name).stem().string() + "_overlay.png"), overlay);
      }
    }
    const double pooled_mcc = cgpip::mcc(pooled);
    if (json) {
      std::cout << nlohmann::json{{"genome", genome_file}, {"pooled_mcc", pooled_mcc}, {"images", per_image}}
                       .dump(2)
                << "\n";
    } else {
      for (const auto& r : per_image) {
        std::cout << std::left << std::setw(60) << r["image"].get<std::string>() << " MCC " << std::fixed
                  << std::setprecision(4) << r["mcc"].get<double>() << "\n";
      }
      std::cout << "pooled MCC over " << images.size() << " images: " << std::fixed << std::setprecision(4)
                << pooled_mcc << "\n";
    }
    return icv_tools::kExitOk;
  });
}
