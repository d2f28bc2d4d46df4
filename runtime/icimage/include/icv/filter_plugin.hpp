// The installed include path of the filter plugin ABI, kept for hand-written plugins: the ABI
// itself is icv/icimage/filter_plugin.hpp.
#pragma once

#include "icv/icimage/filter_plugin.hpp"
