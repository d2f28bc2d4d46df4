// Confusion counts and the Matthews correlation coefficient, the CGP-IP fitness.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace cgpip {

// Pixel counts of a binary prediction against a mask. Mask pixels other than 0 and 255 are
// "don't care" and are not counted.
struct Counts {
  std::int64_t tp = 0, fp = 0, tn = 0, fn = 0;
  Counts& operator+=(const Counts& o) {
    tp += o.tp;
    fp += o.fp;
    tn += o.tn;
    fn += o.fn;
    return *this;
  }
  std::int64_t total() const { return tp + fp + tn + fn; }
};

// MCC = (TP*TN - FP*FN) / sqrt((TP+FP)(TP+FN)(TN+FP)(TN+FN)), 0 when the denominator is 0.
double mcc(const Counts& c);

// The usual segmentation figures of some counts. A ratio whose denominator is 0 is 1 when the truth
// has nothing the ratio could miss (no object to find, nothing found) and 0 otherwise.
struct Metrics {
  double mcc = 0.0, iou = 0.0, f1 = 0.0, precision = 0.0, recall = 0.0;
};
Metrics metrics(const Counts& c);

// Fitness f = 1 - |MCC|: lower is better, 0 is perfect.
inline double fitness_from_mcc(double m) { return 1.0 - (m < 0 ? -m : m); }

// Counts of (values > threshold) against an 8-bit mask; values CV_32FC1, same size as mask.
Counts count_thresholded(const cv::Mat& values, float threshold, const cv::Mat& mask8);

// A mask prepared for the evaluator's threshold count: a bit a pixel for "object" and one for
// "background" (neither: don't care), 64 pixels a word, every row starting a new word. The count
// then reads only the values and a quarter of a byte a pixel of mask: compare, pack the comparisons
// into bits, AND, popcount. Built once per training image.
struct CodedMask {
  cv::Size size;
  int words_per_row = 0;
  std::vector<std::uint64_t> object_bits, background_bits;
  std::int64_t objects = 0, background = 0;
};
CodedMask code_mask(const cv::Mat& mask8);

// The same counts as count_thresholded(values, threshold, mask8) for the mask `mask` was made of.
Counts count_thresholded(const cv::Mat& values, float threshold, const CodedMask& mask);

// Both counts of count_thresholded against two masks of the values' size (training and held-out
// pixels) in one pass: the thresholded row is packed into bits once.
void count_thresholded(const cv::Mat& values, float threshold, const CodedMask& first,
                       const CodedMask& second, Counts& first_counts, Counts& second_counts);

// Counts of a binary 8-bit prediction (non-zero = object) against a mask.
Counts count_binary(const cv::Mat& prediction8, const cv::Mat& mask8);

}  // namespace cgpip
