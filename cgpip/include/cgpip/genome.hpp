// The CGP-IP genotype, its decoding into a phenotype (the active DAG), and its JSON form.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cgpip/channels.hpp"
#include "cgpip/functions.hpp"

namespace cgpip {

class Rng;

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

// Reads a genome JSON document; throws InputError naming `origin` and the problem.
struct LoadedGenome {
  Genome genome;
  int max_side = 0;
  double fitness = 1.0;
  double mcc = 0.0;
  bool inverted() const { return mcc < 0.0; }
};
LoadedGenome genome_from_json(const nlohmann::json& j, const std::string& origin);
LoadedGenome load_genome(const std::string& file);

}  // namespace cgpip
