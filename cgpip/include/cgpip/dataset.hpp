// Labelled images: loading, validation, the JSON manifest and the working scale.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icv/base/error.hpp"
#include "icv/base/files.hpp"
#include "icv/base/time.hpp"

namespace icv {
class JsonValue;
}

namespace cgpip {

// The shared base library's error, files and time, under the engine's names (icv/base/).
using icv::InputError;
using icv::read_json_file;
using icv::utc_timestamp;
using icv::write_file_atomically;
using icv::write_image_atomically;

struct PairPath {
  std::filesystem::path image;
  std::filesystem::path mask;
};

// A dataset manifest: training and test pairs, paths resolved against the manifest's folder.
struct Manifest {
  std::string name;
  std::vector<PairPath> train;
  std::vector<PairPath> test;
};

// Reads a manifest (format "cgpip-dataset", version 1; see docs/dataset-manifest.md).
// Throws InputError naming the file and the problem.
Manifest load_manifest(const std::filesystem::path& file);
using icv::JsonValue;
// The same from a parsed manifest; pairs resolve against `base`, the name defaults to `default_name`.
Manifest manifest_from_json(const JsonValue& document, const std::filesystem::path& base,
                            const std::string& default_name);

// Parses "IMG:MASK" (the last ':' separates them). Throws InputError.
PairPath parse_pair_argument(const std::string& argument);

// One labelled image at its working scale: 8-bit BGR image, 8-bit mask (0 background,
// 255 object, anything else don't care), both of one size.
struct LabelledImage {
  cv::Mat image;
  cv::Mat mask;
  std::string name;  // the image's path as given, for reports
};

// The scale rule shared by evolution, apply and emitted code: an image whose longer side exceeds
// max_side is shrunk by area averaging so that its longer side is max_side (rounded); 0 = as is.
cv::Size working_size(cv::Size original, int max_side);
cv::Mat to_working_scale(const cv::Mat& image, int max_side);      // INTER_AREA
cv::Mat mask_to_working_scale(const cv::Mat& mask, int max_side);  // INTER_NEAREST

// Reads an image as 8-bit BGR. Throws InputError naming the file when it is missing or unreadable.
cv::Mat read_image(const std::filesystem::path& file);
// Reads a mask as 8-bit single channel. Throws InputError.
cv::Mat read_mask(const std::filesystem::path& file);

// Loads and validates pairs (same size, readable) at the working scale. Throws InputError.
std::vector<LabelledImage> load_pairs(const std::vector<PairPath>& pairs, int max_side);

// Throws InputError unless the set has at least one object pixel and one background pixel
// (a single image without the object is a valid negative example).
void require_both_classes(const std::vector<LabelledImage>& set, const std::string& what);

}  // namespace cgpip
