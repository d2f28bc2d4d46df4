#include "cgpip/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "cgpip/rng.hpp"

namespace cgpip {

namespace {

// The image of slot `slot` for image `i`: a channel, or an earlier step's output. Steps are seen
// through pointers (to the parent's cached images or to this run's), so that reusing an image
// costs no reference count.
const cv::Mat& slot_image(int slot, const Channels& channels, const std::vector<const cv::Mat*>& steps) {
  return slot < kNumChannels ? channels[static_cast<std::size_t>(slot)]
                             : *steps[static_cast<std::size_t>(slot - kNumChannels)];
}

cv::Mat run_step(const Step& s, const Channels& channels, const std::vector<const cv::Mat*>& outputs) {
  const FunctionSpec& spec = function_table()[static_cast<std::size_t>(s.function)];
  if (spec.input_move != InputMove::kNone) return channels[static_cast<std::size_t>(s.channel)];
  const cv::Mat& a = slot_image(s.src0, channels, outputs);
  const cv::Mat& b = slot_image(s.src1, channels, outputs);
  return spec.eval(a, b, s.params);
}

}  // namespace

LabelledImage augment(const LabelledImage& li, const AugmentConfig& config, Rng& rng) {
  const double brightness = rng.uniform(-config.brightness, config.brightness) * 255.0;
  const double contrast = 1.0 + rng.uniform(-config.contrast, config.contrast);
  const double gamma = std::exp(rng.uniform(-config.gamma, config.gamma));
  double gain[3];
  for (double& g : gain) g = 1.0 + rng.uniform(-config.colour, config.colour);
  const double scale =
      config.scale_jitter > 0 ? 1.0 + rng.uniform(-config.scale_jitter, config.scale_jitter) : 1.0;
  const std::uint64_t noise_seed = rng.next();

  cv::Mat f;
  li.image.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::pow(f, gamma, f);
  const cv::Scalar mean = cv::mean(f);
  const double m = (mean[0] + mean[1] + mean[2]) / 3.0;
  std::vector<cv::Mat> planes;
  cv::split(f, planes);
  for (std::size_t c = 0; c < planes.size() && c < 3; ++c) {
    planes[c] = ((planes[c] - m) * contrast + m) * (255.0 * gain[c]) + brightness;
  }
  cv::merge(planes, f);
  if (config.noise > 0) {
    cv::Mat noise(f.size(), f.type());
    cv::RNG cv_rng(noise_seed);
    cv_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(config.noise));
    f += noise;
  }
  LabelledImage out;
  f.convertTo(out.image, CV_8U);  // saturates to 0..255
  out.mask = li.mask;
  out.name = li.name + "#augmented";
  if (scale != 1.0) {
    const cv::Size size(std::max(1, static_cast<int>(std::lround(li.image.cols * scale))),
                        std::max(1, static_cast<int>(std::lround(li.image.rows * scale))));
    cv::resize(out.image, out.image, size, 0, 0, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::resize(li.mask, out.mask, size, 0, 0, cv::INTER_NEAREST);
  }
  return out;
}

TrainingSet make_training_set(const std::vector<LabelledImage>& images, const AugmentConfig& config,
                              std::uint64_t seed) {
  TrainingSet set;
  for (const auto& li : images) {
    set.inputs.push_back(make_channels(li.image));
    set.masks.push_back(li.mask);
    set.coded_masks.push_back(code_mask(li.mask));
  }
  set.originals = static_cast<int>(images.size());
  Rng rng(seed ^ 0x4155474dULL);
  for (int k = 0; k < config.copies; ++k) {
    for (const auto& li : images) {
      const LabelledImage a = augment(li, config, rng);
      set.inputs.push_back(make_channels(a.image));
      set.masks.push_back(a.mask);
      set.coded_masks.push_back(code_mask(a.mask));
    }
  }
  return set;
}

Evaluation evaluate(const Phenotype& ph, const TrainingSet& set, const NodeCache* parent, NodeCache* out,
                    EvalCounters& counters) {
  const std::size_t n_images = set.inputs.size();
  const std::size_t n_steps = ph.steps.size();
  // Per step: the parent's outputs to reuse, or an earlier step of this individual with the same
  // subgraph (computed once), or neither (computed here).
  std::vector<const std::vector<cv::Mat>*> from_parent(n_steps, nullptr);
  std::vector<std::ptrdiff_t> same_as(n_steps, -1);
  for (std::size_t j = 0; j < n_steps; ++j) {
    const std::uint64_t key = ph.steps[j].key;
    if (parent) {
      if (auto it = parent->find(key); it != parent->end()) from_parent[j] = &it->second;
    }
    for (std::size_t k = 0; k < j && !from_parent[j] && same_as[j] < 0; ++k) {
      if (ph.steps[k].key == key) same_as[j] = static_cast<std::ptrdiff_t>(k);
    }
    if (from_parent[j] || same_as[j] >= 0) {
      ++counters.reused_nodes;
    } else {
      ++counters.computed_nodes;
    }
  }
  // Image by image, so that a step's input is usually still in cache when the step runs.
  std::vector<std::vector<cv::Mat>> computed(n_images, std::vector<cv::Mat>(n_steps));
  std::vector<const cv::Mat*> view(n_steps, nullptr);
  Evaluation e;
  for (std::size_t i = 0; i < n_images; ++i) {
    for (std::size_t j = 0; j < n_steps; ++j) {
      if (from_parent[j]) {
        view[j] = &(*from_parent[j])[i];
      } else if (same_as[j] >= 0) {
        view[j] = view[static_cast<std::size_t>(same_as[j])];
      } else {
        computed[i][j] = run_step(ph.steps[j], set.inputs[i], view);
        view[j] = &computed[i][j];
      }
    }
    const cv::Mat& result = slot_image(ph.output_slot, set.inputs[i], view);
    e.counts += i < set.coded_masks.size() ? count_thresholded(result, ph.threshold, set.coded_masks[i])
                                           : count_thresholded(result, ph.threshold, set.masks[i]);
  }
  if (out) {
    for (std::size_t j = 0; j < n_steps; ++j) {
      auto& slot = (*out)[ph.steps[j].key];
      if (!slot.empty()) continue;  // a step with the same subgraph as an earlier one
      if (from_parent[j]) {
        slot = *from_parent[j];
      } else {
        slot.resize(n_images);
        for (std::size_t i = 0; i < n_images; ++i) slot[i] = std::move(computed[i][j]);
      }
    }
  }
  e.mcc = mcc(e.counts);
  e.fitness = fitness_from_mcc(e.mcc);
  e.active_nodes = static_cast<int>(ph.steps.size());
  return e;
}

cv::Mat run_phenotype(const Phenotype& ph, const Channels& channels) {
  std::vector<cv::Mat> outputs(ph.steps.size());
  std::vector<const cv::Mat*> view(ph.steps.size(), nullptr);
  for (std::size_t j = 0; j < ph.steps.size(); ++j) {
    outputs[j] = run_step(ph.steps[j], channels, view);
    view[j] = &outputs[j];
  }
  return slot_image(ph.output_slot, channels, view);
}

cv::Mat apply_filter(const LoadedGenome& genome, const cv::Mat& image_bgr8) {
  const cv::Mat working = to_working_scale(image_bgr8, genome.max_side);
  const Phenotype ph = decode(genome.genome);
  const cv::Mat result = run_phenotype(ph, make_channels(working));
  cv::Mat mask = genome.inverted() ? (result <= ph.threshold) : (result > ph.threshold);
  if (mask.size() != image_bgr8.size()) cv::resize(mask, mask, image_bgr8.size(), 0, 0, cv::INTER_NEAREST);
  return mask;
}

}  // namespace cgpip
