// The shape step after the threshold: keep only the blobs whose size is plausible for the object.
// A filter evolved from two images also fires on other things of the object's colour that the
// training frames did not show (another red box, a red plate); those are mostly far larger or far
// smaller than the object was in the training frames, and a blob's area is cheap to measure.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cgpip {

// Keeps the 8-connected blobs of a 0/255 mask whose area, as a share of the mask's pixels, lies in
// [min_share, max_share]. A share, not a pixel count, so it holds at any working scale.
struct ShapeStep {
  double min_share = 0.0;
  double max_share = 1.0;
  bool operator==(const ShapeStep&) const = default;
};

// How the search sets the shape step: kAuto derives the band from the training masks and keeps it
// when it raises the training score (docs/filters.md); kOff never adds one.
enum class ShapeMode { kAuto, kOff };
const char* to_string(ShapeMode mode);
// The default of cgpip-evolve and cgpip-bench suite, chosen by the measurements in
// docs/benchmarks.md ("Filters that generalise": the shape step).
inline constexpr ShapeMode kDefaultShapeMode = ShapeMode::kAuto;
// "auto" or "off"; throws InputError naming `flag` otherwise.
ShapeMode shape_mode_from_string(const std::string& text, const std::string& flag);

// The object's smallest and largest area in the training masks widen into the band: blobs up to
// kShapeGrowth times the largest, and down to the smallest over kShapeGrowth squared (a blob only
// partly found is smaller than the object).
inline constexpr double kShapeGrowth = 2.0;
// The training score the band must add to be kept (a smaller gain is noise).
inline constexpr double kShapeMinGain = 0.01;
// The band for objects whose shares of their training images are `object_shares` (at least one).
ShapeStep shape_band(const std::vector<double>& object_shares);

// Throws InputError naming `origin` when the band is not 0 <= min_share <= max_share <= 1.
void validate(const ShapeStep& shape, const std::string& origin);

// The mask with only the blobs inside the band (255), the rest 0: empty when no blob is of the
// object's size ("not found" rather than a distractor; measured better than keeping the mask then,
// docs/benchmarks.md). The emitted code calls it too
// (icImage::keepBlobs), so the interpreter and the generated C++ give the same masks.
cv::Mat keep_blobs(const cv::Mat& mask8, const ShapeStep& shape);

}  // namespace cgpip
