#include "icv/autolearn/region.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string_view>
#include <utility>

#include "icv/base/error.hpp"
#include "icv/stereo/disparity.hpp"
#include "plane.hpp"

namespace icv::autolearn {

cv::Mat1b shift_mask(const cv::Mat1b& mask, cv::Point2f shift) {
  cv::Mat1b out(mask.size(), uchar{0});
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(mask, out, m, mask.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

cv::Mat1b region_training_mask(const cv::Mat1b& object, int band) {
  cv::Mat1b out(object.size(), uchar{0});
  const int b = std::max(1, band);
  cv::Mat1b grown, core;
  cv::dilate(object, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * b + 1, 2 * b + 1}));
  cv::erode(object, core, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  out.setTo(128, grown);
  out.setTo(255, core);
  return out;
}

namespace {

cv::Mat1b disk_of(int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}); }

// The flood tolerance a colour method is named with ("colour-10", "grabcut-colour-10"); none for
// the others.
std::optional<double> tolerance_of(std::string_view method) {
  for (const std::string_view prefix : {"colour-", "grabcut-colour-"})
    if (method.starts_with(prefix)) return std::stod(std::string(method.substr(prefix.size())));
  return std::nullopt;
}

// One eye at the working scale.
struct Eye {
  cv::Mat bgr, lab;  // smoothed
};

Eye prepare(const cv::Mat& image, double f) {
  Eye e;
  cv::Mat small = image;
  if (f != 1.0) {
    const cv::Size size(std::max(1, static_cast<int>(std::lround(image.cols * f))),
                        std::max(1, static_cast<int>(std::lround(image.rows * f))));
    cv::resize(image, small, size, 0, 0, cv::INTER_AREA);
  }
  cv::GaussianBlur(small, e.bgr, {5, 5}, 1.2);
  cv::cvtColor(e.bgr, e.lab, cv::COLOR_BGR2Lab);
  return e;
}

// The connected component of `m` at p (or the nearest one within 3 px), holes filled; empty when none.
cv::Mat1b component_at(const cv::Mat1b& m, cv::Point p, bool fill_holes = true) {
  cv::Mat1i labels;
  cv::connectedComponents(m, labels, 8, CV_32S);
  int label = 0;
  for (int r = 0; r <= 3 && label == 0; ++r) {
    for (int dy = -r; dy <= r && label == 0; ++dy) {
      for (int dx = -r; dx <= r && label == 0; ++dx) {
        const cv::Point q = p + cv::Point(dx, dy);
        if (q.x >= 0 && q.y >= 0 && q.x < m.cols && q.y < m.rows) label = labels(q);
      }
    }
  }
  if (label == 0) return {};
  cv::Mat1b component;
  cv::compare(labels, label, component, cv::CMP_EQ);
  if (!fill_holes) return component;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(component, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat1b filled(m.size(), uchar{0});
  cv::drawContours(filled, contours, -1, cv::Scalar(255), cv::FILLED);
  return filled;
}

cv::Mat1b clean(const cv::Mat1b& m, cv::Point p, bool fill_holes = true) {
  cv::Mat1b out;
  cv::morphologyEx(m, out, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  cv::morphologyEx(out, out, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  return component_at(out, p, fill_holes);
}

cv::Vec3b median_colour(const cv::Mat& lab, cv::Point p) {
  const cv::Rect w = cv::Rect(p.x - 2, p.y - 2, 5, 5) & cv::Rect(0, 0, lab.cols, lab.rows);
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    std::vector<uchar> v;
    for (int y = w.y; y < w.y + w.height; ++y)
      for (int x = w.x; x < w.x + w.width; ++x) v.push_back(lab.at<cv::Vec3b>(y, x)[c]);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    out[c] = v[v.size() / 2];
  }
  return out;
}

cv::Mat1b colour_region(const Eye& eye, cv::Point p, double tol, bool fill_holes = true) {
  cv::Mat lab = eye.lab.clone();
  lab.at<cv::Vec3b>(p) = median_colour(eye.lab, p);
  cv::Mat1b mask(lab.rows + 2, lab.cols + 2, uchar{0});
  const cv::Scalar diff(2.5 * tol, tol, tol);
  cv::floodFill(lab, mask, p, cv::Scalar(), nullptr, diff, diff,
                4 | cv::FLOODFILL_FIXED_RANGE | cv::FLOODFILL_MASK_ONLY | (255 << 8));
  return clean(mask(cv::Rect(1, 1, lab.cols, lab.rows)).clone(), p, fill_holes);
}

// Pixels connected to p at p's disparity (the median of the known ones around it).
cv::Mat1b disparity_region(const cv::Mat1f& disparity, cv::Point p, double tol) {
  std::vector<float> near;
  const cv::Rect w = cv::Rect(p.x - 4, p.y - 4, 9, 9) & cv::Rect(0, 0, disparity.cols, disparity.rows);
  for (int y = w.y; y < w.y + w.height; ++y)
    for (int x = w.x; x < w.x + w.width; ++x)
      if (stereo::known(disparity(y, x))) near.push_back(disparity(y, x));
  if (near.size() < 5) return {};
  std::nth_element(near.begin(), near.begin() + static_cast<long>(near.size() / 2), near.end());
  const float d0 = near[near.size() / 2];
  cv::Mat1b m(disparity.size(), uchar{0});
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const float d = disparity(y, x);
      if (stereo::known(d) && std::abs(d - d0) <= tol) m(y, x) = 255;
    }
  return clean(m, p);
}

// grabCut in the seed's box grown by a quarter; while the object found reaches that box's edge
// (the seed was a patch of a larger object), again in the result's box grown (3 rounds at most).
cv::Mat1b grabcut_region(const Eye& eye, const cv::Mat1b& seed, cv::Point p) {
  if (seed.empty() || cv::countNonZero(seed) == 0) return {};
  const cv::Rect image(0, 0, eye.bgr.cols, eye.bgr.rows);
  cv::Mat1b current = seed, out;
  for (int round = 0; round < 3; ++round) {
    const cv::Rect b = cv::boundingRect(current);
    const int gx = std::max(8, b.width / 4), gy = std::max(8, b.height / 4);
    const cv::Rect rect = cv::Rect(b.x - gx, b.y - gy, b.width + 2 * gx, b.height + 2 * gy) & image;
    if (rect.area() >= image.area() * 9 / 10) break;
    cv::Mat1b gc(eye.bgr.size(), static_cast<uchar>(cv::GC_BGD));
    gc(rect).setTo(cv::GC_PR_BGD);
    gc.setTo(cv::GC_PR_FGD, current);
    gc(cv::Rect(p.x - 2, p.y - 2, 5, 5) & image).setTo(cv::GC_FGD);
    cv::Mat bgd, fgd;
    // grabCut's colour models start from k-means on cv::theRNG(): seeded here, so that the same
    // images give the same mask (the thread's generator is left as it was).
    const cv::RNG saved = cv::theRNG();
    cv::theRNG() = cv::RNG(0x1c5e9d);
    cv::grabCut(eye.bgr, gc, rect, bgd, fgd, 3, cv::GC_INIT_WITH_MASK);
    cv::theRNG() = saved;
    cv::Mat1b fg;
    cv::bitwise_or(gc == cv::GC_FGD, gc == cv::GC_PR_FGD, fg);
    out = clean(fg, p);
    if (out.empty()) break;
    const cv::Rect r = cv::boundingRect(out);
    const bool reaches = (r.x <= rect.x + 1 && rect.x > 0) || (r.y <= rect.y + 1 && rect.y > 0) ||
                         (r.br().x >= rect.br().x - 1 && rect.br().x < image.width) ||
                         (r.br().y >= rect.br().y - 1 && rect.br().y < image.height);
    if (!reaches) break;
    current = out;
  }
  return out;
}

// Where the left region is in the right eye: a masked template match (the region and a 3 px rim of
// what surrounds it, so that its outline counts) within the disparity range and the epipolar band.
bool match_shift(const Eye& l, const Eye& r, const cv::Mat1b& mask, const RegionOptions& o,
                 cv::Point2f& shift) {
  const cv::Rect image(0, 0, l.bgr.cols, l.bgr.rows);
  const cv::Rect b = cv::boundingRect(mask);
  const cv::Rect t = cv::Rect(b.x - 3, b.y - 3, b.width + 6, b.height + 6) & image;
  const cv::Rect window = cv::Rect(t.x - o.max_disparity, t.y - o.epipolar_band,
                                   t.width + 2 * o.max_disparity, t.height + 2 * o.epipolar_band) &
                          image;
  if (window.width < t.width || window.height < t.height) return false;
  cv::Mat1b tmask;
  cv::dilate(mask(t), tmask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  cv::Mat score;
  cv::matchTemplate(r.bgr(window), l.bgr(t), score, cv::TM_SQDIFF, tmask);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(score, &best, nullptr, &at, nullptr);
  shift = cv::Point2f(static_cast<float>(window.x + at.x - t.x), static_cast<float>(window.y + at.y - t.y));
  return true;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

std::string percent(double share) { return std::to_string(static_cast<int>(std::lround(100 * share))) + "%"; }

// Why a region is the table, the wall or a shadow, or "".
std::string background_reason(const Eye& eye, const cv::Mat1b& m, const RegionOptions& o) {
  const double area = static_cast<double>(cv::countNonZero(m)) / static_cast<double>(m.total());
  if (area > o.max_area) return "the region covers " + percent(area) + " of the image: the table or the wall";
  if (area < o.min_area) return "the region is too small to train on (" + percent(area) + " of the image)";
  int sides = 0;
  if (cv::countNonZero(m.row(0)) > 2) ++sides;
  if (cv::countNonZero(m.row(m.rows - 1)) > 2) ++sides;
  if (cv::countNonZero(m.col(0)) > 2) ++sides;
  if (cv::countNonZero(m.col(m.cols - 1)) > 2) ++sides;
  if (sides >= 3 || (sides == 2 && area > 0.05))
    return "the region runs along " + std::to_string(sides) + " sides of the image: the table or the wall";
  cv::Mat1b ring;
  cv::dilate(m, ring, cv::getStructuringElement(cv::MORPH_ELLIPSE, {13, 13}));
  ring &= ~m;
  const cv::Scalar in = cv::mean(eye.lab, m), out = cv::mean(eye.lab, ring);
  const double chroma = std::hypot(in[1] - out[1], in[2] - out[2]);
  if (chroma < 6.0) {
    if (in[0] < out[0] - 12) return "the region is darker than its surround of the same hue: a shadow";
    if (std::abs(in[0] - out[0]) <= 12)
      return "the region has its surround's colour: a patch of table or wall";
  }
  return "";
}

struct Pair {
  Eye left, right;
  cv::Mat1f disparity;  // computed when a method needs it
  double f = 1.0;
  cv::Size input;
};

Pair prepare_pair(const cv::Mat& left, const cv::Mat& right, cv::Point fixation, const RegionOptions& o) {
  if (left.empty() || right.empty()) throw icv::InputError("region segmentation: an image is empty");
  if (left.size() != right.size() || left.type() != right.type() || left.type() != CV_8UC3)
    throw icv::InputError("region segmentation: the images must be 8-bit BGR of one size");
  if (!cv::Rect(0, 0, left.cols, left.rows).contains(fixation))
    throw icv::InputError("region segmentation: the fixation lies outside the image");
  Pair p;
  p.input = left.size();
  p.f = (o.working_width > 0 && left.cols > o.working_width)
            ? static_cast<double>(o.working_width) / left.cols
            : 1.0;
  p.left = prepare(left, p.f);
  p.right = prepare(right, p.f);
  return p;
}

const cv::Mat1f& disparity_of(Pair& p, const RegionOptions& o) {
  if (p.disparity.empty()) {
    stereo::DisparityOptions d;
    d.reference_width = 0;
    d.sgbm.min_disparity = -o.max_disparity;
    d.sgbm.num_disparities = ((2 * o.max_disparity + 15) / 16) * 16;
    d.full_width = o.full_width_disparity;
    p.disparity = stereo::compute_disparity(p.left.bgr, p.right.bgr, d);
  }
  return p.disparity;
}

// Why region `m` (working pixels) lies on the surface around it in depth, or "".
std::string flat_reason(const cv::Mat1f& disparity, const cv::Mat1b& m, const RegionOptions& o) {
  if (o.min_relief <= 0) return "";
  const Relief r = region_relief(disparity, m, o);
  if (!r.decided || r.nearer >= o.min_relief) return "";
  return "the region does not stand off its surround in depth (" + percent(r.nearer) + " of it over " +
         cv::format("%.1f", o.relief_disparity) + " px nearer than the plane around it, " +
         percent(o.min_relief) + " needed): the table or the wall";
}

// The median of the known disparities under `m`; nullopt when fewer than 10 are known.
std::optional<float> median_disparity(const cv::Mat1f& d, const cv::Mat1b& m) {
  std::vector<float> v;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x)
      if (m(y, x) && stereo::known(d(y, x))) v.push_back(d(y, x));
  if (v.size() < 10) return std::nullopt;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// `m` joined with the colour regions (tolerance tol) that touch it along a good part of the smaller
// one's outline at its depth: a cylinder's lit lid and its body, two faces of a box. A region joins
// when it is no background, stands off its surround in depth, and the disparities of the two on
// either side of where they meet agree within disparity_tolerance. Working pixels.
cv::Mat1b joined(const Eye& eye, const cv::Mat1f& d, const cv::Mat1b& m, double tol, const RegionOptions& o) {
  cv::Mat1b near_m, ring, covered;
  cv::dilate(m, near_m, disk_of(2));
  cv::dilate(m, ring, disk_of(5));
  ring.setTo(0, near_m);
  covered = near_m.clone();
  cv::Mat1b out = m.clone(), m_near;
  cv::dilate(m, m_near, disk_of(6));
  const double m_area = cv::countNonZero(m), max_px = o.max_area * static_cast<double>(m.total());
  double out_area = m_area;
  for (int tries = 0; tries < 12; ++tries) {
    cv::Mat1b open_ring = ring.clone();
    open_ring.setTo(0, covered);
    std::vector<cv::Point> left;
    cv::findNonZero(open_ring, left);
    if (left.empty()) break;
    const cv::Point at = left.front();
    // Holes are not filled: a flood of the table around the region holds it and its body as holes.
    cv::Mat1b f = colour_region(eye, at, tol, false);
    cv::circle(covered, at, 3, cv::Scalar(255), cv::FILLED);
    if (f.empty()) continue;
    covered.setTo(255, f);
    const double area = cv::countNonZero(f);
    if (area < o.min_area * static_cast<double>(m.total()) || area + out_area > max_px) continue;
    // Mostly the region itself (its colour floods back into it): no other surface.
    if (2 * cv::countNonZero(f & m) > area) continue;
    // A region joins only where its relief can be told and it stands off (a shadow beside the
    // object, or a patch at the image's edge, often cannot be told).
    const Relief relief = region_relief(d, f, o);
    if (!background_reason(eye, f, o).empty() || !relief.decided || relief.nearer < o.min_relief) continue;
    // Where they meet: each one's pixels within 6 px of the other.
    const cv::Mat1b& smaller = area < m_area ? f : m;
    const cv::Mat1b& other = area < m_area ? m : f;
    cv::Mat1b inner, outline, other_near;
    cv::erode(smaller, inner, disk_of(1));
    cv::subtract(smaller, inner, outline);
    cv::dilate(other, other_near, disk_of(3));
    const double contact =
        cv::countNonZero(outline & other_near) / std::max(1.0, 1.0 * cv::countNonZero(outline));
    if (contact < 0.2) continue;
    cv::Mat1b f_near;
    cv::dilate(f, f_near, disk_of(6));
    cv::Mat1b f_side, m_side;
    cv::bitwise_and(f, m_near, f_side);
    cv::bitwise_and(m, f_near, m_side);
    const auto df = median_disparity(d, f_side), dm = median_disparity(d, m_side);
    if (!df || !dm || std::abs(*df - *dm) > o.disparity_tolerance) continue;
    cv::bitwise_or(out, f, out);
    out_area = cv::countNonZero(out);
  }
  if (out_area == m_area) return m;
  cv::morphologyEx(out, out, cv::MORPH_CLOSE, disk_of(2));
  return out;
}

// A method's name without "+join", and whether it asks for the join.
std::pair<std::string, bool> base_method(const std::string& method) {
  constexpr std::string_view suffix = "+join";
  if (!std::string_view(method).ends_with(suffix)) return {method, false};
  return {method.substr(0, method.size() - suffix.size()), true};
}

// The tolerance the join floods at: the method's own for colour methods, the middle one otherwise.
double join_tolerance(const std::string& method, const RegionOptions& o) {
  if (const auto t = tolerance_of(method)) return *t;
  return o.colour_tolerances.empty() ? 10.0 : o.colour_tolerances[o.colour_tolerances.size() / 2];
}

// The method's mask in the left eye (seed: the left seed mask, or empty to make it).
cv::Mat1b left_mask(Pair& p, cv::Point at, const std::string& method, const RegionOptions& o,
                    cv::Mat1b& seed) {
  if (method.rfind("colour-", 0) == 0) return colour_region(p.left, at, *tolerance_of(method));
  if (method == "grabcut-disparity") {
    seed = disparity_region(disparity_of(p, o), at, o.disparity_tolerance);
  } else if (method.rfind("grabcut-colour-", 0) == 0) {
    seed = colour_region(p.left, at, *tolerance_of(method));
  } else {
    return {};
  }
  const double area =
      seed.empty() ? 0 : static_cast<double>(cv::countNonZero(seed)) / static_cast<double>(seed.total());
  if (area <= 0 || area > 0.5) return {};
  return grabcut_region(p.left, seed, at);
}

RegionCandidate make(Pair& p, cv::Point fixation, const std::string& method, const RegionOptions& o) {
  RegionCandidate c;
  const cv::Point at(std::clamp(static_cast<int>(std::lround(fixation.x * p.f)), 0, p.left.bgr.cols - 1),
                     std::clamp(static_cast<int>(std::lround(fixation.y * p.f)), 0, p.left.bgr.rows - 1));
  cv::Mat1b seed;
  const auto [base, join] = base_method(method);
  cv::Mat1b l = left_mask(p, at, base, o, seed);
  if (l.empty()) return c;
  if (join) l = joined(p.left, disparity_of(p, o), l, join_tolerance(base, o), o);  // l when nothing joins
  c.method = method;
  c.area = static_cast<double>(cv::countNonZero(l)) / static_cast<double>(l.total());
  c.background = background_reason(p.left, l, o);
  c.surface = c.background.find("the table or the wall") != std::string::npos;
  // Not a surface by its size or place (the fixation's colour does not flood the table): a
  // region that lies on the surface around it in depth is no object either.
  if (c.background.empty()) c.background = flat_reason(disparity_of(p, o), l, o);
  cv::Point2f shift;
  cv::Mat1b r;
  if (c.background.empty() && match_shift(p.left, p.right, l, o, shift)) {
    const cv::Point ra(static_cast<int>(std::lround(static_cast<float>(at.x) + shift.x)),
                       static_cast<int>(std::lround(static_cast<float>(at.y) + shift.y)));
    if (cv::Rect(0, 0, l.cols, l.rows).contains(ra)) {
      if (base.rfind("colour-", 0) == 0) {
        r = colour_region(p.right, ra, *tolerance_of(base));
      } else {
        r = grabcut_region(p.right, shift_mask(seed, shift), ra);
      }
      if (join && !r.empty()) {
        // The right eye's disparity, near enough for the join: the left one moved by the region's shift.
        cv::Mat1f moved;
        const cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
        cv::warpAffine(disparity_of(p, o), moved, t, l.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                       cv::Scalar(stereo::kUnknown));
        r = joined(p.right, moved, r, join_tolerance(base, o), o);
      }
    }
    if (!r.empty()) c.eye_agreement = iou(shift_mask(l, shift), r);
  }
  const auto up = [&](const cv::Mat1b& m) {
    cv::Mat1b out;
    if (m.empty()) return cv::Mat1b(p.input, uchar{0});
    cv::resize(m, out, p.input, 0, 0, cv::INTER_NEAREST);
    return out;
  };
  c.left = up(l);
  c.right = up(r);
  c.shift = shift * static_cast<float>(1.0 / p.f);
  return c;
}

std::vector<RegionCandidate> candidates_of(Pair& p, cv::Point fixation, const RegionOptions& options) {
  std::vector<std::string> methods;
  for (double t : options.colour_tolerances) methods.push_back("colour-" + std::to_string(std::lround(t)));
  if (options.grabcut) {
    methods.push_back("grabcut-disparity");
    for (double t : options.colour_tolerances)
      methods.push_back("grabcut-colour-" + std::to_string(std::lround(t)));
  }
  std::vector<RegionCandidate> out;
  for (const auto& m : methods) {
    RegionCandidate c = make(p, fixation, m, options);
    if (!c.method.empty()) out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

std::vector<RegionCandidate> region_candidates(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                               const RegionOptions& options) {
  Pair p = prepare_pair(left, right, fixation, options);
  return candidates_of(p, fixation, options);
}

std::vector<RegionCandidate> region_candidates(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                               const RegionOptions& options, cv::Mat1f& disparity) {
  Pair p = prepare_pair(left, right, fixation, options);
  std::vector<RegionCandidate> out = candidates_of(p, fixation, options);
  disparity = disparity_of(p, options);
  return out;
}

std::optional<cv::Point> find_again(const cv::Mat& image, const cv::Mat1b& mask, cv::Point fixation,
                                    const cv::Mat& other, int radius, double min_correlation,
                                    const RegionOptions& options) {
  if (image.empty() || other.empty() || image.size() != other.size() || mask.size() != image.size())
    throw icv::InputError("find_again: the images and the mask must be of one size");
  const double f = (options.working_width > 0 && image.cols > options.working_width)
                       ? static_cast<double>(options.working_width) / image.cols
                       : 1.0;
  const Eye a = prepare(image, f), b = prepare(other, f);
  cv::Mat1b m;
  cv::resize(mask, m, a.bgr.size(), 0, 0, cv::INTER_NEAREST);
  if (cv::countNonZero(m) == 0) return std::nullopt;
  const cv::Rect all(0, 0, a.bgr.cols, a.bgr.rows);
  const cv::Rect box = cv::boundingRect(m);
  const cv::Rect t = cv::Rect(box.x - 6, box.y - 6, box.width + 12, box.height + 12) & all;
  const int r = static_cast<int>(std::lround(radius * f));
  const cv::Rect window = cv::Rect(t.x - r, t.y - r, t.width + 2 * r, t.height + 2 * r) & all;
  if (window.width < t.width || window.height < t.height) return std::nullopt;
  cv::Mat1b tmask;
  cv::dilate(m(t), tmask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11}));
  cv::Mat score;
  cv::matchTemplate(b.bgr(window), a.bgr(t), score, cv::TM_CCOEFF_NORMED, tmask);
  cv::patchNaNs(score, -1.0);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
  if (best < min_correlation) return std::nullopt;
  const cv::Point2d moved((window.x + at.x - t.x) / f, (window.y + at.y - t.y) / f);
  const cv::Point q(static_cast<int>(std::lround(fixation.x + moved.x)),
                    static_cast<int>(std::lround(fixation.y + moved.y)));
  if (!cv::Rect(0, 0, image.cols, image.rows).contains(q)) return std::nullopt;
  return q;
}

std::string background_of(const cv::Mat& image, const cv::Mat1b& mask, const RegionOptions& options) {
  if (image.empty() || image.type() != CV_8UC3 || mask.size() != image.size())
    throw icv::InputError("background_of: an 8-bit BGR image and a mask of its size");
  const double f = (options.working_width > 0 && image.cols > options.working_width)
                       ? static_cast<double>(options.working_width) / image.cols
                       : 1.0;
  const Eye e = prepare(image, f);
  cv::Mat1b m;
  cv::resize(mask, m, e.bgr.size(), 0, 0, cv::INTER_NEAREST);
  return background_reason(e, m, options);
}

Relief region_relief(const cv::Mat1f& disparity, const cv::Mat1b& mask, const RegionOptions& o) {
  if (disparity.size() != mask.size())
    throw icv::InputError("region_relief: the mask must be the disparity's size");
  Relief out;
  const double area = cv::countNonZero(mask);
  if (area <= 0) return out;
  // SGBM's block (7 px) smears a surface's disparity ~3 px over its outline: the region's core is
  // its mask eroded by that, and the ring begins that far out; it is as wide as half the region's
  // equivalent radius (6..20 px), so that it holds the surface the region lies on or stands on.
  const int gap = 3;
  const int width = std::clamp(static_cast<int>(std::lround(0.5 * std::sqrt(area / CV_PI))), 6, 20);
  cv::Mat1b core, inner, outer;
  cv::erode(mask, core, disk_of(gap));
  if (cv::countNonZero(core) < 20) core = mask.clone();
  cv::dilate(mask, inner, disk_of(gap));
  cv::dilate(mask, outer, disk_of(gap + width));
  cv::Mat1b ring;
  cv::subtract(outer, inner, ring);
  const std::vector<cv::Point3f> ring_pts = known_points(disparity, ring, 1);
  const std::vector<cv::Point3f> region_pts = known_points(disparity, core, 1);
  out.ring_known = static_cast<int>(ring_pts.size());
  out.region_known = static_cast<int>(region_pts.size());
  // Too little to tell: under 30 known disparities, or under a fifth of the pixels.
  if (out.ring_known < 30 || out.ring_known < cv::countNonZero(ring) / 5 || out.region_known < 20 ||
      out.region_known < cv::countNonZero(core) / 5)
    return out;
  int on = 0;
  const Plane plane = fit_plane(ring_pts, o.relief_fit, on);
  out.ring_inliers = static_cast<double>(on) / out.ring_known;
  std::vector<float> off;
  int nearer = 0;
  for (const auto& q : region_pts) {
    off.push_back(q.z - static_cast<float>(plane.at(q.x, q.y)));
    nearer += off.back() > o.relief_disparity ? 1 : 0;
  }
  out.nearer = static_cast<double>(nearer) / out.region_known;
  std::nth_element(off.begin(), off.begin() + static_cast<long>(off.size() / 2), off.end());
  out.median_off = off[off.size() / 2];
  // No one surface holds most of the ring (objects around it, or the table meeting the wall): not told.
  out.decided = out.ring_inliers >= 0.5;
  return out;
}

namespace {

// The pair and the mask at the working width.
Pair working_pair(const cv::Mat& left, const cv::Mat& right, const cv::Mat1b& mask, const RegionOptions& o,
                  cv::Mat1b& m) {
  Pair p = prepare_pair(left, right, {0, 0}, o);
  if (mask.size() != left.size()) throw icv::InputError("region relief: the mask must be the images' size");
  cv::resize(mask, m, p.left.bgr.size(), 0, 0, cv::INTER_NEAREST);
  return p;
}

}  // namespace

Relief relief_of(const cv::Mat& left, const cv::Mat& right, const cv::Mat1b& mask,
                 const RegionOptions& options) {
  cv::Mat1b m;
  Pair p = working_pair(left, right, mask, options, m);
  return region_relief(disparity_of(p, options), m, options);
}

std::string flat_of(const cv::Mat& left, const cv::Mat& right, const cv::Mat1b& mask,
                    const RegionOptions& options) {
  cv::Mat1b m;
  Pair p = working_pair(left, right, mask, options, m);
  return flat_reason(disparity_of(p, options), m, options);
}

std::string flat_of(const cv::Mat1f& disparity, const cv::Mat1b& mask, const RegionOptions& options) {
  if (disparity.empty() || mask.empty()) throw icv::InputError("flat_of: an empty disparity or mask");
  cv::Mat1b m;
  cv::resize(mask, m, disparity.size(), 0, 0, cv::INTER_NEAREST);
  return flat_reason(disparity, m, options);
}

cv::Mat1b surface_pixels(const cv::Mat& left, const cv::Mat& right, const RegionOptions& options) {
  Pair p = prepare_pair(left, right, {0, 0}, options);
  const cv::Mat1f& d = disparity_of(p, options);
  const cv::Mat1b all(d.size(), uchar{255});
  const std::vector<cv::Point3f> pts = known_points(d, all, 2);
  cv::Mat1b out(d.size(), uchar{0});
  int on = 0;
  const Plane plane = fit_plane(pts, options.relief_disparity, on);
  if (pts.size() >= 30 && 3 * on >= static_cast<int>(pts.size())) {
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        if (stereo::known(d(y, x)) && std::abs(d(y, x) - plane.at(x, y)) <= options.relief_disparity)
          out(y, x) = 255;
  }
  cv::Mat1b up;
  cv::resize(out, up, p.input, 0, 0, cv::INTER_NEAREST);
  return up;
}

RegionCandidate region_candidate(const cv::Mat& left, const cv::Mat& right, cv::Point fixation,
                                 const std::string& method, const RegionOptions& options) {
  Pair p = prepare_pair(left, right, fixation, options);
  return make(p, fixation, method, options);
}

}  // namespace icv::autolearn
