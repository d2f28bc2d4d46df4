// Autonomous learning, as in the publications' experiment: saliency picks the most interesting
// point of the scene, the object there is segmented roughly (stereo features, or a dense colour or
// disparity region: icv/autolearn/region.hpp, whichever agrees across the eyes and views), that
// rough segmentation becomes the training set of CGP-IP, and inhibition of return moves attention
// on to the next object, so that one detector is learnt per object without a human mask.
//
// The training set of an object is its stereo view: the left image with the rough mask
// (stereo::SegmentResult::training_mask: 255 object, 128 don't care, 0 background) and the right
// image with the same mask moved by the disparity (Attempt::shift). Everything is deterministic
// for a seed; the evolution's result does not depend on the thread count.
#pragma once

#include <cgpip/committee.hpp>
#include <cgpip/dataset.hpp>
#include <cgpip/evaluate.hpp>
#include <cgpip/evolve.hpp>
#include <functional>
#include <icv/autolearn/region.hpp>
#include <icv/saliency/attention.hpp>
#include <icv/saliency/itti.hpp>
#include <icv/stereo/segment.hpp>
#include <optional>
#include <string>
#include <vector>

namespace icv::autolearn {

// Whether one genome evolved with the whole budget replaces a committee under
// Options::committee_floor. It must fit the rough mask better by more than kOneGenomeMargin (by less,
// the vote's hold on other frames counted for more on the random scenes: docs/benchmarks.md, "A
// committee, or one genome where it fits clearly better"). Where the committee fails
// Options::min_training_mcc, its members could not agree on the region (a shadow, a patch of table,
// two objects at once), and the genome must then fit at least kOneGenomeFit: on the random scenes a
// weaker genome there had found a cue of its own that did not hold on other frames, most under 0.3
// (docs/benchmarks.md, "One genome only where it fits well").
inline constexpr double kOneGenomeMargin = 0.05;
inline constexpr double kOneGenomeFit = 0.9;
inline bool one_genome_fits_better(double committee_mcc, double one_genome_mcc) {
  return one_genome_mcc > committee_mcc + kOneGenomeMargin;
}
inline bool one_genome_replaces(double committee_mcc, double one_genome_mcc, double min_training_mcc) {
  return one_genome_fits_better(committee_mcc, one_genome_mcc) &&
         (committee_mcc >= min_training_mcc || one_genome_mcc >= kOneGenomeFit);
}

struct Options {
  int objects = 3;       // detectors to learn
  int max_attempts = 0;  // fixations tried in all (0: 3 per object)
  saliency::ModelOptions saliency;
  saliency::AttentionOptions attention;  // ior_decay_s infinite by default here: a still scene
  double centre_prior = 0.0;
  stereo::SegmentOptions segment;
  // How the object at a fixation is segmented: "features" (the stereo-feature cluster only, as the
  // publications), "dense" (the region candidates of region.hpp only) or "auto" (both; the dense
  // region when it agrees across the eyes and is not a fragment of the feature cluster's object).
  std::string segmentation = "auto";
  RegionOptions region;
  cgpip::EvolveConfig evolve;  // the budget (max_evals / time_budget) is per object
  cgpip::AugmentConfig augment;
  int max_side = 320;  // the working scale of the evolution
  // How the training images' counts become the fitness, and whether a detector may keep only its
  // blobs of the object's size (cgpip-evolve's --pooling and --shape). Not cgpip-evolve's defaults
  // (mean, auto): on the random-scene benchmark the mean of the images' MCCs lost 2 of 15 good
  // detectors, and the shape step was chosen for 1 of 29 (docs/benchmarks.md, "cgpip-evolve's
  // search in autolearn").
  cgpip::Pooling pooling = cgpip::Pooling::kPooled;
  cgpip::ShapeMode shape = cgpip::ShapeMode::kOff;
  // Members of each detector's committee (1: one genome) and the votes a pixel needs (0: a
  // majority), sharing the per-object budget (cgpip-evolve --committee, --votes). Where members
  // fit their object, the vote drops each member's own false detections on other frames: five
  // gave more good detectors on random scenes (docs/benchmarks.md, "A committee for each detector").
  int committee = 5;
  int votes = 0;
  // A committee whose training MCC stays under this is set against one genome evolved with the
  // whole budget, which replaces it if it fits the rough mask clearly better (one_genome_replaces();
  // 0: never). Members with a fifth of the budget each can miss part of a many-sided object (the
  // scripted tea box's printed sides), and their vote then keeps only the part they share.
  double committee_floor = 0.9;
  // Evolve a detector again with the views it was not segmented in, their oversized detections as
  // background (negatives.hpp), when it marks any there.
  bool oversized_negatives = true;
  // A detector whose training MCC stays under this is not kept: the rough mask was not an object
  // the function set can separate (a shadow, a patch of table), and a weak detector is worse than none.
  double min_training_mcc = 0.7;
  // One object, one detector (checks.hpp): a region more than this share of which lies in an earlier
  // object's rough mask, or in the blobs that object's detector finds in the first view touching
  // that mask, is that object again and is skipped; a larger region that holds more than this share
  // of one earlier rough mask is its whole (a lid, then the cylinder) and replaces it, one holding
  // two is skipped. 1 turns the check off. On the random-scene benchmark it gave 4 more good
  // detectors over 110 scenes and none more under 0.3 (docs/benchmarks.md, "One object, one detector").
  double max_overlap = 0.5;
  // The saliency of each cell is scaled by the share of its pixels off the scene's dominant
  // surface in depth (region.hpp's surface_pixels: the table), so that fewer fixations land on the
  // table's grain and edges. Off by default: on development scenes 500-509 it gave as many good
  // detectors (15), a few from better fixations (mean unseen MCC 0.70, 0.69 without), but on random scene
  // 101 (the e2e test) it moved the fixation on the yellow ball to a point whose colour flood is
  // the table, and another object was learnt instead (docs/benchmarks.md, branch autolearn-20d).
  bool suppress_surface = false;
  Options();
};

// One stereo view of the scene (rectified, or near enough for an epipolar band).
struct View {
  cv::Mat left, right;  // 8-bit BGR, same size
  double time_s = 0.0;
  std::optional<saliency::ViewPose> pose;  // of the left camera, for inhibition in the root frame
};

// One fixation and what came of it.
struct Attempt {
  int index = 0;  // 1, 2, ...
  saliency::Winner fixation;
  stereo::SegmentResult segment;   // the chosen segmentation (the feature counts are the cluster's)
  std::string segmentation;        // which: "features", "colour-10", "grabcut-disparity", ... ("" none)
  std::vector<std::string> tried;  // every segmentation tried and what came of it, one line each
  cv::Point2f shift;               // the right eye's mask is the left one moved by this
  bool learned = false;
  std::string reason;  // why not, when !learned
};

struct LearnedObject {  // also kept in Report::rejected when its training MCC is too low
  int attempt = 0;      // index of the Attempt it came from
  std::string name;     // object-01, object-02, ...
  std::vector<cgpip::LabelledImage> training;  // left and right of each view used, at their own size
  std::vector<int> views;                      // the views they came from
  // Views the object was not segmented in whose pixels the first detector marked in blobs far
  // larger than the object: their pairs, those blobs as background and the rest don't care, follow
  // the segmented views' in `training`, and the detector was evolved again with them.
  std::vector<int> negative_views;
  // The detector as the tools read it: the genome (or committee) at the working scale, with its
  // shape step; training_mcc() is what --min-mcc checks.
  cgpip::LoadedGenome detector;
  cgpip::Evaluation evaluation;  // its (first) genome's, on the training set (don't-care pixels left out)
  cgpip::EvolveStats stats;
  cgpip::StopReason stop = cgpip::StopReason::kMaxEvals;
  // The committee's training MCC when it stayed under Options::committee_floor and was set against
  // one genome, and that genome's (the detector is the genome where one_genome_replaces(), else the
  // committee); both 0 otherwise.
  double committee_mcc = 0.0;
  double one_genome_mcc = 0.0;
};

struct Report {
  std::vector<Attempt> attempts;
  std::vector<LearnedObject> objects;
  std::vector<LearnedObject> rejected;  // evolved, but under min_training_mcc
  cv::Mat1f saliency;                   // the map attention started from
  std::string stopped;  // why the loop ended: "learned N objects", "nothing salient left", ...
};

// Called as the loop goes: "fixation 2 at (153, 98): segmented 41 matches, learning ...".
using Progress = std::function<void(const std::string&)>;

// Attention runs on views[0]; the other views (the same scene later: another pose, other light)
// add training images: each object is segmented in them too, at its fixation (re-projected from
// its 3D point when both views have a pose, else at the same pixel), and a view where that fails
// is left out for that object. More views, better generalisation: the publications trained on
// two images.
// Throws icv::InputError for no views, images that are empty, not 8-bit BGR or of different
// sizes, and for options out of range; an empty scene, a failed segmentation or a cluster too small
// to train on are Attempts with a reason, never a detector.
Report learn(const std::vector<View>& views, const Options& options, const Progress& progress = {},
             const std::atomic<bool>* interrupt = nullptr);

// The right eye's training mask from the left one: moved by -disparity in x (x_right = x_left - d),
// 0 where nothing moved in.
cv::Mat1b shift_mask(const cv::Mat1b& left_mask, float disparity);

}  // namespace icv::autolearn
