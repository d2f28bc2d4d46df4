#include "cgpip/baselines.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cgpip/channels.hpp"

namespace cgpip {

namespace {

cv::Mat to8u(const cv::Mat& channel) {
  cv::Mat out;
  channel.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

Counts pooled_counts(const std::vector<cv::Mat>& predictions, const std::vector<LabelledImage>& set) {
  Counts c;
  for (std::size_t i = 0; i < set.size(); ++i) c += count_binary(predictions[i], set[i].mask);
  return c;
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

cv::Mat local_mean(const cv::Mat& x, int window) {
  cv::Mat m;
  cv::blur(x, m, cv::Size(window, window));
  return m;
}

cv::Mat local_std(const cv::Mat& x, int window) {
  const cv::Mat mean = local_mean(x, window);
  const cv::Mat mean_sq = local_mean(x.mul(x), window);
  cv::Mat var = mean_sq - mean.mul(mean);
  var = cv::max(var, 0.0);  // float cancellation can make it slightly negative
  cv::Mat sd;
  cv::sqrt(var, sd);
  return sd;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Otsu

void OtsuBaseline::fit(const std::vector<LabelledImage>& train) {
  require_both_classes(train, "baseline training set");
  std::array<std::vector<cv::Mat>, kNumChannels> planes;  // 8-bit, per channel, per image
  for (const auto& li : train) {
    const Channels ch = make_channels(li.image);
    for (int c = 0; c < kNumChannels; ++c) planes[c].push_back(to8u(ch[c]));
  }
  double best = -2.0;
  for (int c = 0; c < kNumChannels; ++c) {
    // Otsu sees every pixel of every training image as one population (it is unsupervised).
    std::vector<cv::Mat> rows;
    for (const auto& p : planes[c]) rows.push_back(p.reshape(1, 1));
    cv::Mat pooled;
    cv::hconcat(rows, pooled);
    cv::Mat ignored;
    const double t = cv::threshold(pooled, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    for (const bool above : {true, false}) {
      Counts counts;
      for (std::size_t i = 0; i < train.size(); ++i) {
        const cv::Mat pred = above ? planes[c][i] > t : planes[c][i] <= t;
        counts += count_binary(pred, train[i].mask);
      }
      const double m = mcc(counts);
      if (m > best) {
        best = m;
        channel = c;
        object_above = above;
        threshold = t;
      }
    }
  }
}

cv::Mat OtsuBaseline::predict(const cv::Mat& bgr8) const {
  const cv::Mat plane = to8u(make_channels(bgr8)[channel]);
  return object_above ? cv::Mat(plane > threshold) : cv::Mat(plane <= threshold);
}

std::string OtsuBaseline::describe() const {
  return std::string(kChannelNames[channel]) + (object_above ? " > " : " <= ") + format_number(threshold);
}

// ---------------------------------------------------------------------------------------------
// Per-channel box

void ChannelBoxBaseline::fit(const std::vector<LabelledImage>& train) {
  require_both_classes(train, "baseline training set");
  std::array<std::vector<float>, kNumChannels> values;
  for (const auto& li : train) {
    const Channels ch = make_channels(li.image);
    for (int y = 0; y < li.mask.rows; ++y) {
      const unsigned char* m = li.mask.ptr<unsigned char>(y);
      for (int x = 0; x < li.mask.cols; ++x) {
        if (m[x] != 255) continue;
        for (int c = 0; c < kNumChannels; ++c) values[c].push_back(ch[c].ptr<float>(y)[x]);
      }
    }
  }
  auto percentile = [](std::vector<float>& v, double p) {
    const auto k = static_cast<std::size_t>(std::lround(p / 100.0 * static_cast<double>(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  for (int c = 0; c < kNumChannels; ++c) {
    low[c] = percentile(values[c], low_percentile);
    high[c] = percentile(values[c], high_percentile);
  }
}

cv::Mat ChannelBoxBaseline::predict(const cv::Mat& bgr8) const {
  const Channels ch = make_channels(bgr8);
  cv::Mat result(bgr8.size(), CV_8U, cv::Scalar(255));
  for (int c = 0; c < kNumChannels; ++c) {
    cv::Mat inside;
    cv::inRange(ch[c], cv::Scalar(low[c]), cv::Scalar(high[c]), inside);
    result &= inside;
  }
  return result;
}

std::string ChannelBoxBaseline::describe() const {
  std::ostringstream s;
  for (int c = 0; c < kNumChannels; ++c) {
    s << (c ? " " : "") << kChannelNames[c] << "[" << std::lround(low[c]) << "," << std::lround(high[c])
      << "]";
  }
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Random forest

const std::array<std::string, kNumPixelFeatures>& pixel_feature_names() {
  static const std::array<std::string, kNumPixelFeatures> names = {
      "grey",         "R",       "G",        "B",       "H",      "S",       "V",
      "meanR5",       "meanR17", "meanG5",   "meanG17", "meanB5", "meanB17", "meanS5",
      "meanS17",      "sdGrey5", "sdGrey17", "sdS5",    "sdS17",  "gradMag", "laplacian",
      "meanGradMag17"};
  return names;
}

cv::Mat pixel_features(const cv::Mat& bgr8) {
  const Channels ch = make_channels(bgr8);
  const cv::Mat& grey = ch[0];
  const cv::Mat& sat = ch[5];
  std::vector<cv::Mat> f(ch.begin(), ch.end());
  for (int c : {1, 2, 3, 5}) {  // R, G, B, S: colour context around the pixel
    f.push_back(local_mean(ch[c], 5));
    f.push_back(local_mean(ch[c], 17));
  }
  for (const cv::Mat* x : {&grey, &sat}) {  // texture
    f.push_back(local_std(*x, 5));
    f.push_back(local_std(*x, 17));
  }
  cv::Mat dx, dy, magnitude;
  cv::Sobel(grey, dx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, dy, CV_32F, 0, 1, 3);
  cv::magnitude(dx, dy, magnitude);
  f.push_back(magnitude);
  cv::Mat smooth, laplacian;
  cv::GaussianBlur(grey, smooth, cv::Size(3, 3), 0);
  cv::Laplacian(smooth, laplacian, CV_32F, 1);
  f.push_back(laplacian);
  f.push_back(local_mean(magnitude, 17));
  CV_Assert(static_cast<int>(f.size()) == kNumPixelFeatures);
  cv::Mat merged;
  cv::merge(f, merged);
  return merged.reshape(1, bgr8.rows * bgr8.cols);
}

void RandomForestBaseline::fit(const std::vector<LabelledImage>& train) {
  require_both_classes(train, "baseline training set");
  std::vector<cv::Mat> features;
  struct Index {
    int image, row;
  };
  std::vector<Index> object, background;
  for (int i = 0; i < static_cast<int>(train.size()); ++i) {
    features.push_back(pixel_features(train[i].image));
    const cv::Mat flat = train[i].mask.reshape(1, 1);
    const unsigned char* m = flat.ptr<unsigned char>(0);
    for (int p = 0; p < flat.cols; ++p) {
      if (m[p] == 255) object.push_back({i, p});
      if (m[p] == 0) background.push_back({i, p});
    }
  }
  // Balanced: the same number of pixels of each class, or the rare object would be ignored.
  const std::size_t per_class = std::min<std::size_t>(
      {static_cast<std::size_t>(std::max(1, samples_per_class)), object.size(), background.size()});
  cv::RNG rng(seed);
  auto sample = [&](std::vector<Index>& v) {  // partial Fisher-Yates: first per_class are chosen
    for (std::size_t k = 0; k < per_class; ++k) {
      const int j = static_cast<int>(k) + rng.uniform(0, static_cast<int>(v.size() - k));
      std::swap(v[k], v[static_cast<std::size_t>(j)]);
    }
    v.resize(per_class);
  };
  sample(object);
  sample(background);

  cv::Mat samples(static_cast<int>(2 * per_class), kNumPixelFeatures, CV_32F);
  cv::Mat responses(static_cast<int>(2 * per_class), 1, CV_32S);
  int r = 0;
  for (const auto* v : {&background, &object}) {
    const int label = v == &object ? 1 : 0;
    for (const Index& ix : *v) {
      features[static_cast<std::size_t>(ix.image)].row(ix.row).copyTo(samples.row(r));
      responses.at<int>(r) = label;
      ++r;
    }
  }

  cv::theRNG().state = seed;  // RTrees draws its bootstrap samples from OpenCV's RNG
  model = cv::ml::RTrees::create();
  model->setMaxDepth(max_depth);
  model->setMinSampleCount(min_sample_count);
  model->setRegressionAccuracy(0.0f);
  model->setUseSurrogates(false);
  model->setMaxCategories(2);
  model->setCalculateVarImportance(false);
  model->setActiveVarCount(0);  // sqrt(22) features tried per split
  model->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, trees, 0.0));
  model->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses));
}

cv::Mat RandomForestBaseline::predict(const cv::Mat& bgr8) const {
  CV_Assert(model && model->isTrained());
  cv::Mat labels;
  model->predict(pixel_features(bgr8), labels);
  cv::Mat plane = labels.reshape(1, bgr8.rows);
  return plane > 0.5f;
}

std::string RandomForestBaseline::describe() const {
  return std::to_string(trees) + " trees, depth " + std::to_string(max_depth) + ", " +
         std::to_string(kNumPixelFeatures) + " features";
}

// ---------------------------------------------------------------------------------------------

std::vector<BaselineResult> run_baselines(const std::vector<LabelledImage>& train,
                                          const std::vector<LabelledImage>& test,
                                          const BaselineOptions& options) {
  require_both_classes(train, "baseline training set");
  std::vector<BaselineResult> results;
  auto score = [&](const std::string& name, auto& baseline) {
    const auto start = std::chrono::steady_clock::now();
    baseline.fit(train);
    std::vector<cv::Mat> train_pred, test_pred;
    for (const auto& li : train) train_pred.push_back(baseline.predict(li.image));
    for (const auto& li : test) test_pred.push_back(baseline.predict(li.image));
    BaselineResult r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.name = name;
    r.detail = baseline.describe();
    r.train = pooled_counts(train_pred, train);
    r.test = pooled_counts(test_pred, test);
    r.train_mcc = mcc(r.train);
    r.test_mcc = mcc(r.test);
    results.push_back(r);
  };
  OtsuBaseline otsu;
  score("otsu", otsu);
  ChannelBoxBaseline box;
  score("channel-box", box);
  RandomForestBaseline forest = options.forest;
  forest.model.reset();
  score("random-forest", forest);
  return results;
}

}  // namespace cgpip
