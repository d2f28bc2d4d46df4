// The parts of build_pipeline (run_config.hpp) that need the robot: the localisation stage and
// the gaze sink, both reading the encoders through one opener (a port read by both is opened
// once).
#pragma once

#include <functional>
#include <icv/pipeline/localisation_stage.hpp>
#include <icv/pipeline/run_config.hpp>
#include <memory>
#include <string>
#include <vector>

namespace icv::run_parts {

// RunConfig::localiser's stage for the filters `names`. Throws icv::InputError.
std::unique_ptr<Stage> make_localisation(const RunConfig& config, bool stereo,
                                         const std::vector<std::string>& names, const EncoderOpener& open);

// RunConfig::gaze's sink, with the gaze controller's ports when gaze_port is given. Throws
// icv::InputError.
std::unique_ptr<Sink> make_gaze(const RunConfig& config, bool stereo, const std::vector<std::string>& names,
                                const EncoderOpener& open,
                                const std::function<void(const std::string&)>& log);

}  // namespace icv::run_parts
