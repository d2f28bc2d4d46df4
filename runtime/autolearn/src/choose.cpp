#include "choose.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace icv::autolearn {

std::optional<cv::Point> fixation_in(const View& view, const saliency::Winner& w, const View& first,
                                     const cv::Mat1b& object) {
  cv::Point2d p = w.pixel;
  if (!(w.point && view.pose)) {
    // No pose: the object found again by its looks, anywhere in the image. Between two views the
    // head may have turned far: with a window of a quarter of the width, 158 of 289 candidates on
    // random scenes 1100-1119 held in no other view, over the whole image 95.
    const cv::Point at(static_cast<int>(std::lround(w.pixel.x)), static_cast<int>(std::lround(w.pixel.y)));
    return find_again(first.left, object, at, view.left, std::max(view.left.cols, view.left.rows), 0.5);
  }
  {
    const Eigen::Vector3d in_camera = view.pose->root_from_camera.inverse() * *w.point;
    const auto px = view.pose->camera.project(in_camera);
    if (!px) return std::nullopt;
    p = {px->x(), px->y()};
  }
  const cv::Point q(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  if (q.x < 0 || q.y < 0 || q.x >= view.left.cols || q.y >= view.left.rows) return std::nullopt;
  return q;
}

void describe(stereo::SegmentResult& segment, const cv::Mat1b& mask, int margin) {
  const cv::Rect image(0, 0, mask.cols, mask.rows);
  std::vector<cv::Point> points;
  cv::findNonZero(mask, points);
  segment.ok = true;
  segment.failure = stereo::SegmentFailure::none;
  segment.reason.clear();
  segment.object = cv::boundingRect(points) & image;
  const cv::Rect o = segment.object;
  segment.rough = cv::Rect(o.x - margin, o.y - margin, o.width + 2 * margin, o.height + 2 * margin) & image;
  segment.hull.clear();
  cv::convexHull(points, segment.hull);
  segment.training_mask = region_training_mask(mask, margin / 2);
}

namespace {

std::string fixed(double v) { return cv::format("%.2f", v); }

// How well a candidate of views[0] holds in the other views: its eyes' agreement there times the
// ratio of its areas (the head moves a little between views, the object does not change size much).
double view_agreement(const RegionCandidate& first, const RegionCandidate& other) {
  if (!other.usable() || first.area <= 0) return 0.0;
  return other.eye_agreement * std::min(first.area, other.area) / std::max(first.area, other.area);
}

// The fixation's colour floods most of the image or its sides: the fixation is on the table or the
// wall, and a feature cluster there is the grain of the wood. Then the choice to skip it.
std::optional<Choice> on_a_surface(const std::vector<RegionCandidate>& candidates) {
  int colour = 0, surface = 0;
  for (const auto& c : candidates) {
    if (c.method.rfind("colour-", 0) != 0) continue;
    ++colour;
    if (c.surface) ++surface;
  }
  if (!(colour > 0 && 2 * surface > colour)) return std::nullopt;
  Choice choice;
  for (const auto& c : candidates)
    if (c.surface) {
      choice.reason = "skipped: " + c.background + " (" + std::to_string(surface) + " of " +
                      std::to_string(colour) + " colour regions)";
      break;
    }
  return choice;
}

// A usable candidate's score: its eyes' agreement times (1 + its mean agreement in the other views) / 2;
// `in_views` receives it and its segmentations there. Said in `tried`.
double scored(const std::vector<View>& views, const saliency::Winner& winner, const RegionCandidate& c,
              const RegionOptions& ro, std::vector<RegionCandidate>& in_views,
              std::vector<std::string>& tried) {
  in_views = {c};
  double views_sum = 0;
  for (std::size_t k = 1; k < views.size(); ++k) {
    const auto at = fixation_in(views[k], winner, views.front(), c.left);
    in_views.push_back(at ? region_candidate(views[k].left, views[k].right, *at, c.method, ro)
                          : RegionCandidate{});
    views_sum += view_agreement(c, in_views.back());
  }
  const double views_mean = views.size() > 1 ? views_sum / static_cast<double>(views.size() - 1) : 1.0;
  const double score = c.eye_agreement * (0.5 + 0.5 * views_mean);
  tried.push_back(c.method + ": eyes agree " + fixed(c.eye_agreement) + ", views " + fixed(views_mean) +
                  ", score " + fixed(score));
  return score;
}

// The region chosen may be a part of its object (a lit lid, one face): joined with the regions that
// meet it at its depth, it is chosen instead unless its eyes or views agree much less.
void join_choice(const std::vector<View>& views, const saliency::Winner& winner, cv::Point fixation,
                 const RegionOptions& ro, Choice& choice, double& best_score,
                 std::vector<std::string>& tried) {
  const View& view = views.front();
  RegionCandidate j = region_candidate(view.left, view.right, fixation, choice.method + "+join", ro);
  const bool grown = cv::countNonZero(j.left) > cv::countNonZero(choice.left) * 21 / 20;
  if (!grown || !j.usable() || j.eye_agreement < ro.min_eye_agreement) return;
  std::vector<RegionCandidate> in_views;
  const double score = scored(views, winner, j, ro, in_views, tried);
  if (score < ro.join_score * best_score) return;
  best_score = score;
  choice.method = j.method;
  choice.left = j.left;
  choice.shift = j.shift;
  choice.in_views = std::move(in_views);
}

}  // namespace

Choice choose(const std::vector<View>& views, const saliency::Winner& winner, cv::Point fixation,
              const stereo::SegmentResult& features, const Options& options,
              std::vector<std::string>& tried) {
  Choice choice;
  const View& view = views.front();
  tried.push_back("features: " + (features.ok
                                      ? std::to_string(features.cluster.size()) + " matches, object " +
                                            std::to_string(features.object.width) + "x" +
                                            std::to_string(features.object.height) + " px"
                                      : features.reason));
  if (options.segmentation == "features") {
    if (features.ok) {
      choice.method = "features";
    } else {
      choice.reason = features.reason;
    }
    return choice;
  }
  const RegionOptions& ro = options.region;
  cv::Mat1f disparity;  // the pair's, for the feature cluster's check below
  std::vector<RegionCandidate> candidates = region_candidates(view.left, view.right, fixation, ro, disparity);
  double best_score = 0;
  std::string background, best_weak;
  double best_weak_agreement = -1;
  int backgrounds = 0, weak = 0;
  for (auto& c : candidates) {
    if (!c.background.empty()) {
      tried.push_back(c.method + ": " + c.background);
      if (background.empty()) background = c.background;
      ++backgrounds;
      continue;
    }
    if (c.eye_agreement < ro.min_eye_agreement) {
      tried.push_back(c.method + ": the eyes agree " + fixed(c.eye_agreement) + " only");
      ++weak;
      if (c.eye_agreement > best_weak_agreement) {
        best_weak_agreement = c.eye_agreement;
        best_weak = c.method;
      }
      continue;
    }
    std::vector<RegionCandidate> in_views;
    const double score = scored(views, winner, c, ro, in_views, tried);
    if (score > best_score) {
      best_score = score;
      choice.method = c.method;
      choice.left = c.left;
      choice.shift = c.shift;
      choice.in_views = std::move(in_views);
    }
  }
  if (!choice.method.empty() && ro.join) join_choice(views, winner, fixation, ro, choice, best_score, tried);
  if (auto skipped = on_a_surface(candidates)) return *skipped;
  if (options.segmentation == "auto" && features.ok) {
    // A dense region that covers little of the feature cluster's hull is a fragment of a textured
    // object (one patch of its print): the cluster outlines that object better.
    cv::Mat1b hull(view.left.size(), uchar{0});
    if (features.hull.size() >= 3) cv::fillConvexPoly(hull, features.hull, cv::Scalar(255));
    const double hull_area = cv::countNonZero(hull);
    const double covered =
        choice.left.empty() || hull_area <= 0 ? 0.0 : cv::countNonZero(hull & choice.left) / hull_area;
    if (!choice.method.empty())
      tried.push_back(choice.method + ": covers " + fixed(covered) + " of the feature cluster's hull");
    if (covered < ro.min_hull_cover && !(best_score >= ro.strong_score && covered >= 0.5)) {
      choice = Choice{};
      // A cluster on the table's grain lies on the table in depth, however its colour differs.
      std::string why = background_of(view.left, hull, ro);
      if (why.empty()) why = flat_of(disparity, hull, ro);
      if (!why.empty()) {
        tried.push_back("features: " + why);
        choice.reason = "skipped: " + why + " (the feature cluster)";
      } else {
        choice.method = "features";
      }
      return choice;
    }
  }
  if (choice.method.empty()) {
    if (backgrounds > 0 && backgrounds >= weak) {
      choice.reason = "skipped: " + background;
    } else if (!best_weak.empty()) {
      choice.reason = "no segmentation agrees across the eyes (best: " + best_weak + ", " +
                      fixed(best_weak_agreement) + "; " + fixed(ro.min_eye_agreement) + " needed)";
    } else {
      choice.reason = "no segmentation at the fixation";
    }
    if (!features.ok && options.segmentation == "auto") choice.reason += "; features: " + features.reason;
  }
  return choice;
}

}  // namespace icv::autolearn
