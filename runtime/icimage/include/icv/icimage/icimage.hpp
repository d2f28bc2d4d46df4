// icImage and icFilter: the API of evolved (and hand-written) CGP-IP filters.
//
// An icImage is a single-channel float (CV_32FC1) image with one method per function of the CGP-IP
// function table (docs/functions.md; the methods are declared from <cgpip/functions.def>). Each method calls
// the very kernel the engine's interpreter runs, so a filter written with these methods computes what the
// evolved genome computed, bit for bit. Images are immutable by convention: every method returns a new image
// and never modifies its operands (results may share pixels with an operand, e.g. nop()).
//
// An icFilter holds the 7 input channels of a frame (InputImages: grey, R, G, B, H, S, V, all
// 0..255) and computes a binary output in runFilter(). A whole filter can be two lines:
//
//   struct BlueAbove150 : icv::icFilter {
//     icv::icImage runFilter() override { return InputImages[Blue].threshold(150.0f); }
//   };
//   cv::Mat mask = BlueAbove150().apply(cv::imread("frame.png"));  // 0/255, the frame's size
#pragma once

#include <array>
#include <cgpip/function_signatures.hpp>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <span>

// The parameter list of an icImage method for each signature of <cgpip/functions.def>.
#define ICV_PARAMS_C_P0 float p0
#define ICV_PARAMS_U
#define ICV_PARAMS_BIN const icImage& other
#define ICV_PARAMS_U_P0 float p0
#define ICV_PARAMS_U_P1 int p1
#define ICV_PARAMS_U_P0_P1 float p0, int p1
#define ICV_PARAMS_U_P1_P2 int p1, int p2
#define ICV_PARAMS_U_GF_GO int gabor_frequency, int gabor_orientation
#define ICV_PARAMS_U_P0_GF_GO float p0, int gabor_frequency, int gabor_orientation

namespace icv {

class icImage {
 public:
  // Special members are out of line: emitted filters have many images, and inlining cv::Mat's
  // reference counting into every statement only makes them slow to compile.
  icImage();
  ~icImage();
  icImage(const icImage&);
  icImage(icImage&&) noexcept;
  icImage& operator=(const icImage&);
  icImage& operator=(icImage&&) noexcept;
  // Wraps a single-channel CV_32F image (shared, not copied). Throws std::invalid_argument for any
  // other type.
  explicit icImage(cv::Mat image);

  const cv::Mat& mat() const { return mat_; }
  cv::Size size() const { return mat_.size(); }
  bool empty() const { return mat_.empty(); }

  // One method per function of the table with a kernel, declared from <cgpip/functions.def>,
  // which gives each its function, genes and exact mapping (docs/functions.md lists them all). Genes
  // are the function's parameter genes (p0 real, p1 and p2 ints in [-16, 16], gabor_frequency in
  // [0, 16], gabor_orientation in [-8, 8]), in that order. Binary methods need `other` to have this
  // image's size (std::invalid_argument otherwise). constant() makes an image of this image's size.
  // For example:
  //   icImage constant(float p0) const;              // CONST: fill with p0
  //   icImage add(const icImage& other) const;       // ADD: a + b
  //   icImage threshold(float p0) const;             // THRESHOLD: 255 where x > p0, else 0
  //   icImage SmoothGaussian2(int p1, int p2) const; // GAUSS2: Gaussian k(p1) wide x k(p2) high
  //   icImage resizeThenGabor(float p0, int gabor_frequency, int gabor_orientation) const;
#define CGPIP_FUNCTION(NAME, METHOD, SIG, KERNEL, DOC) icImage METHOD(ICV_PARAMS_##SIG) const;
#include <cgpip/functions.def>
#undef CGPIP_FUNCTION

  // A committee's vote (not a CGP function): 255 where at least `needed` of the images are
  // non-zero, 0 elsewhere; the same as the interpreter's vote (cgpip::vote_masks). The images must
  // have one size (std::invalid_argument otherwise).
  static icImage vote(std::initializer_list<icImage> members, int needed);
  // A filter's shape step (not a CGP function): the 8-connected blobs of the non-zero pixels whose
  // area, as a share of the image, is in [minShare, maxShare] become 255, the rest 0; the same as
  // the interpreter's (cgpip::keep_blobs).
  static icImage keepBlobs(const icImage& mask, double minShare, double maxShare);

 private:
  cv::Mat mat_;
};

// The base of every filter. apply() does what cgpip::apply_filter does for a genome (both call
// cgpip::apply_at_working_scale): shrink the frame to the working scale (maxSide(), area
// averaging), split it into the 7 channels, run runFilter(), take its non-zero pixels as the object
// and scale that mask back to the frame's size (nearest neighbour).
class icFilter {
 public:
  enum Channel { Grey = 0, Red = 1, Green = 2, Blue = 3, Hue = 4, Saturation = 5, Value = 6 };

  icFilter();
  virtual ~icFilter();
  icFilter(const icFilter&) = default;
  icFilter& operator=(const icFilter&) = default;

  // The binary output at the working scale: 255 (any non-zero value) object, 0 background.
  virtual icImage runFilter() = 0;
  // The working scale: frames whose longer side exceeds it are shrunk to it; 0 = native size.
  virtual int maxSide() const { return 0; }

  // An 8-bit BGR (or grey) frame in, an 8-bit 0/255 mask of the frame's size out. Throws
  // std::invalid_argument for an empty frame or when runFilter() returns an image of another size.
  cv::Mat apply(const cv::Mat& bgr8);

  // Set by apply() before runFilter() runs: grey, R, G, B, H, S, V, float 0..255.
  std::array<icImage, 7> InputImages;
};

// Runs `filter` on a frame's 7 channels (grey, R, G, B, H, S, V; CV_32F, one size, at its working
// scale): sets its InputImages from them and returns runFilter()'s image. icFilter::apply and the
// plugin ABI (filter_plugin.hpp) both run a filter through it.
icImage run_on_channels(icFilter& filter, std::span<const cv::Mat, 7> channels);

}  // namespace icv
