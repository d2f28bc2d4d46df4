// libFuzzer target for the JSON readers (make fuzz): the input is parsed as JSON and read as the
// format named by $ICV_FUZZ_FORMAT (genome, manifest, checkpoint, suite, localiser, scene,
// toolchain, against), through the library functions the tools use. Text that is not JSON and a
// document the reader refuses with cgpip::InputError are fine; anything else (another exception,
// a crash, a sanitizer report, a leak, running out of memory) is a finding. Seeds: json_seeds/.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "bench/bench.hpp"
#include "cgpip/committee.hpp"
#include "cgpip/evaluate.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/json_reader.hpp"
#include "icv/localisation/localiser.hpp"
#include "icv/pipeline/plugin_toolchain.hpp"
#include "icv/sim/scene.hpp"

namespace {

using nlohmann::json;

enum class Format { genome, manifest, checkpoint, suite, localiser, scene, toolchain, against };

Format format = Format::genome;
bool verbose = false;  // $ICV_FUZZ_VERBOSE: print each input's outcome (to check the seeds load)

// The checkpoints of json_seeds/checkpoint were taken with these search settings (cgpip-evolve
// --nodes 12 --islands 2 --sync-interval 2 --seed 1, one or two members); the training images are
// the harness's own, so its fingerprint replaces the document's to let the fuzzer past that check.
struct CheckpointSetting {
  cgpip::TrainingSet set;
  cgpip::EvolveConfig config{.nodes = 12, .islands = 2, .sync_interval = 2, .seed = 1, .threads = 1};
  json fingerprint;
};
std::unique_ptr<CheckpointSetting> checkpoints;

void make_checkpoint_setting() {
  checkpoints = std::make_unique<CheckpointSetting>();
  cv::Mat image(8, 8, CV_8UC3, cv::Scalar(30, 60, 90)), mask(8, 8, CV_8U, cv::Scalar(0));
  image(cv::Rect(2, 2, 4, 4)).setTo(cv::Scalar(200, 40, 40));
  mask(cv::Rect(2, 2, 4, 4)).setTo(255);
  checkpoints->set = cgpip::make_training_set({{image, mask, "a"}}, {}, 1);
  checkpoints->fingerprint =
      cgpip::Evolution(checkpoints->set, checkpoints->config).checkpoint()["training_fingerprint"];
}

void use_harness_fingerprint(json& state) {
  if (state.is_object() && state.contains("training_fingerprint") &&
      state["training_fingerprint"].is_number_unsigned())
    state["training_fingerprint"] = checkpoints->fingerprint;
}

void restore_checkpoint(json document) {
  use_harness_fingerprint(document);
  const bool of_committee =
      document.is_object() && document.contains("states") && document["states"].is_array();
  if (of_committee) {
    for (auto& state : document["states"]) use_harness_fingerprint(state);
  }
  const cgpip::CommitteeConfig committee{.members = of_committee ? 2 : 1};
  cgpip::CommitteeEvolution evolution(checkpoints->set, checkpoints->config, committee);
  evolution.restore(document, "ckpt");
}

void read_as_format(const json& document) {
  switch (format) {
    case Format::genome:
      cgpip::genome_from_json(document, "g.json");
      break;
    case Format::manifest:
      cgpip::manifest_from_json(cgpip::JsonValue(document, "m.json"), "", "m");
      break;
    case Format::checkpoint:
      restore_checkpoint(document);
      break;
    case Format::suite:
      // As if beside the repository's suites, so that the seed's task manifests (../splits) load.
      icv_bench::suite_from_json(cgpip::JsonValue(document, "s.json"),
                                 std::filesystem::path(ICV_SOURCE_DIR) / "datasets/suites/s.json");
      break;
    case Format::localiser:
      icv::localisation::Localiser::from_json(document, "model.json");
      break;
    case Format::scene:
      icv::sim::scene_from_json(document, "scene.json");
      break;
    case Format::toolchain:
      icv::plugin_toolchain_from_json(cgpip::JsonValue(document, "toolchain"));
      break;
    case Format::against: {
      json report = json::parse(R"({"schema": "cgpip-bench-report", "kind": "score", "filters": [
          {"name": "a", "pooled": {"mcc": 0.5}, "ms_per_frame": 1.5}]})");
      icv_bench::Gates gates;
      gates.against = document;
      gates.against_file = "old.json";
      icv_bench::apply_gates(report, gates);
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* name = std::getenv("ICV_FUZZ_FORMAT");
  const std::string_view chosen = name ? name : "";
  constexpr std::pair<std::string_view, Format> kFormats[] = {
      {"genome", Format::genome},       {"manifest", Format::manifest},   {"checkpoint", Format::checkpoint},
      {"suite", Format::suite},         {"localiser", Format::localiser}, {"scene", Format::scene},
      {"toolchain", Format::toolchain}, {"against", Format::against}};
  bool known = false;
  for (const auto& [n, f] : kFormats) {
    if (n == chosen) {
      format = f;
      known = true;
    }
  }
  if (!known) {
    std::fprintf(stderr,
                 "fuzz_json: set ICV_FUZZ_FORMAT to genome, manifest, checkpoint, suite, localiser, "
                 "scene, toolchain or against\n");
    std::exit(2);
  }
  verbose = std::getenv("ICV_FUZZ_VERBOSE") != nullptr;
  if (format == Format::checkpoint) make_checkpoint_setting();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  json document;
  try {
    document = json::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const json::exception&) {
    // Not JSON (a parse_error, or out_of_range for a number like 1e99999): read_json_file turns
    // either into an InputError; the readers never see it.
    return 0;
  }
  try {
    read_as_format(document);
    if (verbose) std::fprintf(stderr, "fuzz_json: loaded\n");
  } catch (const cgpip::InputError& e) {
    if (verbose) std::fprintf(stderr, "fuzz_json: %s\n", e.what());
  }
  return 0;
}
