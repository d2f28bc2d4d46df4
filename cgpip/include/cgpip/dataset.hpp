// Labelled images: loading, validation, the JSON manifest and the working scale.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace cgpip {

// An input problem the user can fix (bad file, bad value): tools print what() and exit 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
class JsonValue;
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

// Reads a whole JSON document. Throws InputError "[WHAT ]'FILE': cannot open" or "... not valid
// JSON (...)"; `what` (a flag name, say) prefixes the message when given.
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what = "");

// The current time in ISO 8601 UTC (2026-12-13T21:49:10Z), for provenance fields.
std::string utc_timestamp();

// Writes bytes to `file` atomically: a temporary file beside it, then rename. Throws InputError
// naming the file when it cannot be written.
void write_file_atomically(const std::filesystem::path& file, const std::string& bytes);
// Encodes an image (format from the extension) and writes it atomically. Throws InputError.
void write_image_atomically(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace cgpip
