// cgpip-prune: the smallest genome with the same training masks (or a fitness within a tolerance).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cgpip/evaluate.hpp"
#include "common/cli.hpp"
#include "common/training_flags.hpp"
#include "icv/codegen/prune.hpp"

namespace {

std::string ms_text(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", ms);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Prune a genome: drop inactive nodes, then bypass nodes and merge duplicate subgraphs that do not "
      "change the training masks."};
  std::string genome_file, out_file;
  double tolerance = -1.0;
  bool json = false;
  icv_tools::TrainingFlags flags;
  app.add_option("genome", genome_file, "The genome to prune (JSON)")->required();
  flags.add_to(app);
  app.add_option("--tolerance", tolerance,
                 "Also accept changes that worsen the training fitness (1 - |MCC|) by at most F")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--out", out_file, "Where to write the pruned genome (JSON)")->required();
  app.add_flag("--json", json, "Print a JSON summary on stdout");

  return icv_tools::run_tool("cgpip-prune", app, argc, argv, [&]() -> int {
    cgpip::LoadedGenome genome = cgpip::load_genome(genome_file);
    nlohmann::json document = cgpip::read_json_file(genome_file);
    // The masks are compared at the scale the filter runs at.
    if (app.count("--max-side") == 0) {
      flags.max_side = genome.max_side;
    } else if (flags.max_side != genome.max_side) {
      throw cgpip::InputError("--max-side " + std::to_string(flags.max_side) +
                              " differs from the genome's working scale " + std::to_string(genome.max_side) +
                              " (a filter runs at the scale it was evolved at)");
    }
    icv_tools::require_writable_file(out_file, "--out");
    const auto images = flags.load();
    const cgpip::TrainingSet set = cgpip::make_training_set(images, cgpip::AugmentConfig{}, 0);

    icv::codegen::PruneOptions options;
    options.tolerance = tolerance;
    const auto result = icv::codegen::prune_filter(genome, set, options);
    const auto& r = result.members.front();
    const cgpip::LoadedGenome& pruned = result.filter;
    std::vector<cv::Mat> frames;
    for (const auto& li : images) frames.push_back(li.image);
    const double ms_before = icv::codegen::median_ms_per_frame(genome, frames, 5);
    const double ms_after = icv::codegen::median_ms_per_frame(pruned, frames, 5);

    cgpip::GenomeInfo info;
    info.max_side = genome.max_side;
    info.fitness = pruned.fitness;
    info.mcc = pruned.mcc;
    const nlohmann::json fresh = cgpip::genome_to_json(pruned.genome, info);
    for (const char* key : {"nodes", "output", "threshold", "fitness", "mcc", "inverted", "active_nodes"})
      document[key] = fresh[key];
    cgpip::add_committee_json(document, pruned);
    cgpip::add_shape_json(document, pruned);
    int tried = 0, accepted = 0, passes = 0;
    double fitness_before = r.fitness_before, fitness_after = r.fitness_after;
    for (const auto& m : result.members) {
      tried += m.tried;
      accepted += m.accepted;
      passes = std::max(passes, m.passes);
    }
    if (genome.is_committee()) {
      // A committee's fitness is its vote's.
      fitness_before = cgpip::fitness_from_mcc(genome.committee_mcc);
      fitness_after = cgpip::fitness_from_mcc(pruned.committee_mcc);
    }
    nlohmann::json summary = {{"source", genome_file},
                              {"tool", "cgpip-prune"},
                              {"version", cgpip::kVersion},
                              {"created", cgpip::utc_timestamp()},
                              {"mode", tolerance < 0 ? "identical masks" : "tolerance"},
                              {"tolerance", tolerance < 0 ? 0.0 : tolerance},
                              {"training", flags.record(images).to_json()},
                              {"nodes_before", genome.genome.nodes.size()},
                              {"members", genome.members()},
                              {"active_nodes_before", result.active_before},
                              {"active_nodes_after", result.active_after},
                              {"changes_tried", tried},
                              {"changes_kept", accepted},
                              {"passes", passes},
                              {"masks_identical", result.masks_identical},
                              {"fitness_before", fitness_before},
                              {"fitness_after", fitness_after},
                              {"ms_per_frame_before", ms_before},
                              {"ms_per_frame_after", ms_after},
                              {"frame_size", {frames.front().cols, frames.front().rows}}};
    document["pruned"] = summary;
    // The result must read back as a valid genome before it is written.
    (void)cgpip::genome_from_json(document, out_file);
    cgpip::write_file_atomically(out_file, document.dump(2) + "\n");

    std::cerr << "cgpip-prune: active nodes " << result.active_before << " -> " << result.active_after << " ("
              << accepted << " of " << tried << " changes kept, " << passes << " passes)\n"
              << "cgpip-prune: " << ms_text(ms_before) << " -> " << ms_text(ms_after) << " ms per "
              << frames.front().cols << "x" << frames.front().rows << " frame (median, interpreted)\n"
              << "cgpip-prune: training fitness " << fitness_before << " -> " << fitness_after
              << (result.masks_identical ? " (masks identical)" : "") << "\n";
    if (json) std::cout << summary.dump() << "\n";
    return icv_tools::kExitOk;
  });
}
