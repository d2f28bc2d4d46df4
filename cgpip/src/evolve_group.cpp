// The island model across processes: each runs its block of islands; at a synchronisation they
// exchange what the decision needs (counts, generators, fitness, the local champion's genes) in
// one all-gather and all take the same decision, so that the search is the one-process search.
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "cgpip/evolve.hpp"

namespace cgpip {

namespace {

// Fixed-width native bytes: the processes of one job run the same build on the same platform.
class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof v);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > bytes_.size()) throw std::runtime_error("a short message from another process");
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
};

void put_genome(Writer& w, const Genome& g) {
  w.put(static_cast<std::int32_t>(g.nodes.size()));
  for (const NodeGenes& n : g.nodes) {
    for (const int v : {n.function, n.in0, n.in1}) w.put(static_cast<std::int32_t>(v));
    w.put(n.params.p0);
    for (const int v : {n.params.p1, n.params.p2, n.params.gabor_freq, n.params.gabor_orient})
      w.put(static_cast<std::int32_t>(v));
  }
  w.put(static_cast<std::int32_t>(g.output));
  w.put(g.threshold);
}

Genome get_genome(Reader& r) {
  Genome g;
  const auto n = r.get<std::int32_t>();
  if (n < 0 || n > 10000) throw std::runtime_error("a corrupt genome from another process");
  g.nodes.resize(static_cast<std::size_t>(n));
  for (NodeGenes& node : g.nodes) {
    node.function = r.get<std::int32_t>();
    node.in0 = r.get<std::int32_t>();
    node.in1 = r.get<std::int32_t>();
    node.params.p0 = r.get<float>();
    node.params.p1 = r.get<std::int32_t>();
    node.params.p2 = r.get<std::int32_t>();
    node.params.gabor_freq = r.get<std::int32_t>();
    node.params.gabor_orient = r.get<std::int32_t>();
  }
  g.output = r.get<std::int32_t>();
  g.threshold = r.get<float>();
  return g;
}

}  // namespace

IslandRange Evolution::owned() const {
  if (!config_.group) return {0, config_.islands};
  return island_range(config_.islands, config_.group->rank(), config_.group->size());
}

double Evolution::agree_stop_inputs(bool& interrupted, double now) {
  Writer w;
  w.put(static_cast<std::uint8_t>(interrupted));
  w.put(now);
  const std::vector<std::string> all = config_.group->all_gather(w.bytes());
  interrupted = false;
  for (const std::string& m : all) interrupted = (Reader(m).get<std::uint8_t>() != 0) || interrupted;
  Reader root(all.front());
  root.get<std::uint8_t>();
  agreed_elapsed_ = root.get<double>();
  return agreed_elapsed_;
}

void Evolution::exchange_and_synchronise() {
  ProcessGroup& group = *config_.group;
  const IslandRange mine = owned();
  Writer w;
  int local_best = -1;
  for (int i = mine.begin; i < mine.end; ++i) {
    const Island& island = islands_[static_cast<std::size_t>(i)];
    const EvolveStats& c = island.counts;
    for (const std::int64_t v : {c.evaluations, c.evaluated, c.skipped_identical, c.rejected_early,
                                 c.computed_nodes, c.reused_nodes})
      w.put(v);
    w.put(static_cast<std::int32_t>(island.generations_run));
    for (const std::uint64_t s : island.rng.state()) w.put(s);
    w.put(island.parent.eval.fitness);
    w.put(static_cast<std::int32_t>(island.parent.eval.active_nodes));
    if (local_best < 0 ||
        better(island.parent.eval, islands_[static_cast<std::size_t>(local_best)].parent.eval))
      local_best = i;
  }
  if (local_best >= 0) put_genome(w, islands_[static_cast<std::size_t>(local_best)].parent.genome);
  const std::vector<std::string> all = group.all_gather(w.bytes());

  // The first island strictly better than those before it, as best_island() picks.
  int best = -1;
  Evaluation best_eval;
  Genome best_genome;
  for (int r = 0; r < group.size(); ++r) {
    const IslandRange range = island_range(config_.islands, r, group.size());
    Reader in(all[static_cast<std::size_t>(r)]);
    bool best_here = false;
    for (int i = range.begin; i < range.end; ++i) {
      Island& island = islands_[static_cast<std::size_t>(i)];
      EvolveStats c;
      c.evaluations = in.get<std::int64_t>();
      c.evaluated = in.get<std::int64_t>();
      c.skipped_identical = in.get<std::int64_t>();
      c.rejected_early = in.get<std::int64_t>();
      c.computed_nodes = in.get<std::int64_t>();
      c.reused_nodes = in.get<std::int64_t>();
      const int generations_run = in.get<std::int32_t>();
      std::array<std::uint64_t, 4> state{};
      for (auto& s : state) s = in.get<std::uint64_t>();
      Evaluation e;
      e.fitness = in.get<double>();
      e.active_nodes = in.get<std::int32_t>();
      if (r != group.rank()) {
        island.counts = c;
        island.generations_run = generations_run;
        island.rng.set_state(state);
      }
      if (best < 0 || better(e, best_eval)) {
        best = i;
        best_eval = e;
        best_here = true;
      }
    }
    if (range.begin < range.end) {
      Genome g = get_genome(in);
      if (best_here) best_genome = std::move(g);
    }
  }
  if (best >= mine.begin && best < mine.end) {
    best_ = islands_[static_cast<std::size_t>(best)].parent;
  } else {
    // Evaluated again here for its scores and node outputs: the same genome gives the same
    // evaluation, and it is not counted (the process that bred it counted it).
    EvalCounters uncounted;
    best_ = make_individual(std::move(best_genome), uncounted);
  }
  for (auto& island : islands_) island.parent = best_;
}

}  // namespace cgpip
