// The saliency model of Itti, Koch & Niebur (1998), "A model of saliency-based visual attention for
// rapid scene analysis" (IEEE PAMI 20(11)), as ../shared/docs/icub-facts.md summarises it:
//
//   9-level dyadic Gaussian pyramids (level 0 = the image, level k = 1/2^k of it);
//   intensity I = (r+g+b)/3; colour: r, g, b divided by I where I > max(I)/10 (0 elsewhere),
//   broadly tuned R = r-(g+b)/2, G = g-(r+b)/2, B = b-(r+g)/2, Y = (r+g)/2-|r-g|/2-b (negatives
//   to 0), opponency R-G and B-Y; orientation: Gabor energy at 0, 45, 90, 135 degrees on the
//   intensity pyramid;
//   centre-surround |X(c) - X(s)| (X(s) interpolated to level c) at c in {2,3,4}, s = c+3, c+4:
//   6 intensity, 12 colour (6 RG + 6 BY) and 24 orientation maps, 42 feature maps;
//   N(.): scale to [0,1], multiply by (1 - mean of the other local maxima)^2;
//   conspicuity maps summed at level 4 (I = sum N(I(c,s)); C = sum N(RG(c,s)) + N(BY(c,s));
//   O = sum over angles of N(sum N(O(c,s,angle)))); S = (N(I) + N(C) + N(O)) / 3.
//
// With the 1998 N(.) (the default), S lies in [0, 1]: a map with one dominant peak keeps values near 1/3..1,
// a scene of many equal peaks (texture, noise) or no contrast at all (a uniform image) stays near 0, so an
// absolute floor on S says "nothing is salient here". A 320x240 image gives a 20x15 map. See
// docs/saliency.md.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace icv::saliency {

inline constexpr int kPyramidLevels = 9;
inline constexpr int kMapLevel = 4;  // the level of the conspicuity and saliency maps
inline constexpr std::array<int, 3> kCentreLevels{2, 3, 4};
inline constexpr std::array<int, 2> kSurroundDeltas{3, 4};
inline constexpr std::array<int, 4> kOrientationsDeg{0, 45, 90, 135};
inline constexpr int kFeatureMapCount = 42;
// Feature maps whose range is below this are flat (the model's inputs are scaled to [0, 1]: a grey
// level is 0.004); N(.) gives them 0 instead of magnifying float rounding noise.
inline constexpr double kFlatMapRange = 1e-4;

// The even (cosine) and odd (sine) Gabor filters whose energy sqrt(even^2 + odd^2) gives the
// orientation channel at each pyramid level. Defaults: the SaliencyToolbox's (Walther & Koch
// 2006), a circular envelope of 2.33 px over a 7 px period on a 9x9 support.
struct GaborOptions {
  int size = 9;             // odd, pixels
  double sigma = 2.3333;    // envelope standard deviation, pixels
  double wavelength = 7.0;  // carrier period, pixels
  double aspect = 1.0;      // envelope aspect ratio across / along the carrier
};

// Which normalisation operator the model applies to feature and conspicuity maps.
enum class Normalisation {
  local_maxima,  // N(.) of the 1998 paper (the facts page's): the default
  iterative,     // Itti & Koch (2001), "Feature combination strategies...": iterated DoG competition,
                 // the Saliency Toolbox's default; much sparser maps (see docs/saliency.md)
};

struct ModelOptions {
  Normalisation normalisation = Normalisation::local_maxima;
  int iterations = 3;  // of the iterative normalisation (the Saliency Toolbox's default)
  // Local maxima below this fraction of a map's range are ignored by N(.) (Itti's and Walther's
  // implementations use 1/10: otherwise tiny ripples on a flat map count as "many peaks").
  double local_max_threshold = 0.1;
  // r, g, b are divided by I only where I exceeds this fraction of max(I) (the paper's 1/10).
  double colour_intensity_floor = 0.1;
  GaborOptions gabor;
  // Run the three channels (and the four orientations) as parallel TBB tasks. Every task writes
  // its own maps and the sums run in a fixed order, so the result is the same either way.
  bool parallel = true;
};

enum class Channel { intensity, colour, orientation };
const char* to_string(Channel channel);

// One centre-surround feature map |X(c) - X(s)| at level c (before N).
struct FeatureMap {
  Channel channel;
  std::string feature;  // "I", "RG", "BY", "O0", "O45", "O90", "O135"
  int centre;           // c
  int surround;         // s = c + delta
  cv::Mat1f map;        // at level c
};

// Everything the model computes, for inspection and tests.
struct ModelMaps {
  std::vector<cv::Size> level_sizes;  // the 9 pyramid levels
  std::vector<FeatureMap> features;   // the 42 feature maps, intensity, colour, orientation
  cv::Mat1f intensity;                // conspicuity maps at level 4, before the final N(.)
  cv::Mat1f colour;
  cv::Mat1f orientation;
  cv::Mat1f saliency;  // S at level 4, in [0, 1]
};

// The normalisation operator N(.): the map scaled to [0, 1] (min to 0, max to 1), multiplied by
// (1 - m)^2 where m is the mean of its local maxima other than the global one that reach
// `local_max_threshold` (m = 0 when there is none: a lone peak keeps its full weight; a map of
// many equal peaks is driven to 0). A local maximum is a pixel >= its 8 neighbours (ties on a
// plateau count once). A constant map gives zeros, and so does one whose range (max - min) does
// not exceed `min_range`: without it, the rounding noise of a flat region (1e-8) would be blown up
// to full scale. Negative inputs are allowed (the scaling maps the minimum to 0).
cv::Mat1f normalise(const cv::Mat1f& map, double local_max_threshold = 0.1, double min_range = 0.0);

// The iterative normalisation of Itti & Koch (2001): the map clamped at 0 and scaled to [0, 1], then
// `iterations` times M <- max(0, M + M*G_ex - M*G_inh - 0.02 max(M)), G_ex a Gaussian of sigma 2%
// and weight 0.25, G_inh of sigma 25% and weight 2.25 (sigmas relative to the map's larger side,
// kernels truncated at half the smaller side and renormalised at the borders). Isolated peaks grow,
// clusters of peaks and uniform regions die out. A constant or empty map gives zeros.
cv::Mat1f normalise_iterative(const cv::Mat1f& map, int iterations = 3, double min_range = 0.0);

// The local maxima N(.) counts (value >= threshold after scaling to [0,1]), in raster order.
std::vector<cv::Point> local_maxima(const cv::Mat1f& map, double local_max_threshold = 0.1);

// One level down a dyadic Gaussian pyramid: blurred by the 5-tap binomial, then 2x2 area averaging
// to size ceil(size / 2). Every level spans the whole image (pixel j of a level of n pixels sits at
// (j + 0.5) * width / n - 0.5 in the image), the convention cv::resize uses, so maps of different
// levels line up when resized onto each other or onto the image. (cv::pyrDown keeps every second
// pixel instead, which anchors each level at the top-left corner: mixing it with cv::resize
// misplaces a level-8 surround by some 60 image pixels.)
cv::Mat1f pyramid_down(const cv::Mat1f& level);

// A dyadic Gaussian pyramid of `levels` levels, level 0 being `image` itself.
std::vector<cv::Mat1f> gaussian_pyramid(const cv::Mat1f& image, int levels = kPyramidLevels);

// The size of pyramid level `level` for an image of size `image`.
cv::Size level_size(cv::Size image, int level);

class Model {
 public:
  // Throws std::invalid_argument for options out of range (thresholds outside [0, 1), an even or
  // non-positive Gabor size, a non-positive sigma or wavelength).
  explicit Model(ModelOptions options = {});

  const ModelOptions& options() const { return options_; }

  // The saliency map S at level 4 (image size / 16, rounded up) of an 8-bit image: BGR, grey (then
  // the colour channel is 0) or BGRA (alpha ignored). Throws icv::InputError for an empty image
  // or another type. Any size from 1x1 up works; below 16 px a side the map is a single cell.
  cv::Mat1f compute(const cv::Mat& image) const;
  // The same with every intermediate map.
  ModelMaps compute_all(const cv::Mat& image) const;

  // The size of the map compute() returns for an image of size `image`.
  static cv::Size map_size(cv::Size image) { return level_size(image, kMapLevel); }

 private:
  ModelOptions options_;
  std::array<cv::Mat1f, 4> gabor_even_;  // one per angle of kOrientationsDeg
  std::array<cv::Mat1f, 4> gabor_odd_;
};

}  // namespace icv::saliency
