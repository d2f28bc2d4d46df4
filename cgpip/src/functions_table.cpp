// The function table: the input functions, then every entry of cgpip/functions.def (whose header
// documents the notation of the docs).
#include <algorithm>
#include <array>
#include <cstdlib>

#include "cgpip/function_signatures.hpp"
#include "cgpip/functions.hpp"
#include "kernels.hpp"

namespace cgpip {

// At most 17: the cost of a neighbourhood grows with its side, and at the 320x240 working scale
// wider kernels were a third of all evaluation time for little use.
int odd_kernel_size(int p) { return 2 * std::min(std::abs(std::clamp(p, kP12Min, kP12Max)), 8) + 1; }

int iterations_or_half(int p) { return std::max(1, std::abs(std::clamp(p, kP12Min, kP12Max))); }

namespace {

using namespace detail;

// clang-format off
constexpr std::array kTable = {
  // input: no kernel; the decoder resolves the channel they read
  FunctionSpec{"INP", 0, kUsesNone, InputMove::kNext, "inputNext",
               "read the next channel: pointer = (pointer + 1) mod 7, resolved at decode", nullptr},
  FunctionSpec{"INPP", 0, kUsesNone, InputMove::kPrevious, "inputPrevious",
               "read the previous channel: pointer = (pointer + 6) mod 7, resolved at decode",
               nullptr},
  FunctionSpec{"SKIP", 0, kUsesP0, InputMove::kSkip, "inputSkip",
               "pointer = (pointer + trunc(p0)) mod 7 (non-negative), resolved at decode", nullptr},
#define CGPIP_FUNCTION(NAME, METHOD, SIG, KERNEL, DOC)                                              \
  FunctionSpec{#NAME, CGPIP_ARITY_##SIG, static_cast<std::uint8_t>(CGPIP_USES_##SIG), InputMove::kNone, \
               #METHOD, DOC, KERNEL},
#include "cgpip/functions.def"
#undef CGPIP_FUNCTION
};
// clang-format on

}  // namespace

std::span<const FunctionSpec> function_table() { return kTable; }

int function_index(std::string_view name) {
  for (std::size_t i = 0; i < kTable.size(); ++i)
    if (kTable[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace cgpip
