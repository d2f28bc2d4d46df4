// What surrounds the model's map: the baselines (spectral residual, a centred Gaussian), the centre
// prior, the combination of both eyes' maps, resizing to the image, and the Pearson correlation
// (CC) with a human fixation map as the MIT saliency benchmark computes it.
#pragma once

#include <opencv2/core.hpp>

namespace icv::saliency {

// Hou & Zhang's spectral residual (CVPR 2007) through OpenCV contrib's
// cv::saliency::StaticSaliencySpectralResidual with its defaults (the image reduced to 64x64 grey,
// the result resized back and blurred): a map of the image's size in [0, 1]. Throws
// icv::InputError for an empty image or one that is not 8-bit grey/BGR/BGRA.
cv::Mat1f spectral_residual(const cv::Mat& image);

// A Gaussian centred on the image with standard deviation `sigma_fraction` of each side (so it is
// stretched to the image's aspect ratio), peak 1. Throws std::invalid_argument for an empty size
// or a sigma that is not positive.
cv::Mat1f centre_gaussian(cv::Size size, double sigma_fraction = 0.25);

// The centre prior: map * ((1 - weight) + weight * G), G = centre_gaussian(map size). Multiplying
// (rather than adding G) keeps an empty map empty. weight in [0, 1]; 0 returns the map as it is.
cv::Mat1f apply_centre_prior(const cv::Mat1f& map, double weight, double sigma_fraction = 0.25);

// How both eyes' maps are combined.
enum class EyeCombination {
  mean,  // (L + R) / 2: what both eyes see counts most
  max,   // max(L, R): anything either eye finds salient
};

// One map from both eyes' saliency maps of the same size. `disparity_cells` shifts the right map to
// the left one's coordinates first: a point at column x of the right map lands at x + disparity
// (objects at the vergence distance have disparity 0, the iCub's usual case while fixating). Throws
// icv::InputError when a map is empty or the two differ in size.
cv::Mat1f combine_eyes(const cv::Mat1f& left, const cv::Mat1f& right,
                       EyeCombination how = EyeCombination::mean, double disparity_cells = 0.0);

// A map resized (bicubic, as MATLAB's imresize does) to `size`.
cv::Mat1f resize_map(const cv::Mat1f& map, cv::Size size);

// 8-bit rendering: the map scaled so that its maximum is 255 (an all-zero map stays black).
cv::Mat to_8bit(const cv::Mat1f& map);

// Pearson's correlation coefficient of a saliency map with a fixation map, as the MIT benchmark's
// CC.m computes it: the saliency map resized bicubically to the fixation map's size, both
// z-scored, the mean of their product. `fixation_map` may be 8-bit or float, one channel. Returns
// 0 when either map is constant. Throws icv::InputError for empty or multi-channel maps.
double pearson_cc(const cv::Mat1f& saliency_map, const cv::Mat& fixation_map);

}  // namespace icv::saliency
