// The engine's name for the shared checked JSON reader (icv/base/json_reader.hpp).
#pragma once

#include "icv/base/files.hpp"
#include "icv/base/json_reader.hpp"

namespace cgpip {

using icv::json_kind;
using icv::JsonValue;
using icv::last_json_file_read;

}  // namespace cgpip
