// The installed include path of the icImage filter API, kept for emitted and hand-written filters:
// the API itself is icv/icimage/icimage.hpp.
#pragma once

#include "icv/icimage/icimage.hpp"
