// How a genome was made, as its file records it beside the genome: "training" (the images it was
// evolved on), "generator" and "created", and for cgpip-evolve's genomes "search",
// "augmentation" and "generalisation". The tools that make genomes write it with to_json();
// cgpip-emit reads it back with read() for the generated code's comment. Reading is lenient (a
// field that is absent or of another type is left out): the record is a description, not input.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cgpip/dataset.hpp"
#include "cgpip/estimate.hpp"
#include "cgpip/evolve.hpp"

namespace cgpip {

struct TrainingPairRecord {
  std::string image, mask;
  std::optional<cv::Size> working_size;  // the image's size at the working scale
};

struct TrainingRecord {
  std::vector<TrainingPairRecord> pairs;
  std::optional<int> max_side;
  std::optional<std::string> manifest;  // the dataset manifest the pairs came from
  std::optional<std::string> source;    // how the masks were made, when not labelled by hand

  // The pairs as given (`paths`) with their working sizes (`images`, loaded from them).
  static TrainingRecord describe(const std::vector<PairPath>& paths, const std::vector<LabelledImage>& images,
                                 int max_side, const std::string& manifest = "");
  nlohmann::json to_json() const;
  static TrainingRecord from_json(const nlohmann::json& j);
};

// cgpip-evolve's search settings and how the search ended ("search" and "augmentation").
struct SearchRecord {
  EvolveConfig config;
  TrainingRecipe recipe;
  int votes = 0;  // the committee's votes in use (its setting of 0 resolved)
  double leave_one_out = 0.0;
  StopReason stop_reason = StopReason::kMaxEvals;
  std::int64_t generations = 0;

  nlohmann::json search_json() const;
  nlohmann::json augmentation_json() const;
};

struct GeneratorRecord {
  std::string tool;
  // Absent for a "generator" field not of the form {"tool", "version"}: `tool` is then its JSON.
  std::optional<std::string> version;
  std::string text() const { return version ? tool + " " + *version : tool; }
};

struct GenomeProvenance {
  std::optional<TrainingRecord> training;
  std::optional<SearchRecord> search;            // written only: nothing reads it back
  std::optional<nlohmann::json> generalisation;  // GeneralisationEstimate::to_json, written only
  std::optional<GeneratorRecord> generator;
  std::optional<std::string> created;  // a UTC time stamp

  // The fields to write beside the genome (GenomeInfo::extra).
  nlohmann::json to_json() const;
  // The fields found in a genome document.
  static GenomeProvenance read(const nlohmann::json& document);
};

}  // namespace cgpip
