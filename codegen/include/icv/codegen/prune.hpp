// Pruning: the smallest genome that computes the same training masks (or, with a tolerance, a
// fitness no more than that much worse).
#pragma once

#include <vector>

#include "cgpip/evaluate.hpp"
#include "cgpip/genome.hpp"

namespace icv::codegen {

// The active nodes only, renumbered in order, connections remapped. Input-pointer nodes (INP, INPP,
// SKIP) are resolved: their readers read the channel directly (an output that is a channel becomes
// NOP of it), so no later change can move the pointer. Computes exactly what `g` computes.
cgpip::Genome compact(const cgpip::Genome& g);

struct PruneOptions {
  double tolerance = -1.0;  // < 0: masks must stay bit-identical; else max fitness increase
};

struct PruneResult {
  cgpip::Genome genome;    // compact
  int active_before = 0;   // active nodes of the input genome
  int active_compact = 0;  // after compaction (input-pointer nodes resolved)
  int active_after = 0;
  int accepted = 0;  // changes kept
  int tried = 0;     // changes tried
  int passes = 0;
  double fitness_before = 1.0, fitness_after = 1.0;  // 1 - effective MCC on `set`
  double mcc_before = 0.0, mcc_after = 0.0;          // signed, as recorded (negative: inverted)
  bool masks_identical = true;                       // the training masks of the result equal the input's
};

// Prunes `genome` (its inversion taken from genome.inverted()) against the training set: removes
// and bypasses nodes and merges duplicate subgraphs while the masks stay identical (or the fitness
// stays within the tolerance), repeating until nothing changes.
PruneResult prune(const cgpip::LoadedGenome& genome, const cgpip::TrainingSet& set,
                  const PruneOptions& options);

// A filter pruned member by member. Each member keeps its own masks (or stays within the tolerance
// of its own fitness), so a committee's vote keeps its masks too when they are all identical.
struct PrunedFilter {
  cgpip::LoadedGenome filter;
  std::vector<PruneResult> members;         // in member order (one for a single genome)
  int active_before = 0, active_after = 0;  // summed over the members
  bool masks_identical = true;
};
PrunedFilter prune_filter(const cgpip::LoadedGenome& filter, const cgpip::TrainingSet& set,
                          const PruneOptions& options);

// The 0/255 masks of a genome on the set's images, as apply_filter computes them.
std::vector<cv::Mat> training_masks(const cgpip::Genome& g, bool inverted, const cgpip::TrainingSet& set);

// Median milliseconds per frame of cgpip::apply_filter over `frames` (at least `reps` rounds).
double median_ms_per_frame(const cgpip::LoadedGenome& genome, const std::vector<cv::Mat>& frames, int reps);

}  // namespace icv::codegen
