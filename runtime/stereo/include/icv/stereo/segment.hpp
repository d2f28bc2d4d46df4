// Rough object segmentation at a fixation point from sparse stereo features, as in the
// publications' autonomous-learning experiment: match FAST/Gabor features between the eyes,
// cluster the matches greedily by image position and disparity, take the cluster at (or nearest
// to) the fixation point, and its bounding rectangle plus a margin as the rough object mask. Also
// the training mask CGP-IP learns from: 255 object, 0 background, 128 don't care (the engine's MCC
// counts only 0 and 255; cgpip/fitness.hpp).
//
// segment_at works on the images shrunk to `working_width` (the feature, matching and clustering
// options are in those pixels; at the default 320 they are the iCub's 320x240); everything it
// returns (rectangles, hull, matches, disparity, mask) is in the pixels of the images given, as are
// the margin, the minimum area and the fixation distance.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icv/stereo/features.hpp"

namespace icv::stereo {

struct ClusterOptions {
  // A match joins a cluster through a member this near in the left image (at 320 px wide, 1000
  // corners of which a third or so match lie about 15 px apart).
  double link_radius = 20.0;
  double link_disparity = 1.5;     // ... whose disparity differs from its own by at most this
  double cluster_disparity = 4.0;  // ... and the cluster's mean disparity by at most this
};

struct Cluster {
  std::vector<int> members;  // indices into the matches, in the order they joined
  float mean_disparity = 0.0f;
};

// Greedy clustering: seeds in order of decreasing similarity (ties by index); each cluster grows
// breadth-first through the links above. Every match ends in exactly one cluster.
std::vector<Cluster> cluster_matches(const std::vector<StereoMatch>& matches,
                                     const ClusterOptions& options = {});

enum class ObjectShape { hull, rectangle };

struct SegmentOptions {
  int working_width = 320;  // images wider than this are shrunk to it first; 0 = as given
  FeatureOptions features;
  MatchOptions matching;
  ClusterOptions clustering;
  int min_cluster_matches = 8;                   // fewer matches: too small to train on
  double min_object_area = 200.0;                // hull area in input pixels; smaller: too small to train on
  int margin = 20;                               // input pixels around the object rectangle: the rough mask
  double max_fixation_distance = 20;             // input pixels from the fixation to the cluster's hull
  ObjectShape object_shape = ObjectShape::hull;  // what the training mask calls object
};

enum class SegmentFailure {
  none,
  no_features,        // no usable corners in one of the images (an empty scene)
  no_matches,         // corners, but none matched between the eyes
  no_cluster,         // no cluster near the fixation point
  cluster_too_small,  // the cluster there has too few matches or too small an area
  no_background,      // the rough mask covers the whole image: nothing to call background
};
const char* to_string(SegmentFailure failure);

struct SegmentResult {
  bool ok = false;
  SegmentFailure failure = SegmentFailure::none;
  std::string reason;  // one line when !ok

  cv::Rect object;                   // bounding rectangle of the cluster's left-image features
  cv::Rect rough;                    // object grown by the margin, clipped to the image: the rough mask
  std::vector<cv::Point> hull;       // convex hull of the cluster's left-image features
  float disparity = 0.0f;            // median disparity of the cluster, input pixels
  bool fixation_inside = false;      // the fixation lies in the hull
  double fixation_distance = 0;      // from the fixation to the hull, 0 inside
  std::vector<StereoMatch> cluster;  // the chosen cluster's matches, input pixels
  cv::Mat1b training_mask;           // 255 / 128 / 0, the size of the input; empty when !ok

  // What was found on the way (also when !ok), for reports.
  int left_features = 0, right_features = 0, matches = 0, clusters = 0;
};

// Segments the object at `fixation` (left-image pixels) in a rectified 8-bit pair: the cluster of
// the matched feature nearest to the fixation (within max_fixation_distance). Throws
// icv::InputError when an image is empty, the two differ in size or type, or the fixation lies
// outside the image; every other failure is a result with ok = false and a reason (never a mask).
SegmentResult segment_at(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                         const SegmentOptions& options = {});

// The training mask: 0 outside `rough`, 128 inside it, 255 inside `object_polygon` (filled).
cv::Mat1b make_training_mask(cv::Size size, const std::vector<cv::Point>& object_polygon, cv::Rect rough);

}  // namespace icv::stereo
