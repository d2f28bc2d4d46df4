// icv-autolearn's results folder (docs/autolearn.md): saliency.png, attention.png, and per object
// its training images and manifest, genome.json (with how it was learnt), the generated C++ and an
// overlay; summary.json lists the objects and every attempt.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "icv/autolearn/autolearn.hpp"

namespace icv::autolearn {

// What the summary says of the input, beside the report.
struct RunDescription {
  std::string left, right;  // the eyes' sources as given
  std::vector<int> frames;  // the stereo pairs learnt from
};

// The attention picture: every fixation numbered, green when it gave a detector, red when not,
// with the rough rectangle of each segmentation.
cv::Mat attention_picture(const cv::Mat& left, const Report& report);

// summary.json's content; `written`: its time stamp.
nlohmann::json summary_json(const Report& report, const Options& options, const RunDescription& run,
                            const std::string& written);

// Writes the results of `report` (learnt from `views`, the first attention's) into `out`, a folder
// that must not exist or be empty: everything goes to a temporary folder beside it, renamed when
// complete, so that `out` never holds half the results. Returns the summary.
nlohmann::json write_results(const std::filesystem::path& out, const Report& report,
                             const std::vector<View>& views, const Options& options,
                             const RunDescription& run);

}  // namespace icv::autolearn
