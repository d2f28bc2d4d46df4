// icImage: every function of the table has its method, and the method is the kernel, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "cgpip/evaluate.hpp"
#include "cgpip/functions.hpp"
#include "cgpip/rng.hpp"
#include "icv/icimage/icimage.hpp"
#include "icv/icimage/method_registry.hpp"
#include "random_genes.hpp"

namespace {

bool bitwise_equal(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

using icv_test::random_params;

// The genes a function reads; the others zeroed, as the decoder passes them.
cgpip::Params only_used(cgpip::Params p, std::uint8_t uses) {
  if (!(uses & cgpip::kUsesP0)) p.p0 = 0;
  if (!(uses & cgpip::kUsesP1)) p.p1 = 0;
  if (!(uses & cgpip::kUsesP2)) p.p2 = 0;
  if (!(uses & cgpip::kUsesGaborFreq)) p.gabor_freq = 0;
  if (!(uses & cgpip::kUsesGaborOrient)) p.gabor_orient = 0;
  return p;
}

cv::Mat random_channel(cv::Size size, cgpip::Rng& rng) {
  cv::Mat m(size, CV_32F);
  cv::RNG cv_rng(rng.next());
  cv_rng.fill(m, cv::RNG::UNIFORM, 0.0, 255.0);
  // Some structure, so that morphology and edges have something to work on.
  cv::rectangle(m, cv::Rect(size.width / 4, size.height / 4, size.width / 3, size.height / 3),
                cv::Scalar(200), cv::FILLED);
  return m;
}

TEST(IcImage, EveryFunctionWithAKernelHasItsMethod) {
  const auto table = cgpip::function_table();
  int with_kernel = 0;
  for (const auto& spec : table) {
    const icv::MethodEntry* m = icv::find_method(spec.name);
    if (!spec.eval) {
      EXPECT_EQ(m, nullptr) << spec.name << " reads an input channel; it needs no method";
      continue;
    }
    ++with_kernel;
    ASSERT_NE(m, nullptr) << "icImage has no method for " << spec.name << " (cgpip/functions.def)";
    EXPECT_EQ(m->method, spec.method) << spec.name;
    EXPECT_EQ(m->arity, spec.arity) << spec.name;
    EXPECT_EQ(m->uses, spec.uses) << spec.name << ": the method takes other genes than the function reads";
  }
  EXPECT_EQ(static_cast<int>(icv::method_registry().size()), with_kernel) << "methods without a function";
  std::set<std::string_view> names;
  for (const auto& e : icv::method_registry()) {
    EXPECT_TRUE(names.insert(e.function).second) << "two methods for " << e.function;
    EXPECT_GE(cgpip::function_index(e.function), 0) << e.function << " is not in the table";
  }
}

TEST(IcImage, MethodsAreTheKernelsBitForBit) {
  cgpip::Rng rng(20240611);
  const auto table = cgpip::function_table();
  const cv::Size sizes[] = {{64, 48}, {37, 23}, {5, 3}};
  int compared = 0;
  for (const auto& spec : table) {
    if (!spec.eval) continue;
    const icv::MethodEntry* m = icv::find_method(spec.name);
    ASSERT_NE(m, nullptr) << spec.name;
    for (int trial = 0; trial < 12; ++trial) {
      const cv::Size size = sizes[trial % 3];
      const cv::Mat a = random_channel(size, rng), b = random_channel(size, rng);
      const cgpip::Params p = only_used(random_params(rng), spec.uses);
      const cv::Mat expected = spec.eval(a, spec.arity == 2 ? b : a, p);
      // The method must not read the genes the function does not use: pass them scrambled.
      cgpip::Params scrambled = random_params(rng);
      if (spec.uses & cgpip::kUsesP0) scrambled.p0 = p.p0;
      if (spec.uses & cgpip::kUsesP1) scrambled.p1 = p.p1;
      if (spec.uses & cgpip::kUsesP2) scrambled.p2 = p.p2;
      if (spec.uses & cgpip::kUsesGaborFreq) scrambled.gabor_freq = p.gabor_freq;
      if (spec.uses & cgpip::kUsesGaborOrient) scrambled.gabor_orient = p.gabor_orient;
      const icv::icImage got = m->invoke(icv::icImage(a), icv::icImage(b), scrambled);
      ASSERT_TRUE(bitwise_equal(got.mat(), expected))
          << spec.name << "." << spec.method << " differs from its kernel (trial " << trial << ")";
      ++compared;
    }
  }
  EXPECT_GT(compared, 600);
}

TEST(IcImage, NamedMethodsCallTheirKernels) {
  cgpip::Rng rng(3);
  const cv::Mat a = random_channel({40, 30}, rng), b = random_channel({40, 30}, rng);
  auto kernel = [](const char* name) { return cgpip::function_table()[cgpip::function_index(name)].eval; };
  cgpip::Params p;
  EXPECT_TRUE(bitwise_equal(icv::icImage(a).absdiff(icv::icImage(b)).mat(), kernel("ABSDIFF")(a, b, p)));
  p.p1 = 3;
  p.p2 = 2;
  EXPECT_TRUE(bitwise_equal(icv::icImage(a).SmoothBilateral(3, 2).mat(), kernel("BILATERAL")(a, a, p)));
  cgpip::Params t;
  t.p0 = 12.5f;
  EXPECT_TRUE(bitwise_equal(icv::icImage(a).threshold(12.5f).mat(), kernel("THRESHOLD")(a, a, t)));
  const icv::icImage c = icv::icImage(a).constant(7.25f);
  EXPECT_EQ(c.size(), a.size());
  EXPECT_EQ(c.mat().at<float>(3, 4), 7.25f);
}

TEST(IcImage, RejectsWrongImages) {
  EXPECT_THROW(icv::icImage(cv::Mat(4, 4, CV_8U)), std::invalid_argument);
  const icv::icImage a(cv::Mat(4, 4, CV_32F, cv::Scalar(1))), b(cv::Mat(5, 4, CV_32F, cv::Scalar(1)));
  EXPECT_THROW((void)a.add(b), std::invalid_argument);
  EXPECT_THROW((void)icv::icImage().Sqrt(), std::invalid_argument);
}

}  // namespace
