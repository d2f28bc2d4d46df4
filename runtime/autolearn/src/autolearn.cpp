#include "icv/autolearn/autolearn.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "choose.hpp"
#include "icv/autolearn/checks.hpp"
#include "icv/autolearn/negatives.hpp"
#include "icv/saliency/maps.hpp"

namespace icv::autolearn {

Options::Options() {
  // A still scene: a place once visited stays visited for the whole session.
  attention.ior_decay_s = std::numeric_limits<double>::infinity();
  attention.min_saliency = 0.05;
  // The iCub's eyes verge rather than being rectified: what is nearer than the fixation distance has
  // a positive disparity, what is farther a negative one, and the rows differ by a few pixels.
  segment.matching.min_disparity = -48.0;
  segment.matching.max_disparity = 48.0;
  segment.matching.epipolar_band = 8.0;
  // Objects a few tens of pixels wide at 320x240 carry few strong corners: a lower FAST threshold
  // and a smaller cluster still give a usable rough mask (the margin absorbs the rest).
  segment.features.fast_threshold = 10;
  segment.min_cluster_matches = 5;
}

cv::Mat1b shift_mask(const cv::Mat1b& left_mask, float disparity) {
  cv::Mat1b out(left_mask.size(), uchar{0});
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -static_cast<double>(disparity), 0, 1, 0);
  cv::warpAffine(left_mask, out, m, left_mask.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

namespace {

void check(const View& view, const Options& o) {
  if (view.left.empty() || view.right.empty())
    throw icv::InputError("autolearn: an image of the stereo view is empty");
  if (view.left.type() != CV_8UC3 || view.right.type() != CV_8UC3)
    throw icv::InputError("autolearn: the stereo view's images must be 8-bit colour");
  if (view.left.size() != view.right.size()) {
    throw icv::InputError("autolearn: the left image is " + std::to_string(view.left.cols) + "x" +
                          std::to_string(view.left.rows) + " and the right " +
                          std::to_string(view.right.cols) + "x" + std::to_string(view.right.rows) +
                          ": a stereo pair must be of one size");
  }
  if (o.objects < 1) throw icv::SettingError({icv::Setting{"objects"}, ": at least 1"});
  if (o.max_attempts < 0) throw icv::SettingError({icv::Setting{"max_attempts"}, ": not negative"});
  if (o.max_side < 0) throw icv::SettingError({icv::Setting{"max_side"}, ": not negative"});
  if (!(o.centre_prior >= 0 && o.centre_prior <= 1))
    throw icv::SettingError({icv::Setting{"centre_prior"}, ": within 0..1"});
  if (!(o.min_training_mcc >= 0 && o.min_training_mcc <= 1))
    throw icv::SettingError({icv::Setting{"min_training_mcc"}, ": within 0..1"});
  if (!(o.max_overlap >= 0 && o.max_overlap <= 1))
    throw icv::SettingError({icv::Setting{"max_overlap"}, ": within 0..1"});
  cgpip::validate(cgpip::CommitteeConfig{.members = o.committee, .votes = o.votes});
  if (!(o.committee_floor >= 0 && o.committee_floor <= 1))
    throw icv::SettingError({icv::Setting{"committee_floor"}, ": within 0..1"});
  if (o.segmentation != "auto" && o.segmentation != "features" && o.segmentation != "dense")
    throw icv::SettingError(
        {icv::Setting{"segmentation"}, ": auto, features or dense, not '" + o.segmentation + "'"});
  cgpip::validate(o.evolve);
}

std::string pixel_text(const cv::Point2d& p) {
  std::ostringstream s;
  s << "(" << std::lround(p.x) << ", " << std::lround(p.y) << ")";
  return s.str();
}

// Both classes, and enough of each, or the evolution learns nothing useful.
std::string training_problem(const std::vector<cgpip::LabelledImage>& set) {
  long object = 0, background = 0;
  for (const auto& li : set) {
    object += cv::countNonZero(li.mask == 255);
    background += cv::countNonZero(li.mask == 0);
  }
  if (object < 50) return "the rough mask has too few object pixels to train on";
  if (background < 50) return "the rough mask leaves too little background to train on";
  return "";
}

void check_views(const std::vector<View>& views, const Options& options) {
  if (views.empty()) throw icv::InputError("autolearn: no stereo view to learn from");
  for (const auto& v : views) check(v, options);
  for (const auto& v : views) {
    if (v.left.size() != views[0].left.size())
      throw icv::InputError("autolearn: the learning views differ in size");
  }
}

// Both eyes' saliency of a view, with the centre prior when asked for.
cv::Mat1f saliency_map(const View& view, const Options& options) {
  const saliency::Model model(options.saliency);
  cv::Mat1f map = saliency::combine_eyes(model.compute(view.left), model.compute(view.right));
  if (options.centre_prior > 0) map = saliency::apply_centre_prior(map, options.centre_prior);
  return map;
}

// Each cell's saliency times the share of its pixels off the dominant surface in depth.
void suppress_surface(cv::Mat1f& map, const View& view, const RegionOptions& o) {
  const cv::Mat1b surface = surface_pixels(view.left, view.right, o);
  cv::Mat on;
  cv::resize(surface, on, map.size(), 0, 0, cv::INTER_AREA);
  cv::Mat1f off;
  on.convertTo(off, CV_32F, -1.0 / 255.0, 1.0);
  map = map.mul(off);
}

// Zeroes the saliency map's cells under `rough` (a rectangle of a frame of `frame` size).
void clear_attended(cv::Mat1f& map, const cv::Rect& rough, cv::Size frame) {
  const double sx = static_cast<double>(map.cols) / frame.width,
               sy = static_cast<double>(map.rows) / frame.height;
  const cv::Rect& r = rough;
  const cv::Rect cells(static_cast<int>(std::floor(r.x * sx)), static_cast<int>(std::floor(r.y * sy)),
                       static_cast<int>(std::ceil(r.width * sx)) + 1,
                       static_cast<int>(std::ceil(r.height * sy)) + 1);
  map(cells & cv::Rect(0, 0, map.cols, map.rows)) = 0.0f;
}

// The object `name` of attempt `a` with its training pairs: the first view's, then those of the
// other views where the chosen method segments it too (a view where it does not is left out, and
// said).
LearnedObject training_pairs(const std::string& name, const std::vector<View>& views, const Choice& choice,
                             const Attempt& a, const Options& options,
                             const std::function<void(const std::string&)>& say) {
  LearnedObject object;
  object.attempt = a.index;
  object.name = name;
  object.training.push_back({views[0].left.clone(), a.segment.training_mask.clone(), object.name + "/left"});
  object.training.push_back(
      {views[0].right.clone(), shift_mask(a.segment.training_mask, a.shift), object.name + "/right"});
  object.views.push_back(0);
  for (std::size_t k = 1; k < views.size(); ++k) {
    const std::string tag = object.name + "/view" + std::to_string(k);
    if (choice.method != "features") {
      const RegionCandidate& c = choice.in_views[k];
      const RegionCandidate& first = choice.in_views[0];
      const double ratio = std::min(c.area, first.area) / std::max({c.area, first.area, 1e-9});
      if (!c.usable() || c.eye_agreement < options.region.min_eye_agreement || ratio < 0.5) {
        say("fixation " + std::to_string(a.index) + ", view " + std::to_string(k) + ": " + choice.method +
            " does not segment it there (view left out)");
        continue;
      }
      const cv::Mat1b mask = region_training_mask(c.left, options.segment.margin / 2);
      object.training.push_back({views[k].left.clone(), mask, tag + "/left"});
      object.training.push_back({views[k].right.clone(), shift_mask(mask, c.shift), tag + "/right"});
      object.views.push_back(static_cast<int>(k));
      continue;
    }
    cv::Mat1b hull(views[0].left.size(), uchar{0});
    if (a.segment.hull.size() >= 3) cv::fillConvexPoly(hull, a.segment.hull, cv::Scalar(255));
    const auto at = fixation_in(views[k], a.fixation, views[0], hull);
    if (!at) continue;
    const stereo::SegmentResult seg = stereo::segment_at(views[k].left, views[k].right, *at, options.segment);
    if (!seg.ok) {
      say("fixation " + std::to_string(a.index) + ", view " + std::to_string(k) + ": " + seg.reason +
          " (view left out)");
      continue;
    }
    object.training.push_back({views[k].left.clone(), seg.training_mask.clone(), tag + "/left"});
    object.training.push_back(
        {views[k].right.clone(), shift_mask(seg.training_mask, seg.disparity), tag + "/right"});
    object.views.push_back(static_cast<int>(k));
  }
  return object;
}

// One detector search: a committee of `members` (1: one genome) sharing the object's budget.
struct Search {
  cgpip::LoadedGenome detector;
  cgpip::Evaluation evaluation;
  cgpip::EvolveStats stats;
  cgpip::StopReason stop = cgpip::StopReason::kMaxEvals;
};

Search search(const cgpip::TrainingSet& set, const cgpip::EvolveConfig& evolve, const Options& options,
              int members, const std::atomic<bool>* interrupt) {
  // A one-member committee is the plain evolution (the first member has the run's seed).
  cgpip::CommitteeEvolution evolution(set, evolve,
                                      {.members = members, .votes = options.votes, .shape = options.shape});
  Search out;
  out.stop = evolution.run({}, interrupt);
  out.detector = evolution.result(options.max_side);
  out.evaluation = evolution.first().best_evaluation();
  out.stats = evolution.stats();
  return out;
}

// Evolves the object's detector on its training pairs at the working scale (a seed of its own for
// each attempt). A committee that fits the rough mask worse than options.committee_floor is set
// against one genome given the whole budget, which replaces it where it fits clearly better and well.
void evolve_detector(LearnedObject& object, const Options& options, int attempt,
                     const std::atomic<bool>* interrupt) {
  std::vector<cgpip::LabelledImage> scaled;
  for (const auto& li : object.training) {
    scaled.push_back({cgpip::to_working_scale(li.image, options.max_side),
                      cgpip::mask_to_working_scale(li.mask, options.max_side), li.name});
  }
  cgpip::EvolveConfig evolve = options.evolve;
  evolve.seed = options.evolve.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
  const cgpip::TrainingSet set =
      cgpip::make_training_set(scaled, options.augment, evolve.seed, cgpip::HoldoutConfig{}, options.pooling);
  Search found = search(set, evolve, options, options.committee, interrupt);
  object.committee_mcc = object.one_genome_mcc = 0.0;
  const double committee_mcc = std::abs(found.detector.training_mcc());
  if (options.committee > 1 && committee_mcc < options.committee_floor && !(interrupt && interrupt->load())) {
    Search single = search(set, evolve, options, 1, interrupt);
    object.committee_mcc = committee_mcc;
    cgpip::EvolveStats spent = found.stats;  // both searches' evaluations and time count
    spent += single.stats;
    object.one_genome_mcc = std::abs(single.detector.training_mcc());
    if (one_genome_replaces(committee_mcc, object.one_genome_mcc, options.min_training_mcc))
      found = std::move(single);
    found.stats = spent;
  }
  object.detector = std::move(found.detector);
  object.evaluation = std::move(found.evaluation);
  object.stats = found.stats;
  object.stop = found.stop;
}

// Says how a committee under the floor fared against one genome, when they were compared.
void say_committee(const LearnedObject& object, const Options& options,
                   const std::function<void(const std::string&)>& say) {
  if (object.committee_mcc <= 0) return;
  std::string verdict = "one genome with the whole budget fits " + cv::format("%.3f", object.one_genome_mcc);
  if (!object.detector.is_committee())
    verdict += ", better: it replaces it";
  else if (!one_genome_fits_better(object.committee_mcc, object.one_genome_mcc))
    verdict += ", no better: kept";
  else
    verdict += ", under the " + cv::format("%.2f", kOneGenomeFit) +
               " asked of one genome where the committee fails --min-mcc";
  say(object.name + ": the committee's training MCC " + cv::format("%.3f", object.committee_mcc) +
      " is under " + cv::format("%.2f", options.committee_floor) + "; " + verdict);
}

// Why a detector under --min-mcc is not kept, with the one genome it was set against if that fit
// better but not well enough to replace it.
std::string weak_fit(const LearnedObject& object, const Options& options) {
  std::string why = "the evolved detector separates the rough mask with MCC " +
                    cv::format("%.3f", std::abs(object.detector.training_mcc())) + " only (" +
                    cv::format("%.2f", options.min_training_mcc) + " needed)";
  if (object.detector.is_committee() && one_genome_fits_better(object.committee_mcc, object.one_genome_mcc))
    why += "; one genome fits it " + cv::format("%.3f", object.one_genome_mcc) + ", under the " +
           cv::format("%.2f", kOneGenomeFit) + " asked of it there";
  return why;
}

// The object's detector, evolved again with the views it was not segmented in as background
// where it marks oversized blobs there (negatives.hpp).
void learn_detector(LearnedObject& object, const std::vector<View>& views, const Options& options,
                    int attempt, const std::function<void(const std::string&)>& say,
                    const std::atomic<bool>* interrupt) {
  evolve_detector(object, options, attempt, interrupt);
  say_committee(object, options, say);
  if (!options.oversized_negatives || (interrupt && interrupt->load())) return;
  const int added = add_oversized_negatives(object, views);
  if (added == 0) return;
  say(object.name + ": its detector marks blobs over " + cv::format("%.0f", kOversizedBlob) +
      " times the object's area in " + std::to_string(added) +
      " view(s) it was not segmented in; evolving it again with them as background");
  const cgpip::EvolveStats first = object.stats;
  evolve_detector(object, options, attempt, interrupt);
  say_committee(object, options, say);
  object.stats += first;
}

// Adds a detector learnt to the report; one learnt from a region holding an earlier object as its
// part (Known::whole_of) takes that object's place, and the earlier attempt is no longer a learnt one.
void keep(Report& report, LearnedObject object, const Known& known,
          const std::function<void(const std::string&)>& say) {
  if (known.whole_of < 0) {
    report.objects.push_back(std::move(object));
    return;
  }
  LearnedObject& part = report.objects[static_cast<std::size_t>(known.whole_of)];
  Attempt& earlier = report.attempts[static_cast<std::size_t>(part.attempt - 1)];
  earlier.learned = false;
  earlier.reason = "a part of the region of fixation " + std::to_string(object.attempt) +
                   ", which replaces it (" + known.why_whole + ")";
  say(object.name + ": replaces the detector of fixation " + std::to_string(part.attempt) + ", " +
      known.why_whole);
  part = std::move(object);
}

}  // namespace

Report learn(const std::vector<View>& views, const Options& options, const Progress& progress,
             const std::atomic<bool>* interrupt) {
  check_views(views, options);
  const View& view = views[0];
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  Report report;
  // An attempt that learns nothing: its reason, said and kept.
  const auto give_up = [&](Attempt& a, const std::string& reason) {
    a.reason = reason;
    say("fixation " + std::to_string(a.index) + " at " + pixel_text(a.fixation.pixel) + ": " + a.reason);
    report.attempts.push_back(std::move(a));
  };
  cv::Mat1f map = saliency_map(view, options);
  if (options.suppress_surface) suppress_surface(map, view, options.region);
  report.saliency = map.clone();
  saliency::Attention attention(options.attention);
  const int max_attempts = options.max_attempts > 0 ? options.max_attempts : 3 * options.objects;
  const cv::Size size = view.left.size();

  while (static_cast<int>(report.objects.size()) < options.objects) {
    if (interrupt && interrupt->load()) {
      report.stopped = "interrupted";
      break;
    }
    if (static_cast<int>(report.attempts.size()) >= max_attempts) {
      report.stopped = "no more attempts (" + std::to_string(max_attempts) + ")";
      break;
    }
    const auto winner = attention.next_winner(map, size, view.time_s, view.pose);
    if (!winner) {
      report.stopped = "nothing salient left";
      break;
    }
    Attempt a;
    a.index = static_cast<int>(report.attempts.size()) + 1;
    a.fixation = *winner;
    const cv::Point fixation(std::clamp(static_cast<int>(std::lround(winner->pixel.x)), 0, size.width - 1),
                             std::clamp(static_cast<int>(std::lround(winner->pixel.y)), 0, size.height - 1));
    a.segment = stereo::segment_at(view.left, view.right, fixation, options.segment);
    Choice choice = choose(views, *winner, fixation, a.segment, options, a.tried);
    if (choice.method.empty()) {
      give_up(a, choice.reason);
      continue;
    }
    a.segmentation = choice.method;
    if (choice.method != "features") {
      describe(a.segment, choice.left, options.segment.margin);
      a.shift = choice.shift;
    } else {
      a.shift = cv::Point2f(-a.segment.disparity, 0.0f);
    }
    // The whole object is attended now, not just the disk around the fixation.
    clear_attended(map, a.segment.rough, size);
    cv::Mat1b core;
    cv::compare(a.segment.training_mask, 255, core, cv::CMP_EQ);
    const Known known = compare_with_learnt(core, view.left, report.objects, options.max_overlap);
    if (!known.again.empty()) {
      give_up(a, "skipped: " + known.again);
      continue;
    }
    // A region that holds an earlier object as its part is learnt under that object's name.
    const std::string name = known.whole_of >= 0
                                 ? report.objects[static_cast<std::size_t>(known.whole_of)].name
                                 : cv::format("object-%02d", static_cast<int>(report.objects.size()) + 1);
    LearnedObject object = training_pairs(name, views, choice, a, options, say);
    if (const std::string problem = training_problem(object.training); !problem.empty()) {
      give_up(a, problem);
      continue;
    }
    say("fixation " + std::to_string(a.index) + " at " + pixel_text(winner->pixel) + ": " + a.segmentation +
        ", object " + std::to_string(a.segment.object.width) + "x" + std::to_string(a.segment.object.height) +
        " px, learning " + object.name);
    learn_detector(object, views, options, a.index, say, interrupt);
    const double training_mcc = std::abs(object.detector.training_mcc());
    const std::string mcc = cv::format("%.3f", training_mcc);
    if (training_mcc < options.min_training_mcc) {
      a.reason = weak_fit(object, options);
      say("fixation " + std::to_string(a.index) + ": " + a.reason + ", not kept");
      report.attempts.push_back(std::move(a));
      report.rejected.push_back(std::move(object));
      continue;
    }
    a.learned = true;
    say(object.name + ": training MCC " + mcc + " after " + std::to_string(object.stats.evaluations) +
        " evaluations");
    report.attempts.push_back(std::move(a));
    keep(report, std::move(object), known, say);
  }
  if (report.stopped.empty())
    report.stopped = "learned " + std::to_string(report.objects.size()) + " objects";
  return report;
}

}  // namespace icv::autolearn
