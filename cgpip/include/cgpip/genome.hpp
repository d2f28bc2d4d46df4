// The CGP-IP genotype, its decoding into a phenotype (the active DAG), and its JSON form.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cgpip/channels.hpp"
#include "cgpip/functions.hpp"
#include "cgpip/shape.hpp"

namespace icv {
class JsonValue;
class Rng;
}  // namespace icv

namespace cgpip {

using icv::JsonValue;
using icv::Rng;

// The 8 genes of one node. A connection gene is an address: 0..6 read an input channel directly
// (grey, R, G, B, H, S, V), 7 + k reads node k, and node i may only read addresses < 7 + i.
struct NodeGenes {
  int function = 0;
  int in0 = 0;
  int in1 = 0;
  Params params;
  bool operator==(const NodeGenes&) const = default;
};

struct Genome {
  std::vector<NodeGenes> nodes;
  int output = 0;          // the node whose image is thresholded
  float threshold = 0.0f;  // pixels above it are "object"; drawn in [0, 255]
  bool operator==(const Genome&) const = default;
};

inline constexpr int kGenesPerNode = 8;
inline constexpr float kThresholdMin = 0.0f, kThresholdMax = 255.0f;

// The number of genes, counting the output and threshold genes.
inline int gene_count(const Genome& g) { return static_cast<int>(g.nodes.size()) * kGenesPerNode + 2; }

// A uniformly random genome of n nodes.
Genome random_genome(int nodes, Rng& rng);

// Redraws each of `count` genes chosen at random (with replacement) uniformly in its range;
// a real gene is perturbed by a small Gaussian step instead half of the time.
void mutate(Genome& g, int count, Rng& rng);

// Throws InputError when any gene is out of its range (message names the node and gene).
void validate(const Genome& g, const std::string& origin);

// One step of the phenotype. Operands are slots: 0..6 are the input channels, 7 + j is step j.
struct Step {
  int node = 0;      // index of the node in the genome
  int function = 0;  // index into function_table()
  int src0 = 0, src1 = 0;
  Params params;          // only the genes the function reads; the others are zeroed
  int channel = -1;       // for input-pointer functions: the channel it resolved to
  std::uint64_t key = 0;  // structural hash of this step and its whole input subgraph
};

struct Phenotype {
  std::vector<Step> steps;  // the active nodes, in genome order
  int output_slot = 0;      // slot whose image is thresholded
  float threshold = 0.0f;
  std::uint64_t key = 0;  // hash of the active graph and the threshold: equal keys, equal output
};

// Keeps the active nodes, resolves the input pointer (it starts at channel 0 and moves once per
// active INP/INPP/SKIP, in node order) and hashes every step structurally.
Phenotype decode(const Genome& g);

// Slot key of an input channel (what a step that reads channel c directly refers to).
std::uint64_t channel_key(int c);

// JSON form of a genome with its provenance (schema "cgpip-genome", version 1; docs/genome-format.md).
struct GenomeInfo {
  int max_side = 0;  // working scale the genome was evolved at (0: native size)
  double fitness = 1.0;
  double mcc = 0.0;  // negative: the output is inverted when used
  std::uint64_t seed = 0;
  std::int64_t evaluations = 0;
  nlohmann::json* extra = nullptr;  // optional extra fields (training set description, ...)
};

nlohmann::json genome_to_json(const Genome& g, const GenomeInfo& info);

// A further member of a committee: a genome evolved apart and its training MCC (negative: its
// output is inverted).
struct CommitteeMember {
  Genome genome;
  double mcc = 0.0;
  bool inverted() const { return mcc < 0.0; }
  bool operator==(const CommitteeMember&) const = default;
};

// A filter as the tools read it: one genome, or a committee whose first member is `genome` (with
// its own fitness and MCC) and whose further members are `committee`. A committee's mask is object
// where at least `votes` of its members' masks are.
struct LoadedGenome {
  Genome genome;
  int max_side = 0;
  double fitness = 1.0;
  double mcc = 0.0;
  std::vector<CommitteeMember> committee;  // empty: a single genome
  int votes = 1;
  double committee_mcc = 0.0;  // the committee's training MCC (informative)
  // The blobs kept after the threshold (and the vote); none: every blob (docs/filters.md).
  std::optional<ShapeStep> shape;
  double shaped_mcc = 0.0;  // the training MCC with the shape step (informative)
  bool inverted() const { return mcc < 0.0; }
  bool is_committee() const { return !committee.empty(); }
  int members() const { return 1 + static_cast<int>(committee.size()); }
  // Member k (0: the first) as a genome and its MCC.
  CommitteeMember member(int k) const {
    return k == 0 ? CommitteeMember{genome, mcc} : committee[static_cast<std::size_t>(k - 1)];
  }
  // The training MCC to report: with the shape step, the committee's, or the genome's.
  double training_mcc() const { return shape ? shaped_mcc : is_committee() ? committee_mcc : mcc; }
};
// The votes a committee of n members needs by default: more than half.
inline int majority(int members) { return members / 2 + 1; }

// Reads a genome JSON document (version 1: one genome; version 2: a committee; version 3: either,
// with a shape step); throws
// InputError naming `origin` and the problem.
LoadedGenome genome_from_json(const nlohmann::json& j, const std::string& origin);
LoadedGenome genome_from_json(const JsonValue& j);
// The most nodes a genome file may have (a run's --nodes is far below).
inline constexpr int kMaxGenomeNodes = 100'000;
LoadedGenome load_genome(const std::string& file);

// Adds the committee of `filter` to a genome document written by genome_to_json for its first
// member: "version" 2 and a "committee" object (docs/genome-format.md). No change for one genome.
void add_committee_json(nlohmann::json& document, const LoadedGenome& filter);
// Adds the shape step of `filter`: "version" 3 and a "shape" object. No change without one.
void add_shape_json(nlohmann::json& document, const LoadedGenome& filter);

}  // namespace cgpip
