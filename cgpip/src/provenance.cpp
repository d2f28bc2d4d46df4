#include "cgpip/provenance.hpp"

namespace cgpip {

namespace {

using nlohmann::json;

std::optional<std::string> string_field(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_string()) return j[key].get<std::string>();
  return std::nullopt;
}

}  // namespace

TrainingRecord TrainingRecord::describe(const std::vector<PairPath>& paths,
                                        const std::vector<LabelledImage>& images, int max_side,
                                        const std::string& manifest) {
  TrainingRecord r;
  for (std::size_t i = 0; i < paths.size() && i < images.size(); ++i)
    r.pairs.push_back({paths[i].image.string(), paths[i].mask.string(), images[i].image.size()});
  r.max_side = max_side;
  if (!manifest.empty()) r.manifest = manifest;
  return r;
}

json TrainingRecord::to_json() const {
  json j = json::object();
  if (!pairs.empty() || max_side) {
    json pairs_json = json::array();
    for (const auto& p : pairs) {
      json pj = {{"image", p.image}, {"mask", p.mask}};
      if (p.working_size) pj["working_size"] = {p.working_size->width, p.working_size->height};
      pairs_json.push_back(pj);
    }
    j["pairs"] = pairs_json;
  }
  if (max_side) j["max_side"] = *max_side;
  if (manifest) j["manifest"] = *manifest;
  if (source) j["source"] = *source;
  return j;
}

TrainingRecord TrainingRecord::from_json(const json& j) {
  TrainingRecord r;
  r.manifest = string_field(j, "manifest");
  r.source = string_field(j, "source");
  if (j.contains("max_side") && j["max_side"].is_number_integer()) r.max_side = j["max_side"].get<int>();
  if (j.contains("pairs") && j["pairs"].is_array()) {
    for (const auto& p : j["pairs"]) {
      const auto image = string_field(p, "image");
      if (!image) continue;  // nothing to tell of a pair without its image
      TrainingPairRecord pair{*image, string_field(p, "mask").value_or(""), std::nullopt};
      if (p.contains("working_size") && p["working_size"].is_array() && p["working_size"].size() == 2 &&
          p["working_size"][0].is_number_integer() && p["working_size"][1].is_number_integer())
        pair.working_size = cv::Size(p["working_size"][0].get<int>(), p["working_size"][1].get<int>());
      r.pairs.push_back(pair);
    }
  }
  return r;
}

json SearchRecord::search_json() const {
  return {{"nodes", config.nodes},
          {"islands", config.islands},
          {"offspring", config.offspring},
          {"mutation_rate", config.mutation_rate},
          {"sync_interval", config.sync_interval},
          {"parsimony", config.parsimony},
          {"pooling", to_string(recipe.pooling)},
          {"holdout", recipe.holdout.share},
          {"holdout_tile", recipe.holdout.tile},
          {"select_on_heldout", config.select_on_heldout},
          {"patience", config.patience},
          {"committee", recipe.committee.members},
          {"votes", votes},
          {"shape", to_string(recipe.committee.shape)},
          {"leave_one_out", leave_one_out},
          {"stop_reason", to_string(stop_reason)},
          {"generations", generations}};
}

json SearchRecord::augmentation_json() const {
  const AugmentConfig& a = recipe.augment;
  return {
      {"copies", a.copies}, {"brightness", a.brightness}, {"contrast", a.contrast},        {"gamma", a.gamma},
      {"colour", a.colour}, {"noise", a.noise},           {"scale_jitter", a.scale_jitter}};
}

json GenomeProvenance::to_json() const {
  json j = json::object();
  if (training) j["training"] = training->to_json();
  if (search) {
    j["search"] = search->search_json();
    j["augmentation"] = search->augmentation_json();
  }
  if (generalisation) j["generalisation"] = *generalisation;
  if (generator) j["generator"] = {{"tool", generator->tool}, {"version", generator->version.value_or("")}};
  if (created) j["created"] = *created;
  return j;
}

GenomeProvenance GenomeProvenance::read(const json& document) {
  GenomeProvenance p;
  if (document.contains("training") && document["training"].is_object())
    p.training = TrainingRecord::from_json(document["training"]);
  p.created = string_field(document, "created");
  if (document.contains("generator")) {
    const json& g = document["generator"];
    if (const auto tool = string_field(g, "tool"))
      p.generator = GeneratorRecord{*tool, string_field(g, "version").value_or("")};
    else
      p.generator = GeneratorRecord{g.dump(), std::nullopt};
  }
  return p;
}

}  // namespace cgpip
