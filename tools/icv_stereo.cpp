// icv-stereo: the disparity map of a rectified stereo pair (SGBM with the iCub defaults scaled to
// the width, optionally WLS-filtered), its errors against a ground truth, and the rough feature
// segmentation at a fixation point with its training mask.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/cli.hpp"
#include "icv/stereo/disparity.hpp"
#include "icv/stereo/ground_truth.hpp"
#include "icv/stereo/metrics.hpp"
#include "icv/stereo/segment.hpp"

namespace fs = std::filesystem;
namespace st = icv::stereo;
using nlohmann::json;

namespace {

json to_json(const st::ErrorStats& s) {
  return {{"truth_pixels", s.truth_pixels},
          {"evaluated_pixels", s.evaluated_pixels},
          {"coverage_percent", s.coverage},
          {"bad_percent", s.bad_percent},
          {"bad_or_missing_percent", s.bad_or_missing_percent},
          {"average_error", s.average_error},
          {"rms_error", s.rms_error}};
}

json to_json(const st::SgbmParams& p) {
  return {{"min_disparity", p.min_disparity},
          {"num_disparities", p.num_disparities},
          {"block_size", p.block_size},
          {"pre_filter_cap", p.pre_filter_cap},
          {"uniqueness_ratio", p.uniqueness_ratio},
          {"speckle_window", p.speckle_window},
          {"speckle_range", p.speckle_range}};
}

json rect_json(const cv::Rect& r) { return json::array({r.x, r.y, r.width, r.height}); }

void print_stats(const char* name, const st::ErrorStats& s, double threshold) {
  std::cout << std::fixed << std::setprecision(2) << name << ": bad-" << std::setprecision(1) << threshold
            << std::setprecision(2) << " " << s.bad_percent << "%, average error " << s.average_error
            << " px, RMS " << s.rms_error << " px over " << s.evaluated_pixels << " px (coverage "
            << s.coverage << "%; bad or missing " << s.bad_or_missing_percent << "%)\n";
}

cv::Point parse_point(const std::string& text, const std::string& flag) {
  int x = 0, y = 0;
  char comma = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> x >> comma >> y) || comma != ',' || (in >> extra)) {
    throw cgpip::InputError(flag + " '" + text + "': expected X,Y in left-image pixels");
  }
  return {x, y};
}

cv::Mat segment_overlay(const cv::Mat& left, const st::SegmentResult& r, cv::Point fixation) {
  cv::Mat out = left.channels() == 3 ? left.clone() : cv::Mat();
  if (out.empty()) cv::cvtColor(left, out, cv::COLOR_GRAY2BGR);
  for (const auto& m : r.cluster) cv::circle(out, m.left_point, 2, {0, 255, 0}, -1);
  if (!r.hull.empty())
    cv::polylines(out, std::vector<std::vector<cv::Point>>{r.hull}, true, {0, 255, 255}, 1);
  cv::rectangle(out, r.rough, {0, 0, 255}, 1);
  cv::drawMarker(out, fixation, {255, 0, 255}, cv::MARKER_CROSS, 15, 2);
  return out;
}

struct Flags {
  std::string left_file, right_file, out, gt_file, segment_at, mask_out, overlay_out;
  bool wls = false, full_width = false, json_out = false, nonocc = false;
  double threshold = 2.0, gt_scale = 1.0;
  int reference_width = st::kReferenceWidth;
  st::SegmentOptions seg;
};

void add_disparity_flags(CLI::App& app, Flags& f) {
  app.add_option("left", f.left_file, "Left image")->required();
  app.add_option("right", f.right_file, "Right image")->required();
  app.add_option("--out", f.out,
                 "Write the disparity: .png (16-bit, disparity*256, 0 = none) or .pfm (inf = none)");
  app.add_flag("--wls", f.wls, "Filter the disparity with ximgproc's WLS filter (left-right confidence)");
  app.add_flag("--full-width", f.full_width,
               "Pad the pair so that SGBM matches every column, the bands at the sides included");
  app.add_option("--reference-width", f.reference_width,
                 "Width the iCub SGBM defaults are scaled from (0: use them unscaled)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
}

void add_truth_flags(CLI::App& app, Flags& f) {
  app.add_option("--gt", f.gt_file,
                 "Ground-truth disparity: .pfm (inf = unknown) or .png (value/--gt-scale, 0 = unknown)");
  app.add_option("--gt-scale", f.gt_scale, "PNG ground truth: stored value per pixel of disparity")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--threshold", f.threshold, "bad-N threshold, pixels")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--nonocc", f.nonocc,
               "Also report non-occluded pixels (occlusion derived from the ground truth)");
}

void add_segment_flags(CLI::App& app, Flags& f) {
  app.add_option("--segment", f.segment_at, "Segment the object at this fixation point X,Y (left image)");
  app.add_option("--mask", f.mask_out,
                 "With --segment: write the training mask (255 object, 128 don't care, 0 background)");
  app.add_option("--overlay", f.overlay_out,
                 "With --segment: write the left image with the cluster, hull and rough rectangle");
  app.add_option("--margin", f.seg.margin, "With --segment: margin of the rough mask, pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  app.add_flag("--json", f.json_out, "Print the results as one JSON object");
}

// The checked inputs: the pair, the ground truth (empty without --gt) and the fixation.
struct Inputs {
  cv::Mat left, right;
  cv::Mat1f truth;
  cv::Point fixation;
};

Inputs read_inputs(const Flags& f) {
  if ((!f.mask_out.empty() || !f.overlay_out.empty()) && f.segment_at.empty()) {
    throw cgpip::InputError("--mask and --overlay need --segment X,Y");
  }
  if (f.out.empty() && f.gt_file.empty() && f.segment_at.empty()) {
    throw cgpip::InputError("nothing to do: give --out, --gt or --segment");
  }
  if (!f.out.empty()) {
    const std::string ext = fs::path(f.out).extension().string();
    if (ext != ".png" && ext != ".pfm")
      throw cgpip::InputError("--out '" + f.out + "': must end in .png or .pfm");
    icv_tools::require_writable_file(f.out, "--out");
  }
  if (!f.mask_out.empty()) icv_tools::require_writable_file(f.mask_out, "--mask");
  if (!f.overlay_out.empty()) icv_tools::require_writable_file(f.overlay_out, "--overlay");
  Inputs in{cgpip::read_image(f.left_file), cgpip::read_image(f.right_file), {}, {}};
  const cv::Mat& left = in.left;
  if (left.size() != in.right.size()) {
    throw cgpip::InputError("'" + f.right_file + "': " + std::to_string(in.right.cols) + "x" +
                            std::to_string(in.right.rows) + " but the left image '" + f.left_file + "' is " +
                            std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                            "; a stereo pair must be one size");
  }
  if (!f.gt_file.empty()) {
    in.truth = st::read_ground_truth(f.gt_file, f.gt_scale);
    if (in.truth.size() != left.size()) {
      throw cgpip::InputError("--gt '" + f.gt_file + "': " + std::to_string(in.truth.cols) + "x" +
                              std::to_string(in.truth.rows) + " but the images are " +
                              std::to_string(left.cols) + "x" + std::to_string(left.rows));
    }
  }
  if (!f.segment_at.empty()) in.fixation = parse_point(f.segment_at, "--segment");
  return in;
}

cv::Mat1f disparity_of(const Flags& f, const Inputs& in, json& report) {
  st::DisparityOptions options;
  options.reference_width = f.reference_width;
  options.wls = f.wls;
  options.full_width = f.full_width;
  const auto start = std::chrono::steady_clock::now();
  cv::Mat1f disparity = st::compute_disparity(in.left, in.right, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double dens = st::density(disparity);
  const auto p = st::effective_params(options, in.left.cols);
  report["sgbm"] = to_json(p);
  report["wls"] = f.wls;
  report["full_width"] = f.full_width;
  report["seconds"] = seconds;
  report["density_percent"] = 100.0 * dens;
  if (!f.json_out) {
    std::cout << "disparity: " << in.left.cols << "x" << in.left.rows << ", SGBM " << p.num_disparities
              << " disparities, block " << p.block_size << (f.wls ? ", WLS" : "")
              << (f.full_width ? ", full width" : "") << ", " << std::fixed << std::setprecision(3) << seconds
              << " s, density " << std::setprecision(1) << 100.0 * dens << "%\n";
  }
  return disparity;
}

void report_errors(const Flags& f, const cv::Mat1f& disparity, const cv::Mat1f& truth, json& report) {
  const st::DisparityErrors e =
      st::evaluate(disparity, truth, f.threshold, f.nonocc ? st::nonoccluded_from_truth(truth) : cv::Mat1b());
  json m{{"threshold", f.threshold}, {"all", to_json(e.all)}};
  if (e.nonoccluded) m["nonoccluded"] = to_json(*e.nonoccluded);
  report["errors"] = m;
  if (!f.json_out) {
    print_stats("all", e.all, f.threshold);
    if (e.nonoccluded) print_stats("non-occluded", *e.nonoccluded, f.threshold);
  }
}

json to_json(const st::SegmentResult& segment, cv::Point fixation) {
  json s{{"fixation", {fixation.x, fixation.y}},
         {"ok", segment.ok},
         {"failure", st::to_string(segment.failure)},
         {"left_features", segment.left_features},
         {"right_features", segment.right_features},
         {"matches", segment.matches},
         {"clusters", segment.clusters}};
  if (!segment.ok) s["reason"] = segment.reason;
  if (!segment.cluster.empty()) {
    s["object"] = rect_json(segment.object);
    s["rough"] = rect_json(segment.rough);
    s["cluster_matches"] = segment.cluster.size();
    s["disparity"] = segment.disparity;
    s["fixation_inside"] = segment.fixation_inside;
  }
  return s;
}

st::SegmentResult segment_of(const Flags& f, const Inputs& in, json& report) {
  st::SegmentResult segment = st::segment_at(in.left, in.right, in.fixation, f.seg);
  report["segment"] = to_json(segment, in.fixation);
  if (f.json_out) return segment;
  if (segment.ok) {
    const cv::Rect& o = segment.object;
    std::cout << "segment: " << segment.cluster.size() << " matches at disparity " << std::fixed
              << std::setprecision(1) << segment.disparity << " px, object " << o.width << "x" << o.height
              << "+" << o.x << "+" << o.y << ", rough " << segment.rough.width << "x" << segment.rough.height
              << "+" << segment.rough.x << "+" << segment.rough.y << "\n";
  } else {
    std::cout << "segment: none: " << segment.reason << "\n";
  }
  return segment;
}

int run(const Flags& f) {
  const Inputs in = read_inputs(f);
  json report{
      {"left", f.left_file}, {"right", f.right_file}, {"width", in.left.cols}, {"height", in.left.rows}};
  cv::Mat1f disparity;
  if (!f.out.empty() || !f.gt_file.empty()) disparity = disparity_of(f, in, report);
  if (!in.truth.empty()) report_errors(f, disparity, in.truth, report);
  st::SegmentResult segment;
  if (!f.segment_at.empty()) segment = segment_of(f, in, report);
  // Everything computed: now write.
  if (!f.out.empty()) {
    if (fs::path(f.out).extension() == ".pfm") {
      st::write_pfm(f.out, disparity);
    } else {
      st::write_disparity_png16(f.out, disparity);
    }
  }
  if (!f.overlay_out.empty())
    cgpip::write_image_atomically(f.overlay_out, segment_overlay(in.left, segment, in.fixation));
  if (!f.mask_out.empty() && segment.ok) cgpip::write_image_atomically(f.mask_out, segment.training_mask);
  if (f.json_out) std::cout << report.dump(2) << "\n";
  // A failed segmentation wrote no mask: say so by the exit status.
  return (!f.segment_at.empty() && !segment.ok) ? icv_tools::kExitFailure : icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Disparity of a rectified stereo pair (OpenCV SGBM with the iCub defaults, scaled to the image width; "
      "optionally WLS-filtered), its errors against a ground truth, and the rough object segmentation "
      "at a fixation point. See docs/stereo.md."};
  Flags flags;
  add_disparity_flags(app, flags);
  add_truth_flags(app, flags);
  add_segment_flags(app, flags);
  return icv_tools::run_tool("icv-stereo", app, argc, argv, [&] { return run(flags); });
}
