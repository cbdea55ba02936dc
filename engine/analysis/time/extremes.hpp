#pragma once
/// \file
/// Extremes of sampled signals for the time-domain analyses: the running extremes of a whole run
/// (simulate with a duration; four signals at a time with AVX2, bit for bit the scalar results)
/// and the parabola-refined extremes of one window (runup).

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace torsim::engine {

/// Max and min of each of n signals sampled at equal steps over a whole run, streamed: an
/// interior extreme is refined by the parabola through it and its two neighbours, as in
/// refined_extremes() (error O(h⁴) for a smooth signal); the end samples count as they are.
/// Fed in blocks of samples (add_block), four signals at a time where the machine has AVX2.
class RunningExtremes {
 public:
  explicit RunningExtremes(std::size_t n)
      : high_(n, -std::numeric_limits<double>::infinity()),
        low_(n, std::numeric_limits<double>::infinity()),
        before_(n),
        last_(n),
        sum_(n, 0.0) {}

  /// The next `count` samples of every signal: row k at rows + k·stride (stride ≥ n).
  void add_block(const double* rows, int count, std::size_t stride);
  /// (max − min)/2 of signal i over the samples so far.
  double half_range(std::size_t i) const { return 0.5 * (high_[i] - low_[i]); }
  double high(std::size_t i) const { return high_[i]; }  ///< max of signal i so far
  double low(std::size_t i) const { return low_[i]; }    ///< min of signal i so far
  /// Mean of signal i over the samples so far.
  double mean(std::size_t i) const {
    return count_ > 0 ? sum_[i] / static_cast<double>(count_) : 0.0;
  }

 private:
  std::vector<double> high_, low_, before_, last_, sum_;
  long count_ = 0;
};

/// Max and min of equally spaced samples, each refined by the parabola through the extreme
/// sample and its neighbours (error O(h⁴) for a smooth signal).
std::pair<double, double> refined_extremes(const double* x, int count, int stride);

}  // namespace torsim::engine
