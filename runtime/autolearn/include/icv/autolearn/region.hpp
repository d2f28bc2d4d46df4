// Dense segmentation of the object at a fixation, for objects with or without texture (issue 20).
//
// The sparse FAST/Gabor clusters of stereo::segment_at need corners on the object; a plain-coloured
// box, cup or ball has none inside its outline. Here the candidates are dense regions around the
// fixation, each made in the left eye and then made again, independently, in the right eye at the
// place the left region matches (a masked template match along the epipolar band):
//
//  - colour: a flood fill of the smoothed Lab image from the fixation's colour, at a few tolerances;
//  - grabcut: OpenCV's grabCut seeded by the dense SGBM disparity region at the fixation (pixels
//    connected to it at its disparity) or by the colour region, the fixation itself sure object.
//  - <method>+join: the method's region joined with the colour regions that meet it at its depth
//    (a cylinder's lit lid and its body), the same region when none does.
//
// A candidate's eye agreement is the IoU of the left mask moved by the match with the right one;
// across views, the area it has in each view. Regions that are the table, the wall or a shadow
// (too large, running along the image's sides, or of their surround's hue and not brighter) are
// recognised and named, never chosen.
//
// All pixels are those of the images given; the work is done at `working_width`.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace icv::autolearn {

struct RegionOptions {
  int working_width = 320;
  std::vector<double> colour_tolerances{6, 10, 15};  // a, b units of 8-bit Lab; L gets 2.5x
  int max_disparity = 48;                            // |x_left - x_right| searched, working pixels
  int epipolar_band = 8;                             // rows searched either side, working pixels
  // The dense disparity over the whole width (stereo::DisparityOptions::full_width): without it the
  // 48 working columns at either side have none, and a region there cannot be told from the table
  // or the wall in depth. Off: on 100 random scenes it changed good detectors 174 -> 172 and those
  // kept under 0.3 not at all (docs/benchmarks.md, "The sides in depth").
  bool full_width_disparity = false;
  double disparity_tolerance = 1.5;                  // the disparity region, working pixels
  double min_area = 0.004;                           // of the image: smaller is no object to learn
  double max_area = 0.20;                            // of the image: larger is the table or the wall
  double min_eye_agreement = 0.6;                    // IoU of the two eyes' masks
  bool grabcut = true;
  // With segmentation "auto", a dense region must cover this much of the feature cluster's hull
  // (when there is one) to be chosen over it: less is a part of a textured object.
  // A region whose score (eye agreement x views) reaches strong_score needs to cover only half.
  double min_hull_cover = 0.8;
  double strong_score = 0.85;
  // An object stands nearer to the eyes than the surface around it (the table it stands on, the wall
  // behind it); a patch of table or wall lies on that surface, whatever its colour. A plane fitted to
  // the dense disparity of a ring around the region (RANSAC, inliers within relief_fit) is the
  // surface; a region less than min_relief of whose known disparities lie more than
  // relief_disparity nearer than that plane is the table or the wall. Working pixels: on patches of
  // the simulated table, 95% of a ring's disparities (median) lie within 1 px of its plane and the
  // patch's median lies within -0.6..0.5 px of it (10th..90th percentile), so 1.5 px is three times
  // that spread; at the simulated iCub's 0.068 m baseline and 257 px focal length (320 px wide) it
  // is about 2 cm of depth at 0.5 m: an object a few cm tall stands off over most of its image,
  // its base only within 1.5 px of the table. min_relief: on development scenes 500-509 the
  // regions at fixations on the table or the wall had 0-4% of them nearer, those on objects 24% or
  // more (a rough mask holds its object's base, some table, and a ball cut by the image's edge
  // little of its top); 0 turns the check off.
  double relief_disparity = 1.5;
  double relief_fit = 1.0;
  double min_relief = 0.15;
  // The chosen region joined with the colour regions that meet it at its depth (a lid and its body)
  // is chosen instead when its score reaches join_score of the region's.
  bool join = true;
  double join_score = 0.8;
};

// How a region stands off the surface around it in depth (region_relief).
struct Relief {
  bool decided = false;  // false: too few known disparities in the region or its ring, or no
                         // plane holds most of the ring (nothing is said then)
  int region_known = 0;  // known disparities in the region's core (its outline's SGBM smear left out)
  int ring_known = 0;
  double ring_inliers = 0;  // share of the ring's known disparities on the plane
  double nearer = 0;        // share of the region's known disparities nearer than the plane
  double median_off = 0;    // median of (disparity - plane) over the region, working pixels
};

// One candidate segmentation of one view.
struct RegionCandidate {
  std::string method;        // "colour-6", "grabcut-disparity", ...
  cv::Mat1b left;            // 255 object, 0 not; input pixels
  cv::Mat1b right;           // the same object segmented in the right eye
  cv::Point2f shift;         // right = left + shift (x: minus the disparity), input pixels
  double eye_agreement = 0;  // IoU(left moved by shift, right)
  double area = 0;           // share of the image
  std::string background;    // why it is the table, the wall or a shadow; "" when it is not
  bool surface = false;      // too large or along the image's sides: the table or the wall
  bool usable() const { return background.empty() && eye_agreement > 0; }
};

// Every candidate at `fixation` (left-image pixels) of an 8-bit BGR pair. Throws icv::InputError
// for empty images, images of different sizes or types, or a fixation outside the image.
std::vector<RegionCandidate> region_candidates(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                               const RegionOptions& options = {});

// As above; `disparity` also receives the pair's SGBM disparity at the working width, on which the
// candidates were judged, so that more regions of the pair can be judged by flat_of without a
// second SGBM.
std::vector<RegionCandidate> region_candidates(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                               const RegionOptions& options, cv::Mat1f& disparity);

// The same method as `like` (its name) at another fixation, e.g. in another view; an empty
// candidate (method "") when that method makes nothing there.
RegionCandidate region_candidate(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                 const std::string& method, const RegionOptions& options = {});

// Where the object `mask` of `image` (fixated at `fixation`) is in `other`, another view of the same
// scene (the head moved, the light changed): a masked normalised-correlation match of the object and
// its rim within `radius` pixels; the fixation's pixel there, or nullopt when no place correlates
// at `min_correlation`.
std::optional<cv::Point> find_again(const cv::Mat& image, const cv::Mat1b& mask, cv::Point fixation,
                                    const cv::Mat& other, int radius, double min_correlation = 0.6,
                                    const RegionOptions& options = {});

// Why the region `mask` (255 object) of `image` is the table, the wall or a shadow rather than an
// object: too large, running along the image's sides, or of its surround's hue and not brighter;
// "" when none of these.
std::string background_of(const cv::Mat& image, const cv::Mat1b& mask, const RegionOptions& options = {});

// How the region `mask` (255 object; the disparity's size) stands off a plane fitted to the known
// disparities of a ring around it (kUnknown where SGBM gives none). Deterministic.
Relief region_relief(const cv::Mat1f& disparity, const cv::Mat1b& mask, const RegionOptions& options = {});

// region_relief of the region `mask` (255 object) of the left image of an 8-bit BGR pair, on the
// SGBM disparity of the pair at the working width (as region_candidates computes it). Throws
// icv::InputError for images unlike region_candidates' or a mask not of their size.
Relief relief_of(const cv::Mat& left, const cv::Mat& right, const cv::Mat1b& mask,
                 const RegionOptions& options = {});

// Why that region lies on the surface around it in depth: "the region does not stand off its
// surround in depth (...): the table or the wall"; "" when it does, or when that cannot be told.
std::string flat_of(const cv::Mat& left, const cv::Mat& right, const cv::Mat1b& mask,
                    const RegionOptions& options = {});

// The same on `disparity`, the pair's from region_candidates (the mask at the images' size).
std::string flat_of(const cv::Mat1f& disparity, const cv::Mat1b& mask, const RegionOptions& options = {});

// The pixels of the left image (input size) on the scene's dominant surface in depth: the plane
// most known SGBM disparities of the pair lie on within relief_disparity (RANSAC at the working
// width), when it holds at least a third of them (the table in front of the head); empty (all 0)
// when none does. Objects stand off it, save where they touch it. Deterministic.
cv::Mat1b surface_pixels(const cv::Mat& left, const cv::Mat& right, const RegionOptions& options = {});

// The training mask of a dense region: 255 on the object shrunk by 2 px, 0 beyond `band` px around
// it, 128 (don't care) between: the outline of a rough mask is never trusted to the pixel.
cv::Mat1b region_training_mask(const cv::Mat1b& object, int band);

// `mask` moved by (dx, dy), 0 where nothing moved in.
cv::Mat1b shift_mask(const cv::Mat1b& mask, cv::Point2f shift);

}  // namespace icv::autolearn
