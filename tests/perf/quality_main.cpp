// cgpip-quality: the quality benchmark. For each dataset manifest, evolve on its training pairs
// under a budget and report training MCC, the MCC pooled over its test pairs and, with held-out
// pixels, their estimate; optionally the test MCC of the champion along the run (how much more
// search helps or overfits) and the baselines trained on the same pairs.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cgpip/baselines.hpp"
#include "cgpip/committee.hpp"
#include "cgpip/estimate.hpp"
#include "cgpip/evaluate.hpp"
#include "common/cli.hpp"

namespace {

double test_mcc(const cgpip::LoadedGenome& genome, const std::vector<cgpip::LabelledImage>& images) {
  cgpip::Counts counts;
  for (const auto& li : images) counts += cgpip::count_binary(cgpip::apply_filter(genome, li.image), li.mask);
  return cgpip::mcc(counts);
}

// 1000, 2000, 5000, 10000, 20000, ...
std::int64_t following_mark(std::int64_t mark) {
  std::int64_t decade = 1;
  while (decade * 10 <= mark) decade *= 10;
  return mark / decade == 2 ? mark / 2 * 5 : mark * 2;
}

cgpip::LoadedGenome single(const cgpip::CommitteeMember& m, int max_side) {
  cgpip::LoadedGenome g;
  g.genome = m.genome;
  g.mcc = m.mcc;
  g.max_side = max_side;
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Quality benchmark: evolve per dataset, score the held-out test pairs."};
  std::vector<std::string> datasets;
  cgpip::EvolveConfig config;
  cgpip::AugmentConfig augment;
  cgpip::HoldoutConfig holdout = cgpip::kDefaultHoldout;
  std::string pooling = cgpip::to_string(cgpip::kDefaultPooling);
  int max_side = 320;
  double seconds = 60;
  bool json = false, no_parsimony = false, curve = false, baselines = false;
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
  app.add_option("--pooling", pooling, "pooled, mean or min: how per-image counts become the fitness");
  app.add_option("--holdout", holdout.share, "Share of tiles held out to choose the result on (0: none)");
  app.add_option("--holdout-tile", holdout.tile, "Held-out tile size in pixels");
  app.add_flag("--select-on-heldout", config.select_on_heldout,
               "Choose the champion best on the held-out pixels");
  app.add_option("--patience", config.patience, "Stop after N syncs without a better held-out score");
  app.add_flag("--no-parsimony", no_parsimony, "Disable the preference for shorter programs");
  app.add_option("--islands", config.islands, "Islands");
  app.add_option("--offspring", config.offspring, "Offspring of each island's 1+lambda strategy");
  app.add_option("--sync-interval", config.sync_interval, "Generations between synchronisations");
  app.add_option("--mutation-rate", config.mutation_rate, "Share of the genes redrawn in an offspring");
  app.add_option("--nodes", config.nodes, "Nodes of a genome");
  app.add_flag("--curve", curve, "Also score the champion at 1k, 2k, 5k, 10k, 20k, 50k ... evaluations");
  app.add_flag("--baselines", baselines, "Also train and score Otsu, channel box and the random forest");
  app.add_flag("--json", json, "JSON lines output");
  int committee = 0;
  std::string shape = cgpip::to_string(cgpip::kDefaultShapeMode);
  app.add_option("--shape", shape, "auto or off: the shape step after the threshold (cgpip-evolve --shape)");
  double leave_one_out = cgpip::kDefaultLeaveOneOutShare;
  app.add_option("--leave-one-out", leave_one_out,
                 "Share of the budget for the estimate's leave-one-image-out runs (cgpip-evolve's flag)");
  app.add_option("--committee", committee, "Also evolve a committee of K with the same budget, shared");

  return icv_tools::run_tool("cgpip-quality", app, argc, argv, [&]() -> int {
    config.parsimony = !no_parsimony;
    config.time_budget = max_evals >= 0 ? 0.0 : seconds;
    config.max_evals = max_evals;
    const cgpip::Pooling pool = cgpip::pooling_from_string(pooling, "--pooling");
    const cgpip::ShapeMode shape_mode = cgpip::shape_mode_from_string(shape, "--shape");
    for (const auto& file : datasets) {
      const cgpip::Manifest m = cgpip::load_manifest(file);
      const auto train = cgpip::load_pairs(m.train, max_side);
      const auto test = cgpip::load_pairs(m.test, max_side);
      if (baselines) {
        nlohmann::json r = {{"dataset", m.name}, {"baselines", nlohmann::json::object()}};
        for (const auto& b : cgpip::run_baselines(train, test)) r["baselines"][b.name] = b.test_mcc;
        std::cout << r.dump() << std::endl;
      }
      for (const auto seed : seeds) {
        config.seed = seed;
        const cgpip::TrainingSet set = cgpip::make_training_set(train, augment, seed, holdout, pool);
        const cgpip::LeaveOneOutPlan plan = cgpip::plan_leave_one_out(train, leave_one_out);
        cgpip::Evolution evolution(set, plan.main_config(config));
        // The champion whenever the evaluation count passes a mark of 1, 2, 5 x 10^k.
        std::vector<std::pair<std::int64_t, cgpip::LoadedGenome>> marks;
        std::int64_t next_mark = 1000;
        evolution.run([&](const cgpip::SyncRecord& r) {
          if (!curve) return;
          while (r.evaluations >= next_mark) {
            marks.push_back(
                {next_mark, single({evolution.champion(), evolution.champion_evaluation().mcc}, max_side)});
            next_mark = following_mark(next_mark);
          }
        });
        const cgpip::Evaluation& chosen = evolution.best_evaluation();
        const cgpip::LoadedGenome plain = single({evolution.best(), chosen.mcc}, max_side);
        cgpip::LoadedGenome genome = plain;
        if (shape_mode == cgpip::ShapeMode::kAuto) cgpip::choose_shape(genome, set);
        const cgpip::LoadedGenome champion =
            single({evolution.champion(), evolution.champion_evaluation().mcc}, max_side);
        nlohmann::json r = {{"dataset", m.name},
                            {"seed", seed},
                            {"train_mcc", chosen.mcc},
                            {"test_mcc", test_mcc(genome, test)},
                            {"shape", genome.shape.has_value()},
                            {"test_mcc_without_shape", test_mcc(plain, test)},
                            {"evaluations", evolution.stats().evaluations},
                            {"seconds", evolution.stats().wall_seconds},
                            {"active_nodes", chosen.active_nodes},
                            {"augment", augment.copies},
                            {"scale_jitter", augment.scale_jitter},
                            {"pooling", pooling},
                            {"holdout", holdout.share},
                            {"parsimony", config.parsimony}};
        if (set.has_validation()) {
          r["validation_mcc"] = chosen.validation_mcc;
          r["chosen_at"] = evolution.chosen_at_evaluations();
          r["champion_test_mcc"] = test_mcc(champion, test);
          r["champion_train_mcc"] = evolution.champion_evaluation().mcc;
        }
        // The estimate as cgpip-evolve makes it: the result's score on its held-out tiles (its shape
        // step included) and the leave-one-image-out runs.
        cgpip::GeneralisationEstimate estimate;
        if (set.has_validation()) estimate.tiles_mcc = cgpip::heldout_score(genome, set);
        const cgpip::TrainingRecipe recipe{augment, holdout, pool, {.shape = shape_mode}, max_side};
        estimate.left_out = cgpip::leave_one_image_out(train, recipe, plan, config);
        if (estimate.mcc()) r["estimate"] = estimate.to_json(train);
        if (!estimate.left_out.empty()) {
          // Experiment: the result and the filters evolved without one image each, by majority vote.
          cgpip::Counts voted;
          for (const auto& li : test) {
            cv::Mat votes = cgpip::apply_filter(genome, li.image) / 255;
            for (const auto& l : estimate.left_out) votes += cgpip::apply_filter(l.filter, li.image) / 255;
            const int members = 1 + static_cast<int>(estimate.left_out.size());
            voted += cgpip::count_binary((votes > members / 2), li.mask);
          }
          r["vote_test_mcc"] = cgpip::mcc(voted);
          nlohmann::json each = nlohmann::json::array();
          for (const auto& l : estimate.left_out) each.push_back(test_mcc(l.filter, test));
          r["left_out_test_mcc"] = each;
        }
        if (committee > 0) {
          // The committee as cgpip-evolve --committee K evolves it (budget shared), and each of its
          // members alone, with every number of votes.
          cgpip::CommitteeEvolution members(set, config, {.members = committee, .shape = shape_mode});
          members.run(nullptr);
          cgpip::LoadedGenome filter = members.result(max_side);
          nlohmann::json by_votes = nlohmann::json::array(), singles = nlohmann::json::array();
          for (int needed = 1; needed <= filter.members(); ++needed) {
            filter.votes = needed;
            by_votes.push_back(test_mcc(filter, test));
          }
          for (int k = 0; k < filter.members(); ++k)
            singles.push_back(test_mcc(single(filter.member(k), max_side), test));
          r["committee_test_mcc"] = by_votes;
          r["member_test_mcc"] = singles;
        }
        if (curve) {
          nlohmann::json c = nlohmann::json::array();
          for (const auto& [evals, g] : marks) c.push_back({evals, test_mcc(g, test)});
          r["curve"] = c;
        }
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
