/// \file
/// Extremes of sampled signals (extremes.hpp).

#include "engine/analysis/time/extremes.hpp"

#include <algorithm>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

namespace torsim::engine {

namespace {

/// Extreme value of the parabola through three equally spaced samples ym, y0, yp with y0 the
/// extreme sample (vertex offset d = ½(ym − yp)/(ym − 2y0 + yp) samples, |d| ≤ ½): y0 − ¼(ym −
/// yp)·d.
double parabola_vertex(double ym, double y0, double yp) {
  const double den = ym - 2.0 * y0 + yp;
  if (den == 0) return y0;
  return y0 - 0.25 * (ym - yp) * (0.5 * (ym - yp) / den);
}

/// One sample (ym, y0, yp) of a signal into its running extremes: when y0 is a local extremum,
/// the vertex of the parabola through the three (RunningExtremes).
inline void refine_extreme(double ym, double y0, double yp, double& high, double& low) {
  if ((y0 >= ym && y0 >= yp) || (y0 <= ym && y0 <= yp)) {
    const double vertex = parabola_vertex(ym, y0, yp);
    high = std::max(high, vertex);
    low = std::min(low, vertex);
  }
}

/// The state of RunningExtremes per signal, and a block of `count` samples, row k of `stride`
/// signals at rows + k·stride, signals [begin, end): scalar, in sample order.
struct ExtremesState {
  double *high, *low, *before, *last, *sum;
};

void extremes_scalar(const double* rows, int count, std::size_t stride, std::size_t begin,
                     std::size_t end, int first, const ExtremesState& st) {
  for (std::size_t i = begin; i < end; ++i) {
    double hi = st.high[i], lo = st.low[i], ym = st.before[i], y0 = st.last[i], sum = st.sum[i];
    for (int k = 0; k < count; ++k) {
      const double yp = rows[static_cast<std::size_t>(k) * stride + i];
      if (k >= first) refine_extreme(ym, y0, yp, hi, lo);
      hi = std::max(hi, yp);
      lo = std::min(lo, yp);
      sum += yp;
      ym = y0;
      y0 = yp;
    }
    st.high[i] = hi;
    st.low[i] = lo;
    st.before[i] = ym;
    st.last[i] = y0;
    st.sum[i] = sum;
  }
}

/// refine_extreme for the lanes j of `mask` of four samples (a, b, c) of four signals (h, l).
void refine_lanes(int mask, const double* a, const double* b, const double* c, double* h,
                  double* l) {
  for (int j = 0; j < 4; ++j) {
    if ((mask & (1 << j)) != 0) refine_extreme(a[j], b[j], c[j], h[j], l[j]);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
/// The same, four signals at a time (AVX2), for the signals [0, 4⌊end/4⌋); returns where it
/// stopped. Bit for bit the results of extremes_scalar: per lane the same operations in the
/// same order (std::max(hi, y) = hi < y ? y : hi is maxpd(y, hi): hi on ties and NaN), and a
/// sample is refined (refine_extreme, exactly as there) only where its vertex could move hi or
/// lo. The vertex of (ym, y0, yp) lies within ⅛|ym − yp| of y0 (|offset| ≤ ½ sample; a local
/// maximum's vertex ≥ y0 ≥ lo, a minimum's ≤ y0 ≤ hi), so a sample with
/// y0 + ¼|ym − yp| < hi and y0 − ¼|ym − yp| > lo leaves both unchanged: skipping it is exact.
/// hi and lo only grow apart, so testing two samples against the values before them is too.
/// For steady signals that leaves the few samples near each cycle's extremes.
/// Lanes of the samples (p, q, r) whose vertex may move hi or lo: q ± ¼|p − r| reaching them.
__attribute__((target("avx2"), always_inline)) inline __m256d extreme_candidates(
    __m256d p, __m256d q, __m256d r, __m256d hi, __m256d lo) {
  const __m256d t = _mm256_mul_pd(_mm256_andnot_pd(_mm256_set1_pd(-0.0), _mm256_sub_pd(p, r)),
                                  _mm256_set1_pd(0.25));
  return _mm256_or_pd(_mm256_cmp_pd(_mm256_add_pd(q, t), hi, _CMP_GE_OQ),
                      _mm256_cmp_pd(_mm256_sub_pd(q, t), lo, _CMP_LE_OQ));
}

/// refine_lanes on the lanes of `mask` of the samples (p, q, r), updating hi and lo.
__attribute__((target("avx2"))) void refine_avx2(int mask, __m256d p, __m256d q, __m256d r,
                                                 __m256d& hi, __m256d& lo) {
  alignas(32) double a[4], b[4], c[4], h[4], l[4];
  _mm256_store_pd(a, p);
  _mm256_store_pd(b, q);
  _mm256_store_pd(c, r);
  _mm256_store_pd(h, hi);
  _mm256_store_pd(l, lo);
  refine_lanes(mask, a, b, c, h, l);
  hi = _mm256_load_pd(h);
  lo = _mm256_load_pd(l);
}

__attribute__((target("avx2"))) std::size_t extremes_avx2(const double* rows, int count,
                                                          std::size_t stride, std::size_t end,
                                                          int first, const ExtremesState& st) {
  std::size_t i = 0;
  for (; i + 4 <= end; i += 4) {
    __m256d hi = _mm256_loadu_pd(st.high + i), lo = _mm256_loadu_pd(st.low + i),
            ym = _mm256_loadu_pd(st.before + i), y0 = _mm256_loadu_pd(st.last + i),
            sum = _mm256_loadu_pd(st.sum + i);
    const double* x = rows + i;
    int k = 0;
    for (; k < count && k < first; ++k, x += stride) {
      const __m256d yp = _mm256_loadu_pd(x);
      hi = _mm256_max_pd(yp, hi);
      lo = _mm256_min_pd(yp, lo);
      sum = _mm256_add_pd(sum, yp);
      ym = y0;
      y0 = yp;
    }
    for (; k + 2 <= count; k += 2, x += 2 * stride) {
      const __m256d y1 = _mm256_loadu_pd(x), y2 = _mm256_loadu_pd(x + stride);
      const __m256d m1 = extreme_candidates(ym, y0, y1, hi, lo),
                    m2 = extreme_candidates(y0, y1, y2, hi, lo);
      if (_mm256_movemask_pd(_mm256_or_pd(m1, m2)) != 0) {
        const int mask1 = _mm256_movemask_pd(m1), mask2 = _mm256_movemask_pd(m2);
        if (mask1 != 0) refine_avx2(mask1, ym, y0, y1, hi, lo);
        hi = _mm256_max_pd(y1, hi);
        lo = _mm256_min_pd(y1, lo);
        if (mask2 != 0) refine_avx2(mask2, y0, y1, y2, hi, lo);
        hi = _mm256_max_pd(y2, hi);
        lo = _mm256_min_pd(y2, lo);
      } else {
        hi = _mm256_max_pd(y2, _mm256_max_pd(y1, hi));
        lo = _mm256_min_pd(y2, _mm256_min_pd(y1, lo));
      }
      sum = _mm256_add_pd(_mm256_add_pd(sum, y1), y2);
      ym = y1;
      y0 = y2;
    }
    for (; k < count; ++k, x += stride) {
      const __m256d yp = _mm256_loadu_pd(x);
      const int mask = _mm256_movemask_pd(extreme_candidates(ym, y0, yp, hi, lo));
      if (mask != 0) refine_avx2(mask, ym, y0, yp, hi, lo);
      hi = _mm256_max_pd(yp, hi);
      lo = _mm256_min_pd(yp, lo);
      sum = _mm256_add_pd(sum, yp);
      ym = y0;
      y0 = yp;
    }
    _mm256_storeu_pd(st.high + i, hi);
    _mm256_storeu_pd(st.low + i, lo);
    _mm256_storeu_pd(st.before + i, ym);
    _mm256_storeu_pd(st.last + i, y0);
    _mm256_storeu_pd(st.sum + i, sum);
  }
  return i;
}
#endif

}  // namespace

void RunningExtremes::add_block(const double* rows, int count, std::size_t stride) {
  const ExtremesState st{high_.data(), low_.data(), before_.data(), last_.data(), sum_.data()};
  // The first two samples of the run have no neighbour before them.
  const int first = static_cast<int>(std::clamp<long>(2 - count_, 0, count));
  std::size_t done = 0;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) done = extremes_avx2(rows, count, stride, high_.size(), first, st);
#endif
  extremes_scalar(rows, count, stride, done, high_.size(), first, st);
  count_ += count;
}

/// Max and min of equally spaced samples, each refined by the parabola through the extreme
/// sample and its neighbours (error O(h⁴) for a smooth signal).
std::pair<double, double> refined_extremes(const double* x, int count, int stride) {
  int imax = 0, imin = 0;
  for (int i = 1; i < count; ++i) {
    if (x[i * stride] > x[imax * stride]) imax = i;
    if (x[i * stride] < x[imin * stride]) imin = i;
  }
  auto refine = [&](int i) {
    const double y0 = x[i * stride];
    if (i == 0 || i == count - 1) return y0;
    return parabola_vertex(x[(i - 1) * stride], y0, x[(i + 1) * stride]);
  };
  return {refine(imax), refine(imin)};
}

}  // namespace torsim::engine
