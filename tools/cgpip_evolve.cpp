// cgpip-evolve: evolve an image filter from labelled images with CGP-IP.
#include <csignal>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cgpip/committee.hpp"
#include "cgpip/estimate.hpp"
#include "cgpip/functions.hpp"
#include "common/cli.hpp"
#include "common/mpi_option.hpp"
#include "common/training_flags.hpp"
#include "icv/base/interrupt.hpp"

namespace {

std::string uses_text(std::uint8_t uses) {
  std::string s;
  const auto add = [&](std::uint8_t flag, const char* name) {
    if (uses & flag) s += (s.empty() ? "" : ",") + std::string(name);
  };
  add(cgpip::kUsesP0, "p0");
  add(cgpip::kUsesP1, "p1");
  add(cgpip::kUsesP2, "p2");
  add(cgpip::kUsesGaborFreq, "gabor_frequency");
  add(cgpip::kUsesGaborOrient, "gabor_orientation");
  return s.empty() ? "-" : s;
}

int list_functions(bool json) {
  const auto table = cgpip::function_table();
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& f : table) {
      out.push_back({{"name", f.name},
                     {"arity", f.arity},
                     {"genes", uses_text(f.uses)},
                     {"method", f.method},
                     {"doc", f.doc}});
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& f : table) {
    std::cout << std::left << std::setw(20) << f.name << " " << f.arity << "  " << std::setw(34)
              << uses_text(f.uses) << " " << f.doc << "\n";
  }
  return 0;
}

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}
  void update(int member, const cgpip::SyncRecord& r, const cgpip::EvolveConfig& c, int members) {
    if (!enabled_) return;
    const double evals = static_cast<double>(r.evaluations), elapsed = r.elapsed;  // the run's totals
    const double rate = elapsed > 0 ? evals / elapsed : 0.0;
    std::ostringstream s;
    s << "\r";
    if (members > 1) s << "member " << member + 1 << "/" << members << "  ";
    s << r.evaluations << " evals  best MCC " << std::fixed << std::setprecision(4) << r.best_mcc;
    if (r.has_validation) s << "  held-out MCC " << r.chosen_validation_mcc;
    s << "  " << std::setprecision(0) << rate << " evals/s";
    if (c.time_budget > 0) s << "  " << std::max(0.0, c.time_budget - elapsed) << " s left";
    if (c.max_evals >= 0 && rate > 0)
      s << "  " << std::max(0.0, (static_cast<double>(c.max_evals) - evals) / rate) << " s to budget";
    s << "   ";
    std::cerr << s.str() << std::flush;
    shown_ = true;
  }
  // A leave-one-image-out run of the estimate.
  void update_left_out(int k, int runs, const cgpip::SyncRecord& r) {
    if (!enabled_) return;
    std::ostringstream s;
    s << "\restimate: image " << k + 1 << "/" << runs << " left out  " << r.evaluations << " evals  best MCC "
      << std::fixed << std::setprecision(4) << r.best_mcc << "   ";
    std::cerr << s.str() << std::flush;
    shown_ = true;
  }
  // Ends the progress line so that what follows starts on a line of its own.
  void finish() {
    if (shown_) std::cerr << "\n";
    shown_ = false;
  }
  ~ProgressLine() { finish(); }

 private:
  bool enabled_;
  bool shown_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  icv_tools::MpiOption mpi(argc, argv);
  CLI::App app{"Evolve an image filter that finds an object, from labelled images (CGP-IP)."};
  mpi.add_to(app);
  icv_tools::TrainingFlags training;
  training.add_to(app);
  cgpip::EvolveConfig config;
  cgpip::AugmentConfig augment;
  cgpip::HoldoutConfig holdout = cgpip::kDefaultHoldout;
  cgpip::CommitteeConfig committee;
  std::string pooling = cgpip::to_string(cgpip::kDefaultPooling);
  std::string shape = cgpip::to_string(cgpip::kDefaultShapeMode);
  std::string out_file, log_file, stats_file, checkpoint_file, resume_file;
  bool quiet = false, list = false, list_json = false, no_parsimony = false;
  std::int64_t max_evals = -1;
  double time_budget = -1;
  double leave_one_out = cgpip::kDefaultLeaveOneOutShare;

  app.add_option("--out", out_file, "Where to write the best genome (JSON)");
  app.add_option("--max-evals", max_evals, "Stop after N evaluations (the initial parents included)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-budget", time_budget, "Stop after SECONDS (default 60 when no --max-evals is given)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--target-fitness", config.target_fitness, "Stop once the best fitness 1-|MCC| is at most F")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", config.seed, "Random seed; the same seed gives the same genome for any --threads");
  app.add_option("--threads", config.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--nodes", config.nodes, "Nodes per genome")->check(CLI::Range(1, 10000));
  app.add_option("--islands", config.islands, "Islands")->check(CLI::Range(1, 1024));
  app.add_option("--offspring", config.offspring,
                 "Offspring per island and generation (the lambda of 1+lambda)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--mutation-rate", config.mutation_rate, "Share of all genes mutated in an offspring")
      ->check(CLI::Range(1e-9, 1.0));
  app.add_option("--sync-interval", config.sync_interval, "Generations between island synchronisations")
      ->check(CLI::Range(1, 1000000));
  app.add_flag("--no-parsimony", no_parsimony, "Do not prefer the shorter program among equally fit ones");
  app.add_option("--augment", augment.copies, "Photometrically augmented copies of each training image")
      ->check(CLI::Range(0, 64));
  app.add_option("--augment-brightness", augment.brightness, "Brightness shift, share of 255 (+-)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--augment-contrast", augment.contrast, "Contrast gain range (1 +- C)")
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--augment-gamma", augment.gamma, "Gamma range, exp(+-G)")->check(CLI::Range(0.0, 3.0));
  app.add_option("--augment-colour", augment.colour, "Per-channel colour gain range (1 +- C)")
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--augment-noise", augment.noise, "Sensor noise sigma in grey levels")
      ->check(CLI::Range(0.0, 128.0));
  app.add_option("--scale-jitter", augment.scale_jitter, "Augmented copies are also resized by 1 +- S")
      ->check(CLI::Range(0.0, 0.9));
  app.add_option(
         "--pooling", pooling,
         "How the training images' pixel counts become the fitness: pooled (one MCC over all pixels), "
         "mean (the mean of the images' MCCs) or min (the worst image's MCC)")
      ->capture_default_str();
  app.add_option("--holdout", holdout.share,
                 "Share of each training image held out in tiles, kept out of the fitness (0: none); the "
                 "filter's MCC on them is the estimate of its MCC on other frames")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  app.add_option("--holdout-tile", holdout.tile, "Side of a held-out tile in pixels at the working scale")
      ->check(CLI::Range(4, 4096))
      ->capture_default_str();
  app.add_flag("--select-on-heldout", config.select_on_heldout,
               "With --holdout: the result is the synchronisation champion best on the held-out pixels "
               "(early stopping), not the last one");
  app.add_option("--patience", config.patience,
                 "With --select-on-heldout: stop after N synchronisations without a better held-out score "
                 "(0: never)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--committee", committee.members,
                 "Evolve N filters apart (their own seeds, the budget shared) and combine them by vote; "
                 "1: a single filter")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--votes", committee.votes,
                 "With --committee: the members that must agree for a pixel to be object (0: more than half)")
      ->check(CLI::Range(0, 64));
  app.add_option("--shape", shape,
                 "auto: keep only the blobs of the object's size in the training masks (a quarter of the "
                 "smallest to twice the largest) when that raises the training score; off: every blob")
      ->capture_default_str();
  app.add_option("--leave-one-out", leave_one_out,
                 "Share of the budget spent on the estimate's leave-one-image-out runs: a filter evolved "
                 "on the other training images, scored on the one left out (0: none; needs 2+ images)")
      ->check(CLI::Range(0.0, cgpip::kMaxLeaveOneOutShare))
      ->capture_default_str();
  app.add_option("--log", log_file, "Write one JSON line per synchronisation to FILE");
  app.add_option("--stats", stats_file, "Write run statistics (JSON) to FILE at the end");
  app.add_option("--checkpoint", checkpoint_file,
                 "Write the search state to FILE (atomically) at every synchronisation");
  app.add_option("--resume", resume_file,
                 "Continue the run saved in a checkpoint FILE (same data and search flags)");
  app.add_flag("--quiet,-q", quiet, "No progress line on stderr");
  app.add_flag("--list-functions", list, "Print the function table and exit");
  app.add_flag("--json", list_json, "With --list-functions: print it as JSON");

  return mpi.finish(icv_tools::run_tool("cgpip-evolve", app, argc, argv, [&]() -> int {
    if (list) return list_functions(list_json);
    mpi.require();
    // Only rank 0 writes and speaks; every rank runs the same search.
    const bool writes = mpi.writes();
    quiet = quiet || !writes;
    config.group = mpi.group();
    std::vector<cgpip::LabelledImage> images;
    std::optional<cgpip::TrainingSet> set_storage;
    cgpip::LeaveOneOutPlan plan;
    cgpip::EvolveConfig main_config;
    std::unique_ptr<cgpip::CommitteeEvolution> evolution_storage;
    cgpip::Pooling pool = cgpip::kDefaultPooling;
    // Every rank checks; the first failure is told by rank 0 and all exit 2 before any work.
    mpi.agree([&] {
      if (list_json) throw cgpip::InputError("--json goes with --list-functions");
      if (out_file.empty()) throw cgpip::InputError("--out is required (where to write the best genome)");
      config.parsimony = !no_parsimony;
      pool = cgpip::pooling_from_string(pooling, "--pooling");
      cgpip::validate(holdout);
      committee.shape = cgpip::shape_mode_from_string(shape, "--shape");
      cgpip::validate(committee);
      if (config.select_on_heldout && holdout.share <= 0)
        throw cgpip::InputError("--select-on-heldout needs held-out pixels (--holdout > 0)");
      if (config.patience > 0 && !config.select_on_heldout)
        throw cgpip::InputError("--patience needs --select-on-heldout");
      config.max_evals = max_evals;
      config.time_budget = time_budget >= 0 ? time_budget : (max_evals >= 0 ? 0.0 : 60.0);
      cgpip::validate(config);

      // Everything the user can get wrong is checked before the run starts.
      if (writes) {
        icv_tools::require_writable_file(out_file, "--out");
        if (!log_file.empty()) icv_tools::require_writable_file(log_file, "--log");
        if (!stats_file.empty()) icv_tools::require_writable_file(stats_file, "--stats");
        if (!checkpoint_file.empty()) icv_tools::require_writable_file(checkpoint_file, "--checkpoint");
      }
      images = training.load();
      set_storage.emplace(cgpip::make_training_set(images, augment, config.seed, holdout, pool));
      // The budget is the whole run's: the leave-one-out runs take their share of it.
      plan = cgpip::plan_leave_one_out(images, leave_one_out);
      main_config = plan.main_config(config);
      evolution_storage = std::make_unique<cgpip::CommitteeEvolution>(*set_storage, main_config, committee);
      if (!resume_file.empty())
        evolution_storage->restore(cgpip::read_json_file(resume_file, "--resume"),
                                   "--resume '" + resume_file + "'");
    });
    cgpip::CommitteeEvolution& evolution = *evolution_storage;

    std::ofstream log;
    if (!log_file.empty() && writes) {
      log.open(log_file, resume_file.empty() ? std::ios::trunc : std::ios::app);
      if (!log) throw cgpip::InputError("--log '" + log_file + "': cannot open for writing");
    }
    // mpirun passes Ctrl-C on to the ranks as SIGTERM.
    if (config.group) {
      icv::install_stop_handler({SIGINT, SIGTERM});
    } else {
      icv::install_stop_handler({SIGINT});
    }
    ProgressLine progress(!quiet && icv_tools::stderr_is_terminal());
    const cgpip::StopReason reason = evolution.run(
        [&](int member, const cgpip::SyncRecord& r) {
          if (log.is_open()) {
            nlohmann::json line = {{"generation", r.generation},     {"evaluations", r.evaluations},
                                   {"best_fitness", r.best_fitness}, {"best_mcc", r.best_mcc},
                                   {"active_nodes", r.active_nodes}, {"elapsed", r.elapsed}};
            if (r.has_validation) {
              line["best_heldout_mcc"] = r.best_validation_mcc;
              line["chosen_mcc"] = r.chosen_mcc;
              line["chosen_heldout_mcc"] = r.chosen_validation_mcc;
              line["chosen_at_evaluations"] = r.chosen_evaluations;
            }
            if (committee.members > 1) line["member"] = member;
            log << line.dump() << "\n" << std::flush;
          }
          if (!checkpoint_file.empty() && writes)
            cgpip::write_file_atomically(checkpoint_file, evolution.checkpoint().dump());
          progress.update(member, r, main_config, committee.members);
        },
        &icv::stop_requested());

    const cgpip::LoadedGenome result = evolution.result(training.max_side);
    const cgpip::TrainingRecipe recipe{augment, holdout, pool, committee, training.max_side};
    const cgpip::GeneralisationEstimate generalisation = cgpip::estimate_generalisation(
        evolution, result, images, recipe, plan, config,
        [&](int k, int runs, const cgpip::SyncRecord& r) { progress.update_left_out(k, runs, r); },
        &icv::stop_requested());
    progress.finish();
    const cgpip::Evaluation& best = evolution.first().best_evaluation();
    const cgpip::EvolveStats stats = evolution.stats();
    const nlohmann::json estimate = generalisation.to_json(images);
    nlohmann::json extra = {{"training", training.describe(images)},
                            {"search",
                             {{"nodes", config.nodes},
                              {"islands", config.islands},
                              {"offspring", config.offspring},
                              {"mutation_rate", config.mutation_rate},
                              {"sync_interval", config.sync_interval},
                              {"parsimony", config.parsimony},
                              {"pooling", cgpip::to_string(pool)},
                              {"holdout", holdout.share},
                              {"holdout_tile", holdout.tile},
                              {"select_on_heldout", config.select_on_heldout},
                              {"patience", config.patience},
                              {"committee", committee.members},
                              {"votes", result.votes},
                              {"shape", cgpip::to_string(committee.shape)},
                              {"leave_one_out", leave_one_out},
                              {"stop_reason", cgpip::to_string(reason)},
                              {"generations", evolution.generations()}}},
                            {"augmentation",
                             {{"copies", augment.copies},
                              {"brightness", augment.brightness},
                              {"contrast", augment.contrast},
                              {"gamma", augment.gamma},
                              {"colour", augment.colour},
                              {"noise", augment.noise},
                              {"scale_jitter", augment.scale_jitter}}},
                            {"generalisation", estimate},
                            {"generator", {{"tool", "cgpip-evolve"}, {"version", cgpip::kVersion}}},
                            {"created", cgpip::utc_timestamp()}};
    cgpip::GenomeInfo info;
    info.max_side = training.max_side;
    info.fitness = best.fitness;
    info.mcc = best.mcc;
    info.seed = config.seed;
    info.evaluations = stats.evaluations;
    info.extra = &extra;
    nlohmann::json document = cgpip::genome_to_json(result.genome, info);
    cgpip::add_committee_json(document, result);
    cgpip::add_shape_json(document, result);
    if (writes) cgpip::write_file_atomically(out_file, document.dump(2) + "\n");

    if (!stats_file.empty() && writes) {
      nlohmann::json s = {
          {"evaluations", stats.evaluations},
          {"evaluated", stats.evaluated},
          {"skipped_identical", stats.skipped_identical},
          {"rejected_early", stats.rejected_early},
          {"computed_nodes", stats.computed_nodes},
          {"reused_nodes", stats.reused_nodes},
          {"wall_seconds", stats.wall_seconds},
          {"evaluations_per_second", stats.evaluations_per_second()},
          {"generations", evolution.generations()},
          {"threads", config.threads},
          {"stop_reason", cgpip::to_string(reason)},
          {"best_fitness", best.fitness},
          {"best_mcc", result.training_mcc()},
          {"active_nodes", best.active_nodes},
          {"committee", result.members()},
          {"left_out_evaluations", generalisation.left_out_evaluations()},  // not in "evaluations"
          {"generalisation", estimate}};
      if (const icv::mpi::Session* session = mpi.session()) {
        // Rank 0's side of the synchronisations (docs/benchmarks.md, issue 16).
        const icv::mpi::Traffic t = session->traffic();
        s["mpi"] = {{"ranks", session->size()},
                    {"collectives", t.collectives},
                    {"bytes_sent", t.bytes_sent},
                    {"collective_seconds", t.seconds}};
      }
      cgpip::write_file_atomically(stats_file, s.dump(2) + "\n");
    }
    if (!quiet) {
      std::cerr << "cgpip-evolve: " << cgpip::to_string(reason) << " after " << stats.evaluations
                << " evaluations in " << std::fixed << std::setprecision(1) << stats.wall_seconds << " s ("
                << std::setprecision(0) << stats.evaluations_per_second() << "/s); training MCC "
                << std::setprecision(4) << result.training_mcc();
      if (result.is_committee())
        std::cerr << " (a committee of " << result.members() << ", " << result.votes << " votes needed)";
      else
        std::cerr << ", " << best.active_nodes << " active nodes";
      if (result.shape)
        std::cerr << ", keeping blobs of " << std::setprecision(2) << 100 * result.shape->min_share << "-"
                  << 100 * result.shape->max_share << "% of the image";
      std::cerr << " -> " << out_file << "\n";
      if (const auto e = generalisation.mcc()) {
        std::cerr << "cgpip-evolve: estimated MCC on other frames " << std::setprecision(4) << *e;
        if (generalisation.tiles_mcc && !generalisation.left_out.empty())
          std::cerr << " (the mean of " << *generalisation.tiles_mcc << " on the held-out tiles and "
                    << *generalisation.left_out_mcc() << " with each training image left out)\n";
        else if (generalisation.tiles_mcc)
          std::cerr << " (on the held-out tiles, pixels no member was fitted to)\n";
        else
          std::cerr << " (with each training image left out)\n";
        if (*e < cgpip::kPoorEstimate)
          std::cerr << "cgpip-evolve: warning: estimated MCC under " << cgpip::kPoorEstimate
                    << ", the filter may not find the object in other frames: label another image\n";
      }
    }
    return icv_tools::kExitOk;
  }));
}
