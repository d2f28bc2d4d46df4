// Applying a filter to a frame: the one recipe the interpreter (apply_filter), icFilter::apply and
// the runtime (icv::apply_to_frame, for genomes and plugins) follow.
#pragma once

#include <functional>
#include <opencv2/core.hpp>

#include "cgpip/channels.hpp"

namespace cgpip {

// A filter on a frame's channels: the 7 channels at the working scale in, its 0/255 CV_8U mask at
// that scale out.
using ChannelFilter = std::function<cv::Mat(const Channels&)>;

// Shrinks an 8-bit BGR (or grey) frame to the working scale `max_side` (area averaging; 0: native
// size), makes its channels, runs `run` on them and scales the mask back to the frame's size
// (nearest neighbour).
cv::Mat apply_at_working_scale(const cv::Mat& bgr8, int max_side, const ChannelFilter& run);

}  // namespace cgpip
