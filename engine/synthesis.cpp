#include "engine/synthesis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include "models/errors.hpp"
#include "models/units.hpp"

namespace torsim::engine {

namespace {
/// q·P counts as whole within this (orders come from sums of exact halves, or from gear
/// ratios typed with ~10 digits).
constexpr double kWhole = 1e-9;
/// Newton steps on the Taylor polynomial; it converges quadratically from the cell centre in
/// 3-6 steps, the limit only guards against cycling.
constexpr int kNewtonSteps = 30;
/// Newton step in the cell coordinate u ∈ [−1, 1] below which the extreme is converged.
constexpr double kConverged = 1e-13;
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
  half_spacing_ = units::kPi * cycle_ / n;
  taylor_.resize(m, kTaylorDegree + 2);  // row-major: one order's powers are contiguous
  curvature_.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const double a = orders_[static_cast<std::size_t>(k)] * half_spacing_;
    taylor_(k, 0) = 1.0;
    for (int p = 1; p <= kTaylorDegree + 1; ++p) taylor_(k, p) = taylor_(k, p - 1) * a / p;
    curvature_[k] = 0.5 * a * a;
  }
  re_.resize(m);
  im_.resize(m);
  cos_.resize(n, m);
  sin_.resize(n, m);
  basis_.resize(n, 2 * m);
  for (int j = 0; j < n; ++j) {
    const double theta = 2.0 * units::kPi * cycle_ * j / n;
    theta_[static_cast<std::size_t>(j)] = theta;
    for (Eigen::Index k = 0; k < m; ++k) {
      cos_(j, k) = std::cos(orders_[static_cast<std::size_t>(k)] * theta);
      sin_(j, k) = std::sin(orders_[static_cast<std::size_t>(k)] * theta);
      basis_(j, k) = cos_(j, k);
      basis_(j, m + k) = -sin_(j, k);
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

double Synthesis::cell_extreme(const Eigen::Ref<const Eigen::VectorXcd>& x, Eigen::Index j,
                               double sign, double margin, double threshold) const {
  // z_q = X̂_q e^{iqθ_j} from the sample tables; a_n = Re(iⁿ Σ z_q (q·h/2)ⁿ/n!), so even n take
  // Re z, odd n take Im z, with the signs of iⁿ: +, −, −, + for n mod 4 = 0, 1, 2, 3.
  const auto m = static_cast<Eigen::Index>(orders_.size());
  const double* c = cos_.data() + j;  // column-major samples × orders: stride n per order
  const double* sn = sin_.data() + j;
  const Eigen::Index stride = cos_.rows();
  double sum0 = 0.0;
  double sum1 = 0.0;
  for (Eigen::Index k = 0; k < m; ++k) {
    const double ck = c[k * stride];
    const double sk = sn[k * stride];
    const double re = x[k].real() * ck - x[k].imag() * sk;
    const double im = x[k].real() * sk + x[k].imag() * ck;
    re_[k] = re;
    im_[k] = im;
    sum0 += re;
    sum1 += taylor_(k, 1) * im;
  }
  std::array<double, kTaylorDegree + 1> a{};
  // On the cell, sign·x ≤ a_0 + |a_1| + margin (the margin bounds the second-order rest): a
  // cell on a slope below the best value found so far is skipped after two sums.
  a[0] = sign * sum0;
  a[1] = -sign * sum1;
  if (a[0] + std::abs(a[1]) + margin < threshold) return -std::numeric_limits<double>::infinity();
  // The other coefficients in one pass over the orders (taylor_ is row-major per order).
  std::array<double, kTaylorDegree + 1> sum{};
  for (Eigen::Index k = 0; k < m; ++k) {
    const double* t = taylor_.data() + k * (kTaylorDegree + 2);
    const double re = re_[k];
    const double im = im_[k];
    for (int n = 2; n <= kTaylorDegree; n += 2) sum[static_cast<std::size_t>(n)] += t[n] * re;
    for (int n = 3; n <= kTaylorDegree; n += 2) sum[static_cast<std::size_t>(n)] += t[n] * im;
  }
  for (int n = 2; n <= kTaylorDegree; ++n) {
    const int r = n % 4;
    const double v = sum[static_cast<std::size_t>(n)];
    a[static_cast<std::size_t>(n)] = sign * ((r == 0 || r == 3) ? v : -v);
  }
  auto value = [&](double u) {
    double p = a[kTaylorDegree];
    for (int n = kTaylorDegree - 1; n >= 0; --n) p = p * u + a[static_cast<std::size_t>(n)];
    return p;
  };
  // Newton on p'(u) = 0 from the sample (u = 0), kept inside the cell; where p is not concave
  // the step follows the slope to the cell edge, whose value is taken as well.
  double u = 0.0;
  bool converged = false;
  for (int it = 0; it < kNewtonSteps && !converged; ++it) {
    double d1 = kTaylorDegree * a[kTaylorDegree];
    double d2 = kTaylorDegree * (kTaylorDegree - 1) * a[kTaylorDegree];
    for (int n = kTaylorDegree - 1; n >= 1; --n) {
      d1 = d1 * u + n * a[static_cast<std::size_t>(n)];
      if (n >= 2) d2 = d2 * u + n * (n - 1) * a[static_cast<std::size_t>(n)];
    }
    const double next = std::clamp(d2 < 0.0 ? u - d1 / d2 : (d1 > 0.0 ? 1.0 : -1.0), -1.0, 1.0);
    converged = std::abs(next - u) < kConverged;
    u = next;
  }
  double result = std::max({value(u), value(-1.0), value(1.0), a[0]});
  if (!converged) {
    // Cycling between cell edges (p with two inflections in the cell, rare): polish the best
    // of a dense scan of the polynomial by bisection on its slope instead.
    constexpr int kScan = 64;
    double best_u = 0.0;
    for (int i = 0; i <= kScan; ++i) {
      const double ui = -1.0 + 2.0 * i / kScan;
      if (value(ui) > value(best_u)) best_u = ui;
    }
    double lo = std::max(-1.0, best_u - 2.0 / kScan);
    double hi = std::min(1.0, best_u + 2.0 / kScan);
    for (int i = 0; i < 60; ++i) {  // golden-section-like: p is unimodal this close
      const double m1 = lo + (hi - lo) / 3.0;
      const double m2 = hi - (hi - lo) / 3.0;
      if (value(m1) < value(m2)) {
        lo = m1;
      } else {
        hi = m2;
      }
    }
    result = std::max({result, value(best_u), value(0.5 * (lo + hi))});
  }
  return result;
}

std::pair<double, double> Synthesis::refine(const Eigen::Ref<const Eigen::VectorXd>& samples,
                                            const Eigen::Ref<const Eigen::VectorXcd>& x) const {
  const auto n = static_cast<Eigen::Index>(theta_.size());
  const double margin = this->margin(x);
  // Only a sample within `margin` of the sampled extreme can have the true extreme in its
  // cell; cells are searched best sample first until no remaining one can beat the result.
  auto best = [&](double sign) {
    candidates_.clear();
    const double top = sign > 0 ? samples.maxCoeff() : -samples.minCoeff();
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = sign * samples[j];
      if (v >= top - margin) candidates_.emplace_back(v, j);
    }
    std::sort(candidates_.begin(), candidates_.end(),
              [](const auto& l, const auto& r) { return l.first > r.first; });
    double result = -std::numeric_limits<double>::infinity();
    for (const auto& [v, j] : candidates_) {
      if (v + margin < result) break;
      result = std::max(result, cell_extreme(x, j, sign, margin, result));
    }
    return sign * result;
  };
  const double hi = best(1.0);
  const double lo = best(-1.0);
  return {lo, hi};
}

double Synthesis::margin(const Eigen::Ref<const Eigen::VectorXcd>& x) const {
  double m = 0.0;
  for (Eigen::Index k = 0; k < x.size(); ++k) m += curvature_[k] * std::sqrt(std::norm(x[k]));
  return m;
}

void Synthesis::sample(const Eigen::MatrixXd& stacked, Eigen::MatrixXd& samples) const {
  TORSIM_ASSERT(stacked.rows() == basis_.cols());
  samples.noalias() = basis_ * stacked;
}

std::pair<double, double> Synthesis::half_range_bounds(
    const Eigen::Ref<const Eigen::VectorXd>& samples,
    const Eigen::Ref<const Eigen::VectorXcd>& x) const {
  const double sampled = 0.5 * (samples.maxCoeff() - samples.minCoeff());
  return {sampled, sampled + margin(x)};
}

std::pair<double, double> Synthesis::extremes(const Eigen::VectorXcd& x) const {
  const Eigen::VectorXd samples = cos_ * x.real() - sin_ * x.imag();
  return refine(samples, x);
}

void Synthesis::half_ranges(const Eigen::MatrixXcd& amplitudes, Eigen::VectorXd& half_range,
                            Eigen::MatrixXd& work) const {
  // One product [cos, −sin]·[Re X; Im X] (samples × 2·orders times 2·orders × signals).
  const Eigen::Index m = amplitudes.rows();
  stacked_.resize(2 * m, amplitudes.cols());
  stacked_.topRows(m) = amplitudes.real();
  stacked_.bottomRows(m) = amplitudes.imag();
  work.noalias() = basis_ * stacked_;
  half_range.resize(amplitudes.cols());
  for (Eigen::Index s = 0; s < amplitudes.cols(); ++s) {
    const auto [lo, hi] = refine(work.col(s), amplitudes.col(s));
    half_range[s] = 0.5 * (hi - lo);
  }
}

}  // namespace torsim::engine
