#pragma once
/// \file
/// Phase-correct synthesis of harmonic orders and its half-range (standards.md §4.6, §1.3):
///
///   x(θ) = Σ_q Re(X̂_q e^{i q θ}),  θ ∈ [0, 2π·P),   half-range = (max x − min x)/2,
///
/// θ being the reference disc's angle and P the number of its revolutions in one working
/// cycle (2 for four-stroke engines, whose half orders repeat every 720°). This is what the
/// rules assess; Σ|X̂_q| is only an upper bound.
///
/// The extremes are found without a dense scan: the signal is sampled at kSamplesPerPeriod
/// points per period of its highest harmonic (a batched matrix product over many signals),
/// then every sampled local extreme that could hide the true one (within a bound of the
/// sampling error, Σ|X̂_q|·(1 − cos(π q/(8 q_max)))) is polished by Newton's method on
/// x'(θ) = 0. The polished extremes are the true ones to rounding.

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace torsim::engine {

/// Sample points per period of the highest order; 8 keeps every local extremum
/// separated by at least two samples, so Newton starts in its basin.
inline constexpr int kSamplesPerPeriod = 8;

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

  /// One signal's synthesis at θ. Not thread-safe (scratch buffers): one Synthesis per thread.
  double value(const Eigen::VectorXcd& amplitudes, double theta) const;
  /// Extremes of one signal: {min, max}.
  std::pair<double, double> extremes(const Eigen::VectorXcd& amplitudes) const;

 private:
  double polish(const Eigen::VectorXcd& amplitudes, double theta) const;
  /// e^{i q_k θ} for every order into phasors_ (by powers of e^{iθ/P} when periodic).
  void phasors(double theta) const;
  std::pair<double, double> refine(const Eigen::Ref<const Eigen::VectorXd>& samples,
                                   const Eigen::VectorXcd& amplitudes) const;

  std::vector<double> orders_;
  double cycle_;
  bool periodic_ = true;
  std::vector<double> theta_;
  Eigen::MatrixXd cos_, sin_;  // samples × orders
  std::vector<int> multiple_;  // periodic: q_k·P, so e^{i q_k θ} = (e^{iθ/P})^{q_k·P}
  double q_max_ = 0.0;
  mutable std::vector<std::complex<double>> powers_, phasors_;
  mutable std::vector<std::pair<double, Eigen::Index>> candidates_;
};

/// Smallest number of reference revolutions P ≤ max_revolutions in which every order
/// completes whole periods (q·P integral to 1e-9), at least `minimum` (the working cycle).
/// Returns `max_revolutions` when none is found.
double common_period(const std::vector<double>& orders, double minimum, double max_revolutions);

}  // namespace torsim::engine
