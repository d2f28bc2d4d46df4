#include "cgpip/genome.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cgpip/dataset.hpp"
#include "cgpip/json_reader.hpp"
#include "cgpip/rng.hpp"

namespace cgpip {

namespace {

int function_count() { return static_cast<int>(function_table().size()); }

float draw_p0(Rng& rng) { return static_cast<float>(rng.uniform(kP0Min, kP0Max)); }

void redraw_gene(Genome& g, int gene, Rng& rng) {
  const int n = static_cast<int>(g.nodes.size());
  if (gene == n * kGenesPerNode) {
    g.output = rng.uniform_int(0, n - 1);
    return;
  }
  if (gene == n * kGenesPerNode + 1) {
    // Half of the time a small step, so a good threshold can be fine-tuned.
    const double t =
        rng.uniform01() < 0.5 ? rng.uniform(kThresholdMin, kThresholdMax) : g.threshold + 8.0 * rng.normal();
    g.threshold = static_cast<float>(std::clamp(t, double{kThresholdMin}, double{kThresholdMax}));
    return;
  }
  const int i = gene / kGenesPerNode;
  NodeGenes& node = g.nodes[static_cast<std::size_t>(i)];
  switch (gene % kGenesPerNode) {
    case 0:
      node.function = rng.uniform_int(0, function_count() - 1);
      break;
    case 1:
      node.in0 = rng.uniform_int(0, kNumChannels + i - 1);
      break;
    case 2:
      node.in1 = rng.uniform_int(0, kNumChannels + i - 1);
      break;
    case 3: {
      const double p =
          rng.uniform01() < 0.5 ? rng.uniform(kP0Min, kP0Max) : node.params.p0 + 16.0 * rng.normal();
      node.params.p0 = static_cast<float>(std::clamp(p, double{kP0Min}, double{kP0Max}));
      break;
    }
    case 4:
      node.params.p1 = rng.uniform_int(kP12Min, kP12Max);
      break;
    case 5:
      node.params.p2 = rng.uniform_int(kP12Min, kP12Max);
      break;
    case 6:
      node.params.gabor_freq = rng.uniform_int(kGaborFreqMin, kGaborFreqMax);
      break;
    default:
      node.params.gabor_orient = rng.uniform_int(kGaborOrientMin, kGaborOrientMax);
      break;
  }
}

// 64-bit hash combining (a splitmix finaliser over the running value).
std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  std::uint64_t z = h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t float_bits(float f) {
  if (f == 0.0f) f = 0.0f;  // -0 and +0 behave alike in every kernel
  return std::bit_cast<std::uint32_t>(f);
}

Params used_params(const FunctionSpec& spec, const Params& p) {
  Params u;
  if (spec.uses & kUsesP0) u.p0 = p.p0;
  if (spec.uses & kUsesP1) u.p1 = p.p1;
  if (spec.uses & kUsesP2) u.p2 = p.p2;
  if (spec.uses & kUsesGaborFreq) u.gabor_freq = p.gabor_freq;
  if (spec.uses & kUsesGaborOrient) u.gabor_orient = p.gabor_orient;
  return u;
}

[[noreturn]] void gene_error(const std::string& origin, int node, const std::string& what) {
  throw InputError(origin + ": node " + std::to_string(node) + ": " + what);
}

}  // namespace

Genome random_genome(int nodes, Rng& rng) {
  Genome g;
  g.nodes.resize(static_cast<std::size_t>(nodes));
  for (int gene = 0; gene < gene_count(g); ++gene) redraw_gene(g, gene, rng);
  // The first draw of the real genes is uniform, not a step from zero.
  for (auto& node : g.nodes) node.params.p0 = draw_p0(rng);
  g.threshold = static_cast<float>(rng.uniform(kThresholdMin, kThresholdMax));
  return g;
}

void mutate(Genome& g, int count, Rng& rng) {
  const int total = gene_count(g);
  for (int k = 0; k < count; ++k) redraw_gene(g, rng.uniform_int(0, total - 1), rng);
}

void validate(const Genome& g, const std::string& origin) {
  const int n = static_cast<int>(g.nodes.size());
  if (n == 0) throw InputError(origin + ": the genome has no node");
  for (int i = 0; i < n; ++i) {
    const NodeGenes& node = g.nodes[static_cast<std::size_t>(i)];
    const Params& p = node.params;
    if (node.function < 0 || node.function >= function_count())
      gene_error(origin, i, "function index out of range");
    if (node.in0 < 0 || node.in0 >= kNumChannels + i)
      gene_error(origin, i, "connection 0 out of range [0, " + std::to_string(kNumChannels + i - 1) + "]");
    if (node.in1 < 0 || node.in1 >= kNumChannels + i)
      gene_error(origin, i, "connection 1 out of range [0, " + std::to_string(kNumChannels + i - 1) + "]");
    if (!std::isfinite(p.p0) || p.p0 < kP0Min || p.p0 > kP0Max)
      gene_error(origin, i, "p0 out of range [-255, 255]");
    if (p.p1 < kP12Min || p.p1 > kP12Max) gene_error(origin, i, "p1 out of range [-16, 16]");
    if (p.p2 < kP12Min || p.p2 > kP12Max) gene_error(origin, i, "p2 out of range [-16, 16]");
    if (p.gabor_freq < kGaborFreqMin || p.gabor_freq > kGaborFreqMax)
      gene_error(origin, i, "gabor_frequency out of range [0, 16]");
    if (p.gabor_orient < kGaborOrientMin || p.gabor_orient > kGaborOrientMax)
      gene_error(origin, i, "gabor_orientation out of range [-8, 8]");
  }
  if (g.output < 0 || g.output >= n)
    throw InputError(origin + ": output gene out of range [0, " + std::to_string(n - 1) + "]");
  if (!std::isfinite(g.threshold) || g.threshold < kThresholdMin || g.threshold > kThresholdMax) {
    throw InputError(origin + ": threshold out of range [0, 255]");
  }
}

std::uint64_t channel_key(int c) { return mix(0x43484e4cULL, static_cast<std::uint64_t>(c)); }

Phenotype decode(const Genome& g) {
  const auto table = function_table();
  const int n = static_cast<int>(g.nodes.size());
  std::vector<char> active(static_cast<std::size_t>(n), 0);
  active[static_cast<std::size_t>(g.output)] = 1;
  for (int i = n - 1; i >= 0; --i) {
    if (!active[static_cast<std::size_t>(i)]) continue;
    const NodeGenes& node = g.nodes[static_cast<std::size_t>(i)];
    const int arity = table[static_cast<std::size_t>(node.function)].arity;
    if (arity >= 1 && node.in0 >= kNumChannels) active[static_cast<std::size_t>(node.in0 - kNumChannels)] = 1;
    if (arity >= 2 && node.in1 >= kNumChannels) active[static_cast<std::size_t>(node.in1 - kNumChannels)] = 1;
  }

  Phenotype ph;
  std::vector<int> slot_of_node(static_cast<std::size_t>(n), -1);
  std::vector<std::uint64_t> slot_keys;
  for (int c = 0; c < kNumChannels; ++c) slot_keys.push_back(channel_key(c));
  const auto slot_of_address = [&](int address) {
    return address < kNumChannels ? address : slot_of_node[static_cast<std::size_t>(address - kNumChannels)];
  };

  int pointer = 0;
  for (int i = 0; i < n; ++i) {
    if (!active[static_cast<std::size_t>(i)]) continue;
    const NodeGenes& node = g.nodes[static_cast<std::size_t>(i)];
    const FunctionSpec& spec = table[static_cast<std::size_t>(node.function)];
    Step s;
    s.node = i;
    s.function = node.function;
    s.params = used_params(spec, node.params);
    switch (spec.input_move) {
      case InputMove::kNext:
        pointer = (pointer + 1) % kNumChannels;
        break;
      case InputMove::kPrevious:
        pointer = (pointer + kNumChannels - 1) % kNumChannels;
        break;
      case InputMove::kSkip: {
        const int jump =
            static_cast<int>(std::fmod(std::trunc(static_cast<double>(node.params.p0)), kNumChannels));
        pointer = ((pointer + jump) % kNumChannels + kNumChannels) % kNumChannels;
        break;
      }
      case InputMove::kNone:
        break;
    }
    if (spec.input_move != InputMove::kNone) {
      // An input node is its channel: same key, so its image is shared with direct reads.
      s.channel = pointer;
      s.src0 = s.src1 = pointer;
      s.key = channel_key(pointer);
    } else {
      s.src0 = spec.arity >= 1 ? slot_of_address(node.in0) : 0;
      s.src1 = spec.arity >= 2 ? slot_of_address(node.in1) : s.src0;
      std::uint64_t h = mix(0x5354455053ULL, std::hash<std::string_view>{}(spec.name));
      h = mix(h, float_bits(s.params.p0));
      h = mix(h, static_cast<std::uint64_t>(static_cast<std::int64_t>(s.params.p1)));
      h = mix(h, static_cast<std::uint64_t>(static_cast<std::int64_t>(s.params.p2)));
      h = mix(h, static_cast<std::uint64_t>(s.params.gabor_freq));
      h = mix(h, static_cast<std::uint64_t>(static_cast<std::int64_t>(s.params.gabor_orient)));
      if (spec.arity >= 1) h = mix(h, slot_keys[static_cast<std::size_t>(s.src0)]);
      if (spec.arity >= 2) h = mix(h, slot_keys[static_cast<std::size_t>(s.src1)]);
      s.key = h;
    }
    slot_of_node[static_cast<std::size_t>(i)] = kNumChannels + static_cast<int>(ph.steps.size());
    slot_keys.push_back(s.key);
    ph.steps.push_back(s);
  }
  ph.output_slot = slot_of_node[static_cast<std::size_t>(g.output)];
  ph.threshold = g.threshold;
  ph.key = mix(slot_keys[static_cast<std::size_t>(ph.output_slot)], float_bits(g.threshold));
  return ph;
}

nlohmann::json genome_to_json(const Genome& g, const GenomeInfo& info) {
  const auto table = function_table();
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& node : g.nodes) {
    nodes.push_back({{"function", std::string(table[static_cast<std::size_t>(node.function)].name)},
                     {"in", {node.in0, node.in1}},
                     {"p0", node.params.p0},
                     {"p1", node.params.p1},
                     {"p2", node.params.p2},
                     {"gabor_frequency", node.params.gabor_freq},
                     {"gabor_orientation", node.params.gabor_orient}});
  }
  const Phenotype ph = decode(g);
  nlohmann::json active = nlohmann::json::array();
  for (const auto& s : ph.steps) active.push_back(s.node);
  nlohmann::json channels = nlohmann::json::array();
  for (auto name : kChannelNames) channels.push_back(std::string(name));

  nlohmann::json j = {{"format", "cgpip-genome"},
                      {"version", 1},
                      {"channels", channels},
                      {"nodes", nodes},
                      {"output", g.output},
                      {"threshold", g.threshold},
                      {"max_side", info.max_side},
                      {"fitness", info.fitness},
                      {"mcc", info.mcc},
                      {"inverted", info.mcc < 0.0},
                      {"active_nodes", active},
                      {"seed", info.seed},
                      {"evaluations", info.evaluations}};
  if (info.extra) {
    for (auto it = info.extra->begin(); it != info.extra->end(); ++it) j[it.key()] = it.value();
  }
  return j;
}

namespace {

// The genotype fields of a genome or committee member: nodes, output, threshold.
Genome genome_body_from_json(const JsonValue& j, const std::string& origin) {
  Genome genome;
  const auto nodes = j["nodes"].elements(1, kMaxGenomeNodes);
  for (const JsonValue& jn : nodes) {
    // Node i reads the channels and the nodes before it.
    const int last_address = kNumChannels + static_cast<int>(genome.nodes.size()) - 1;
    NodeGenes node;
    const JsonValue function = jn["function"];
    const std::string name = function.string();
    node.function = function_index(name);
    if (node.function < 0) function.fail("unknown function '" + name + "'");
    const JsonValue in = jn["in"];
    in.size(2, 2);
    node.in0 = in[0].as<int>(0, last_address);
    node.in1 = in[1].as<int>(0, last_address);
    node.params.p0 = jn.require<float>("p0", kP0Min, kP0Max);
    node.params.p1 = jn.require<int>("p1", kP12Min, kP12Max);
    node.params.p2 = jn.require<int>("p2", kP12Min, kP12Max);
    node.params.gabor_freq = jn.require<int>("gabor_frequency", kGaborFreqMin, kGaborFreqMax);
    node.params.gabor_orient = jn.require<int>("gabor_orientation", kGaborOrientMin, kGaborOrientMax);
    genome.nodes.push_back(node);
  }
  genome.output = j.require<int>("output", 0, static_cast<int>(nodes.size()) - 1);
  genome.threshold = j.require<float>("threshold", kThresholdMin, kThresholdMax);
  validate(genome, origin);
  return genome;
}

// A member's MCC, checked against its explicit 'inverted' flag.
double member_mcc_from_json(const JsonValue& j) {
  const double mcc = j.optional<double>("mcc", 0.0);
  const auto inverted = j.find("inverted");
  if (inverted && inverted->boolean() != (mcc < 0.0)) inverted->fail("contradicts the sign of 'mcc'");
  return mcc;
}

void committee_from_json(const JsonValue& j, LoadedGenome& out) {
  const auto members = j["members"].elements(1, 63);
  for (const JsonValue& jm : members) {
    out.committee.push_back({genome_body_from_json(jm, jm.where()), member_mcc_from_json(jm)});
  }
  out.votes = j.require<int>("votes", 1, out.members());
  out.committee_mcc = j.optional<double>("mcc", 0.0);
}

}  // namespace

LoadedGenome genome_from_json(const nlohmann::json& j, const std::string& origin) {
  return genome_from_json(JsonValue(j, origin));
}

LoadedGenome genome_from_json(const JsonValue& j) {
  if (j.require<std::string>("format") != "cgpip-genome") j["format"].fail("expected \"cgpip-genome\"");
  const int version = j.require<int>("version");
  if (version < 1 || version > 3)
    j["version"].fail("unsupported genome version (this tool reads versions 1 to 3)");
  LoadedGenome out;
  out.genome = genome_body_from_json(j, j.where());
  out.max_side = j.optional<int>("max_side", 0, 0, std::numeric_limits<int>::max());
  out.fitness = j.optional<double>("fitness", 1.0);
  out.mcc = member_mcc_from_json(j);
  const auto committee = j.find("committee");
  if (version == 2 && !committee) j.fail("a version 2 genome needs a 'committee'");
  if (version == 1 && committee) committee->fail("a committee needs genome version 2 or 3");
  if (committee) committee_from_json(*committee, out);
  const auto shape = j.find("shape");
  if (version == 3 && !shape) j.fail("a version 3 genome needs a 'shape'");
  if (version < 3 && shape) shape->fail("a shape step needs genome version 3");
  if (shape) {
    ShapeStep step;
    step.min_share = shape->require<double>("min_share", 0.0, 1.0);
    step.max_share = shape->require<double>("max_share", step.min_share, 1.0);
    out.shape = step;
    out.shaped_mcc = shape->optional<double>("mcc", 0.0);
  }
  return out;
}

void add_committee_json(nlohmann::json& document, const LoadedGenome& filter) {
  if (!filter.is_committee()) return;
  nlohmann::json members = nlohmann::json::array();
  for (const auto& m : filter.committee) {
    nlohmann::json jm = genome_to_json(m.genome, {.mcc = m.mcc});
    nlohmann::json body;
    for (const char* key : {"nodes", "output", "threshold", "mcc", "inverted", "active_nodes"})
      body[key] = jm[key];
    members.push_back(std::move(body));
  }
  document["version"] = 2;
  document["committee"] = {{"votes", filter.votes}, {"mcc", filter.committee_mcc}, {"members", members}};
}

void add_shape_json(nlohmann::json& document, const LoadedGenome& filter) {
  if (!filter.shape) return;
  document["version"] = 3;
  document["shape"] = {{"keep", "blobs whose area share is in [min_share, max_share]"},
                       {"min_share", filter.shape->min_share},
                       {"max_share", filter.shape->max_share},
                       {"mcc", filter.shaped_mcc}};
}

LoadedGenome load_genome(const std::string& file) {
  return genome_from_json(read_json_file(file), "'" + file + "'");
}

}  // namespace cgpip
