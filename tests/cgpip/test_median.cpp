// MEDIAN's own float median (cgpip::median_blur) must stay cv::medianBlur bit for bit: saved genomes
// keep their masks and the search its genomes. The networks are checked on every 0-1 input (which,
// by the 0-1 principle, proves them for every input), the filter against cv::medianBlur on random
// images of every small size and awkward values (duplicates, huge, subnormal, +0 with and without
// -0, NaN), views included.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "cgpip/functions.hpp"
#include "cgpip/median.hpp"

namespace {

using Word = std::uint64_t;
namespace net = cgpip::median_net;

// Input `i` of an n-input 0-1 check, for block `block` of 64 inputs: its lowest six inputs vary
// across the 64 lanes of a word, the others with the block.
Word lane_input(int i, std::uint64_t block) {
  static constexpr Word kLanes[6] = {0xAAAAAAAAAAAAAAAAull, 0xCCCCCCCCCCCCCCCCull, 0xF0F0F0F0F0F0F0F0ull,
                                     0xFF00FF00FF00FF00ull, 0xFFFF0000FFFF0000ull, 0xFFFFFFFF00000000ull};
  if (i < 6) return kLanes[i];
  return ((block >> (i - 6)) & 1u) != 0 ? ~Word{0} : Word{0};
}

// The lanes whose inputs `first` .. `first + count - 1` hold at least `ones` ones.
Word expected_median(const std::vector<Word>& in, int first, int count, int ones) {
  Word out = 0;
  for (int lane = 0; lane < 64; ++lane) {
    int n = 0;
    for (int i = first; i < first + count; ++i)
      n += static_cast<int>((in[static_cast<std::size_t>(i)] >> lane) & 1u);
    if (n >= ones) out |= Word{1} << lane;
  }
  return out;
}

// Sorted 0-1 lists: `za` zeros then ones, and `zb`; merged, the zeros come first and add up.
template <std::size_t N, std::size_t M>
void expect_merge_sorts() {
  for (std::size_t za = 0; za <= N; ++za)
    for (std::size_t zb = 0; zb <= M; ++zb) {
      net::List<Word, N> a{};
      net::List<Word, M> b{};
      for (std::size_t i = 0; i < N; ++i) a[i] = i < za ? 0 : 1;
      for (std::size_t i = 0; i < M; ++i) b[i] = i < zb ? 0 : 1;
      const auto c = net::merge(a, b);
      for (std::size_t i = 0; i < N + M; ++i)
        ASSERT_EQ(c[i], i < za + zb ? 0u : 1u) << N << "+" << M << " " << i;
    }
}

TEST(MedianNetwork, MergeSortsEvery01PairOfSortedLists) {
  expect_merge_sorts<1, 1>();
  expect_merge_sorts<1, 2>();
  expect_merge_sorts<2, 1>();
  expect_merge_sorts<3, 1>();
  expect_merge_sorts<1, 4>();
  expect_merge_sorts<2, 3>();
  expect_merge_sorts<3, 3>();
  expect_merge_sorts<4, 4>();
  expect_merge_sorts<5, 3>();
  expect_merge_sorts<3, 7>();
  expect_merge_sorts<6, 5>();
  expect_merge_sorts<8, 8>();
  expect_merge_sorts<16, 4>();
  expect_merge_sorts<9, 13>();
}

TEST(MedianNetwork, SortsEvery01Input) {
  {  // the 32 inputs of five values in the lanes of one word
    std::vector<Word> v(5);
    for (int i = 0; i < 5; ++i) v[static_cast<std::size_t>(i)] = lane_input(i, 0);
    const auto s5 = net::sort5(v[0], v[1], v[2], v[3], v[4]);
    const auto s4 = net::sort4(v[0], v[1], v[2], v[3]);
    // The r-th smallest (0-based) of n 0-1 values is 1 where at least n - r of them are.
    for (int r = 0; r < 5; ++r)
      EXPECT_EQ(s5[static_cast<std::size_t>(r)], expected_median(v, 0, 5, 5 - r)) << r;
    for (int r = 0; r < 4; ++r)
      EXPECT_EQ(s4[static_cast<std::size_t>(r)], expected_median(v, 0, 4, 4 - r)) << r;
  }
}

// Every 0-1 input of the 6x5 block behind two vertically adjacent 5x5 windows would be 2^30; each
// window's 25 inputs run through all 2^25 with the other row fixed (at 0 and at 1).
TEST(MedianNetwork, Median5x5OfEvery01WindowPair) {
  // The median of a window is 1 where at least 13 of its 25 inputs are: by the ones among the 19
  // inputs of the block, the lanes whose six lane inputs hold the rest.
  std::vector<Word> median_of_lanes(20);
  for (int ones = 0; ones < 20; ++ones)
    for (int lane = 0; lane < 64; ++lane)
      if (std::popcount(static_cast<unsigned>(lane)) + ones >= 13)
        median_of_lanes[static_cast<std::size_t>(ones)] |= Word{1} << lane;
  for (const Word other : {Word{0}, ~Word{0}}) {
    for (std::uint64_t block = 0; block < (1u << 19); ++block) {
      std::vector<Word> w(25);
      for (int i = 0; i < 25; ++i) w[static_cast<std::size_t>(i)] = lane_input(i, block);
      const Word expected = median_of_lanes[std::popcount(block)];
      net::List<Word, 30> upper{}, lower{};
      std::copy(w.begin(), w.end(), upper.begin());
      upper[25] = upper[26] = upper[27] = upper[28] = upper[29] = other;
      lower[0] = lower[1] = lower[2] = lower[3] = lower[4] = other;
      std::copy(w.begin(), w.end(), lower.begin() + 5);
      const Word got_upper = net::median5_pair_block(upper).first;
      const Word got_lower = net::median5_pair_block(lower).second;
      if (got_upper != expected || got_lower != expected) {
        FAIL() << "block " << block << " other " << other;
      }
    }
  }
}

// ---- the filter against cv::medianBlur ----

bool bitwise_equal(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.elemSize() * static_cast<std::size_t>(a.cols)) != 0) return false;
  return true;
}

enum class Values { kUniform, kFewDuplicates, kHuge, kSubnormal, kPositiveZeros, kBothZeros, kNaN };

cv::Mat random_image(int w, int h, Values kind, std::mt19937& rng) {
  cv::Mat m(h, w, CV_32FC1);
  std::uniform_real_distribution<float> uniform(-1000.0f, 1000.0f);
  std::uniform_int_distribution<int> few(0, 3);
  const float special[] = {FLT_MAX, -FLT_MAX, 1e9f, -1e9f, 3.0e38f, -2.5e38f, 1.0f, 0.0f};
  const float tiny = std::numeric_limits<float>::denorm_min();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v = uniform(rng);
      switch (kind) {
        case Values::kUniform:
          break;
        case Values::kFewDuplicates:
          v = static_cast<float>(few(rng));
          break;
        case Values::kHuge:
          v = special[few(rng) * 2 + (few(rng) & 1)];
          break;
        case Values::kSubnormal:
          v = tiny * static_cast<float>(few(rng) - 1) * 3.0f;  // -3, 0, 3, 6 times the smallest
          break;
        case Values::kPositiveZeros:
          v = few(rng) == 0 ? 0.0f : static_cast<float>(few(rng) - 2);  // +0, -2, -1, 1
          break;
        case Values::kBothZeros:
          v = few(rng) < 2 ? (few(rng) < 2 ? -0.0f : 0.0f) : static_cast<float>(few(rng) - 2);
          break;
        case Values::kNaN:
          v = few(rng) == 0 ? std::numeric_limits<float>::quiet_NaN() : v;
          break;
      }
      m.at<float>(y, x) = v;
    }
  return m;
}

void expect_as_opencv(const cv::Mat& a, int k, const std::string& what) {
  cv::Mat expected;
  cv::medianBlur(a, expected, k);
  const cv::Mat got = cgpip::median_blur(a, k);
  EXPECT_TRUE(bitwise_equal(got, expected)) << what << " k " << k;
}

const Values kAllValues[] = {Values::kUniform,   Values::kFewDuplicates, Values::kHuge,
                             Values::kSubnormal, Values::kPositiveZeros, Values::kBothZeros,
                             Values::kNaN};

TEST(MedianBlur, EqualsOpenCVBitForBitOnEverySmallSize) {
  std::mt19937 rng(19);
  for (int h = 1; h <= 9; ++h)
    for (int w = 1; w <= 19; ++w)
      for (const Values kind : kAllValues)
        for (int k : {3, 5})
          expect_as_opencv(random_image(w, h, kind, rng), k,
                           std::to_string(w) + "x" + std::to_string(h) + " kind " +
                               std::to_string(static_cast<int>(kind)));
}

TEST(MedianBlur, EqualsOpenCVBitForBitOnLargeImagesAndViews) {
  std::mt19937 rng(7);
  for (const cv::Size size :
       {cv::Size(320, 240), cv::Size(321, 241), cv::Size(67, 31), cv::Size(1, 300), cv::Size(300, 1)})
    for (const Values kind : kAllValues)
      for (int k : {3, 5}) {
        const cv::Mat a = random_image(size.width, size.height, kind, rng);
        const std::string what = std::to_string(size.width) + "x" + std::to_string(size.height) + " kind " +
                                 std::to_string(static_cast<int>(kind));
        expect_as_opencv(a, k, what);
        if (size.width > 4 && size.height > 4)  // a view: the filter sees only the view (as OpenCV)
          expect_as_opencv(a(cv::Rect(1, 2, size.width - 3, size.height - 4)), k, what + " view");
      }
}

TEST(MedianBlur, ThroughTheFunctionTableEqualsOpenCV) {
  std::mt19937 rng(3);
  const int i = cgpip::function_index("MEDIAN");
  ASSERT_GE(i, 0);
  const auto& f = cgpip::function_table()[static_cast<std::size_t>(i)];
  for (const int p1 : {-16, -2, -1, 0, 1, 2, 16}) {
    cgpip::Params p;
    p.p1 = p1;
    const cv::Mat a = random_image(320, 240, Values::kPositiveZeros, rng);
    cv::Mat expected;
    cv::medianBlur(a, expected, std::abs(p1) <= 1 ? 3 : 5);
    EXPECT_TRUE(bitwise_equal(f.eval(a, a, p), expected)) << p1;
  }
}

}  // namespace
