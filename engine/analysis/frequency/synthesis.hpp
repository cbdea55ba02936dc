#pragma once
/// \file
/// Phase-correct synthesis of harmonic orders and its half-range (docs/references.md §4.6, §1.3):
///
///   x(θ) = Σ_q Re(X̂_q e^{i q θ}),  θ ∈ [0, 2π·P),   half-range = (max x − min x)/2,
///
/// θ being the reference disc's angle and P the number of its revolutions in one working
/// cycle (2 for four-stroke engines, whose half orders repeat every 720°). This is what the
/// rules assess; Σ|X̂_q| is only an upper bound.
///
/// The extremes are found without a dense scan. The signal is sampled at kSamplesPerPeriod
/// points per period of its highest harmonic (one matrix product over many signals). The
/// extreme lies within half a sample spacing h/2 of some sample j, and there x* − x_j ≤
/// max|x''|·(h/2)²/2 ≤ Σ q²|X̂_q|·(h/2)²/2 (Taylor about the extreme, where x' = 0), so only
/// samples within that margin of the sampled extreme can hold it. About each such sample the
/// signal is expanded exactly to degree kTaylorDegree,
///
///   x(θ_j + u·h/2) = Σ_n a_n uⁿ + R,  a_n = Re(iⁿ Σ_q X̂_q e^{iqθ_j} (q·h/2)ⁿ/n!),
///   |R| ≤ Σ_q |X̂_q| (q·h/2)^{K+1}/(K+1)!  (≤ 1.1e-10·Σ|X̂_q| for q·h/2 ≤ π/4),
///
/// and the polynomial is maximised on u ∈ [−1, 1] by Newton's method. The extremes are thus
/// the true ones within R plus rounding; no sample-based estimate is ever returned.

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace torsim::engine {

/// Sample points per period of the highest order (q·h/2 ≤ π/4 for every order).
inline constexpr int kSamplesPerPeriod = 4;
/// Degree K of the local Taylor expansion; (π/4)^{K+1}/(K+1)! = 1.1e-10 for K = 11.
inline constexpr int kTaylorDegree = 11;

/// Samples and basis for a fixed set of orders; built once, reused for every speed.
class Synthesis {
 public:
  /// \param orders harmonic orders per reference revolution, > 0.
  /// \param revolutions_per_cycle P; every q·P should be a whole number (else the window is
  ///        one approximation of the signal's extremes, see is_periodic()).
  Synthesis(std::vector<double> orders, double revolutions_per_cycle);

  const std::vector<double>& orders() const { return orders_; }
  double revolutions_per_cycle() const { return cycle_; }
  /// True when every order repeats within the window (q·P whole).
  bool is_periodic() const { return periodic_; }
  int samples() const { return static_cast<int>(theta_.size()); }

  /// Half-ranges of many signals at once: column j of `amplitudes` (orders × signals)
  /// holds X̂_q of signal j. Writes `half_range` (size signals). `work` is scratch
  /// (resized once, then reused).
  void half_ranges(const Eigen::MatrixXcd& amplitudes, Eigen::VectorXd& half_range,
                   Eigen::MatrixXd& work) const;

  /// Samples of many signals: column s of `stacked` (2·orders × signals) holds [Re X̂; Im X̂]
  /// of signal s; writes samples(j, s) = x_s(θ_j) (samples × signals) in one matrix product.
  /// The samples are linear in X̂: samples of a linear combination of signals are that
  /// combination of their samples.
  void sample(const Eigen::Ref<const Eigen::MatrixXd>& stacked, Eigen::MatrixXd& samples) const;
  /// What the samples alone prove about a signal's half-range: it lies in
  /// [sampled half-range, sampled half-range + margin] (file doc, margin = Σ q²|X̂_q|(h/2)²/2).
  /// `split` is the signal's [Re X̂; Im X̂] (a column of sample()'s input).
  std::pair<double, double> half_range_bounds(const Eigen::Ref<const Eigen::VectorXd>& samples,
                                              const Eigen::Ref<const Eigen::VectorXd>& split) const;
  /// One signal's half-range from its samples (sample()) and split amplitudes [Re X̂; Im X̂].
  double half_range(const Eigen::Ref<const Eigen::VectorXd>& samples,
                    const Eigen::Ref<const Eigen::VectorXd>& split) const {
    const auto [lo, hi] = refine(samples, split);
    return 0.5 * (hi - lo);
  }

  /// One signal's synthesis at θ. Not thread-safe (scratch buffers): one Synthesis per thread.
  double value(const Eigen::VectorXcd& amplitudes, double theta) const;
  /// Extremes of one signal: {min, max}.
  std::pair<double, double> extremes(const Eigen::VectorXcd& amplitudes) const;

 private:
  /// Largest value of sign·x over the cell |θ − θ_j| ≤ h/2 (to within the Taylor remainder),
  /// or −∞ when a bound on the cell's polynomial shows it is below `threshold`.
  /// The signal is the one last given to refine() (re_x_, im_x_).
  double cell_extreme(Eigen::Index j, double sign, double threshold) const;
  /// e^{i q_k θ} for every order into phasors_ (by powers of e^{iθ/P} when periodic).
  void phasors(double theta) const;
  std::pair<double, double> refine(const Eigen::Ref<const Eigen::VectorXd>& samples,
                                   const Eigen::Ref<const Eigen::VectorXd>& split) const;
  /// Σ_q q²(h/2)²/2·|X̂_q|: the most a sample can miss the extreme in its cell by.
  double margin(const Eigen::Ref<const Eigen::VectorXd>& split) const;

  std::vector<double> orders_;
  double cycle_;
  bool periodic_ = true;
  std::vector<double> theta_;
  std::vector<double> cos_rows_, sin_rows_;  // cos, sin(q_k θ_j): samples × padded_, row-major
  Eigen::MatrixXd basis_;                    // [cos, −sin]: samples × 2·orders
  mutable Eigen::MatrixXd stacked_;          // [Re X; Im X] scratch
  std::vector<int> multiple_;  // periodic: q_k·P, so e^{i q_k θ} = (e^{iθ/P})^{q_k·P}
  double q_max_ = 0.0;
  double half_spacing_ = 0.0;         // h/2 [rad of the reference disc]
  std::vector<double> taylor_lanes_;  // (q_k·h/2)ⁿ/n! in blocks of 4 orders (synthesis.cpp)
  Eigen::Index padded_ = 0;           // orders rounded up to a multiple of 4
  Eigen::VectorXd curvature_;         // q_k²·(h/2)²/2: the margin weight per order
  mutable std::vector<double> re_x_, im_x_;  // Re, Im of the signal being refined
  mutable std::vector<std::complex<double>> powers_, phasors_;
  mutable std::vector<std::pair<double, Eigen::Index>> candidates_;
  mutable std::vector<Eigen::Index> high_, low_;  // refine(): candidate cells of max and min
};

/// Smallest number of reference revolutions P ≤ max_revolutions in which every order
/// completes whole periods (q·P integral to 1e-9), at least `minimum` (the working cycle).
/// Returns `max_revolutions` when none is found.
double common_period(const std::vector<double>& orders, double minimum, double max_revolutions);

}  // namespace torsim::engine
