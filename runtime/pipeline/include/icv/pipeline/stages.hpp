// The detection stages: channels -> filters -> blobs.
#pragma once

#include <icv/pipeline/blobs.hpp>
#include <icv/pipeline/filters.hpp>
#include <icv/pipeline/pipeline.hpp>
#include <memory>
#include <vector>

namespace icv {

using FilterSet = std::shared_ptr<const std::vector<NamedFilter>>;

// The 7 channels of each eye, once at every working scale some filter needs, shared by all filters.
std::unique_ptr<Stage> make_channels_stage(FilterSet filters);
// Every filter on every eye, in parallel; each mask is scaled back to the frame's size.
std::unique_ptr<Stage> make_filters_stage(FilterSet filters);
// Blobs of every mask.
std::unique_ptr<Stage> make_blobs_stage(BlobOptions options);

}  // namespace icv
