// Running phenotypes on images: the training set, incremental evaluation and applying a filter.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cgpip/channels.hpp"
#include "cgpip/dataset.hpp"
#include "cgpip/fitness.hpp"
#include "cgpip/genome.hpp"

namespace cgpip {

// Photometric (and optional geometric) augmentation of the training images. Each training image
// gets `copies` extra versions with random brightness, contrast, gamma, per-channel colour gain and
// sensor noise, drawn once from the seed so that fitness stays deterministic.
struct AugmentConfig {
  int copies = 0;
  double brightness = 0.15;   // additive shift, fraction of 255 (uniform in +-)
  double contrast = 0.25;     // gain around the mean, uniform in 1 +- contrast
  double gamma = 0.35;        // gamma = exp(uniform(+-gamma))
  double colour = 0.10;       // per-channel gain, uniform in 1 +- colour
  double noise = 4.0;         // Gaussian noise sigma, grey levels
  double scale_jitter = 0.0;  // resize by a factor uniform in 1 +- scale_jitter (0: off)
};

// One augmented copy of an 8-bit BGR image and its mask, drawn from rng.
LabelledImage augment(const LabelledImage& li, const AugmentConfig& config, class Rng& rng);

// The images the fitness is computed on: every training image (and its augmented copies) as the
// 7 channels plus its mask.
struct TrainingSet {
  std::vector<Channels> inputs;
  std::vector<cv::Mat> masks;
  std::vector<CodedMask> coded_masks;  // masks[i] prepared for the fitness count (same order)
  int originals = 0;                   // the first `originals` entries are the unaugmented images
};
TrainingSet make_training_set(const std::vector<LabelledImage>& images, const AugmentConfig& config,
                              std::uint64_t seed);

// The node outputs of one individual on every training image, by structural step key. Images are
// immutable once computed, so offspring share them with their parent without copying.
using NodeCache = std::unordered_map<std::uint64_t, std::vector<cv::Mat>>;

struct EvalCounters {
  std::int64_t computed_nodes = 0;  // node outputs computed
  std::int64_t reused_nodes = 0;    // node outputs taken from the parent's cache
};

struct Evaluation {
  Counts counts;
  double mcc = 0.0;
  double fitness = 1.0;
  int active_nodes = 0;
};

// Evaluates a phenotype on the set. Node outputs found in `parent` (may be null) are reused;
// every node output of this individual is stored in `out` (may be null).
Evaluation evaluate(const Phenotype& ph, const TrainingSet& set, const NodeCache* parent, NodeCache* out,
                    EvalCounters& counters);

// The phenotype's output image (before the threshold) on one frame's channels.
cv::Mat run_phenotype(const Phenotype& ph, const Channels& channels);

// Applies a genome to an 8-bit image exactly as every consumer does: shrink to the genome's working
// scale, run, threshold (inverted when the genome's MCC is negative), and return a 0/255 mask at
// the image's own size (nearest neighbour).
cv::Mat apply_filter(const LoadedGenome& genome, const cv::Mat& image_bgr8);

}  // namespace cgpip
