#include "cgpip/fitness.hpp"

#include <cmath>

namespace cgpip {

double mcc(const Counts& c) {
  const double tp = static_cast<double>(c.tp), fp = static_cast<double>(c.fp);
  const double tn = static_cast<double>(c.tn), fn = static_cast<double>(c.fn);
  const double denominator = (tp + fp) * (tp + fn) * (tn + fp) * (tn + fn);
  if (denominator <= 0.0) return 0.0;
  return (tp * tn - fp * fn) / std::sqrt(denominator);
}

Counts count_thresholded(const cv::Mat& values, float threshold, const cv::Mat& mask8) {
  CV_Assert(values.type() == CV_32FC1 && mask8.type() == CV_8UC1 && values.size() == mask8.size());
  Counts c;
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    const unsigned char* m = mask8.ptr<unsigned char>(y);
    // Branch-free with 32-bit row counters, so the compiler vectorises the hottest loop.
    int pos_obj = 0, n_obj = 0, pos_bg = 0, n_bg = 0;
    for (int x = 0; x < values.cols; ++x) {
      const int predicted = v[x] > threshold;
      const int is_obj = m[x] == 255;
      const int is_bg = m[x] == 0;
      pos_obj += predicted & is_obj;
      n_obj += is_obj;
      pos_bg += predicted & is_bg;
      n_bg += is_bg;
    }
    c.tp += pos_obj;
    c.fn += n_obj - pos_obj;
    c.fp += pos_bg;
    c.tn += n_bg - pos_bg;
  }
  return c;
}

Counts count_binary(const cv::Mat& prediction8, const cv::Mat& mask8) {
  CV_Assert(prediction8.type() == CV_8UC1 && mask8.type() == CV_8UC1 && prediction8.size() == mask8.size());
  Counts c;
  for (int y = 0; y < mask8.rows; ++y) {
    const unsigned char* p = prediction8.ptr<unsigned char>(y);
    const unsigned char* m = mask8.ptr<unsigned char>(y);
    for (int x = 0; x < mask8.cols; ++x) {
      const bool predicted = p[x] != 0;
      if (m[x] == 255) {
        predicted ? ++c.tp : ++c.fn;
      } else if (m[x] == 0) {
        predicted ? ++c.fp : ++c.tn;
      }
    }
  }
  return c;
}

Metrics metrics(const Counts& c) {
  const auto ratio = [](std::int64_t num, std::int64_t den, bool vacuous) {
    return den == 0 ? (vacuous ? 1.0 : 0.0) : static_cast<double>(num) / static_cast<double>(den);
  };
  Metrics m;
  m.mcc = mcc(c);
  m.iou = ratio(c.tp, c.tp + c.fp + c.fn, true);
  m.f1 = ratio(2 * c.tp, 2 * c.tp + c.fp + c.fn, true);
  m.precision = ratio(c.tp, c.tp + c.fp, c.fn == 0);
  m.recall = ratio(c.tp, c.tp + c.fn, c.fp == 0);
  return m;
}

}  // namespace cgpip
