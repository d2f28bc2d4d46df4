#include "icv/autolearn/results.hpp"

#include <icv/codegen/emit.hpp>
#include <icv/saliency/maps.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "cgpip/evaluate.hpp"
#include "cgpip/genome.hpp"
#include "cgpip/overlay.hpp"
#include "cgpip/version.hpp"
#include "icv/base/files.hpp"
#include "icv/base/time.hpp"

namespace icv::autolearn {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Json pixel_json(const cv::Point2d& p) { return {p.x, p.y}; }
Json rect_json(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

const Attempt& attempt_of(const Report& report, const LearnedObject& object) {
  return report.attempts[static_cast<std::size_t>(object.attempt - 1)];
}

std::string class_name_of(const LearnedObject& object) {
  return "Object" + object.name.substr(object.name.size() - 2);
}

// The object's training pairs and their manifest in `dir`.
void write_training(const fs::path& dir, const LearnedObject& object) {
  fs::create_directories(dir / "train");
  Json train = Json::array();
  for (std::size_t i = 0; i < object.training.size(); ++i) {
    // left.png, right.png for the first view, then view1-left.png ..., then view2-negatives-left.png ...
    const std::size_t v = i / 2;
    const std::size_t segmented = object.views.size();
    const std::string view =
        v == 0          ? std::string()
        : v < segmented ? "view" + std::to_string(object.views[v]) + "-"
                        : "view" + std::to_string(object.negative_views[v - segmented]) + "-negatives-";
    const std::string eye = view + (i % 2 == 0 ? "left" : "right");
    cv::imwrite((dir / "train" / (eye + ".png")).string(), object.training[i].image);
    cv::imwrite((dir / "train" / (eye + "-mask.png")).string(), object.training[i].mask);
    train.push_back({{"image", "train/" + eye + ".png"}, {"mask", "train/" + eye + "-mask.png"}});
  }
  const Json manifest = {
      {"format", "cgpip-dataset"}, {"version", 1}, {"name", object.name}, {"train", train}};
  icv::write_file_atomically(dir / "manifest.json", manifest.dump(2) + "\n");
}

Json genome_document(const LearnedObject& object, const Attempt& attempt, const Options& options) {
  Json extra = {
      {"training",
       {{"manifest", "manifest.json"}, {"source", "icv-autolearn rough segmentation at a fixation"}}},
      {"autolearn",
       {{"fixation", pixel_json(attempt.fixation.pixel)},
        {"object_box", rect_json(attempt.segment.object)},
        {"rough_box", rect_json(attempt.segment.rough)},
        {"disparity", attempt.segment.disparity},
        {"segmentation", attempt.segmentation},
        {"matches", attempt.segment.cluster.size()}}},
      {"generator", {{"tool", "icv-autolearn"}, {"version", cgpip::kVersion}}},
      {"created", icv::utc_timestamp()}};
  cgpip::GenomeInfo info;
  info.max_side = options.max_side;
  info.fitness = object.evaluation.fitness;
  info.mcc = object.evaluation.mcc;
  info.seed = options.evolve.seed;
  info.evaluations = object.stats.evaluations;
  info.extra = &extra;
  Json document = cgpip::genome_to_json(object.detector.genome, info);
  cgpip::add_committee_json(document, object.detector);
  cgpip::add_shape_json(document, object.detector);
  return document;
}

// One object's folder: training, genome, generated C++ and overlay on `left`.
void write_object(const fs::path& dir, const LearnedObject& object, const Attempt& attempt,
                  const cv::Mat& left, const Options& options) {
  write_training(dir, object);
  const Json genome = genome_document(object, attempt, options);
  icv::write_file_atomically(dir / "genome.json", genome.dump(2) + "\n");
  const cgpip::LoadedGenome loaded = cgpip::genome_from_json(genome, object.name);
  const std::string class_name = class_name_of(object);
  const auto code = icv::codegen::emit_cpp(loaded, genome, class_name, object.name + "/genome.json", false);
  icv::write_file_atomically(dir / (class_name + ".hpp"), code.header);
  icv::write_file_atomically(dir / (class_name + ".cpp"), code.source);
  const cv::Mat mask = cgpip::apply_filter(loaded, left);
  cv::Mat overlay = cgpip::red_overlay(left, mask);
  cv::rectangle(overlay, attempt.segment.rough, cv::Scalar(0, 220, 0), 1);
  cv::imwrite((dir / "overlay.png").string(), overlay);
}

Json object_json(const LearnedObject& object, const Attempt& attempt) {
  return {{"name", object.name},
          {"attempt", object.attempt},
          {"genome", object.name + "/genome.json"},
          {"cpp", object.name + "/" + class_name_of(object) + ".cpp"},
          {"training_mcc", object.detector.training_mcc()},
          {"members", object.detector.members()},
          {"committee_mcc", object.committee_mcc},
          {"one_genome_mcc", object.one_genome_mcc},
          {"negative_views", object.negative_views},
          {"shape", object.detector.shape.has_value()},
          {"segmentation", attempt.segmentation},
          {"views", object.views},
          {"active_nodes", object.evaluation.active_nodes},
          {"evaluations", object.stats.evaluations},
          {"seconds", object.stats.wall_seconds},
          {"stop", cgpip::to_string(object.stop)},
          {"fixation", pixel_json(attempt.fixation.pixel)},
          {"object_box", rect_json(attempt.segment.object)}};
}

Json attempt_json(const Attempt& a) {
  Json j = {{"index", a.index},
            {"fixation", pixel_json(a.fixation.pixel)},
            {"saliency", a.fixation.saliency},
            {"learned", a.learned},
            {"features", {a.segment.left_features, a.segment.right_features}},
            {"matches", a.segment.matches},
            {"clusters", a.segment.clusters},
            {"segmentation", a.segmentation},
            {"tried", a.tried}};
  if (a.fixation.point) j["point"] = {a.fixation.point->x(), a.fixation.point->y(), a.fixation.point->z()};
  if (a.segment.ok) j["object_box"] = rect_json(a.segment.object);
  if (!a.learned) j["reason"] = a.reason;
  return j;
}

}  // namespace

cv::Mat attention_picture(const cv::Mat& left, const Report& report) {
  cv::Mat out = left.clone();
  for (const auto& a : report.attempts) {
    const cv::Scalar colour = a.learned ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 230);
    if (a.segment.ok) cv::rectangle(out, a.segment.rough, colour, 1);
    const cv::Point p(static_cast<int>(a.fixation.pixel.x), static_cast<int>(a.fixation.pixel.y));
    cv::drawMarker(out, p, colour, cv::MARKER_CROSS, 12, 2);
    cv::putText(out, std::to_string(a.index), p + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour,
                1);
  }
  return out;
}

Json summary_json(const Report& report, const Options& options, const RunDescription& run,
                  const std::string& written) {
  Json objects = Json::array();
  for (const auto& object : report.objects)
    objects.push_back(object_json(object, attempt_of(report, object)));
  Json attempts = Json::array();
  for (const auto& a : report.attempts) attempts.push_back(attempt_json(a));
  return {{"tool", std::string("icv-autolearn ") + cgpip::kVersion},
          {"left", run.left},
          {"right", run.right},
          {"frames", run.frames},
          {"objects_asked", options.objects},
          {"objects", objects},
          {"attempts", attempts},
          {"stopped", report.stopped},
          {"seed", options.evolve.seed},
          {"written", written}};
}

Json write_results(const fs::path& out, const Report& report, const std::vector<View>& views,
                   const Options& options, const RunDescription& run) {
  const View& view = views.front();
  icv::AtomicFolder folder(out, "tmp");
  const fs::path& tmp = folder.path();
  cv::imwrite((tmp / "saliency.png").string(),
              saliency::to_8bit(saliency::resize_map(report.saliency, view.left.size())));
  cv::imwrite((tmp / "attention.png").string(), attention_picture(view.left, report));
  for (const auto& object : report.objects)
    write_object(tmp / object.name, object, attempt_of(report, object), view.left, options);
  const Json summary = summary_json(report, options, run, icv::utc_timestamp());
  icv::write_file_atomically(tmp / "summary.json", summary.dump(2) + "\n");
  folder.commit();  // replaces an empty folder, checked by the caller
  return summary;
}

}  // namespace icv::autolearn
