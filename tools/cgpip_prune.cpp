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

struct Flags {
  std::string genome_file, out_file;
  double tolerance = -1.0;
  bool json = false;
  icv_tools::TrainingFlags training;
};

// The pruned genome in place of the source's, the rest of the source's document kept.
void replace_genome(nlohmann::json& document, const cgpip::LoadedGenome& pruned, int max_side) {
  cgpip::GenomeInfo info;
  info.max_side = max_side;
  info.fitness = pruned.fitness;
  info.mcc = pruned.mcc;
  const nlohmann::json fresh = cgpip::genome_to_json(pruned.genome, info);
  for (const char* key : {"nodes", "output", "threshold", "fitness", "mcc", "inverted", "active_nodes"})
    document[key] = fresh[key];
  cgpip::add_committee_json(document, pruned);
  cgpip::add_shape_json(document, pruned);
}

// Timings of the interpreted filter before and after, on the training frames.
struct Timing {
  double ms_before = 0, ms_after = 0;
  cv::Size frame;
};

// The document's "pruned" record (cgpip-emit tells it in the generated code's comment).
nlohmann::json prune_summary(const Flags& f, const std::vector<cgpip::LabelledImage>& images,
                             const cgpip::LoadedGenome& genome, const icv::codegen::PrunedFilter& result,
                             const Timing& t) {
  int tried = 0, accepted = 0, passes = 0;
  double fitness_before = result.members.front().fitness_before,
         fitness_after = result.members.front().fitness_after;
  for (const auto& m : result.members) {
    tried += m.tried;
    accepted += m.accepted;
    passes = std::max(passes, m.passes);
  }
  if (genome.is_committee()) {
    // A committee's fitness is its vote's.
    fitness_before = cgpip::fitness_from_mcc(genome.committee_mcc);
    fitness_after = cgpip::fitness_from_mcc(result.filter.committee_mcc);
  }
  return {{"source", f.genome_file},
          {"tool", "cgpip-prune"},
          {"version", cgpip::kVersion},
          {"created", cgpip::utc_timestamp()},
          {"mode", f.tolerance < 0 ? "identical masks" : "tolerance"},
          {"tolerance", f.tolerance < 0 ? 0.0 : f.tolerance},
          {"training", f.training.record(images).to_json()},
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
          {"ms_per_frame_before", t.ms_before},
          {"ms_per_frame_after", t.ms_after},
          {"frame_size", {t.frame.width, t.frame.height}}};
}

void print_summary(const nlohmann::json& s) {
  std::cerr << "cgpip-prune: active nodes " << s["active_nodes_before"].get<int>() << " -> "
            << s["active_nodes_after"].get<int>() << " (" << s["changes_kept"].get<int>() << " of "
            << s["changes_tried"].get<int>() << " changes kept, " << s["passes"].get<int>() << " passes)\n"
            << "cgpip-prune: " << ms_text(s["ms_per_frame_before"].get<double>()) << " -> "
            << ms_text(s["ms_per_frame_after"].get<double>()) << " ms per " << s["frame_size"][0].get<int>()
            << "x" << s["frame_size"][1].get<int>() << " frame (median, interpreted)\n"
            << "cgpip-prune: training fitness " << s["fitness_before"].get<double>() << " -> "
            << s["fitness_after"].get<double>()
            << (s["masks_identical"].get<bool>() ? " (masks identical)" : "") << "\n";
}

int run(const CLI::App& app, Flags& f) {
  cgpip::LoadedGenome genome = cgpip::load_genome(f.genome_file);
  nlohmann::json document = cgpip::read_json_file(f.genome_file);
  // The masks are compared at the scale the filter runs at.
  if (app.count("--max-side") == 0) {
    f.training.max_side = genome.max_side;
  } else if (f.training.max_side != genome.max_side) {
    throw cgpip::InputError("--max-side " + std::to_string(f.training.max_side) +
                            " differs from the genome's working scale " + std::to_string(genome.max_side) +
                            " (a filter runs at the scale it was evolved at)");
  }
  icv_tools::require_writable_file(f.out_file, "--out");
  const auto images = f.training.load();
  const cgpip::TrainingSet set = cgpip::make_training_set(images, cgpip::AugmentConfig{}, 0);
  icv::codegen::PruneOptions options;
  options.tolerance = f.tolerance;
  const auto result = icv::codegen::prune_filter(genome, set, options);
  std::vector<cv::Mat> frames;
  for (const auto& li : images) frames.push_back(li.image);
  const Timing timing{icv::codegen::median_ms_per_frame(genome, frames, 5),
                      icv::codegen::median_ms_per_frame(result.filter, frames, 5), frames.front().size()};
  replace_genome(document, result.filter, genome.max_side);
  const nlohmann::json summary = prune_summary(f, images, genome, result, timing);
  document["pruned"] = summary;
  // The result must read back as a valid genome before it is written.
  (void)cgpip::genome_from_json(document, f.out_file);
  cgpip::write_file_atomically(f.out_file, document.dump(2) + "\n");
  print_summary(summary);
  if (f.json) std::cout << summary.dump() << "\n";
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Prune a genome: drop inactive nodes, then bypass nodes and merge duplicate subgraphs that do not "
      "change the training masks."};
  Flags f;
  app.add_option("genome", f.genome_file, "The genome to prune (JSON)")->required();
  f.training.add_to(app);
  app.add_option("--tolerance", f.tolerance,
                 "Also accept changes that worsen the training fitness (1 - |MCC|) by at most F")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--out", f.out_file, "Where to write the pruned genome (JSON)")->required();
  app.add_flag("--json", f.json, "Print a JSON summary on stdout");
  return icv_tools::run_tool("cgpip-prune", app, argc, argv, [&] { return run(app, f); });
}
