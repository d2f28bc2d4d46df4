// Checkpoints: the search state at a synchronisation, enough to continue the same run exactly.
#include "cgpip/evolve.hpp"
#include "cgpip/json_reader.hpp"

namespace cgpip {

namespace {

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

nlohmann::json config_json(const EvolveConfig& c) {
  // Only what shapes the search; the stop conditions and threads may change on resume.
  nlohmann::json j = {{"nodes", c.nodes},
                      {"islands", c.islands},
                      {"offspring", c.offspring},
                      {"mutation_rate", c.mutation_rate},
                      {"sync_interval", c.sync_interval},
                      {"seed", c.seed},
                      {"parsimony", c.parsimony}};
  // Only when on, so that checkpoints of earlier versions still resume.
  if (c.select_on_heldout) j["select_on_heldout"] = true;
  return j;
}

}  // namespace

std::uint64_t Evolution::training_fingerprint() const {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < set_.inputs.size(); ++i) {
    for (const cv::Mat& m : {set_.masks[i], set_.inputs[i][0], set_.inputs[i][4]}) {
      const cv::Mat c = m.isContinuous() ? m : m.clone();
      h = fnv(h, c.data, c.total() * c.elemSize());
    }
  }
  // Held-out pixels and the pooling rule change the fitness; a set without them hashes as before.
  for (const CodedMask& m : set_.validation_masks) {
    h = fnv(h, m.object_bits.data(), m.object_bits.size() * sizeof(std::uint64_t));
    h = fnv(h, m.background_bits.data(), m.background_bits.size() * sizeof(std::uint64_t));
  }
  if (set_.pooling != Pooling::kPooled) {
    const int pooling = static_cast<int>(set_.pooling);
    h = fnv(h, &pooling, sizeof pooling);
  }
  return h;
}

nlohmann::json Evolution::checkpoint() const {
  nlohmann::json islands = nlohmann::json::array();
  for (const auto& island : islands_) {
    const auto& s = island.rng.state();
    islands.push_back(
        {{"genome", genome_to_json(island.parent.genome, {})}, {"rng", {s[0], s[1], s[2], s[3]}}});
  }
  nlohmann::json j = {{"format", "cgpip-checkpoint"},
                      {"version", 1},
                      {"config", config_json(config_)},
                      {"training_fingerprint", training_fingerprint()},
                      {"generation", generation_},
                      {"elapsed", stats_.wall_seconds},
                      {"stats",
                       {{"evaluations", stats_.evaluations},
                        {"evaluated", stats_.evaluated},
                        {"skipped_identical", stats_.skipped_identical},
                        {"rejected_early", stats_.rejected_early},
                        {"computed_nodes", stats_.computed_nodes},
                        {"reused_nodes", stats_.reused_nodes}}},
                      {"islands", islands}};
  if (selecting()) {
    j["chosen"] = {{"genome", genome_to_json(chosen_.genome, {})},
                   {"evaluations", chosen_at_},
                   {"syncs_since", syncs_since_choice_}};
  }
  return j;
}

void Evolution::restore(const nlohmann::json& j, const std::string& origin) { restore(JsonValue(j, origin)); }

void Evolution::restore(const JsonValue& j) {
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  if (j.optional<std::string>("format", "") != "cgpip-checkpoint" || j.optional<int>("version", 0) != 1)
    j.fail("not a cgpip checkpoint (format \"cgpip-checkpoint\", version 1)");
  const JsonValue config = j["config"];
  config.require_object();
  if (config.raw() != config_json(config_)) {
    std::string settings = config.raw().dump();
    if (settings.size() > 200) settings = settings.substr(0, 200) + "...";
    using icv::Setting;
    j.fail_setting({"the checkpoint was made with other search settings (" + settings + "); give the same ",
                    Setting{"nodes"}, ", ", Setting{"islands"}, ", ", Setting{"offspring"}, ", ",
                    Setting{"mutation_rate"}, ", ", Setting{"sync_interval"}, ", ", Setting{"seed"}, " and ",
                    Setting{"parsimony"}});
  }
  if (j.require<std::uint64_t>("training_fingerprint") != training_fingerprint())
    j.fail("the checkpoint was made on other training images or settings");
  const auto jislands = j["islands"].elements(islands_.size(), islands_.size());
  EvalCounters counters;
  for (std::size_t i = 0; i < islands_.size(); ++i) {
    const JsonValue& ji = jislands[i];
    const JsonValue jg = ji["genome"];
    Genome g = genome_from_json(jg).genome;
    if (static_cast<int>(g.nodes.size()) != config_.nodes)
      jg.fail_setting({"genome size differs from ", icv::Setting{"nodes"}});
    std::array<std::uint64_t, 4> state{};
    const JsonValue rng = ji["rng"];
    rng.size(4, 4);
    for (std::size_t k = 0; k < 4; ++k) state[k] = rng[k].as<std::uint64_t>();
    islands_[i].rng.set_state(state);
    islands_[i].parent = make_individual(std::move(g), counters);
  }
  generation_ = j.require<std::int64_t>("generation", 0, kMaxCount);
  elapsed_before_ = j.require<double>("elapsed", 0.0, 1e12);
  const JsonValue js = j["stats"];
  stats_.evaluations = js.require<std::int64_t>("evaluations", 0, kMaxCount);
  stats_.evaluated = js.require<std::int64_t>("evaluated", 0, kMaxCount);
  stats_.skipped_identical = js.require<std::int64_t>("skipped_identical", 0, kMaxCount);
  // Absent from the checkpoints of earlier versions.
  stats_.rejected_early = js.optional<std::int64_t>("rejected_early", 0, 0, kMaxCount);
  stats_.computed_nodes = js.require<std::int64_t>("computed_nodes", 0, kMaxCount);
  stats_.reused_nodes = js.require<std::int64_t>("reused_nodes", 0, kMaxCount);
  stats_.wall_seconds = elapsed_before_;
  best_ = islands_[static_cast<std::size_t>(best_island())].parent;
  chosen_ = best_;
  chosen_at_ = stats_.evaluations;
  syncs_since_choice_ = 0;
  if (selecting()) {
    const JsonValue jc = j["chosen"];
    chosen_ = make_individual(genome_from_json(jc["genome"]).genome, counters);
    chosen_at_ = jc.require<std::int64_t>("evaluations", 0, kMaxCount);
    syncs_since_choice_ = jc.require<int>("syncs_since", 0, std::numeric_limits<int>::max());
  }
}

}  // namespace cgpip
