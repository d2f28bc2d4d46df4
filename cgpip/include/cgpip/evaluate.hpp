// Running phenotypes on images: the training set, incremental evaluation and applying a filter.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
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

// How the per-image confusion counts become one training score.
//  kPooled: the MCC of all pixels together (the close-up frame, with the most object pixels, dominates);
//  kMean:   the mean of the images' MCCs;
//  kMin:    the worst image's MCC.
// Images without both classes (in the counted pixels) have no MCC and are left out of kMean/kMin.
enum class Pooling { kPooled, kMean, kMin };
const char* to_string(Pooling p);
// "pooled", "mean" or "min"; throws InputError naming `flag` otherwise.
Pooling pooling_from_string(const std::string& text, const std::string& flag);

// Pixels of the training images kept out of the fitness to judge candidates on: square tiles of
// `tile` pixels (at the working scale), one tile in every 1/share, drawn from the seed in each
// block of tiles so that the held-out pixels cover the whole image.
struct HoldoutConfig {
  double share = 0.0;  // 0: no held-out pixels; otherwise in (0, 0.5]
  int tile = 32;
};
// Throws InputError naming the flag when a value is out of range.
void validate(const HoldoutConfig& holdout);

// The search's defaults, shared by cgpip-evolve and cgpip-bench suite; chosen by the measurements
// in docs/benchmarks.md ("Filters that generalise"): the mean of the images' MCCs generalised
// better than the pooled MCC, and a quarter of the pixels held out gives the estimate at no
// measurable cost in test MCC.
inline constexpr Pooling kDefaultPooling = Pooling::kMean;
inline constexpr HoldoutConfig kDefaultHoldout{.share = 0.25, .tile = 32};

// The images the fitness is computed on: every training image (and its augmented copies) as the
// 7 channels plus its mask.
struct TrainingSet {
  std::vector<Channels> inputs;
  std::vector<cv::Mat> masks;               // the pixels the fitness counts (held-out tiles are don't care)
  std::vector<CodedMask> coded_masks;       // masks[i] prepared for the fitness count (same order)
  std::vector<CodedMask> validation_masks;  // the held-out pixels of each image; empty: none
  int originals = 0;                        // the first `originals` entries are the unaugmented images
  std::vector<double> object_shares;        // each original's object pixels, share of its pixels
  Pooling pooling = Pooling::kPooled;
  bool has_validation() const { return !validation_masks.empty(); }
};
TrainingSet make_training_set(const std::vector<LabelledImage>& images, const AugmentConfig& config,
                              std::uint64_t seed, const HoldoutConfig& holdout = {},
                              Pooling pooling = Pooling::kPooled);

// The held-out tile map of an image of `size`: 255 where a pixel is held out, 0 elsewhere.
cv::Mat holdout_tiles(cv::Size size, const HoldoutConfig& holdout, std::uint64_t seed);

// One score from per-image counts under a pooling rule: a signed MCC-like value in [-1, 1] whose
// sign says whether the output is inverted.
double pooled_score(const std::vector<Counts>& per_image, Pooling pooling);

// The node outputs of one individual on every training image, by structural step key. Images are
// immutable once computed, so offspring share them with their parent without copying.
using NodeCache = std::unordered_map<std::uint64_t, std::vector<cv::Mat>>;

struct EvalCounters {
  std::int64_t computed_nodes = 0;  // node outputs computed
  std::int64_t reused_nodes = 0;    // node outputs taken from the parent's cache
};

struct Evaluation {
  Counts counts;         // all counted training pixels together
  double mcc = 0.0;      // the training score under the set's pooling (pooled: the MCC of `counts`)
  double fitness = 1.0;  // 1 - |mcc|
  int active_nodes = 0;
  double validation_mcc = 0.0;      // the same score on the held-out pixels (0 without them)
  double validation_fitness = 1.0;  // 1 - validation_mcc in the sign of mcc
  // Stopped early: the images evaluated prove that the fitness cannot reach the Acceptance asked
  // for. Then fitness is +infinity, the other scores are those of the images evaluated, and no
  // node output was stored.
  bool rejected = false;
  std::vector<Counts> image_counts;  // each image's counts, in the set's order (empty when rejected)
};

// What an evaluation must reach to matter (an offspring, to replace its parent): a fitness of at
// most `fitness`, or below it when `strict`.
struct Acceptance {
  double fitness = 1.0;
  bool strict = false;
  // The order to evaluate the images in (a permutation of the set's; empty: the set's order). The
  // scores do not depend on it, only how soon a hopeless evaluation stops.
  std::span<const std::size_t> order;
};

// The images from the parent's worst to its best (read in the sign of its score): an offspring
// usually fails where its parent is weakest, so it is rejected after fewer images.
std::vector<std::size_t> rejection_order(const Evaluation& parent);

// Evaluates a phenotype on the set. Node outputs found in `parent` (may be null) are reused;
// every node output of this individual is stored in `out` (may be null). With `need`, the images
// are evaluated one by one until their counts prove the fitness cannot meet it (then the result is
// `rejected`); an evaluation that is not rejected is the same as without `need`.
Evaluation evaluate(const Phenotype& ph, const TrainingSet& set, const NodeCache* parent, NodeCache* out,
                    EvalCounters& counters, const Acceptance* need = nullptr);

// The phenotype's output image (before the threshold) on one frame's channels.
cv::Mat run_phenotype(const Phenotype& ph, const Channels& channels);

// A member's 0/255 mask: its output above the threshold (at or below it when inverted).
cv::Mat threshold_output(const cv::Mat& output, float threshold, bool inverted);

// The committee's vote: 255 where at least `needed` of the 0/255 masks are non-zero, 0 elsewhere.
// Emitted committees call the same function (icImage::vote), so they give the same masks.
cv::Mat vote_masks(const std::vector<cv::Mat>& masks, int needed);

// A filter decoded once: every member's phenotype, its inversion, and the votes needed.
class DecodedFilter {
 public:
  explicit DecodedFilter(const LoadedGenome& filter);
  // 7 channels at the working scale in, the 0/255 CV_8U mask at that scale out (after the vote
  // and the shape step).
  cv::Mat run(const Channels& channels) const;
  int max_side() const { return max_side_; }

 private:
  std::vector<Phenotype> phenotypes_;
  std::vector<bool> inverted_;
  std::optional<ShapeStep> shape_;
  int votes_ = 1;
  int max_side_ = 0;
};

// The filter's confusion counts on every counted pixel of the set (its own masks, vote and shape
// step included), all images together.
Counts count_filter(const LoadedGenome& filter, const TrainingSet& set);

// Applies a genome (or committee) to an 8-bit image exactly as every consumer does: shrink to the
// genome's working scale, run, threshold (inverted when the genome's MCC is negative), vote when it
// is a committee, and return a 0/255 mask at the image's own size (nearest neighbour).
cv::Mat apply_filter(const LoadedGenome& genome, const cv::Mat& image_bgr8);

}  // namespace cgpip
