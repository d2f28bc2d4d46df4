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
#include "cgpip/provenance.hpp"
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

// Every flag's value; the add_*_flags groups below fill it.
struct EvolveFlags {
  icv_tools::TrainingFlags training;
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
};

void add_run_flags(CLI::App& app, EvolveFlags& f) {
  app.add_option("--out", f.out_file, "Where to write the best genome (JSON)");
  app.add_option("--max-evals", f.max_evals, "Stop after N evaluations (the initial parents included)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-budget", f.time_budget,
                 "Stop after SECONDS (default 60 when no --max-evals is given)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--target-fitness", f.config.target_fitness,
                 "Stop once the best fitness 1-|MCC| is at most F")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", f.config.seed,
                 "Random seed; the same seed gives the same genome for any --threads");
  app.add_option("--threads", f.config.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
}

void add_search_flags(CLI::App& app, EvolveFlags& f) {
  cgpip::EvolveConfig& c = f.config;
  app.add_option("--nodes", c.nodes, "Nodes per genome")->check(CLI::Range(1, 10000));
  app.add_option("--islands", c.islands, "Islands")->check(CLI::Range(1, 1024));
  app.add_option("--offspring", c.offspring, "Offspring per island and generation (the lambda of 1+lambda)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--mutation-rate", c.mutation_rate, "Share of all genes mutated in an offspring")
      ->check(CLI::Range(1e-9, 1.0));
  app.add_option("--sync-interval", c.sync_interval, "Generations between island synchronisations")
      ->check(CLI::Range(1, 1000000));
  app.add_flag("--no-parsimony", f.no_parsimony, "Do not prefer the shorter program among equally fit ones");
}

void add_augment_flags(CLI::App& app, cgpip::AugmentConfig& a) {
  app.add_option("--augment", a.copies, "Photometrically augmented copies of each training image")
      ->check(CLI::Range(0, 64));
  app.add_option("--augment-brightness", a.brightness, "Brightness shift, share of 255 (+-)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--augment-contrast", a.contrast, "Contrast gain range (1 +- C)")
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--augment-gamma", a.gamma, "Gamma range, exp(+-G)")->check(CLI::Range(0.0, 3.0));
  app.add_option("--augment-colour", a.colour, "Per-channel colour gain range (1 +- C)")
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--augment-noise", a.noise, "Sensor noise sigma in grey levels")
      ->check(CLI::Range(0.0, 128.0));
  app.add_option("--scale-jitter", a.scale_jitter, "Augmented copies are also resized by 1 +- S")
      ->check(CLI::Range(0.0, 0.9));
}

// The fitness and the held-out pixels it leaves out.
void add_selection_flags(CLI::App& app, EvolveFlags& f) {
  app.add_option(
         "--pooling", f.pooling,
         "How the training images' pixel counts become the fitness: pooled (one MCC over all pixels), "
         "mean (the mean of the images' MCCs) or min (the worst image's MCC)")
      ->capture_default_str();
  app.add_option("--holdout", f.holdout.share,
                 "Share of each training image held out in tiles, kept out of the fitness (0: none); the "
                 "filter's MCC on them is the estimate of its MCC on other frames")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  app.add_option("--holdout-tile", f.holdout.tile, "Side of a held-out tile in pixels at the working scale")
      ->check(CLI::Range(4, 4096))
      ->capture_default_str();
  app.add_flag("--select-on-heldout", f.config.select_on_heldout,
               "With --holdout: the result is the synchronisation champion best on the held-out pixels "
               "(early stopping), not the last one");
  app.add_option("--patience", f.config.patience,
                 "With --select-on-heldout: stop after N synchronisations without a better held-out score "
                 "(0: never)")
      ->check(CLI::Range(0, 1000000));
}

// The committee, the shape step and the leave-one-out estimate.
void add_committee_flags(CLI::App& app, EvolveFlags& f) {
  app.add_option("--committee", f.committee.members,
                 "Evolve N filters apart (their own seeds, the budget shared) and combine them by vote; "
                 "1: a single filter")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--votes", f.committee.votes,
                 "With --committee: the members that must agree for a pixel to be object (0: more than half)")
      ->check(CLI::Range(0, 64));
  app.add_option("--shape", f.shape,
                 "auto: keep only the blobs of the object's size in the training masks (a quarter of the "
                 "smallest to twice the largest) when that raises the training score; off: every blob")
      ->capture_default_str();
  app.add_option("--leave-one-out", f.leave_one_out,
                 "Share of the budget spent on the estimate's leave-one-image-out runs: a filter evolved "
                 "on the other training images, scored on the one left out (0: none; needs 2+ images)")
      ->check(CLI::Range(0.0, cgpip::kMaxLeaveOneOutShare))
      ->capture_default_str();
}

void add_file_flags(CLI::App& app, EvolveFlags& f) {
  app.add_option("--log", f.log_file, "Write one JSON line per synchronisation to FILE");
  app.add_option("--stats", f.stats_file, "Write run statistics (JSON) to FILE at the end");
  app.add_option("--checkpoint", f.checkpoint_file,
                 "Write the search state to FILE (atomically) at every synchronisation");
  app.add_option("--resume", f.resume_file,
                 "Continue the run saved in a checkpoint FILE (same data and search flags)");
  app.add_flag("--quiet,-q", f.quiet, "No progress line on stderr");
  app.add_flag("--list-functions", f.list, "Print the function table and exit");
  app.add_flag("--json", f.list_json, "With --list-functions: print it as JSON");
}

// What the search runs on, made once every flag has been checked.
struct Search {
  std::vector<cgpip::LabelledImage> images;
  std::optional<cgpip::TrainingSet> set;
  cgpip::LeaveOneOutPlan plan;
  cgpip::EvolveConfig main_config;
  cgpip::Pooling pooling = cgpip::kDefaultPooling;
  std::unique_ptr<cgpip::CommitteeEvolution> evolution;
};

// Checks the flags and the output files, loads the images and makes the search: everything the
// user can get wrong fails here, before the run starts.
void prepare(EvolveFlags& f, bool writes, Search& s) {
  if (f.list_json) throw cgpip::InputError("--json goes with --list-functions");
  if (f.out_file.empty()) throw cgpip::InputError("--out is required (where to write the best genome)");
  cgpip::EvolveConfig& config = f.config;
  config.parsimony = !f.no_parsimony;
  s.pooling = cgpip::pooling_from_string(f.pooling, "--pooling");
  cgpip::validate(f.holdout);
  f.committee.shape = cgpip::shape_mode_from_string(f.shape, "--shape");
  cgpip::validate(f.committee);
  if (config.select_on_heldout && f.holdout.share <= 0)
    throw cgpip::InputError("--select-on-heldout needs held-out pixels (--holdout > 0)");
  if (config.patience > 0 && !config.select_on_heldout)
    throw cgpip::InputError("--patience needs --select-on-heldout");
  config.max_evals = f.max_evals;
  config.time_budget = f.time_budget >= 0 ? f.time_budget : (f.max_evals >= 0 ? 0.0 : 60.0);
  cgpip::validate(config);
  if (writes) {
    icv_tools::require_writable_file(f.out_file, "--out");
    if (!f.log_file.empty()) icv_tools::require_writable_file(f.log_file, "--log");
    if (!f.stats_file.empty()) icv_tools::require_writable_file(f.stats_file, "--stats");
    if (!f.checkpoint_file.empty()) icv_tools::require_writable_file(f.checkpoint_file, "--checkpoint");
  }
  s.images = f.training.load();
  s.set.emplace(cgpip::make_training_set(s.images, f.augment, config.seed, f.holdout, s.pooling));
  // The budget is the whole run's: the leave-one-out runs take their share of it.
  s.plan = cgpip::plan_leave_one_out(s.images, f.leave_one_out);
  s.main_config = s.plan.main_config(config);
  s.evolution = std::make_unique<cgpip::CommitteeEvolution>(*s.set, s.main_config, f.committee);
  if (!f.resume_file.empty())
    s.evolution->restore(cgpip::read_json_file(f.resume_file, "--resume"),
                         "--resume '" + f.resume_file + "'");
}

nlohmann::json log_line(const cgpip::SyncRecord& r, int member, bool committee) {
  nlohmann::json line = {{"generation", r.generation},     {"evaluations", r.evaluations},
                         {"best_fitness", r.best_fitness}, {"best_mcc", r.best_mcc},
                         {"active_nodes", r.active_nodes}, {"elapsed", r.elapsed}};
  if (r.has_validation) {
    line["best_heldout_mcc"] = r.best_validation_mcc;
    line["chosen_mcc"] = r.chosen_mcc;
    line["chosen_heldout_mcc"] = r.chosen_validation_mcc;
    line["chosen_at_evaluations"] = r.chosen_evaluations;
  }
  if (committee) line["member"] = member;
  return line;
}

// Runs the search to its end, logging and checkpointing every synchronisation.
cgpip::StopReason run_search(const EvolveFlags& f, const Search& s, bool writes, ProgressLine& progress) {
  std::ofstream log;
  if (!f.log_file.empty() && writes) {
    log.open(f.log_file, f.resume_file.empty() ? std::ios::trunc : std::ios::app);
    if (!log) throw cgpip::InputError("--log '" + f.log_file + "': cannot open for writing");
  }
  // mpirun passes Ctrl-C on to the ranks as SIGTERM.
  if (f.config.group) {
    icv::install_stop_handler({SIGINT, SIGTERM});
  } else {
    icv::install_stop_handler({SIGINT});
  }
  cgpip::CommitteeEvolution& evolution = *s.evolution;
  return evolution.run(
      [&](int member, const cgpip::SyncRecord& r) {
        if (log.is_open()) log << log_line(r, member, f.committee.members > 1).dump() << "\n" << std::flush;
        if (!f.checkpoint_file.empty() && writes)
          cgpip::write_file_atomically(f.checkpoint_file, evolution.checkpoint().dump());
        progress.update(member, r, s.main_config, f.committee.members);
      },
      &icv::stop_requested());
}

// What the run produced, for the genome, the statistics and the summary.
struct Outcome {
  cgpip::StopReason reason;
  cgpip::LoadedGenome result;
  cgpip::GeneralisationEstimate generalisation;
  nlohmann::json estimate;  // generalisation.to_json
};

cgpip::TrainingRecipe recipe_of(const EvolveFlags& f, const Search& s) {
  return {f.augment, f.holdout, s.pooling, f.committee, f.training.max_side};
}

nlohmann::json genome_document(const EvolveFlags& f, const Search& s, const Outcome& o) {
  const cgpip::CommitteeEvolution& evolution = *s.evolution;
  cgpip::GenomeProvenance provenance;
  provenance.training = f.training.record(s.images);
  provenance.search = cgpip::SearchRecord{f.config,        recipe_of(f, s), o.result.votes,
                                          f.leave_one_out, o.reason,        evolution.generations()};
  provenance.generalisation = o.estimate;
  provenance.generator = cgpip::GeneratorRecord{"cgpip-evolve", cgpip::kVersion};
  provenance.created = cgpip::utc_timestamp();
  nlohmann::json extra = provenance.to_json();
  const cgpip::Evaluation& best = evolution.first().best_evaluation();
  cgpip::GenomeInfo info;
  info.max_side = f.training.max_side;
  info.fitness = best.fitness;
  info.mcc = best.mcc;
  info.seed = f.config.seed;
  info.evaluations = evolution.stats().evaluations;
  info.extra = &extra;
  nlohmann::json document = cgpip::genome_to_json(o.result.genome, info);
  cgpip::add_committee_json(document, o.result);
  cgpip::add_shape_json(document, o.result);
  return document;
}

nlohmann::json stats_document(const EvolveFlags& f, const Search& s, const Outcome& o,
                              const icv::mpi::Session* session) {
  const cgpip::CommitteeEvolution& evolution = *s.evolution;
  const cgpip::EvolveStats stats = evolution.stats();
  const cgpip::Evaluation& best = evolution.first().best_evaluation();
  nlohmann::json j = {
      {"evaluations", stats.evaluations},
      {"evaluated", stats.evaluated},
      {"skipped_identical", stats.skipped_identical},
      {"rejected_early", stats.rejected_early},
      {"computed_nodes", stats.computed_nodes},
      {"reused_nodes", stats.reused_nodes},
      {"wall_seconds", stats.wall_seconds},
      {"evaluations_per_second", stats.evaluations_per_second()},
      {"generations", evolution.generations()},
      {"threads", f.config.threads},
      {"stop_reason", cgpip::to_string(o.reason)},
      {"best_fitness", best.fitness},
      {"best_mcc", o.result.training_mcc()},
      {"active_nodes", best.active_nodes},
      {"committee", o.result.members()},
      {"left_out_evaluations", o.generalisation.left_out_evaluations()},  // not in "evaluations"
      {"generalisation", o.estimate}};
  if (session) {
    // Rank 0's side of the synchronisations (docs/benchmarks.md, issue 16).
    const icv::mpi::Traffic t = session->traffic();
    j["mpi"] = {{"ranks", session->size()},
                {"collectives", t.collectives},
                {"bytes_sent", t.bytes_sent},
                {"collective_seconds", t.seconds}};
  }
  return j;
}

void print_summary(const EvolveFlags& f, const Search& s, const Outcome& o) {
  const cgpip::EvolveStats stats = s.evolution->stats();
  const cgpip::LoadedGenome& result = o.result;
  std::cerr << "cgpip-evolve: " << cgpip::to_string(o.reason) << " after " << stats.evaluations
            << " evaluations in " << std::fixed << std::setprecision(1) << stats.wall_seconds << " s ("
            << std::setprecision(0) << stats.evaluations_per_second() << "/s); training MCC "
            << std::setprecision(4) << result.training_mcc();
  if (result.is_committee())
    std::cerr << " (a committee of " << result.members() << ", " << result.votes << " votes needed)";
  else
    std::cerr << ", " << s.evolution->first().best_evaluation().active_nodes << " active nodes";
  if (result.shape)
    std::cerr << ", keeping blobs of " << std::setprecision(2) << 100 * result.shape->min_share << "-"
              << 100 * result.shape->max_share << "% of the image";
  std::cerr << " -> " << f.out_file << "\n";
  const cgpip::GeneralisationEstimate& g = o.generalisation;
  const auto e = g.mcc();
  if (!e) return;
  std::cerr << "cgpip-evolve: estimated MCC on other frames " << std::setprecision(4) << *e;
  if (g.tiles_mcc && !g.left_out.empty())
    std::cerr << " (the mean of " << *g.tiles_mcc << " on the held-out tiles and " << *g.left_out_mcc()
              << " with each training image left out)\n";
  else if (g.tiles_mcc)
    std::cerr << " (on the held-out tiles, pixels no member was fitted to)\n";
  else
    std::cerr << " (with each training image left out)\n";
  if (*e < cgpip::kPoorEstimate)
    std::cerr << "cgpip-evolve: warning: estimated MCC under " << cgpip::kPoorEstimate
              << ", the filter may not find the object in other frames: label another image\n";
}

int evolve(EvolveFlags& f, icv_tools::MpiOption& mpi) {
  if (f.list) return list_functions(f.list_json);
  mpi.require();
  // Only rank 0 writes and speaks; every rank runs the same search.
  const bool writes = mpi.writes();
  f.quiet = f.quiet || !writes;
  f.config.group = mpi.group();
  Search s;
  // Every rank checks; the first failure is told by rank 0 and all exit 2 before any work.
  mpi.agree([&] { prepare(f, writes, s); });
  ProgressLine progress(!f.quiet && icv_tools::stderr_is_terminal());
  const cgpip::StopReason reason = run_search(f, s, writes, progress);
  cgpip::LoadedGenome result = s.evolution->result(f.training.max_side);
  cgpip::GeneralisationEstimate generalisation = cgpip::estimate_generalisation(
      *s.evolution, result, s.images, recipe_of(f, s), s.plan, f.config,
      [&](int k, int runs, const cgpip::SyncRecord& r) { progress.update_left_out(k, runs, r); },
      &icv::stop_requested());
  progress.finish();
  nlohmann::json estimate = generalisation.to_json(s.images);
  const Outcome o{reason, std::move(result), std::move(generalisation), std::move(estimate)};
  if (writes) cgpip::write_file_atomically(f.out_file, genome_document(f, s, o).dump(2) + "\n");
  if (!f.stats_file.empty() && writes)
    cgpip::write_file_atomically(f.stats_file, stats_document(f, s, o, mpi.session()).dump(2) + "\n");
  if (!f.quiet) print_summary(f, s, o);
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  icv_tools::MpiOption mpi(argc, argv);
  CLI::App app{"Evolve an image filter that finds an object, from labelled images (CGP-IP)."};
  mpi.add_to(app);
  EvolveFlags flags;
  flags.training.add_to(app);
  add_run_flags(app, flags);
  add_search_flags(app, flags);
  add_augment_flags(app, flags.augment);
  add_selection_flags(app, flags);
  add_committee_flags(app, flags);
  add_file_flags(app, flags);
  return mpi.finish(icv_tools::run_tool("cgpip-evolve", app, argc, argv, [&] { return evolve(flags, mpi); }));
}
