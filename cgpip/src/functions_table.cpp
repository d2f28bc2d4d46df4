// The function table. Names are stable forever (saved genomes refer to them); so are the gene
// mappings documented in `doc`. Common notation in the docs:
//   k(p) = 2 min(|p|, 8) + 1, in [1, 17]  (odd_kernel_size)
//   n(p) = max(1, |p|), at most 16    (iterations_or_half)
//   p0 is read as clamped to [-1e9, 1e9] (NaN -> 0); p1, p2 are clamped to [-16, 16];
//   results that can leave the finite range are clamped to [-1e9, 1e9] with NaN -> 0;
//   every neighbourhood operation uses BORDER_REPLICATE.
#include <algorithm>
#include <array>
#include <cstdlib>

#include "cgpip/functions.hpp"
#include "kernels.hpp"

namespace cgpip {

// At most 17: the cost of a neighbourhood grows with its side, and at the 320x240 working scale
// wider kernels were a third of all evaluation time for little use.
int odd_kernel_size(int p) { return 2 * std::min(std::abs(std::clamp(p, kP12Min, kP12Max)), 8) + 1; }

int iterations_or_half(int p) { return std::max(1, std::abs(std::clamp(p, kP12Min, kP12Max))); }

namespace {

using namespace detail;

constexpr std::uint8_t P0 = kUsesP0, P1 = kUsesP1, P2 = kUsesP2;
constexpr std::uint8_t GF = kUsesGaborFreq, GO = kUsesGaborOrient;
constexpr std::uint8_t NONE = kUsesNone;
constexpr InputMove NO = InputMove::kNone;

// clang-format off
constexpr std::array kTable = {
  // input / constant
  FunctionSpec{"INP", 0, NONE, InputMove::kNext, "inputNext",
               "read the next channel: pointer = (pointer + 1) mod 7, resolved at decode", nullptr},
  FunctionSpec{"INPP", 0, NONE, InputMove::kPrevious, "inputPrevious",
               "read the previous channel: pointer = (pointer + 6) mod 7, resolved at decode",
               nullptr},
  FunctionSpec{"SKIP", 0, P0, InputMove::kSkip, "inputSkip",
               "pointer = (pointer + trunc(p0)) mod 7 (non-negative), resolved at decode", nullptr},
  FunctionSpec{"CONST", 0, P0, NO, "constant", "fill with p0", k_const},
  FunctionSpec{"NOP", 1, NONE, NO, "nop",
               "identity (shares the input image; copies a non-continuous view)", k_nop},
  // two-image arithmetic
  FunctionSpec{"ADD", 2, NONE, NO, "add", "a + b", k_add},
  FunctionSpec{"SUB", 2, NONE, NO, "sub", "a - b", k_sub},
  FunctionSpec{"MUL", 2, NONE, NO, "mul", "a * b", k_mul},
  FunctionSpec{"DIV", 2, NONE, NO, "div", "a / b; a where |b| < 1e-6", k_div},
  FunctionSpec{"AVG", 2, NONE, NO, "avg", "0.5 a + 0.5 b", k_avg},
  FunctionSpec{"ABSDIFF", 2, NONE, NO, "absdiff", "|a - b|", k_absdiff},
  FunctionSpec{"MIN", 2, NONE, NO, "min", "min(a, b)", k_min},
  FunctionSpec{"MAX", 2, NONE, NO, "max", "max(a, b)", k_max},
  // with a constant
  FunctionSpec{"ADDC", 1, P0, NO, "addC", "x + p0", k_addc},
  FunctionSpec{"SUBC", 1, P0, NO, "subC", "x - p0", k_subc},
  FunctionSpec{"MULC", 1, P0, NO, "mulC", "x * p0", k_mulc},
  FunctionSpec{"MINC", 1, P0, NO, "minC", "min(x, p0)", k_minc},
  FunctionSpec{"MAXC", 1, P0, NO, "maxC", "max(x, p0)", k_maxc},
  // pointwise maths
  FunctionSpec{"LOG", 1, NONE, NO, "log", "log(1 + |x|)", k_log},
  FunctionSpec{"EXP", 1, NONE, NO, "exp", "exp(clamp(x, -87, 20))", k_exp},
  FunctionSpec{"SQRT", 1, NONE, NO, "Sqrt", "sqrt(|x|)", k_sqrt},
  FunctionSpec{"POW", 1, P0, NO, "pow",
               "|x|^e, e = clamp(p0/64, -4, 4); for e < 0 the base is at least 1e-3", k_pow},
  FunctionSpec{"ABS", 1, NONE, NO, "abs", "|x|", k_abs},
  FunctionSpec{"INVERT", 1, NONE, NO, "invert", "255 - x", k_invert},
  FunctionSpec{"SQUARE", 1, NONE, NO, "square", "x * x", k_square},
  FunctionSpec{"CLAMP", 1, NONE, NO, "clamp", "clamp(x, 0, 255)", k_clamp},
  FunctionSpec{"SIGMOID", 1, P0 | P1, NO, "sigmoid",
               "255 / (1 + exp(-(x - p0) / s)), s = 2 n(p1)", k_sigmoid},
  // morphology
  FunctionSpec{"DILATE", 1, P1, NO, "dilate", "max over a square of side 2 min(n(p1), 8) + 1", k_dilate},
  FunctionSpec{"ERODE", 1, P1, NO, "erode", "min over a square of side 2 min(n(p1), 8) + 1", k_erode},
  FunctionSpec{"OPEN", 1, P1, NO, "open", "dilate(erode(x)), square of side 2 min(n(p1), 8) + 1", k_open},
  FunctionSpec{"CLOSE", 1, P1, NO, "close", "erode(dilate(x)), square of side 2 min(n(p1), 8) + 1",
               k_close},
  FunctionSpec{"MORPH_GRADIENT", 1, P1, NO, "morphGradient",
               "dilate(x) - erode(x), square of side 2 min(n(p1), 8) + 1", k_morph_gradient},
  FunctionSpec{"TOPHAT", 1, P1, NO, "topHat", "x - open(x), square of side 2 min(n(p1), 8) + 1",
               k_tophat},
  FunctionSpec{"BLACKHAT", 1, P1, NO, "blackHat", "close(x) - x, square of side 2 min(n(p1), 8) + 1",
               k_blackhat},
  // smoothing
  FunctionSpec{"GAUSS", 1, P1, NO, "SmoothGaussian",
               "Gaussian k(p1) x k(p1), sigma = 0.3((k-1)/2 - 1) + 0.8 (OpenCV default)", k_gauss},
  FunctionSpec{"GAUSS2", 1, P1 | P2, NO, "SmoothGaussian2",
               "Gaussian k(p1) wide x k(p2) high, sigmas from the sizes as GAUSS", k_gauss2},
  FunctionSpec{"BLUR", 1, P1, NO, "SmoothBlur", "box mean k(p1) x k(p1)", k_blur},
  FunctionSpec{"MEDIAN", 1, P1, NO, "SmoothMedian",
               "float median, aperture 3 if |p1| <= 1 else 5", k_median},
  FunctionSpec{"LOCAL_MEDIAN", 1, P1, NO, "localMedian",
               "median over about 2 n(p1) + 1 pixels, n <= 8: shrink by n (area), 3x3 median of the saturated 8-bit copy, scale back (bilinear)",
               k_local_median},
  FunctionSpec{"BILATERAL", 1, P1 | P2, NO, "SmoothBilateral",
               "bilateral of the saturated 8-bit copy, d = 3 if |p1| <= 1 else 5, sigmaColor = 10 (|p2| + 1), sigmaSpace = d/2",
               k_bilateral},
  FunctionSpec{"UNSHARPEN", 1, P1, NO, "unsharpen",
               "x + 1.5 (x - g), g = GAUSS with the same k(p1)", k_unsharpen},
  // edges
  FunctionSpec{"LAPLACE", 1, P1, NO, "Laplace",
               "Laplacian, aperture 2 min(|p1|, 3) + 1 (1 means the 3x3 kernel)", k_laplace},
  FunctionSpec{"SOBEL", 1, P1, NO, "Sobel",
               "sqrt(dx^2 + dy^2), Sobel aperture 2 min(|p1|, 3) + 1", k_sobel},
  FunctionSpec{"SOBELX", 1, P1, NO, "SobelX", "d/dx, Sobel aperture 2 min(|p1|, 3) + 1",
               k_sobelx},
  FunctionSpec{"SOBELY", 1, P1, NO, "SobelY", "d/dy, Sobel aperture 2 min(|p1|, 3) + 1",
               k_sobely},
  FunctionSpec{"CANNY", 1, P0 | P1, NO, "Canny",
               "Canny on the saturated 8-bit copy, low = min(|p0|, 1000), high = low + 16|p1|, "
               "aperture 3, L1; 0 / 255", k_canny},
  // Gabor
  FunctionSpec{"GABOR", 1, GF | GO, NO, "gabor",
               "|complex 9x9 Gabor|, lambda = 2 + f/2, sigma = 1 + f/8, aspect 0.5, "
               "theta = o pi/8, envelope sums to 1; f, o clamped to their ranges", k_gabor},
  FunctionSpec{"RESIZE_THEN_GABOR", 1, P0 | GF | GO, NO, "resizeThenGabor",
               "shrink by an integer factor n (area): n = 2 if |p0| < 85, 3 if < 170, else 4; GABOR; back up (bilinear)",
               k_resize_then_gabor},
  // thresholds
  FunctionSpec{"THRESHOLD", 1, P0, NO, "threshold", "255 where x > p0, else 0", k_threshold},
  FunctionSpec{"THRESHOLD_INV", 1, P0, NO, "thresholdInv", "0 where x > p0, else 255",
               k_threshold_inv},
  FunctionSpec{"ADAPTIVE_THRESHOLD", 1, P0 | P1, NO, "adaptiveThreshold",
               "255 where x > mean - p0 (box mean, side 2 n(p1) + 1), else 0",
               k_adaptive_threshold},
  FunctionSpec{"IN_RANGE", 1, P0 | P1, NO, "inRange",
               "255 where |x - p0| <= 8 (|p1| + 1), else 0", k_in_range},
  // normalisation
  FunctionSpec{"NORMALISE", 1, NONE, NO, "Normalize",
               "255 (x - min) / (max - min); 0 for a constant image", k_normalise},
  FunctionSpec{"EQUALISE_HIST", 1, NONE, NO, "equalizeHist",
               "histogram equalisation of the saturated 8-bit copy", k_equalise_hist},
  FunctionSpec{"LOCAL_NORMALISE", 1, P1 | P2, NO, "localNormalize",
               "255 (x - lmin) / (lmax - lmin) over k(p1) x k(p2); 0 where flat",
               k_local_normalise},
  // geometry
  FunctionSpec{"SHIFT", 1, P1 | P2, NO, "shift",
               "move by dx = p1, dy = p2, wrapping: out(r, c) = in((r - dy) mod h, (c - dx) mod w)",
               k_shift},
  FunctionSpec{"SHIFT_UP", 1, P1, NO, "shiftUp", "move up by n(p1) rows, wrapping", k_shift_up},
  FunctionSpec{"SHIFT_DOWN", 1, P1, NO, "shiftDown", "move down by n(p1) rows, wrapping",
               k_shift_down},
  FunctionSpec{"SHIFT_LEFT", 1, P1, NO, "shiftLeft", "move left by n(p1) columns, wrapping",
               k_shift_left},
  FunctionSpec{"SHIFT_RIGHT", 1, P1, NO, "shiftRight", "move right by n(p1) columns, wrapping",
               k_shift_right},
  FunctionSpec{"RESCALE", 1, P0, NO, "rescale",
               "shrink by an integer factor n (area; not below 1x1): n = 2 if |p0| < 85, 3 if < 170, else 4; back up (bilinear)", k_rescale},
  // statistics
  FunctionSpec{"MIN_VALUE", 1, NONE, NO, "minValue", "fill with the global minimum", k_min_value},
  FunctionSpec{"MAX_VALUE", 1, NONE, NO, "maxValue", "fill with the global maximum", k_max_value},
  FunctionSpec{"AVG_VALUE", 1, NONE, NO, "avgValue", "fill with the global mean", k_avg_value},
  FunctionSpec{"LOCAL_MIN", 1, P1 | P2, NO, "localMin", "min over k(p1) wide x k(p2) high",
               k_local_min},
  FunctionSpec{"LOCAL_MAX", 1, P1 | P2, NO, "localMax", "max over k(p1) wide x k(p2) high",
               k_local_max},
  FunctionSpec{"LOCAL_AVG", 1, P1 | P2, NO, "localAvg", "box mean over k(p1) wide x k(p2) high",
               k_local_avg},
  FunctionSpec{"LOCAL_STD", 1, P1 | P2, NO, "localStd",
               "sqrt(max(0, E[x^2] - E[x]^2)), box means over k(p1) wide x k(p2) high",
               k_local_std},
  // other
  FunctionSpec{"DISTANCE_TRANSFORM", 1, P0, NO, "distanceTransform",
               "L2 distance (mask 5) to the nearest pixel with x <= p0; rows + cols if none",
               k_distance_transform},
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
