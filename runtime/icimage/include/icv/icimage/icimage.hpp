// icImage and icFilter: the API of evolved (and hand-written) CGP-IP filters.
//
// An icImage is a single-channel float (CV_32FC1) image with one method per function of the CGP-IP
// function table (docs/functions.md). Each method calls the very kernel the engine's interpreter
// runs, so a filter written with these methods computes what the evolved genome computed, bit for
// bit. Images are immutable by convention: every method returns a new image and never modifies
// its operands (results may share pixels with an operand, e.g. nop()).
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
#include <initializer_list>
#include <opencv2/core.hpp>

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

  // One method per function. Genes are the function's parameter genes (p0 real, p1 and p2 ints in
  // [-16, 16], gabor_frequency in [0, 16], gabor_orientation in [-8, 8]); the comment is the exact
  // mapping from docs/functions.md. Binary methods need `other` to have this image's size
  // (std::invalid_argument otherwise). constant() makes an image of this image's size.
  // CONST: fill with p0
  icImage constant(float p0) const;
  // NOP: identity (shares the input image; copies a non-continuous view)
  icImage nop() const;
  // ADD: a + b
  icImage add(const icImage& other) const;
  // SUB: a - b
  icImage sub(const icImage& other) const;
  // MUL: a * b
  icImage mul(const icImage& other) const;
  // DIV: a / b; a where |b| < 1e-6
  icImage div(const icImage& other) const;
  // AVG: 0.5 a + 0.5 b
  icImage avg(const icImage& other) const;
  // ABSDIFF: |a - b|
  icImage absdiff(const icImage& other) const;
  // MIN: min(a, b)
  icImage min(const icImage& other) const;
  // MAX: max(a, b)
  icImage max(const icImage& other) const;
  // ADDC: x + p0
  icImage addC(float p0) const;
  // SUBC: x - p0
  icImage subC(float p0) const;
  // MULC: x * p0
  icImage mulC(float p0) const;
  // MINC: min(x, p0)
  icImage minC(float p0) const;
  // MAXC: max(x, p0)
  icImage maxC(float p0) const;
  // LOG: log(1 + |x|)
  icImage log() const;
  // EXP: exp(clamp(x, -87, 20))
  icImage exp() const;
  // SQRT: sqrt(|x|)
  icImage Sqrt() const;
  // POW: |x|^e, e = clamp(p0/64, -4, 4); for e < 0 the base is at least 1e-3
  icImage pow(float p0) const;
  // ABS: |x|
  icImage abs() const;
  // INVERT: 255 - x
  icImage invert() const;
  // SQUARE: x * x
  icImage square() const;
  // CLAMP: clamp(x, 0, 255)
  icImage clamp() const;
  // SIGMOID: 255 / (1 + exp(-(x - p0) / s)), s = 2 n(p1)
  icImage sigmoid(float p0, int p1) const;
  // DILATE: max over a square of side 2 min(n(p1), 8) + 1
  icImage dilate(int p1) const;
  // ERODE: min over a square of side 2 min(n(p1), 8) + 1
  icImage erode(int p1) const;
  // OPEN: dilate(erode(x)), square of side 2 min(n(p1), 8) + 1
  icImage open(int p1) const;
  // CLOSE: erode(dilate(x)), square of side 2 min(n(p1), 8) + 1
  icImage close(int p1) const;
  // MORPH_GRADIENT: dilate(x) - erode(x), square of side 2 min(n(p1), 8) + 1
  icImage morphGradient(int p1) const;
  // TOPHAT: x - open(x), square of side 2 min(n(p1), 8) + 1
  icImage topHat(int p1) const;
  // BLACKHAT: close(x) - x, square of side 2 min(n(p1), 8) + 1
  icImage blackHat(int p1) const;
  // GAUSS: Gaussian k(p1) x k(p1), sigma = 0.3((k-1)/2 - 1) + 0.8 (OpenCV default)
  icImage SmoothGaussian(int p1) const;
  // GAUSS2: Gaussian k(p1) wide x k(p2) high, sigmas from the sizes as GAUSS
  icImage SmoothGaussian2(int p1, int p2) const;
  // BLUR: box mean k(p1) x k(p1)
  icImage SmoothBlur(int p1) const;
  // MEDIAN: float median, aperture 3 if |p1| <= 1 else 5
  icImage SmoothMedian(int p1) const;
  // LOCAL_MEDIAN: median over about 2 n(p1) + 1 pixels, n <= 8: shrink by n (area), 3x3 median of the
  // saturated 8-bit copy, scale back (bilinear)
  icImage localMedian(int p1) const;
  // BILATERAL: bilateral of the saturated 8-bit copy, d = 3 if |p1| <= 1 else 5, sigmaColor = 10 (|p2| + 1),
  // sigmaSpace = d/2
  icImage SmoothBilateral(int p1, int p2) const;
  // UNSHARPEN: x + 1.5 (x - g), g = GAUSS with the same k(p1)
  icImage unsharpen(int p1) const;
  // LAPLACE: Laplacian, aperture 2 min(|p1|, 3) + 1 (1 means the 3x3 kernel)
  icImage Laplace(int p1) const;
  // SOBEL: sqrt(dx^2 + dy^2), Sobel aperture 2 min(|p1|, 3) + 1
  icImage Sobel(int p1) const;
  // SOBELX: d/dx, Sobel aperture 2 min(|p1|, 3) + 1
  icImage SobelX(int p1) const;
  // SOBELY: d/dy, Sobel aperture 2 min(|p1|, 3) + 1
  icImage SobelY(int p1) const;
  // CANNY: Canny on the saturated 8-bit copy, low = min(|p0|, 1000), high = low + 16|p1|, aperture 3, L1; 0 /
  // 255
  icImage Canny(float p0, int p1) const;
  // GABOR: |complex 9x9 Gabor|, lambda = 2 + f/2, sigma = 1 + f/8, aspect 0.5, theta = o pi/8, envelope sums
  // to 1; f, o clamped to their ranges
  icImage gabor(int gabor_frequency, int gabor_orientation) const;
  // RESIZE_THEN_GABOR: shrink by an integer factor n (area): n = 2 if |p0| < 85, 3 if < 170, else 4; GABOR;
  // back up (bilinear)
  icImage resizeThenGabor(float p0, int gabor_frequency, int gabor_orientation) const;
  // THRESHOLD: 255 where x > p0, else 0
  icImage threshold(float p0) const;
  // THRESHOLD_INV: 0 where x > p0, else 255
  icImage thresholdInv(float p0) const;
  // ADAPTIVE_THRESHOLD: 255 where x > mean - p0 (box mean, side 2 n(p1) + 1), else 0
  icImage adaptiveThreshold(float p0, int p1) const;
  // IN_RANGE: 255 where |x - p0| <= 8 (|p1| + 1), else 0
  icImage inRange(float p0, int p1) const;
  // NORMALISE: 255 (x - min) / (max - min); 0 for a constant image
  icImage Normalize() const;
  // EQUALISE_HIST: histogram equalisation of the saturated 8-bit copy
  icImage equalizeHist() const;
  // LOCAL_NORMALISE: 255 (x - lmin) / (lmax - lmin) over k(p1) x k(p2); 0 where flat
  icImage localNormalize(int p1, int p2) const;
  // SHIFT: move by dx = p1, dy = p2, wrapping: out(r, c) = in((r - dy) mod h, (c - dx) mod w)
  icImage shift(int p1, int p2) const;
  // SHIFT_UP: move up by n(p1) rows, wrapping
  icImage shiftUp(int p1) const;
  // SHIFT_DOWN: move down by n(p1) rows, wrapping
  icImage shiftDown(int p1) const;
  // SHIFT_LEFT: move left by n(p1) columns, wrapping
  icImage shiftLeft(int p1) const;
  // SHIFT_RIGHT: move right by n(p1) columns, wrapping
  icImage shiftRight(int p1) const;
  // RESCALE: shrink by an integer factor n (area; not below 1x1): n = 2 if |p0| < 85, 3 if < 170, else 4;
  // back up (bilinear)
  icImage rescale(float p0) const;
  // MIN_VALUE: fill with the global minimum
  icImage minValue() const;
  // MAX_VALUE: fill with the global maximum
  icImage maxValue() const;
  // AVG_VALUE: fill with the global mean
  icImage avgValue() const;
  // LOCAL_MIN: min over k(p1) wide x k(p2) high
  icImage localMin(int p1, int p2) const;
  // LOCAL_MAX: max over k(p1) wide x k(p2) high
  icImage localMax(int p1, int p2) const;
  // LOCAL_AVG: box mean over k(p1) wide x k(p2) high
  icImage localAvg(int p1, int p2) const;
  // LOCAL_STD: sqrt(max(0, E[x^2] - E[x]^2)), box means over k(p1) wide x k(p2) high
  icImage localStd(int p1, int p2) const;
  // DISTANCE_TRANSFORM: L2 distance (mask 5) to the nearest pixel with x <= p0; rows + cols if none
  icImage distanceTransform(float p0) const;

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

// The base of every filter. apply() does what cgpip::apply_filter does for a genome: shrink the
// frame to the working scale (maxSide(), area averaging), split it into the 7 channels, run
// runFilter(), take its non-zero pixels as the object and scale that mask back to the frame's
// size (nearest neighbour).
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

}  // namespace icv
