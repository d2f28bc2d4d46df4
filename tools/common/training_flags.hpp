// The dataset flags shared by cgpip-evolve and cgpip-prune: --train, --dataset, --max-side.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cgpip/dataset.hpp"
#include "cgpip/provenance.hpp"

namespace icv_tools {

struct TrainingFlags {
  std::vector<std::string> train;
  std::string dataset;
  int max_side = 320;

  void add_to(CLI::App& app) {
    app.add_option(
        "--train", train,
        "A training pair IMAGE:MASK (repeatable); mask 0 background, 255 object, other values don't care");
    app.add_option("--dataset", dataset,
                   "A dataset manifest (JSON, docs/dataset-manifest.md); its training pairs are used");
    app.add_option(
           "--max-side", max_side,
           "Shrink images whose longer side exceeds PX to that size (0: native size); recorded in the genome")
        ->check(CLI::Range(0, 100000));
  }

  // The pairs to train on. Throws InputError when there are none or both kinds were given.
  std::vector<cgpip::PairPath> pairs() const {
    if (!train.empty() && !dataset.empty())
      throw cgpip::InputError("give either --train or --dataset, not both");
    if (train.empty() && dataset.empty())
      throw cgpip::InputError("no training data: give --train IMAGE:MASK or --dataset MANIFEST");
    std::vector<cgpip::PairPath> out;
    if (!dataset.empty()) return cgpip::load_manifest(dataset).train;
    for (const auto& t : train) out.push_back(cgpip::parse_pair_argument(t));
    return out;
  }

  // Loads and checks the training images at the working scale.
  std::vector<cgpip::LabelledImage> load() const {
    auto images = cgpip::load_pairs(pairs(), max_side);
    cgpip::require_both_classes(images, dataset.empty() ? std::string("--train") : "'" + dataset + "'");
    return images;
  }

  // The training set for the genome's provenance (`images`: loaded by load()).
  cgpip::TrainingRecord record(const std::vector<cgpip::LabelledImage>& images) const {
    return cgpip::TrainingRecord::describe(pairs(), images, max_side, dataset);
  }
};

}  // namespace icv_tools
