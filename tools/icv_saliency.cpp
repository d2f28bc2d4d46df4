// icv-saliency: saliency maps (Itti-Koch-Niebur, or a baseline) of images and their first K winners
// of winner-take-all with inhibition of return. See docs/saliency.md.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "common/cli.hpp"
#include "icv/saliency/attention.hpp"
#include "icv/saliency/itti.hpp"
#include "icv/saliency/maps.hpp"

namespace fs = std::filesystem;
namespace sal = icv::saliency;

namespace {

enum class Method { itti, spectral_residual, centre_gaussian };

struct Flags {
  std::vector<std::string> images;
  std::string out;
  int top = 5;
  Method method = Method::itti;
  sal::Normalisation normalisation = sal::Normalisation::local_maxima;
  int max_side = 0;
  double centre_prior = 0.0;
  double centre_sigma = 0.25;
  double ior_radius = 1.0 / 6.0;
  bool json = false;
};

const char* method_name(Method m) {
  switch (m) {
    case Method::itti:
      return "itti";
    case Method::spectral_residual:
      return "spectral-residual";
    case Method::centre_gaussian:
      return "centre-gaussian";
  }
  return "?";
}

// The image as the method sees it: shrunk so that its longer side is at most max_side (0: as is).
cv::Mat working_image(const cv::Mat& bgr, int max_side) {
  const int side = std::max(bgr.cols, bgr.rows);
  if (max_side <= 0 || side <= max_side) return bgr;
  const double f = static_cast<double>(max_side) / side;
  cv::Mat small;
  cv::resize(bgr, small,
             cv::Size(std::max(1, static_cast<int>(std::lround(bgr.cols * f))),
                      std::max(1, static_cast<int>(std::lround(bgr.rows * f)))),
             0, 0, cv::INTER_AREA);
  return small;
}

cv::Mat1f saliency_map(const Flags& f, const sal::Model& model, const cv::Mat& image) {
  cv::Mat1f map;
  switch (f.method) {
    case Method::itti:
      map = model.compute(image);
      break;
    case Method::spectral_residual:
      map = sal::spectral_residual(image);
      break;
    case Method::centre_gaussian:
      map = sal::centre_gaussian(image.size(), f.centre_sigma);
      break;
  }
  return f.centre_prior > 0.0 ? sal::apply_centre_prior(map, f.centre_prior, f.centre_sigma) : map;
}

struct Result {
  fs::path image;
  std::string map_file;
  std::vector<uchar> map_png;
  nlohmann::json entry;
};

Result process(const Flags& f, const sal::Model& model, const std::string& path) {
  const cv::Mat bgr = cgpip::read_image(path);
  const cv::Mat work = working_image(bgr, f.max_side);
  const cv::Mat1f map = saliency_map(f, model, work);

  // A static image: the winners follow each other with inhibition that never decays.
  sal::AttentionOptions ao;
  ao.ior_radius_fraction = f.ior_radius;
  ao.ior_decay_s = std::numeric_limits<double>::infinity();
  sal::Attention attention(ao);
  const double sx = static_cast<double>(bgr.cols) / work.cols, sy = static_cast<double>(bgr.rows) / work.rows;
  nlohmann::json winners = nlohmann::json::array();
  for (int k = 0; k < f.top; ++k) {
    const auto w = attention.next_winner(map, work.size(), k);
    if (!w) break;  // nothing salient left outside the inhibited disks
    winners.push_back({{"rank", k + 1},
                       {"x", (w->pixel.x + 0.5) * sx - 0.5},
                       {"y", (w->pixel.y + 0.5) * sy - 0.5},
                       {"saliency", w->saliency}});
  }
  double max_saliency = 0.0;
  cv::minMaxLoc(map, nullptr, &max_saliency);

  Result r;
  r.image = path;
  r.map_file = r.image.stem().string() + ".saliency.png";
  cv::Mat1f full = sal::resize_map(map, bgr.size());
  cv::max(full, 0.0, full);  // bicubic overshoot below 0
  if (!cv::imencode(".png", sal::to_8bit(full), r.map_png))
    throw std::runtime_error("cannot encode the map of '" + path + "'");
  r.entry = {{"image", path},
             {"map", r.map_file},
             {"width", bgr.cols},
             {"height", bgr.rows},
             {"map_width", map.cols},
             {"map_height", map.rows},
             {"max_saliency", max_saliency},
             {"winners", winners}};
  return r;
}

// winners.json without its images: the method and its settings.
nlohmann::json winners_document(const Flags& f) {
  return {{"format", "icv-saliency-winners"},
          {"version", 1},
          {"tool", std::string("icv-saliency ") + cgpip::kVersion},
          {"method", method_name(f.method)},
          {"normalisation", f.normalisation == sal::Normalisation::iterative ? "iterative" : "local-maxima"},
          {"top", f.top},
          {"max_side", f.max_side},
          {"centre_prior", f.centre_prior},
          {"centre_sigma", f.centre_sigma},
          {"ior_radius", f.ior_radius},
          {"images", nlohmann::json::array()}};
}

int run(const Flags& f) {
  if (f.method == Method::centre_gaussian && f.centre_prior > 0.0)
    throw cgpip::InputError("--centre-prior: the centre-gaussian method is the prior already");
  std::set<std::string> stems;
  for (const auto& image : f.images) {
    if (!stems.insert(fs::path(image).stem().string()).second)
      throw cgpip::InputError("'" + image +
                              "': another input has the same base name; its map would be overwritten");
  }
  sal::ModelOptions mo;
  mo.normalisation = f.normalisation;
  const sal::Model model(mo);

  // Everything is computed before anything is written, so that bad input leaves no partial output.
  const auto start = std::chrono::steady_clock::now();
  std::vector<Result> results;
  for (const auto& image : f.images) results.push_back(process(f, model, image));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  icv_tools::require_writable_dir(f.out, "--out");
  nlohmann::json doc = winners_document(f);
  nlohmann::json maps = nlohmann::json::array();
  for (const auto& r : results) {
    const fs::path map_path = fs::path(f.out) / r.map_file;
    cgpip::write_file_atomically(map_path, std::string(r.map_png.begin(), r.map_png.end()));
    doc["images"].push_back(r.entry);
    maps.push_back(map_path.string());
  }
  const fs::path winners_path = fs::path(f.out) / "winners.json";
  cgpip::write_file_atomically(winners_path, doc.dump(1) + "\n");

  if (f.json) {
    std::cout << nlohmann::json{{"images", results.size()},
                                {"method", method_name(f.method)},
                                {"out", f.out},
                                {"winners", winners_path.string()},
                                {"maps", maps},
                                {"ms_per_image", 1000.0 * seconds / static_cast<double>(results.size())}}
                     .dump()
              << "\n";
  } else {
    for (const auto& r : results) {
      const auto& w = r.entry["winners"];
      std::cout << r.image.string() << ": " << w.size() << " winners";
      if (!w.empty())
        std::cout << ", first at (" << std::lround(w[0]["x"].get<double>()) << ", "
                  << std::lround(w[0]["y"].get<double>()) << ")";
      std::cout << " -> " << (fs::path(f.out) / r.map_file).string() << "\n";
    }
  }
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Saliency maps of images (Itti-Koch-Niebur 1998, or a baseline) and their first K winners of "
      "winner-take-all with inhibition of return. Writes DIR/NAME.saliency.png per image (the map at the "
      "image's size, maximum 255) and DIR/winners.json (every image's winners in order)."};
  Flags f;
  const std::map<std::string, Method> methods{{"itti", Method::itti},
                                              {"spectral-residual", Method::spectral_residual},
                                              {"centre-gaussian", Method::centre_gaussian}};
  const std::map<std::string, sal::Normalisation> norms{{"local-maxima", sal::Normalisation::local_maxima},
                                                        {"iterative", sal::Normalisation::iterative}};
  app.add_option("images", f.images, "Images (8-bit grey, BGR or BGRA)")->required();
  app.add_option("--out", f.out, "Folder for the maps and winners.json (created if its parent exists)")
      ->required();
  app.add_option("--top", f.top, "Winners per image")->check(CLI::Range(1, 1000))->capture_default_str();
  std::string method = "itti", normalisation = "local-maxima";
  app.add_option("--method", method, "itti, spectral-residual (OpenCV contrib) or centre-gaussian")
      ->check(CLI::IsMember({"itti", "spectral-residual", "centre-gaussian"}))
      ->capture_default_str();
  app.add_option("--normalisation", normalisation,
                 "itti: local-maxima (the 1998 N operator) or iterative (Itti & Koch 2001)")
      ->check(CLI::IsMember({"local-maxima", "iterative"}))
      ->capture_default_str();
  app.add_option("--max-side", f.max_side, "Shrink images to this longer side first (0: native size)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--centre-prior", f.centre_prior,
                 "Weight in [0, 1] of a centred Gaussian multiplying the map (0: off)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--centre-sigma", f.centre_sigma, "Sigma of the centre Gaussian, as a fraction of each side")
      ->check(CLI::Range(0.01, 10.0))
      ->capture_default_str();
  app.add_option("--ior-radius", f.ior_radius,
                 "Inhibition-of-return disk radius, fraction of the smaller side")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  app.add_flag("--json", f.json, "Print a JSON summary on stdout");
  return icv_tools::run_tool("icv-saliency", app, argc, argv, [&]() -> int {
    f.method = methods.at(method);
    f.normalisation = norms.at(normalisation);
    return run(f);
  });
}
