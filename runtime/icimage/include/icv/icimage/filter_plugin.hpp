// The plugin ABI: a filter compiled into a shared library that icv-run (and any host) loads.
//
// A plugin is a filter class deriving from icv::icFilter plus one line:
//
//   ICV_FILTER_PLUGIN(TeaBox)
//
// which exports `icv_filter_plugin_v1()`, returning a descriptor with the ABI version, the class
// name, the working scale and a function that runs the filter on a frame's 7 channels. icv-run
// writes that line itself when it compiles an emitted .cpp; hand-written plugins add it.
#pragma once

#include <cgpip/version.hpp>
#include <icv/icimage/icimage.hpp>
#include <opencv2/core.hpp>

namespace icv {

inline constexpr int kFilterPluginAbi = 1;

struct FilterPluginV1 {
  int abi;                       // kFilterPluginAbi of the headers the plugin was built with
  const char* class_name;        // the filter class
  const char* icvision_version;  // cgpip::kVersion of those headers
  int max_side;                  // the filter's maxSide(): its working scale
  // Runs the filter on `channels` (7 CV_32F images of one size: grey, R, G, B, H, S, V) and
  // writes its 0/255 CV_8U mask at that size to `mask`. May throw.
  void (*run)(const cv::Mat* channels, cv::Mat* mask);
};

// The host has made the channels at the filter's working scale (cgpip::apply_at_working_scale,
// or once for all the filters of a scale) and scales the mask back.
template <class Filter>
void run_plugin_filter(const cv::Mat* channels, cv::Mat* mask) {
  Filter filter;  // one instance a call: runs on several frames and eyes at once stay independent
  *mask = run_on_channels(filter, std::span<const cv::Mat, 7>(channels, 7)).mat() != 0.0f;
}

template <class Filter>
const FilterPluginV1* plugin_descriptor(const char* class_name) {
  static const FilterPluginV1 descriptor{kFilterPluginAbi, class_name, cgpip::kVersion, Filter().maxSide(),
                                         &run_plugin_filter<Filter>};
  return &descriptor;
}

}  // namespace icv

#define ICV_FILTER_PLUGIN(FilterClass)                                                                  \
  extern "C" __attribute__((visibility("default"))) const icv::FilterPluginV1* icv_filter_plugin_v1() { \
    return icv::plugin_descriptor<FilterClass>(#FilterClass);                                           \
  }
