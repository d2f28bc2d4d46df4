// Turning genomes into code: readable, exact C++ filters (icv_runtime's icFilter) and Graphviz.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "cgpip/genome.hpp"

namespace icv::codegen {

// True for a C++ identifier that is not a keyword, not reserved (no "__", no leading "_" +
// capital) and not a name the generated code itself uses (icImage, icFilter, main, ...).
bool is_valid_class_name(std::string_view name);

// A C++ float literal that reads back as exactly `v` (shortest round-trip digits, always with a
// '.' or an exponent, 'f' suffix), e.g. 150.0f, -17.25f, 1e-05f. `v` must be finite.
std::string float_literal(float v);

// The shortest decimal that reads back as `v` (no suffix), for labels and comments.
std::string float_text(float v);

struct EmittedCpp {
  std::string header;  // NAME.hpp
  std::string source;  // NAME.cpp
  std::string main;    // NAME_main.cpp with --standalone, else empty
};

// The genome as a class NAME deriving from icv::icFilter: runFilter() has one statement per active
// node in node order (`icImage nodeN = ...;`) and ends with the threshold (thresholdInv for an
// inverted genome, so the output always marks the object); maxSide() is the genome's working
// scale. `document` is the genome's JSON (provenance for the header comment: fitness, MCC,
// training set, seed, dates, versions); `source` names the genome file. Throws InputError for an
// invalid class name.
EmittedCpp emit_cpp(const cgpip::LoadedGenome& genome, const nlohmann::json& document,
                    const std::string& class_name, const std::string& source, bool standalone);

// Graphviz of the active graph: inputs, one box per active node with its function and the genes it
// reads, and the threshold.
std::string emit_dot(const cgpip::LoadedGenome& genome, const std::string& graph_name);

}  // namespace icv::codegen
