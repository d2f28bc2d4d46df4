#include "cgpip/fitness.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace cgpip {

double mcc(const Counts& c) {
  const double tp = static_cast<double>(c.tp), fp = static_cast<double>(c.fp);
  const double tn = static_cast<double>(c.tn), fn = static_cast<double>(c.fn);
  const double denominator = (tp + fp) * (tp + fn) * (tn + fp) * (tn + fn);
  if (denominator <= 0.0) return 0.0;
  return (tp * tn - fp * fn) / std::sqrt(denominator);
}

Counts count_thresholded(const cv::Mat& values, float threshold, const cv::Mat& mask8) {
  CV_Assert(values.type() == CV_32FC1 && mask8.type() == CV_8UC1 && values.size() == mask8.size());
  Counts c;
  for (int y = 0; y < values.rows; ++y) {
    const float* v = values.ptr<float>(y);
    const unsigned char* m = mask8.ptr<unsigned char>(y);
    // Branch-free with 32-bit row counters, so the compiler vectorises the hottest loop.
    int pos_obj = 0, n_obj = 0, pos_bg = 0, n_bg = 0;
    for (int x = 0; x < values.cols; ++x) {
      const int predicted = v[x] > threshold;
      const int is_obj = m[x] == 255;
      const int is_bg = m[x] == 0;
      pos_obj += predicted & is_obj;
      n_obj += is_obj;
      pos_bg += predicted & is_bg;
      n_bg += is_bg;
    }
    c.tp += pos_obj;
    c.fn += n_obj - pos_obj;
    c.fp += pos_bg;
    c.tn += n_bg - pos_bg;
  }
  return c;
}

CodedMask code_mask(const cv::Mat& mask8) {
  CV_Assert(mask8.type() == CV_8UC1);
  CodedMask m;
  m.size = mask8.size();
  m.words_per_row = (mask8.cols + 63) / 64;
  const std::size_t words = static_cast<std::size_t>(m.words_per_row) * static_cast<std::size_t>(mask8.rows);
  m.object_bits.assign(words, 0);
  m.background_bits.assign(words, 0);
  for (int y = 0; y < mask8.rows; ++y) {
    const unsigned char* p = mask8.ptr<unsigned char>(y);
    std::uint64_t* ob = m.object_bits.data() + static_cast<std::size_t>(y) * m.words_per_row;
    std::uint64_t* bg = m.background_bits.data() + static_cast<std::size_t>(y) * m.words_per_row;
    for (int x = 0; x < mask8.cols; ++x) {
      const std::uint64_t bit = std::uint64_t{1} << (x % 64);
      if (p[x] == 255) ob[x / 64] |= bit;
      if (p[x] == 0) bg[x / 64] |= bit;
      m.objects += p[x] == 255;
      m.background += p[x] == 0;
    }
  }
  return m;
}

namespace {

// Bit i of the result: v[i] > threshold, for i < n <= 64.
std::uint64_t above_bits_scalar(const float* v, int n, float threshold) {
  std::uint64_t bits = 0;
  for (int i = 0; i < n; ++i) bits |= std::uint64_t{v[i] > threshold} << i;
  return bits;
}

// Object and background pixels above the threshold in one row against N coded masks (the
// training mask, and the held-out one: the row is compared and packed into bits once for both).
// `ob[m]` / `bg[m]` point to mask m's words for the row; tp[m] / fp[m] accumulate.
template <int N>
struct RowMasks {
  const std::uint64_t* ob[N];
  const std::uint64_t* bg[N];
};
template <int N>
using RowCounter = void (*)(const float*, int, float, const RowMasks<N>&, std::int64_t*, std::int64_t*);

template <int N>
void add_word(std::uint64_t bits, int k, const RowMasks<N>& m, std::int64_t* tp, std::int64_t* fp) {
  for (int j = 0; j < N; ++j) {
    tp[j] += std::popcount(bits & m.ob[j][k]);
    fp[j] += std::popcount(bits & m.bg[j][k]);
  }
}

template <int N>
void count_row_generic(const float* v, int cols, float threshold, const RowMasks<N>& m, std::int64_t* tp,
                       std::int64_t* fp) {
  int k = 0;
#if defined(__SSE2__)
  // cmpps "greater than" is ordered: false for NaN, like the scalar `>`.
  const __m128 t = _mm_set1_ps(threshold);
  for (; 64 * (k + 1) <= cols; ++k) {
    const float* p = v + 64 * k;
    std::uint64_t bits = 0;
    for (int i = 0; i < 16; ++i)
      bits |= static_cast<std::uint64_t>(_mm_movemask_ps(_mm_cmpgt_ps(_mm_loadu_ps(p + 4 * i), t)))
              << (4 * i);
    add_word<N>(bits, k, m, tp, fp);
  }
#endif
  for (; 64 * k < cols; ++k)
    add_word<N>(above_bits_scalar(v + 64 * k, std::min(64, cols - 64 * k), threshold), k, m, tp, fp);
}

#if defined(__x86_64__) && defined(__GNUC__)
template <int N>
[[gnu::target("avx2,popcnt")]] void count_row_avx2(const float* v, int cols, float threshold,
                                                   const RowMasks<N>& m, std::int64_t* tp, std::int64_t* fp) {
  const __m256 t = _mm256_set1_ps(threshold);
  int k = 0;
  for (; 64 * (k + 1) <= cols; ++k) {
    const float* p = v + 64 * k;
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) {
      const __m256 above = _mm256_cmp_ps(_mm256_loadu_ps(p + 8 * i), t, _CMP_GT_OQ);
      bits |= static_cast<std::uint64_t>(_mm256_movemask_ps(above)) << (8 * i);
    }
    for (int j = 0; j < N; ++j) {
      tp[j] += static_cast<std::int64_t>(_mm_popcnt_u64(bits & m.ob[j][k]));
      fp[j] += static_cast<std::int64_t>(_mm_popcnt_u64(bits & m.bg[j][k]));
    }
  }
  for (; 64 * k < cols; ++k) {
    const std::uint64_t bits = above_bits_scalar(v + 64 * k, std::min(64, cols - 64 * k), threshold);
    for (int j = 0; j < N; ++j) {
      tp[j] += static_cast<std::int64_t>(_mm_popcnt_u64(bits & m.ob[j][k]));
      fp[j] += static_cast<std::int64_t>(_mm_popcnt_u64(bits & m.bg[j][k]));
    }
  }
}
#endif

template <int N>
RowCounter<N> row_counter() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) return count_row_avx2<N>;
#endif
  return count_row_generic<N>;
}

template <int N>
void count_masks(const cv::Mat& values, float threshold, const CodedMask* const* masks, Counts* out) {
  for (int j = 0; j < N; ++j) CV_Assert(values.type() == CV_32FC1 && values.size() == masks[j]->size);
  static const RowCounter<N> count_row_fn = row_counter<N>();
  std::int64_t tp[N] = {}, fp[N] = {};
  RowMasks<N> m{};
  for (int y = 0; y < values.rows; ++y) {
    for (int j = 0; j < N; ++j) {
      const std::size_t offset = static_cast<std::size_t>(y) * masks[j]->words_per_row;
      m.ob[j] = masks[j]->object_bits.data() + offset;
      m.bg[j] = masks[j]->background_bits.data() + offset;
    }
    count_row_fn(values.ptr<float>(y), values.cols, threshold, m, tp, fp);
  }
  for (int j = 0; j < N; ++j) {
    out[j].tp = tp[j];
    out[j].fn = masks[j]->objects - tp[j];
    out[j].fp = fp[j];
    out[j].tn = masks[j]->background - fp[j];
  }
}

}  // namespace

Counts count_thresholded(const cv::Mat& values, float threshold, const CodedMask& mask) {
  const CodedMask* masks[1] = {&mask};
  Counts c;
  count_masks<1>(values, threshold, masks, &c);
  return c;
}

void count_thresholded(const cv::Mat& values, float threshold, const CodedMask& first,
                       const CodedMask& second, Counts& first_counts, Counts& second_counts) {
  const CodedMask* masks[2] = {&first, &second};
  Counts c[2];
  count_masks<2>(values, threshold, masks, c);
  first_counts = c[0];
  second_counts = c[1];
}

Counts count_binary(const cv::Mat& prediction8, const cv::Mat& mask8) {
  CV_Assert(prediction8.type() == CV_8UC1 && mask8.type() == CV_8UC1 && prediction8.size() == mask8.size());
  Counts c;
  for (int y = 0; y < mask8.rows; ++y) {
    const unsigned char* p = prediction8.ptr<unsigned char>(y);
    const unsigned char* m = mask8.ptr<unsigned char>(y);
    for (int x = 0; x < mask8.cols; ++x) {
      const bool predicted = p[x] != 0;
      if (m[x] == 255) {
        predicted ? ++c.tp : ++c.fn;
      } else if (m[x] == 0) {
        predicted ? ++c.fp : ++c.tn;
      }
    }
  }
  return c;
}

Metrics metrics(const Counts& c) {
  const auto ratio = [](std::int64_t num, std::int64_t den, bool vacuous) {
    return den == 0 ? (vacuous ? 1.0 : 0.0) : static_cast<double>(num) / static_cast<double>(den);
  };
  Metrics m;
  m.mcc = mcc(c);
  m.iou = ratio(c.tp, c.tp + c.fp + c.fn, true);
  m.f1 = ratio(2 * c.tp, 2 * c.tp + c.fp + c.fn, true);
  m.precision = ratio(c.tp, c.tp + c.fp, c.fn == 0);
  m.recall = ratio(c.tp, c.tp + c.fn, c.fp == 0);
  return m;
}

}  // namespace cgpip
