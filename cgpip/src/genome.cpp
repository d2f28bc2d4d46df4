#include "cgpip/genome.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cgpip/dataset.hpp"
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

template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing field '" + key + "'");
  const auto& v = j[key];
  if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw InputError(where + ": field '" + key + "' must be a string");
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw InputError(where + ": field '" + key + "' must be an integer");
    const auto x = v.get<std::int64_t>();
    if (x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max()) {
      throw InputError(where + ": field '" + key + "' is out of range");
    }
  } else {
    if (!v.is_number()) throw InputError(where + ": field '" + key + "' must be a number");
  }
  return v.get<T>();
}

// The genotype fields of a genome or committee member: nodes, output, threshold.
Genome genome_body_from_json(const nlohmann::json& j, const std::string& origin) {
  if (!j.contains("nodes") || !j["nodes"].is_array()) throw InputError(origin + ": 'nodes' must be an array");
  Genome genome;
  int index = 0;
  for (const auto& jn : j["nodes"]) {
    const std::string where = origin + ": node " + std::to_string(index);
    if (!jn.is_object()) throw InputError(where + ": must be an object");
    NodeGenes node;
    const std::string name = field<std::string>(jn, "function", where);
    node.function = function_index(name);
    if (node.function < 0) throw InputError(where + ": unknown function '" + name + "'");
    if (!jn.contains("in") || !jn["in"].is_array() || jn["in"].size() != 2 ||
        !jn["in"][0].is_number_integer() || !jn["in"][1].is_number_integer()) {
      throw InputError(where + ": 'in' must be an array of two integers");
    }
    const auto in0 = jn["in"][0].get<std::int64_t>(), in1 = jn["in"][1].get<std::int64_t>();
    if (in0 < 0 || in0 > 1'000'000 || in1 < 0 || in1 > 1'000'000)
      throw InputError(where + ": connection out of range");
    node.in0 = static_cast<int>(in0);
    node.in1 = static_cast<int>(in1);
    const double p0 = field<double>(jn, "p0", where);
    if (!(p0 >= kP0Min && p0 <= kP0Max)) throw InputError(where + ": p0 out of range [-255, 255]");
    node.params.p0 = static_cast<float>(p0);
    node.params.p1 = field<int>(jn, "p1", where);
    node.params.p2 = field<int>(jn, "p2", where);
    node.params.gabor_freq = field<int>(jn, "gabor_frequency", where);
    node.params.gabor_orient = field<int>(jn, "gabor_orientation", where);
    genome.nodes.push_back(node);
    ++index;
  }
  genome.output = field<int>(j, "output", origin);
  const double threshold = field<double>(j, "threshold", origin);
  if (!(threshold >= kThresholdMin && threshold <= kThresholdMax))
    throw InputError(origin + ": threshold out of range [0, 255]");
  genome.threshold = static_cast<float>(threshold);
  validate(genome, origin);
  return genome;
}

// A member's MCC, checked against its explicit 'inverted' flag.
double member_mcc_from_json(const nlohmann::json& j, const std::string& origin) {
  const double mcc = j.contains("mcc") ? field<double>(j, "mcc", origin) : 0.0;
  if (j.contains("inverted") && j["inverted"].is_boolean() && j["inverted"].get<bool>() != (mcc < 0.0)) {
    throw InputError(origin + ": 'inverted' contradicts the sign of 'mcc'");
  }
  return mcc;
}

void committee_from_json(const nlohmann::json& j, const std::string& origin, LoadedGenome& out) {
  const std::string where = origin + ": committee";
  if (!j.is_object()) throw InputError(where + " must be an object");
  if (!j.contains("members") || !j["members"].is_array() || j["members"].empty())
    throw InputError(where + ": 'members' must be a non-empty array (the members after the first)");
  if (j["members"].size() > 63) throw InputError(where + ": at most 64 members");
  int index = 1;
  for (const auto& jm : j["members"]) {
    const std::string at = where + " member " + std::to_string(index++);
    if (!jm.is_object()) throw InputError(at + ": must be an object");
    out.committee.push_back({genome_body_from_json(jm, at), member_mcc_from_json(jm, at)});
  }
  out.votes = field<int>(j, "votes", where);
  if (out.votes < 1 || out.votes > out.members())
    throw InputError(where + ": 'votes' must be in [1, " + std::to_string(out.members()) + "]");
  out.committee_mcc = j.contains("mcc") ? field<double>(j, "mcc", where) : 0.0;
}

}  // namespace

LoadedGenome genome_from_json(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) throw InputError(origin + ": a genome must be a JSON object");
  if (j.value("format", std::string()) != "cgpip-genome")
    throw InputError(origin + ": 'format' must be \"cgpip-genome\"");
  const int version = field<int>(j, "version", origin);
  if (version != 1 && version != 2)
    throw InputError(origin + ": unsupported genome 'version' (this tool reads versions 1 and 2)");
  LoadedGenome out;
  out.genome = genome_body_from_json(j, origin);
  out.max_side = j.contains("max_side") ? field<int>(j, "max_side", origin) : 0;
  if (out.max_side < 0) throw InputError(origin + ": 'max_side' must not be negative");
  out.fitness = j.contains("fitness") ? field<double>(j, "fitness", origin) : 1.0;
  out.mcc = member_mcc_from_json(j, origin);
  if (version == 2) {
    if (!j.contains("committee")) throw InputError(origin + ": a version 2 genome needs a 'committee'");
    committee_from_json(j["committee"], origin, out);
  } else if (j.contains("committee")) {
    throw InputError(origin + ": a 'committee' needs genome 'version' 2");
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

LoadedGenome load_genome(const std::string& file) {
  return genome_from_json(read_json_file(file), "'" + file + "'");
}

}  // namespace cgpip
