#include "cgpip/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <system_error>

#include "cgpip/json_reader.hpp"

namespace fs = std::filesystem;

namespace cgpip {

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

PairPath pair_from_json(const JsonValue& entry, const fs::path& base) {
  return {base / entry.require<std::string>("image"), base / entry.require<std::string>("mask")};
}

}  // namespace

Manifest load_manifest(const fs::path& file) {
  const nlohmann::json document = read_json_file(file);
  return manifest_from_json(JsonValue(document, quoted(file)), file.parent_path(), file.stem().string());
}

Manifest manifest_from_json(const JsonValue& j, const fs::path& base, const std::string& default_name) {
  if (j.require<std::string>("format") != "cgpip-dataset") j["format"].fail("expected \"cgpip-dataset\"");
  if (j.require<int>("version") != 1)
    j["version"].fail("unsupported manifest version (this tool reads version 1)");
  Manifest m;
  m.name = j.optional<std::string>("name", default_name);
  for (const char* key : {"train", "test"}) {
    const auto list = j.find(key);
    if (!list) continue;
    auto& target = std::string(key) == "train" ? m.train : m.test;
    for (const JsonValue& entry : list->elements()) target.push_back(pair_from_json(entry, base));
  }
  if (m.train.empty()) j.fail("the manifest has no training pair ('train' is empty)");
  return m;
}

PairPath parse_pair_argument(const std::string& argument) {
  const auto colon = argument.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == argument.size()) {
    throw icv::SettingError({icv::Setting{"train"}, " '" + argument + "': expected IMAGE:MASK"});
  }
  return {argument.substr(0, colon), argument.substr(colon + 1)};
}

cv::Size working_size(cv::Size original, int max_side) {
  const int longer = std::max(original.width, original.height);
  if (max_side <= 0 || longer <= max_side) return original;
  const double s = static_cast<double>(max_side) / longer;
  return {std::max(1, static_cast<int>(std::lround(original.width * s))),
          std::max(1, static_cast<int>(std::lround(original.height * s)))};
}

cv::Mat to_working_scale(const cv::Mat& image, int max_side) {
  const cv::Size size = working_size(image.size(), max_side);
  if (size == image.size()) return image;
  cv::Mat out;
  cv::resize(image, out, size, 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat mask_to_working_scale(const cv::Mat& mask, int max_side) {
  const cv::Size size = working_size(mask.size(), max_side);
  if (size == mask.size()) return mask;
  cv::Mat out;
  cv::resize(mask, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

cv::Mat read_image(const fs::path& file) {
  if (!fs::exists(file)) throw InputError(quoted(file) + ": no such file");
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
  }
  if (image.empty()) throw InputError(quoted(file) + ": not a readable image");
  return image;
}

cv::Mat read_mask(const fs::path& file) {
  if (!fs::exists(file)) throw InputError(quoted(file) + ": no such file");
  cv::Mat mask;
  try {
    mask = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
  }
  if (mask.empty()) throw InputError(quoted(file) + ": not a readable mask image");
  return mask;
}

std::vector<LabelledImage> load_pairs(const std::vector<PairPath>& pairs, int max_side) {
  std::vector<LabelledImage> out;
  for (const auto& pair : pairs) {
    cv::Mat image = read_image(pair.image);
    cv::Mat mask = read_mask(pair.mask);
    if (image.size() != mask.size()) {
      std::ostringstream msg;
      msg << quoted(pair.mask) << ": mask is " << mask.cols << "x" << mask.rows << " but image "
          << quoted(pair.image) << " is " << image.cols << "x" << image.rows;
      throw InputError(msg.str());
    }
    out.push_back(
        {to_working_scale(image, max_side), mask_to_working_scale(mask, max_side), pair.image.string()});
  }
  return out;
}

void require_both_classes(const std::vector<LabelledImage>& set, const std::string& what) {
  if (set.empty()) throw InputError(what + ": no labelled image");
  std::int64_t object = 0, background = 0;
  for (const auto& li : set) {
    object += cv::countNonZero(li.mask == 255);
    background += cv::countNonZero(li.mask == 0);
  }
  if (object == 0) throw InputError(what + ": no mask has an object pixel (255)");
  if (background == 0) throw InputError(what + ": no mask has a background pixel (0)");
}

}  // namespace cgpip
