// The CGP-IP function table: the single source of truth for what every function does.
//
// Each entry is a function's name (stable: saved genomes refer to it), its arity, which genes it
// reads, its icImage method name, a one-line description of its exact gene mapping, and its
// implementation. The interpreter, the code emitter and the docs are all driven from this table.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string_view>

namespace cgpip {

// The real and integer parameter genes a function may read.
struct Params {
  float p0 = 0.0f;       // real, drawn in [-255, 255]
  int p1 = 0;            // int, [-16, 16]
  int p2 = 0;            // int, [-16, 16]
  int gabor_freq = 0;    // int, [0, 16]
  int gabor_orient = 0;  // int, [-8, 8], units of pi/8
  bool operator==(const Params&) const = default;
};

// Ranges of the parameter genes (inclusive).
inline constexpr float kP0Min = -255.0f, kP0Max = 255.0f;
inline constexpr int kP12Min = -16, kP12Max = 16;
inline constexpr int kGaborFreqMin = 0, kGaborFreqMax = 16;
inline constexpr int kGaborOrientMin = -8, kGaborOrientMax = 8;

// Bit flags: which parameter genes a function reads. Genes a function does not read are neutral.
enum GeneUse : std::uint8_t {
  kUsesNone = 0,
  kUsesP0 = 1u << 0,
  kUsesP1 = 1u << 1,
  kUsesP2 = 1u << 2,
  kUsesGaborFreq = 1u << 3,
  kUsesGaborOrient = 1u << 4,
};

// How a 0-input function moves the input pointer (resolved at decode time).
enum class InputMove : std::uint8_t {
  kNone,      // not an input function
  kNext,      // INP: pointer = (pointer + 1) mod 7, read the channel it points to
  kPrevious,  // INPP: pointer = (pointer + 6) mod 7, read the channel it points to
  kSkip,      // SKIP: pointer = (pointer + trunc(p0)) mod 7 (non-negative), read the channel
};

// A function implementation. Images are single-channel CV_32F, all of one size. `a` is the first
// input (for 0-input functions such as CONST: any image of the output size), `b` the second
// (equal to `a` for functions of arity < 2). Must be total: any Params and any finite input give a
// finite CV_32F output of a's size; never throws; never writes to its inputs.
using Kernel = cv::Mat (*)(const cv::Mat& a, const cv::Mat& b, const Params& p);

struct FunctionSpec {
  std::string_view name;    // e.g. "ADD"; stable forever
  int arity;                // 0, 1 or 2 image inputs
  std::uint8_t uses;        // GeneUse flags
  InputMove input_move;     // kNone except for INP, INPP, SKIP
  std::string_view method;  // icImage method name used by emitted code, e.g. "add"
  std::string_view doc;     // exact gene mapping, one line, for --list-functions and docs
  Kernel eval;              // nullptr only for input-pointer functions (INP, INPP, SKIP)
};

// The whole table, in a fixed order. The order may change between versions; names may not.
std::span<const FunctionSpec> function_table();

// Index of the function with this name in function_table(), or -1 when there is none.
int function_index(std::string_view name);

// The shared helpers the kernels use for their parameter mappings (documented in the table).
int odd_kernel_size(int p);     // 2*min(|p|, 8)+1, in [1, 17]
int iterations_or_half(int p);  // max(1, |p|), at most 16

}  // namespace cgpip
