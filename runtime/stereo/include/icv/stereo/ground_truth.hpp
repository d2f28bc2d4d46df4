// Disparity files: PFM (Middlebury 2014 ground truth and results; +infinity = unknown), 8/16-bit
// PNG ground truth with a scale factor (Middlebury 2006 and the OpenCV aloe: value = disparity *
// scale, 0 = unknown), and a 16-bit PNG writer (disparity * 256, 0 = unknown, KITTI's layout).
//
// Readers return CV_32FC1 left-image disparities with kUnknown (+infinity) where there is none and
// throw icv::InputError naming the file and the problem.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace icv::stereo {

// A grey PFM ("Pf"), either byte order (the sign of the scale field), rows stored bottom to top.
// Values are returned as stored (infinities and NaNs included).
cv::Mat1f read_pfm(const std::filesystem::path& file);
// Writes a grey little-endian PFM (scale -1) atomically.
void write_pfm(const std::filesystem::path& file, const cv::Mat1f& image);

// An 8- or 16-bit single-channel PNG: disparity = value / scale, 0 = unknown.
cv::Mat1f read_disparity_png(const std::filesystem::path& file, double scale = 1.0);
// Writes a 16-bit PNG, value = round(disparity * 256) clamped to 1..65535 (disparities from 256 px
// saturate), 0 where unknown or negative, atomically; read it back with read_disparity_png(file, 256). Throws
// icv::InputError when the file cannot be written.
void write_disparity_png16(const std::filesystem::path& file, const cv::Mat1f& disparity);

// Ground truth by extension: .pfm (non-finite = unknown, stored as kUnknown) or .png (divided by
// `png_scale`, 0 = unknown). Throws icv::InputError for another extension.
cv::Mat1f read_ground_truth(const std::filesystem::path& file, double png_scale = 1.0);

}  // namespace icv::stereo
