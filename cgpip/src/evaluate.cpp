#include "cgpip/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <span>
#include <utility>

#include "cgpip/apply.hpp"
#include "cgpip/rng.hpp"
#include "cgpip/score_bound.hpp"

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

const char* to_string(Pooling p) {
  switch (p) {
    case Pooling::kPooled:
      return "pooled";
    case Pooling::kMean:
      return "mean";
    case Pooling::kMin:
      return "min";
  }
  return "pooled";
}

Pooling pooling_from_string(const std::string& text, const std::string& flag) {
  for (const Pooling p : {Pooling::kPooled, Pooling::kMean, Pooling::kMin}) {
    if (text == to_string(p)) return p;
  }
  throw InputError(flag + " must be pooled, mean or min (got '" + text + "')");
}

void validate(const HoldoutConfig& h) {
  if (!(h.share == 0.0 || (h.share > 0.0 && h.share <= 0.5)))
    throw icv::SettingError({icv::Setting{"holdout"}, " must be 0 or in (0, 0.5]"});
  if (h.tile < 4 || h.tile > 4096)
    throw icv::SettingError({icv::Setting{"holdout_tile"}, " must be in [4, 4096] pixels"});
}

cv::Mat holdout_tiles(cv::Size size, const HoldoutConfig& holdout, std::uint64_t seed) {
  cv::Mat tiles = cv::Mat::zeros(size, CV_8U);
  if (holdout.share <= 0.0) return tiles;
  // Blocks of `per_block` tiles in a row, one held out in each, at a place drawn from the seed.
  const int per_block = std::max(2, static_cast<int>(std::lround(1.0 / holdout.share)));
  const int tiles_x = (size.width + holdout.tile - 1) / holdout.tile;
  const int tiles_y = (size.height + holdout.tile - 1) / holdout.tile;
  Rng rng(seed ^ 0x484f4c44ULL);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int bx = 0; bx < tiles_x; bx += per_block) {
      // Rows shift their blocks so that held-out tiles do not line up in columns.
      const int offset = rng.uniform_int(0, per_block - 1);
      const int tx = bx + offset;
      if (tx >= tiles_x) continue;
      const cv::Rect r(tx * holdout.tile, ty * holdout.tile, holdout.tile, holdout.tile);
      tiles(r & cv::Rect(0, 0, size.width, size.height)).setTo(255);
    }
  }
  return tiles;
}

namespace {

constexpr unsigned char kDontCare = 128;  // any mask value other than 0 and 255

void add_image(TrainingSet& set, const cv::Mat& image, const cv::Mat& mask, const cv::Mat& held_out) {
  set.inputs.push_back(make_channels(image));
  if (held_out.empty()) {
    set.masks.push_back(mask);
    set.coded_masks.push_back(code_mask(mask));
    return;
  }
  cv::Mat fitted = mask.clone(), validation = mask.clone();
  fitted.setTo(kDontCare, held_out);
  validation.setTo(kDontCare, ~held_out);
  // Tiles that hold out all of the object (a small object, a small image) would leave nothing to
  // fit: that image is then fitted whole and has no held-out pixels.
  const auto lost = [&](int value) {
    return cv::countNonZero(mask == value) > 0 && cv::countNonZero(fitted == value) == 0;
  };
  if (lost(255) || lost(0)) {
    fitted = mask;
    validation = cv::Mat(mask.size(), CV_8U, cv::Scalar(kDontCare));
  }
  set.masks.push_back(fitted);
  set.coded_masks.push_back(code_mask(fitted));
  set.validation_masks.push_back(code_mask(validation));
}

}  // namespace

TrainingSet make_training_set(const std::vector<LabelledImage>& images, const AugmentConfig& config,
                              std::uint64_t seed, const HoldoutConfig& holdout, Pooling pooling) {
  validate(holdout);
  TrainingSet set;
  set.pooling = pooling;
  std::vector<cv::Mat> held_out(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto& li = images[i];
    if (holdout.share > 0) held_out[i] = holdout_tiles(li.mask.size(), holdout, seed + i);
    add_image(set, li.image, li.mask, held_out[i]);
  }
  set.originals = static_cast<int>(images.size());
  for (const auto& li : images)
    set.object_shares.push_back(cv::countNonZero(li.mask == 255) / static_cast<double>(li.mask.total()));
  Rng rng(seed ^ 0x4155474dULL);
  for (int k = 0; k < config.copies; ++k) {
    for (std::size_t i = 0; i < images.size(); ++i) {
      const LabelledImage a = augment(images[i], config, rng);
      cv::Mat tiles = held_out[i];
      // A resized copy holds out the same scene pixels (the mask was resized the same way).
      if (!tiles.empty() && tiles.size() != a.mask.size())
        cv::resize(tiles, tiles, a.mask.size(), 0, 0, cv::INTER_NEAREST);
      add_image(set, a.image, a.mask, tiles);
    }
  }
  return set;
}

double pooled_score(const std::vector<Counts>& per_image, Pooling pooling) {
  Counts all;
  for (const Counts& c : per_image) all += c;
  const double pooled = mcc(all);
  if (pooling == Pooling::kPooled) return pooled;
  std::vector<double> scores;
  for (const Counts& c : per_image) {
    const bool both_classes = c.tp + c.fn > 0 && c.tn + c.fp > 0;
    if (both_classes) scores.push_back(mcc(c));
  }
  if (scores.empty()) return pooled;
  double mean = 0.0;
  for (const double s : scores) mean += s;
  mean /= static_cast<double>(scores.size());
  if (pooling == Pooling::kMean) return mean;
  // The worst image in the direction the output is read (inverted when the mean is negative).
  const double sign = mean < 0 ? -1.0 : 1.0;
  double worst = sign * scores.front();
  for (const double s : scores) worst = std::min(worst, sign * s);
  return sign * worst;
}

namespace {

// The counted pixels of every image, for the bound of early rejection; empty when some image has no
// coded mask (then nothing is rejected).
std::vector<ClassSizes> class_sizes(const TrainingSet& set) {
  if (set.coded_masks.size() < set.inputs.size()) return {};
  std::vector<ClassSizes> sizes(set.inputs.size());
  for (std::size_t i = 0; i < sizes.size(); ++i)
    sizes[i] = {set.coded_masks[i].objects, set.coded_masks[i].background};
  return sizes;
}

// Whether the counts of the images done prove that the fitness cannot meet `need`.
bool cannot_meet(const Acceptance& need, std::span<const Counts> known, std::span<const ClassSizes> remaining,
                 Pooling pooling) {
  // 1 - x rounds monotonically, so this is a lower bound on the fitness as evaluate() computes it.
  const double best_reachable = fitness_from_mcc(score_bound(known, remaining, pooling));
  return need.strict ? best_reachable >= need.fitness : best_reachable > need.fitness;
}

}  // namespace

std::vector<std::size_t> rejection_order(const Evaluation& parent) {
  const std::vector<Counts>& c = parent.image_counts;
  const double sign = parent.mcc < 0 ? -1.0 : 1.0;
  // Images without both classes have no MCC of their own: last.
  const auto key = [&](std::size_t i) {
    const bool both = c[i].tp + c[i].fn > 0 && c[i].tn + c[i].fp > 0;
    return both ? sign * mcc(c[i]) : std::numeric_limits<double>::infinity();
  };
  std::vector<std::size_t> order(c.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  return order;
}

Evaluation evaluate(const Phenotype& ph, const TrainingSet& set, const NodeCache* parent, NodeCache* out,
                    EvalCounters& counters, const Acceptance* need) {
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
  std::vector<Counts> per_image(n_images), held_out(set.has_validation() ? n_images : 0);
  // With `need`: the images in the order asked for, and for the bound the counts known so far and
  // the sizes of the images still to do, in that order.
  const std::vector<ClassSizes> sizes = need ? class_sizes(set) : std::vector<ClassSizes>{};
  const bool may_reject = !sizes.empty();
  std::vector<std::size_t> order(n_images);
  for (std::size_t i = 0; i < n_images; ++i) order[i] = i;
  if (may_reject && need->order.size() == n_images) order.assign(need->order.begin(), need->order.end());
  std::vector<Counts> known;
  std::vector<ClassSizes> to_do;
  if (may_reject) {
    for (const std::size_t i : order) to_do.push_back(sizes[i]);
  }
  for (std::size_t t = 0; t < n_images; ++t) {
    const std::size_t i = order[t];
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
    // The held-out count rides along with the training one (the same bits); unused if rejected.
    const bool with_held_out = i < held_out.size() && i < set.coded_masks.size();
    if (with_held_out) {
      count_thresholded(result, ph.threshold, set.coded_masks[i], set.validation_masks[i], per_image[i],
                        held_out[i]);
    } else {
      per_image[i] = i < set.coded_masks.size() ? count_thresholded(result, ph.threshold, set.coded_masks[i])
                                                : count_thresholded(result, ph.threshold, set.masks[i]);
    }
    if (may_reject && t + 1 < n_images) {
      known.push_back(per_image[i]);
      if (cannot_meet(*need, known, std::span<const ClassSizes>(to_do).subspan(t + 1), set.pooling)) {
        Evaluation e;
        for (const Counts& c : known) e.counts += c;
        e.mcc = pooled_score(known, set.pooling);
        e.fitness = std::numeric_limits<double>::infinity();
        e.active_nodes = static_cast<int>(n_steps);
        e.rejected = true;
        return e;
      }
    }
    if (i < held_out.size() && !with_held_out)
      held_out[i] = count_thresholded(result, ph.threshold, set.validation_masks[i]);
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
  Evaluation e;
  for (const Counts& c : per_image) e.counts += c;
  e.mcc = pooled_score(per_image, set.pooling);
  e.image_counts = std::move(per_image);
  e.fitness = fitness_from_mcc(e.mcc);
  e.active_nodes = static_cast<int>(ph.steps.size());
  if (!held_out.empty()) {
    e.validation_mcc = pooled_score(held_out, set.pooling);
    e.validation_fitness = 1.0 - (e.mcc < 0 ? -e.validation_mcc : e.validation_mcc);
  }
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

cv::Mat threshold_output(const cv::Mat& output, float threshold, bool inverted) {
  return inverted ? (output <= threshold) : (output > threshold);
}

cv::Mat vote_masks(const std::vector<cv::Mat>& masks, int needed) {
  CV_Assert(!masks.empty());
  if (masks.size() == 1 && needed <= 1) return masks.front() != 0;
  cv::Mat count = cv::Mat::zeros(masks.front().size(), CV_8U);
  for (const cv::Mat& m : masks) {
    CV_Assert(m.type() == CV_8UC1 && m.size() == count.size());
    cv::add(count, cv::Scalar(1), count, m);  // +1 where the member says "object"
  }
  return count >= needed;
}

DecodedFilter::DecodedFilter(const LoadedGenome& filter)
    : shape_(filter.shape), votes_(filter.votes), max_side_(filter.max_side) {
  if (shape_) validate(*shape_, "the filter's shape step");
  for (int k = 0; k < filter.members(); ++k) {
    const CommitteeMember m = filter.member(k);
    phenotypes_.push_back(decode(m.genome));
    inverted_.push_back(m.inverted());
  }
}

cv::Mat DecodedFilter::run(const Channels& channels) const {
  std::vector<cv::Mat> masks;
  for (std::size_t k = 0; k < phenotypes_.size(); ++k) {
    masks.push_back(
        threshold_output(run_phenotype(phenotypes_[k], channels), phenotypes_[k].threshold, inverted_[k]));
  }
  cv::Mat mask = masks.size() == 1 ? masks.front() : vote_masks(masks, votes_);
  return shape_ ? keep_blobs(mask, *shape_) : mask;
}

Counts count_filter(const LoadedGenome& filter, const TrainingSet& set) {
  const DecodedFilter decoded(filter);
  Counts counts;
  for (std::size_t i = 0; i < set.inputs.size(); ++i)
    counts += count_binary(decoded.run(set.inputs[i]), set.masks[i]);
  return counts;
}

cv::Mat apply_filter(const LoadedGenome& genome, const cv::Mat& image_bgr8) {
  return apply_at_working_scale(image_bgr8, genome.max_side, [&](const Channels& channels) {
    return DecodedFilter(genome).run(channels);
  });
}

}  // namespace cgpip
