#include "engine/synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "models/errors.hpp"
#include "models/units.hpp"

namespace torsim::engine {

namespace {
/// q·P counts as whole within this (orders come from sums of exact halves, or from gear
/// ratios typed with ~10 digits).
constexpr double kWhole = 1e-9;
/// Newton steps when polishing an extreme; quadratic convergence from within a quarter
/// period of the highest harmonic needs 3-5.
constexpr int kNewtonSteps = 8;
/// Newton step [rad] below which an extreme is converged.
constexpr double kConverged = 1e-9;
/// Sampled drop of a harmonic of relative order ρ = q/q_max at most this fraction of its
/// amplitude: 1 − cos(π ρ/kSamplesPerPeriod) ≤ (π ρ/8)²/2 < 0.0772 ρ².
constexpr double kSampleDrop = 0.0772;
}  // namespace

double common_period(const std::vector<double>& orders, double minimum, double max_revolutions) {
  for (double p = minimum; p <= max_revolutions + 0.5; p += minimum) {
    bool whole = true;
    for (double q : orders) {
      const double n = q * p;
      if (std::abs(n - std::round(n)) > kWhole * std::max(1.0, n)) {
        whole = false;
        break;
      }
    }
    if (whole) return p;
  }
  return max_revolutions;
}

Synthesis::Synthesis(std::vector<double> orders, double revolutions_per_cycle)
    : orders_(std::move(orders)), cycle_(revolutions_per_cycle) {
  TORSIM_ASSERT(!orders_.empty() && cycle_ > 0);
  for (double q : orders_) {
    q_max_ = std::max(q_max_, q);
    const double n = q * cycle_;
    if (std::abs(n - std::round(n)) > kWhole * std::max(1.0, n)) periodic_ = false;
  }
  if (periodic_) {
    int largest = 0;
    for (double q : orders_) {
      multiple_.push_back(static_cast<int>(std::lround(q * cycle_)));
      largest = std::max(largest, multiple_.back());
    }
    powers_.resize(static_cast<std::size_t>(largest) + 1);
  }
  phasors_.resize(orders_.size());
  const auto n = static_cast<int>(std::ceil(q_max_ * cycle_ - 1e-9)) * kSamplesPerPeriod;
  const auto m = static_cast<Eigen::Index>(orders_.size());
  theta_.resize(static_cast<std::size_t>(n));
  cos_.resize(n, m);
  sin_.resize(n, m);
  for (int j = 0; j < n; ++j) {
    const double theta = 2.0 * units::kPi * cycle_ * j / n;
    theta_[static_cast<std::size_t>(j)] = theta;
    for (Eigen::Index k = 0; k < m; ++k) {
      cos_(j, k) = std::cos(orders_[static_cast<std::size_t>(k)] * theta);
      sin_(j, k) = std::sin(orders_[static_cast<std::size_t>(k)] * theta);
    }
  }
}

void Synthesis::phasors(double theta) const {
  if (!periodic_) {
    for (std::size_t k = 0; k < orders_.size(); ++k)
      phasors_[k] = std::polar(1.0, orders_[k] * theta);
    return;
  }
  // Powers of e^{iθ/P}: one sincos instead of one per order; the rounding grows with the
  // power (≤ 100 here), staying near 1e-14.
  const std::complex<double> base = std::polar(1.0, theta / cycle_);
  powers_[0] = 1.0;
  for (std::size_t m = 1; m < powers_.size(); ++m) powers_[m] = powers_[m - 1] * base;
  for (std::size_t k = 0; k < orders_.size(); ++k)
    phasors_[k] = powers_[static_cast<std::size_t>(multiple_[k])];
}

double Synthesis::value(const Eigen::VectorXcd& x, double theta) const {
  phasors(theta);
  double v = 0.0;
  for (std::size_t k = 0; k < orders_.size(); ++k)
    v += (x[static_cast<Eigen::Index>(k)] * phasors_[k]).real();
  return v;
}

double Synthesis::polish(const Eigen::VectorXcd& x, double theta) const {
  // Newton on x'(θ) = 0 with x' = Re Σ i q X̂ e^{iqθ}, x'' = −Re Σ q² X̂ e^{iqθ}; steps are
  // limited to one sample spacing so that the iteration stays at the extreme it started by.
  const double spacing = 2.0 * units::kPi * cycle_ / static_cast<double>(theta_.size());
  for (int it = 0; it < kNewtonSteps; ++it) {
    double d1 = 0.0;
    double d2 = 0.0;
    phasors(theta);
    for (std::size_t k = 0; k < orders_.size(); ++k) {
      const std::complex<double> z = x[static_cast<Eigen::Index>(k)] * phasors_[k];
      d1 -= orders_[k] * z.imag();
      d2 -= orders_[k] * orders_[k] * z.real();
    }
    if (d2 == 0.0) break;
    const double step = std::clamp(-d1 / d2, -spacing, spacing);
    theta += step;
    // |step| < 1e-9 rad: the value is then within x''·1e-18, far below rounding.
    if (std::abs(step) < kConverged) break;
  }
  return theta;
}

std::pair<double, double> Synthesis::refine(const Eigen::Ref<const Eigen::VectorXd>& samples,
                                            const Eigen::VectorXcd& x) const {
  const auto n = static_cast<Eigen::Index>(theta_.size());
  double margin = 0.0;
  for (std::size_t k = 0; k < orders_.size(); ++k) {
    const double rho = orders_[k] / q_max_;
    margin += kSampleDrop * rho * rho * std::sqrt(std::norm(x[static_cast<Eigen::Index>(k)]));
  }
  // The true extreme lies within `margin` of its nearest sample. Candidates are the sampled
  // local extremes within `margin` of the sampled extreme, polished best first until no
  // remaining candidate (sample value ± margin) can beat the best polished value.
  auto best = [&](double sign) {
    candidates_.clear();
    const double top = sign * (sign > 0 ? samples.maxCoeff() : samples.minCoeff());
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = sign * samples[j];
      if (v < top - margin) continue;
      if (v >= sign * samples[(j + n - 1) % n] && v >= sign * samples[(j + 1) % n]) candidates_.emplace_back(v, j);
    }
    std::sort(candidates_.begin(), candidates_.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    double result = top;
    for (const auto& [v, j] : candidates_) {
      if (v + margin <= result) break;
      result = std::max(result, sign * value(x, polish(x, theta_[static_cast<std::size_t>(j)])));
    }
    return sign * result;
  };
  const double hi = best(1.0);
  const double lo = best(-1.0);
  return {lo, hi};
}

std::pair<double, double> Synthesis::extremes(const Eigen::VectorXcd& x) const {
  const Eigen::VectorXd samples = cos_ * x.real() - sin_ * x.imag();
  return refine(samples, x);
}

void Synthesis::half_ranges(const Eigen::MatrixXcd& amplitudes, Eigen::VectorXd& half_range,
                            Eigen::MatrixXd& work) const {
  work.noalias() = cos_ * amplitudes.real();
  work.noalias() -= sin_ * amplitudes.imag();
  half_range.resize(amplitudes.cols());
  for (Eigen::Index s = 0; s < amplitudes.cols(); ++s) {
    const auto [lo, hi] = refine(work.col(s), amplitudes.col(s));
    half_range[s] = 0.5 * (hi - lo);
  }
}

}  // namespace torsim::engine
