// cgpip-quality: the quality benchmark. For each dataset manifest, evolve on its training pairs
// under a time budget and report training MCC and the MCC pooled over its test pairs.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cgpip/evaluate.hpp"
#include "cgpip/evolve.hpp"
#include "common/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Quality benchmark: evolve per dataset, score the held-out test pairs."};
  std::vector<std::string> datasets;
  cgpip::EvolveConfig config;
  cgpip::AugmentConfig augment;
  int max_side = 320;
  double seconds = 60;
  bool json = false, no_parsimony = false;
  std::int64_t max_evals = -1;
  std::vector<std::uint64_t> seeds{1};
  config.threads = 2;
  app.add_option("--dataset", datasets, "Dataset manifests (repeatable)")->required();
  app.add_option("--seconds", seconds, "Time budget per run");
  app.add_option("--max-evals", max_evals, "Evaluation budget per run instead of time");
  app.add_option("--threads", config.threads, "Threads");
  app.add_option("--seeds", seeds, "Seeds (one run each)");
  app.add_option("--max-side", max_side, "Working scale");
  app.add_option("--augment", augment.copies, "Augmented copies per training image");
  app.add_option("--scale-jitter", augment.scale_jitter, "Scale jitter of the augmented copies");
  app.add_flag("--no-parsimony", no_parsimony, "Disable the preference for shorter programs");
  app.add_flag("--json", json, "JSON lines output");

  return icv_tools::run_tool("cgpip-quality", app, argc, argv, [&]() -> int {
    config.parsimony = !no_parsimony;
    config.time_budget = max_evals >= 0 ? 0.0 : seconds;
    config.max_evals = max_evals;
    for (const auto& file : datasets) {
      const cgpip::Manifest m = cgpip::load_manifest(file);
      const auto train = cgpip::load_pairs(m.train, max_side);
      const auto test = cgpip::load_pairs(m.test, max_side);
      for (const auto seed : seeds) {
        config.seed = seed;
        const cgpip::TrainingSet set = cgpip::make_training_set(train, augment, seed);
        cgpip::Evolution evolution(set, config);
        evolution.run(nullptr);
        cgpip::LoadedGenome genome{evolution.best(), max_side, evolution.best_evaluation().fitness,
                                   evolution.best_evaluation().mcc};
        cgpip::Counts train_counts, test_counts;
        for (const auto& li : train)
          train_counts += cgpip::count_binary(cgpip::apply_filter(genome, li.image), li.mask);
        for (const auto& li : test)
          test_counts += cgpip::count_binary(cgpip::apply_filter(genome, li.image), li.mask);
        const nlohmann::json r = {{"dataset", m.name},
                                  {"seed", seed},
                                  {"train_mcc", cgpip::mcc(train_counts)},
                                  {"test_mcc", cgpip::mcc(test_counts)},
                                  {"evaluations", evolution.stats().evaluations},
                                  {"seconds", evolution.stats().wall_seconds},
                                  {"active_nodes", evolution.best_evaluation().active_nodes},
                                  {"augment", augment.copies},
                                  {"scale_jitter", augment.scale_jitter},
                                  {"parsimony", config.parsimony}};
        if (json) {
          std::cout << r.dump() << std::endl;
        } else {
          std::cout << std::left << std::setw(24) << m.name << " seed " << seed << std::fixed
                    << std::setprecision(3) << "  train MCC " << r["train_mcc"].get<double>() << "  test MCC "
                    << r["test_mcc"].get<double>() << "  evals " << r["evaluations"] << "  nodes "
                    << r["active_nodes"] << std::endl;
        }
      }
    }
    return 0;
  });
}
