// Time stamps for provenance fields.
#pragma once

#include <string>

namespace icv {

// The current time in ISO 8601 UTC (2026-12-13T21:49:10Z).
std::string utc_timestamp();

}  // namespace icv
