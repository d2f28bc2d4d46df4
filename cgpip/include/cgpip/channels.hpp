// The 7 input channels of a frame: grey, R, G, B, H, S, V, all single-channel float in [0, 255].
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string_view>

namespace cgpip {

inline constexpr int kNumChannels = 7;
inline constexpr std::array<std::string_view, kNumChannels> kChannelNames = {"grey", "R", "G", "B",
                                                                             "H",    "S", "V"};

using Channels = std::array<cv::Mat, kNumChannels>;

// Splits an 8-bit BGR (or grey) image into the 7 channels. Hue is rescaled from [0, 360) and
// saturation and value from [0, 1] to [0, 255], so every channel has the same nominal range.
Channels make_channels(const cv::Mat& bgr8);

}  // namespace cgpip
