// The engine's name for the shared random generator (icv/base/rng.hpp).
#pragma once

#include "icv/base/rng.hpp"

namespace cgpip {

using icv::Rng;

}  // namespace cgpip
