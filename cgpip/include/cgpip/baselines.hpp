// Pixel-wise baseline classifiers for the quality benchmark. Each is trained on the same labelled
// frames as CGP-IP and predicts an 8-bit mask (0 background, 255 object) per image, so evolved
// filters can be compared against simple, standard methods on equal terms.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "cgpip/dataset.hpp"
#include "cgpip/fitness.hpp"

namespace cgpip {

// (1) Otsu's threshold on the best single channel. For each of the 7 channels (make_channels,
// rounded to 8 bits) Otsu's threshold is computed on the pooled training pixels; both polarities
// (object above / at-or-below the threshold) are scored and the channel and polarity with the best
// pooled training MCC are kept.
struct OtsuBaseline {
  int channel = 0;           // index into kChannelNames
  bool object_above = true;  // object is value > threshold (else value <= threshold)
  double threshold = 0.0;    // on the 8-bit channel

  void fit(const std::vector<LabelledImage>& train);
  cv::Mat predict(const cv::Mat& bgr8) const;
  std::string describe() const;
};

// (2) A per-channel box: for each of the 7 channels the [low, high] percentile range of the
// training object pixels; a pixel is object when every channel lies inside its range. (Hue is
// treated as linear, so a red object whose hue wraps around 0 gets a wide box; that is the
// baseline's known weakness, not hidden.)
struct ChannelBoxBaseline {
  double low_percentile = 2.0;
  double high_percentile = 98.0;
  std::array<float, 7> low{}, high{};

  void fit(const std::vector<LabelledImage>& train);
  cv::Mat predict(const cv::Mat& bgr8) const;
  std::string describe() const;
};

// The 22 per-pixel features of the random forest, all computed on the make_channels planes
// (0..255 floats), in this order:
//   0-6    grey, R, G, B, H, S, V
//   7-14   local mean of R, G, B, S in a 5x5 and a 17x17 box (R5, R17, G5, G17, ...)
//   15-18  local standard deviation of grey and S in a 5x5 and a 17x17 box (grey5, grey17, S5, S17)
//   19     gradient magnitude of grey (3x3 Sobel)
//   20     Laplacian of grey (3x3, on a 3x3 Gaussian-smoothed grey)
//   21     local mean of the gradient magnitude in a 17x17 box (edge density)
// Borders are BORDER_REFLECT_101, OpenCV's default.
inline constexpr int kNumPixelFeatures = 22;
const std::array<std::string, kNumPixelFeatures>& pixel_feature_names();
// One row per pixel (row-major), kNumPixelFeatures CV_32F columns.
cv::Mat pixel_features(const cv::Mat& bgr8);

// (3) A random forest (cv::ml::RTrees) on the 22 features, trained on a class-balanced random
// subsample of the training pixels (mask 0 and 255; don't-care pixels are never sampled).
// Deterministic for a seed: the subsample uses cv::RNG(seed) and cv::theRNG() is seeded too.
struct RandomForestBaseline {
  int trees = 50;
  int max_depth = 12;
  int min_sample_count = 5;
  int samples_per_class = 20000;  // at most; fewer when a class has fewer pixels
  std::uint64_t seed = 12345;
  cv::Ptr<cv::ml::RTrees> model;

  void fit(const std::vector<LabelledImage>& train);
  cv::Mat predict(const cv::Mat& bgr8) const;
  std::string describe() const;
};

struct BaselineResult {
  std::string name;    // "otsu", "channel-box", "random-forest"
  std::string detail;  // what was learned, e.g. "S > 97"
  Counts train;        // pooled over the training images
  Counts test;         // pooled over the test images
  double train_mcc = 0.0;
  double test_mcc = 0.0;
  double seconds = 0.0;  // fit + predict wall time
};

struct BaselineOptions {
  RandomForestBaseline forest;  // its tuning parameters (model is ignored)
};

// Trains the three baselines on `train` and scores them on both sets. Throws InputError unless
// the training set has both classes.
std::vector<BaselineResult> run_baselines(const std::vector<LabelledImage>& train,
                                          const std::vector<LabelledImage>& test,
                                          const BaselineOptions& options = {});

}  // namespace cgpip
