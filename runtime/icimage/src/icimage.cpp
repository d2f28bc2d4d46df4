// The icImage methods, expanded from cgpip/functions.def: each looks its kernel up in the
// function table once (by name) and calls it, so that they compute exactly what the interpreter
// computes.
#include "icv/icimage/icimage.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "cgpip/evaluate.hpp"
#include "cgpip/functions.hpp"
#include "icv/icimage/method_registry.hpp"

namespace icv {

namespace {

cgpip::Kernel kernel_of(std::string_view function) {
  const int index = cgpip::function_index(function);
  if (index < 0) throw std::logic_error("icImage: no function " + std::string(function) + " in the table");
  const cgpip::Kernel k = cgpip::function_table()[static_cast<std::size_t>(index)].eval;
  if (!k) throw std::logic_error("icImage: function " + std::string(function) + " has no kernel");
  return k;
}

void require_image(const cv::Mat& m, std::string_view method) {
  if (m.empty()) throw std::invalid_argument("icImage::" + std::string(method) + ": empty image");
}

void require_same_size(const cv::Mat& a, const cv::Mat& b, std::string_view method) {
  require_image(b, method);
  if (a.size() != b.size()) {
    throw std::invalid_argument("icImage::" + std::string(method) + ": images of different sizes (" +
                                std::to_string(a.cols) + "x" + std::to_string(a.rows) + " and " +
                                std::to_string(b.cols) + "x" + std::to_string(b.rows) + ")");
  }
}

}  // namespace

icImage::icImage() = default;
icImage::~icImage() = default;
icImage::icImage(const icImage&) = default;
icImage::icImage(icImage&&) noexcept = default;
icImage& icImage::operator=(const icImage&) = default;
icImage& icImage::operator=(icImage&&) noexcept = default;

icImage::icImage(cv::Mat image) : mat_(std::move(image)) {
  if (!mat_.empty() && mat_.type() != CV_32FC1) {
    throw std::invalid_argument("icImage: the image must be single-channel CV_32F");
  }
}

icImage icImage::vote(std::initializer_list<icImage> members, int needed) {
  if (members.size() == 0) throw std::invalid_argument("icImage::vote: no members");
  std::vector<cv::Mat> masks;
  for (const icImage& m : members) {
    require_same_size(members.begin()->mat_, m.mat_, "vote");
    masks.push_back(m.mat_ != 0.0f);
  }
  cv::Mat votes;
  cgpip::vote_masks(masks, needed).convertTo(votes, CV_32F);
  return icImage(votes);
}

icImage icImage::keepBlobs(const icImage& mask, double minShare, double maxShare) {
  cv::Mat kept;
  cgpip::keep_blobs(mask.mat_ != 0.0f, {.min_share = minShare, .max_share = maxShare})
      .convertTo(kept, CV_32F);
  return icImage(kept);
}

// clang-format off
// Per signature of cgpip/functions.def (the parameter lists are ICV_PARAMS_* in icimage.hpp; the
// arity and genes CGPIP_ARITY_* and CGPIP_USES_* in cgpip/function_signatures.hpp): how it fills the genes,
// and the arguments taken from a gene set `q` (for the registry).
#define ICV_FILL_C_P0 p.p0 = p0;
#define ICV_ARGS_C_P0 q.p0

#define ICV_FILL_U
#define ICV_ARGS_U

#define ICV_FILL_BIN require_same_size(mat_, other.mat_, method);
#define ICV_ARGS_BIN b

#define ICV_FILL_U_P0 p.p0 = p0;
#define ICV_ARGS_U_P0 q.p0

#define ICV_FILL_U_P1 p.p1 = p1;
#define ICV_ARGS_U_P1 q.p1

#define ICV_FILL_U_P0_P1 \
  p.p0 = p0;             \
  p.p1 = p1;
#define ICV_ARGS_U_P0_P1 q.p0, q.p1

#define ICV_FILL_U_P1_P2 \
  p.p1 = p1;             \
  p.p2 = p2;
#define ICV_ARGS_U_P1_P2 q.p1, q.p2

#define ICV_FILL_U_GF_GO          \
  p.gabor_freq = gabor_frequency; \
  p.gabor_orient = gabor_orientation;
#define ICV_ARGS_U_GF_GO q.gabor_freq, q.gabor_orient

#define ICV_FILL_U_P0_GF_GO       \
  p.p0 = p0;                      \
  p.gabor_freq = gabor_frequency; \
  p.gabor_orient = gabor_orientation;
#define ICV_ARGS_U_P0_GF_GO q.p0, q.gabor_freq, q.gabor_orient

// The kernel's second operand: `other` for binary methods, else the image itself (as in the
// interpreter, which passes the first operand twice for functions of arity < 2).
#define ICV_SECOND_C_P0 mat_
#define ICV_SECOND_U mat_
#define ICV_SECOND_BIN other.mat_
#define ICV_SECOND_U_P0 mat_
#define ICV_SECOND_U_P1 mat_
#define ICV_SECOND_U_P0_P1 mat_
#define ICV_SECOND_U_P1_P2 mat_
#define ICV_SECOND_U_GF_GO mat_
#define ICV_SECOND_U_P0_GF_GO mat_

#define CGPIP_FUNCTION(NAME, METHOD, SIG, KERNEL, DOC)            \
  icImage icImage::METHOD(ICV_PARAMS_##SIG) const {                   \
    static const cgpip::Kernel kernel = kernel_of(#NAME);             \
    [[maybe_unused]] constexpr std::string_view method = #METHOD;     \
    require_image(mat_, method);                                      \
    cgpip::Params p;                                                  \
    ICV_FILL_##SIG                                                    \
    return icImage(kernel(mat_, ICV_SECOND_##SIG, p));                \
  }
#include <cgpip/functions.def>
#undef CGPIP_FUNCTION
// clang-format on

namespace {

#define CGPIP_FUNCTION(NAME, METHOD, SIG, KERNEL, DOC)                                        \
  MethodEntry{#NAME, #METHOD, CGPIP_ARITY_##SIG, static_cast<std::uint8_t>(CGPIP_USES_##SIG), \
              [](const icImage& a, [[maybe_unused]] const icImage& b,                         \
                 [[maybe_unused]] const cgpip::Params& q) { return a.METHOD(ICV_ARGS_##SIG); }},
constexpr std::array kRegistry = {
#include <cgpip/functions.def>
};
#undef CGPIP_FUNCTION

}  // namespace

std::span<const MethodEntry> method_registry() { return kRegistry; }

const MethodEntry* find_method(std::string_view function) {
  for (const auto& e : kRegistry)
    if (e.function == function) return &e;
  return nullptr;
}

}  // namespace icv
