// Pruning: compaction, then bypassing nodes and merging duplicate subgraphs while the training
// masks stay the same (or the fitness within a tolerance).
#include "icv/codegen/prune.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

#include "cgpip/functions.hpp"

namespace icv::codegen {

namespace {

using cgpip::Genome;
using cgpip::kNumChannels;

// A NOP reading `address`: how a genome whose output is an input channel is written compactly.
cgpip::NodeGenes nop_of(int address) {
  cgpip::NodeGenes n;
  n.function = cgpip::function_index("NOP");
  n.in0 = address;
  n.in1 = 0;
  return n;
}

// Every reader of node `i` reads `address` (< 7 + i) instead; the output too when it is node i
// (as a NOP when `address` is a channel). Returns the compacted result.
Genome bypass(const Genome& g, int i, int address) {
  Genome out = g;
  const int old_address = kNumChannels + i;
  const auto table = cgpip::function_table();
  for (std::size_t k = static_cast<std::size_t>(i) + 1; k < out.nodes.size(); ++k) {
    auto& n = out.nodes[k];
    const int arity = table[static_cast<std::size_t>(n.function)].arity;
    if (arity >= 1 && n.in0 == old_address) n.in0 = address;
    if (arity >= 2 && n.in1 == old_address) n.in1 = address;
  }
  if (out.output == i) {
    if (address >= kNumChannels) {
      out.output = address - kNumChannels;
    } else {
      out.nodes[static_cast<std::size_t>(i)] = nop_of(address);
    }
  }
  return compact(out);
}

// What a candidate computes on the training set, through a cache of node outputs by key.
struct Measured {
  std::vector<cv::Mat> masks;
  double effective_mcc = 0.0;  // the MCC of the masks as used (sign flipped when inverted)
};

class Evaluator {
 public:
  Evaluator(const cgpip::TrainingSet& set, bool inverted) : set_(set), inverted_(inverted) {
    std::size_t bytes = 0;
    for (const auto& c : set.inputs) bytes += c[0].total() * sizeof(float);
    // Keep the cached node outputs under about 512 MB.
    max_entries_ = std::max<std::size_t>(16, (std::size_t{512} << 20) / std::max<std::size_t>(1, bytes));
  }

  Measured measure(const Genome& g) {
    const cgpip::Phenotype ph = cgpip::decode(g);
    cgpip::NodeCache local;
    cgpip::EvalCounters counters;
    const cgpip::Evaluation e = cgpip::evaluate(ph, set_, &cache_, &local, counters);
    Measured m;
    m.effective_mcc = inverted_ ? -e.mcc : e.mcc;
    const auto& outputs = output_images(ph, local);
    for (const auto& result : outputs) m.masks.push_back(threshold(result, ph.threshold));
    if (cache_.size() + local.size() > max_entries_) cache_.clear();
    cache_.merge(local);
    return m;
  }

  cv::Mat threshold(const cv::Mat& result, float t) const { return inverted_ ? (result <= t) : (result > t); }

 private:
  std::vector<cv::Mat> output_images(const cgpip::Phenotype& ph, const cgpip::NodeCache& local) const {
    if (ph.output_slot < kNumChannels) {
      std::vector<cv::Mat> channel;
      for (const auto& c : set_.inputs) channel.push_back(c[static_cast<std::size_t>(ph.output_slot)]);
      return channel;
    }
    const auto key = ph.steps[static_cast<std::size_t>(ph.output_slot - kNumChannels)].key;
    if (auto it = local.find(key); it != local.end()) return it->second;
    return cache_.at(key);
  }

  const cgpip::TrainingSet& set_;
  bool inverted_;
  std::size_t max_entries_;
  cgpip::NodeCache cache_;
};

bool same_masks(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() || cv::countNonZero(a[i] != b[i]) != 0) return false;
  }
  return true;
}

// The candidate changes of a compact genome, duplicates first, then bypasses from the output back.
std::vector<Genome> candidates(const Genome& g) {
  std::vector<Genome> out;
  const cgpip::Phenotype ph = cgpip::decode(g);
  for (std::size_t k = 1; k < ph.steps.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j) {
      if (ph.steps[j].key == ph.steps[k].key) {
        out.push_back(bypass(g, static_cast<int>(k), kNumChannels + static_cast<int>(j)));
        break;
      }
    }
  }
  const auto table = cgpip::function_table();
  const int nop = cgpip::function_index("NOP");
  for (int i = static_cast<int>(g.nodes.size()) - 1; i >= 0; --i) {
    const auto& n = g.nodes[static_cast<std::size_t>(i)];
    const int arity = table[static_cast<std::size_t>(n.function)].arity;
    // A NOP output reading a channel is already as small as a genome gets.
    if (n.function == nop && g.output == i && n.in0 < kNumChannels) continue;
    if (arity >= 1) out.push_back(bypass(g, i, n.in0));
    if (arity >= 2 && n.in1 != n.in0) out.push_back(bypass(g, i, n.in1));
  }
  return out;
}

}  // namespace

Genome compact(const Genome& g) {
  const cgpip::Phenotype ph = cgpip::decode(g);
  const auto table = cgpip::function_table();
  std::vector<int> address(static_cast<std::size_t>(kNumChannels) + ph.steps.size());
  for (int c = 0; c < kNumChannels; ++c) address[static_cast<std::size_t>(c)] = c;
  Genome out;
  out.threshold = g.threshold;
  for (std::size_t j = 0; j < ph.steps.size(); ++j) {
    const cgpip::Step& s = ph.steps[j];
    const cgpip::FunctionSpec& spec = table[static_cast<std::size_t>(s.function)];
    if (spec.input_move != cgpip::InputMove::kNone) {
      address[kNumChannels + j] = s.channel;
      continue;
    }
    cgpip::NodeGenes n;
    n.function = s.function;
    n.in0 = spec.arity >= 1 ? address[static_cast<std::size_t>(s.src0)] : 0;
    n.in1 = spec.arity >= 2 ? address[static_cast<std::size_t>(s.src1)] : 0;
    n.params = s.params;
    out.nodes.push_back(n);
    address[kNumChannels + j] = kNumChannels + static_cast<int>(out.nodes.size()) - 1;
  }
  const int result = address[static_cast<std::size_t>(ph.output_slot)];
  if (result < kNumChannels) {
    out.nodes.push_back(nop_of(result));
    out.output = static_cast<int>(out.nodes.size()) - 1;
  } else {
    out.output = result - kNumChannels;
  }
  return out;
}

PruneResult prune(const cgpip::LoadedGenome& genome, const cgpip::TrainingSet& set,
                  const PruneOptions& options) {
  PruneResult r;
  const bool inverted = genome.inverted();
  Evaluator evaluator(set, inverted);
  r.active_before = static_cast<int>(cgpip::decode(genome.genome).steps.size());
  const Measured reference = evaluator.measure(genome.genome);
  r.fitness_before = 1.0 - reference.effective_mcc;
  r.mcc_before = genome.mcc;

  Genome current = compact(genome.genome);
  r.active_compact = static_cast<int>(current.nodes.size());
  Measured now = evaluator.measure(current);
  if (!same_masks(now.masks, reference.masks)) {
    throw std::logic_error("prune: the compacted genome computes other masks than the original");
  }
  bool changed = true;
  while (changed) {
    changed = false;
    ++r.passes;
    for (const Genome& candidate : candidates(current)) {
      ++r.tried;
      Measured m = evaluator.measure(candidate);
      bool accept = same_masks(m.masks, reference.masks);
      if (!accept && options.tolerance >= 0.0) {
        // Within the tolerance, and still marking the object rather than the background.
        accept = (1.0 - m.effective_mcc) <= r.fitness_before + options.tolerance &&
                 (m.effective_mcc > 0.0 || reference.effective_mcc <= 0.0) &&
                 candidate.nodes.size() < current.nodes.size();
      }
      if (accept && candidate.nodes.size() <= current.nodes.size() && candidate != current) {
        current = candidate;
        now = std::move(m);
        ++r.accepted;
        changed = true;
        break;  // the candidates of the new genome
      }
    }
  }
  r.genome = current;
  r.active_after = static_cast<int>(cgpip::decode(current).steps.size());
  r.fitness_after = 1.0 - now.effective_mcc;
  r.masks_identical = same_masks(now.masks, reference.masks);
  // Identical masks: the recorded MCC stands. Otherwise the measured one, with the recorded sign.
  r.mcc_after = r.masks_identical ? genome.mcc : (inverted ? -now.effective_mcc : now.effective_mcc);
  return r;
}

PrunedFilter prune_filter(const cgpip::LoadedGenome& filter, const cgpip::TrainingSet& set,
                          const PruneOptions& options) {
  PrunedFilter out;
  out.filter = filter;
  for (int k = 0; k < filter.members(); ++k) {
    const cgpip::CommitteeMember m = filter.member(k);
    cgpip::LoadedGenome one;
    one.genome = m.genome;
    one.max_side = filter.max_side;
    one.mcc = m.mcc;
    one.fitness = k == 0 ? filter.fitness : cgpip::fitness_from_mcc(m.mcc);
    PruneResult r = prune(one, set, options);
    if (k == 0) {
      out.filter.genome = r.genome;
      out.filter.mcc = r.mcc_after;
      out.filter.fitness = r.masks_identical ? filter.fitness : r.fitness_after;
    } else {
      out.filter.committee[static_cast<std::size_t>(k - 1)] = {r.genome, r.mcc_after};
    }
    out.active_before += r.active_before;
    out.active_after += r.active_after;
    out.masks_identical = out.masks_identical && r.masks_identical;
    out.members.push_back(std::move(r));
  }
  if (!out.masks_identical) {
    // Some member's masks changed: the committee's and the shaped training MCCs are measured again.
    if (filter.shape) out.filter.shaped_mcc = cgpip::mcc(cgpip::count_filter(out.filter, set));
    if (filter.is_committee()) {
      cgpip::LoadedGenome votes_only = out.filter;
      votes_only.shape.reset();
      out.filter.committee_mcc = cgpip::mcc(cgpip::count_filter(votes_only, set));
    }
  }
  return out;
}

std::vector<cv::Mat> training_masks(const Genome& g, bool inverted, const cgpip::TrainingSet& set) {
  const cgpip::Phenotype ph = cgpip::decode(g);
  std::vector<cv::Mat> masks;
  for (const auto& channels : set.inputs) {
    const cv::Mat result = cgpip::run_phenotype(ph, channels);
    masks.push_back(inverted ? (result <= ph.threshold) : (result > ph.threshold));
  }
  return masks;
}

double median_ms_per_frame(const cgpip::LoadedGenome& genome, const std::vector<cv::Mat>& frames, int reps) {
  std::vector<double> ms;
  if (frames.empty()) return 0.0;
  (void)cgpip::apply_filter(genome, frames.front());  // warm-up
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0;
       r < reps || (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(300) && r < 200);
       ++r) {
    for (const auto& f : frames) {
      const auto t0 = std::chrono::steady_clock::now();
      (void)cgpip::apply_filter(genome, f);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace icv::codegen
