#include "engine/analysis/frequency/synthesis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/numerics/simd.hpp"

namespace torsim::engine {

namespace {
/// q·P counts as whole within this (orders come from sums of exact halves, or from gear
/// ratios typed with ~10 digits).
constexpr double kWhole = 1e-9;
/// Newton steps on the Taylor polynomial; it converges quadratically from the cell centre in
/// 3-6 steps, the limit only guards against cycling.
constexpr int kNewtonSteps = 30;
/// Newton step in the cell coordinate u ∈ [−1, 1] below which the extreme is converged.
constexpr double kConverged = 1e-7;

/// out(:, c) = basis · in(:, c) for `cols` columns (column-major; basis n × r, in r × cols with
/// leading dimension `in_ld`, out n × cols with leading dimension n). Register-blocked: 16 rows
/// of 2 columns stay in 8 accumulators while k runs, so each basis value loaded serves two
/// columns. n is a multiple of 4 (Synthesis: 4 samples per period of the highest order).
TORSIM_CLONES void sample_kernel(const double* __restrict basis, Eigen::Index n, Eigen::Index r,
                                 const double* __restrict in, Eigen::Index in_ld,
                                 double* __restrict out, Eigen::Index cols) {
  Eigen::Index c = 0;
  for (; c + 1 < cols; c += 2) {
    const double* x0 = in + c * in_ld;
    const double* x1 = x0 + in_ld;
    double* o0 = out + c * n;
    double* o1 = o0 + n;
    Eigen::Index j = 0;
    for (; j + 16 <= n; j += 16) {
      Lanes4 a0 = {}, a1 = {}, a2 = {}, a3 = {}, b0 = {}, b1 = {}, b2 = {}, b3 = {};
      for (Eigen::Index k = 0; k < r; ++k) {
        const double* p = basis + k * n + j;
        const double y0 = x0[k];
        const double y1 = x1[k];
        const Lanes4 p0 = TORSIM_LANES(p), p1 = TORSIM_LANES(p + 4), p2 = TORSIM_LANES(p + 8),
                     p3 = TORSIM_LANES(p + 12);
        a0 += p0 * y0;
        a1 += p1 * y0;
        a2 += p2 * y0;
        a3 += p3 * y0;
        b0 += p0 * y1;
        b1 += p1 * y1;
        b2 += p2 * y1;
        b3 += p3 * y1;
      }
      TORSIM_LANES_OUT(o0 + j) = a0;
      TORSIM_LANES_OUT(o0 + j + 4) = a1;
      TORSIM_LANES_OUT(o0 + j + 8) = a2;
      TORSIM_LANES_OUT(o0 + j + 12) = a3;
      TORSIM_LANES_OUT(o1 + j) = b0;
      TORSIM_LANES_OUT(o1 + j + 4) = b1;
      TORSIM_LANES_OUT(o1 + j + 8) = b2;
      TORSIM_LANES_OUT(o1 + j + 12) = b3;
    }
    for (; j < n; j += 4) {
      Lanes4 a0 = {}, b0 = {};
      for (Eigen::Index k = 0; k < r; ++k) {
        const Lanes4 p0 = TORSIM_LANES(basis + k * n + j);
        a0 += p0 * x0[k];
        b0 += p0 * x1[k];
      }
      TORSIM_LANES_OUT(o0 + j) = a0;
      TORSIM_LANES_OUT(o1 + j) = b0;
    }
  }
  for (; c < cols; ++c) {
    const double* x0 = in + c * in_ld;
    double* o0 = out + c * n;
    for (Eigen::Index j = 0; j < n; j += 4) {
      Lanes4 a0 = {};
      for (Eigen::Index k = 0; k < r; ++k) a0 += TORSIM_LANES(basis + k * n + j) * x0[k];
      TORSIM_LANES_OUT(o0 + j) = a0;
    }
  }
}

/// The Taylor sums of one cell: for every order k, z_k = X̂_k e^{iq_kθ_j} from the sample's
/// cos/sin (row j, contiguous over the orders), then sum[n] = Σ_k t_k[n]·Re z_k for even n and
/// Σ_k t_k[n]·Im z_k for odd n. `table` holds, per block of 4 orders, kTerms rows of 4 lanes
/// (row n = the 4 orders' (q·h/2)ⁿ/n!); the sums run in 4 lanes over the orders and the lanes
/// are added at the end (a fixed order: the same on every run). m_padded is a multiple of 4;
/// re_x, im_x, cos_row, sin_row are zero beyond the last order.
inline constexpr int kTerms = kTaylorDegree + 1;
TORSIM_CLONES void taylor_kernel(const double* __restrict re_x, const double* __restrict im_x,
                                 const double* __restrict cos_row, const double* __restrict sin_row,
                                 const double* __restrict table, Eigen::Index m_padded,
                                 double* __restrict sum) {
  Lanes4 acc[kTerms] = {};
  for (Eigen::Index k = 0; k < m_padded; k += 4) {
    const Lanes4 c = TORSIM_LANES(cos_row + k);
    const Lanes4 s = TORSIM_LANES(sin_row + k);
    const Lanes4 xr = TORSIM_LANES(re_x + k);
    const Lanes4 xi = TORSIM_LANES(im_x + k);
    const Lanes4 re = xr * c - xi * s;
    const Lanes4 im = xr * s + xi * c;
    const double* t = table + k * kTerms;
    for (int n = 0; n < kTerms; n += 2) acc[n] += TORSIM_LANES(t + 4 * n) * re;
    for (int n = 1; n < kTerms; n += 2) acc[n] += TORSIM_LANES(t + 4 * n) * im;
  }
  for (int n = 0; n < kTerms; ++n) sum[n] = (acc[n][0] + acc[n][1]) + (acc[n][2] + acc[n][3]);
}
/// Largest and smallest of n samples (n a multiple of 4), in 4 lanes.
using Mask4 = long __attribute__((vector_size(32)));
TORSIM_CLONES std::pair<double, double> sample_range(const double* __restrict v, Eigen::Index n) {
  Lanes4 top = TORSIM_LANES(v);
  Lanes4 bottom = top;
  for (Eigen::Index j = 4; j < n; j += 4) {
    const Lanes4 x = TORSIM_LANES(v + j);
    top = x > top ? x : top;
    bottom = x < bottom ? x : bottom;
  }
  return {std::max(std::max(top[0], top[1]), std::max(top[2], top[3])),
          std::min(std::min(bottom[0], bottom[1]), std::min(bottom[2], bottom[3]))};
}

/// Indices j of the samples with v_j ≥ high_floor (into high) and v_j ≤ low_ceiling (into
/// low), in increasing j; returns both counts. Blocks of 4 samples with neither are skipped
/// after one vector comparison (most blocks: the candidates cluster at the extremes).
TORSIM_CLONES std::pair<std::size_t, std::size_t> near_extremes(const double* __restrict v,
                                                                Eigen::Index n, double high_floor,
                                                                double low_ceiling,
                                                                Eigen::Index* __restrict high,
                                                                Eigen::Index* __restrict low) {
  std::size_t highs = 0;
  std::size_t lows = 0;
  for (Eigen::Index j = 0; j < n; j += 4) {
    const Lanes4 x = TORSIM_LANES(v + j);
    const Mask4 any = (x >= high_floor) | (x <= low_ceiling);
    if ((any[0] | any[1] | any[2] | any[3]) == 0) continue;
    for (Eigen::Index i = j; i < j + 4; ++i) {
      high[highs] = i;
      highs += v[i] >= high_floor ? 1 : 0;
      low[lows] = i;
      lows += v[i] <= low_ceiling ? 1 : 0;
    }
  }
  return {highs, lows};
}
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
  // Blocks of 4 orders (zero-padded): per block kTerms rows of the 4 orders' (q·h/2)ⁿ/n!.
  padded_ = (m + 3) / 4 * 4;
  taylor_lanes_.assign(static_cast<std::size_t>(padded_ * kTerms), 0.0);
  curvature_.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const double a = orders_[static_cast<std::size_t>(k)] * half_spacing_;
    const Eigen::Index block = k / 4 * 4 * kTerms;
    double power = 1.0;
    for (int p = 0; p < kTerms; ++p) {
      if (p > 0) power *= a / p;
      taylor_lanes_[static_cast<std::size_t>(block + 4 * p + k % 4)] = power;
    }
    curvature_[k] = 0.5 * a * a;
  }
  re_x_.assign(static_cast<std::size_t>(padded_), 0.0);
  im_x_.assign(static_cast<std::size_t>(padded_), 0.0);
  cos_rows_.assign(static_cast<std::size_t>(n * padded_), 0.0);
  sin_rows_.assign(static_cast<std::size_t>(n * padded_), 0.0);
  basis_.resize(n, 2 * m);
  for (int j = 0; j < n; ++j) {
    const double theta = 2.0 * units::kPi * cycle_ * j / n;
    theta_[static_cast<std::size_t>(j)] = theta;
    for (Eigen::Index k = 0; k < m; ++k) {
      const double c = std::cos(orders_[static_cast<std::size_t>(k)] * theta);
      const double sn = std::sin(orders_[static_cast<std::size_t>(k)] * theta);
      cos_rows_[static_cast<std::size_t>(j * padded_ + k)] = c;
      sin_rows_[static_cast<std::size_t>(j * padded_ + k)] = sn;
      basis_(j, k) = c;
      basis_(j, m + k) = -sn;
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

double Synthesis::cell_extreme(Eigen::Index j, double sign, double threshold) const {
  // z_q = X̂_q e^{iqθ_j} from the sample tables; a_n = Re(iⁿ Σ z_q (q·h/2)ⁿ/n!), so even n take
  // Re z, odd n take Im z, with the signs of iⁿ: +, −, −, + for n mod 4 = 0, 1, 2, 3.
  std::array<double, kTerms> sum{};
  taylor_kernel(re_x_.data(), im_x_.data(), cos_rows_.data() + j * padded_,
                sin_rows_.data() + j * padded_, taylor_lanes_.data(), padded_, sum.data());
  std::array<double, kTaylorDegree + 1> a{};
  for (int n = 0; n <= kTaylorDegree; ++n) {
    const double v = sum[static_cast<std::size_t>(n)];
    const int r = n % 4;
    a[static_cast<std::size_t>(n)] = sign * ((r == 0 || r == 3) ? v : -v);
  }
  // A cell whose polynomial stays below the best value found so far is not searched (its
  // maximum would not change the result). On u ∈ [−1, 1], p ≤ max(a_0 + a_1·u + a_2·u²) +
  // Σ_{n≥3}|a_n|: the quadratic's maximum is exact (an edge, or the vertex of a concave one),
  // the rest is small (|a_n| ~ Σ|X̂|(q·h/2)ⁿ/n!), so this prunes the neighbours of an extreme
  // that lies inside a cell rather than near its edge.
  double tail = 0.0;
  for (int n = kTaylorDegree; n >= 3; --n) tail += std::abs(a[static_cast<std::size_t>(n)]);
  double quadratic = a[0] + std::abs(a[1]) + a[2];  // the better edge
  if (a[2] < 0.0 && std::abs(a[1]) <= -2.0 * a[2]) quadratic = a[0] - a[1] * a[1] / (4.0 * a[2]);
  if (quadratic + tail < threshold) return -std::numeric_limits<double>::infinity();
  // p, p' and p'' by Estrin's scheme (powers u², u⁴, u⁸, pairs combined in a tree): a
  // dependency chain of four multiply-adds instead of Horner's eleven, which bounded the
  // speed of this loop (latency, not throughput). The coefficients of p' and p'' once.
  static_assert(kTaylorDegree == 11, "Estrin's trees below are written for degree 11");
  std::array<double, 12> b{};  // p'(u) = Σ b_n uⁿ, n ≤ 10
  std::array<double, 12> c{};  // p''(u) = Σ c_n uⁿ, n ≤ 9
  for (int n = 1; n <= kTaylorDegree; ++n)
    b[static_cast<std::size_t>(n - 1)] = n * a[static_cast<std::size_t>(n)];
  for (int n = 2; n <= kTaylorDegree; ++n)
    c[static_cast<std::size_t>(n - 2)] = n * (n - 1) * a[static_cast<std::size_t>(n)];
  // Σ_{n<12} q_n uⁿ for 12 coefficients (the unused ones zero).
  const auto estrin = [](const std::array<double, 12>& q, double u, double u2, double u4,
                         double u8) {
    const double p01 = q[0] + q[1] * u, p23 = q[2] + q[3] * u, p45 = q[4] + q[5] * u,
                 p67 = q[6] + q[7] * u, p89 = q[8] + q[9] * u, pab = q[10] + q[11] * u;
    const double p03 = p01 + p23 * u2, p47 = p45 + p67 * u2, p8b = p89 + pab * u2;
    return (p03 + p47 * u4) + p8b * u8;
  };
  auto value = [&](double u) {
    const double u2 = u * u, u4 = u2 * u2;
    return estrin(a, u, u2, u4, u4 * u4);
  };
  // Newton on p'(u) = 0 from the sample (u = 0), kept inside the cell; where p is not concave
  // the step follows the slope to the cell edge, whose value is taken as well. It stops when a
  // step is below kConverged: convergence is quadratic, so the point is then within ~1e-14 of
  // the extreme, where p is flat to second order (an error ~|p''|·1e-28).
  double u = 0.0;
  bool converged = false;
  for (int it = 0; it < kNewtonSteps && !converged; ++it) {
    const double u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
    const double d1 = estrin(b, u, u2, u4, u8);
    const double d2 = estrin(c, u, u2, u4, u8);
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
                                            const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const auto n = static_cast<Eigen::Index>(theta_.size());
  const auto m = static_cast<Eigen::Index>(orders_.size());
  TORSIM_ASSERT(samples.size() == n && x.size() == 2 * m);
  for (Eigen::Index k = 0; k < m; ++k) {
    re_x_[static_cast<std::size_t>(k)] = x[k];
    im_x_[static_cast<std::size_t>(k)] = x[m + k];
  }
  const double slack = margin(x);
  const double* v = samples.data();
  const auto [top, bottom] = sample_range(v, n);
  // Only a sample within the margin (slack) of the sampled extreme can have the true extreme
  // in its cell: collect those for both extremes, then search the cells best sample first
  // until no remaining one can beat the result.
  high_.resize(static_cast<std::size_t>(n));
  low_.resize(static_cast<std::size_t>(n));
  const auto [highs, lows] =
      near_extremes(v, n, top - slack, bottom + slack, high_.data(), low_.data());
  auto best = [&](double sign, const std::vector<Eigen::Index>& cells, std::size_t count) {
    candidates_.clear();
    for (std::size_t c = 0; c < count; ++c) candidates_.emplace_back(sign * v[cells[c]], cells[c]);
    std::sort(candidates_.begin(), candidates_.end(),
              [](const auto& l, const auto& r) { return l.first > r.first; });
    double result = -std::numeric_limits<double>::infinity();
    for (const auto& [value, j] : candidates_) {
      if (value + slack < result) break;
      result = std::max(result, cell_extreme(j, sign, result));
    }
    return sign * result;
  };
  const double hi = best(1.0, high_, highs);
  const double lo = best(-1.0, low_, lows);
  return {lo, hi};
}

double Synthesis::margin(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::Index m = curvature_.size();
  double sum = 0.0;
  for (Eigen::Index k = 0; k < m; ++k)
    sum += curvature_[k] * std::sqrt(x[k] * x[k] + x[m + k] * x[m + k]);
  return sum;
}

void Synthesis::sample(const Eigen::Ref<const Eigen::MatrixXd>& stacked,
                       Eigen::MatrixXd& samples) const {
  TORSIM_ASSERT(stacked.rows() == basis_.cols());
  samples.resize(basis_.rows(), stacked.cols());
  sample_kernel(basis_.data(), basis_.rows(), basis_.cols(), stacked.data(), stacked.outerStride(),
                samples.data(), stacked.cols());
}

std::pair<double, double> Synthesis::half_range_bounds(
    const Eigen::Ref<const Eigen::VectorXd>& samples,
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  TORSIM_ASSERT(samples.size() == static_cast<Eigen::Index>(theta_.size()));
  const auto [top, bottom] = sample_range(samples.data(), samples.size());
  const double sampled = 0.5 * (top - bottom);
  return {sampled, sampled + margin(x)};
}

std::pair<double, double> Synthesis::extremes(const Eigen::VectorXcd& x) const {
  Eigen::MatrixXd stacked(2 * x.size(), 1);
  stacked.col(0) << x.real(), x.imag();
  Eigen::MatrixXd samples;
  sample(stacked, samples);
  return refine(samples.col(0), stacked.col(0));
}

void Synthesis::half_ranges(const Eigen::MatrixXcd& amplitudes, Eigen::VectorXd& half_range,
                            Eigen::MatrixXd& work) const {
  // One product [cos, −sin]·[Re X; Im X] (samples × 2·orders times 2·orders × signals).
  const Eigen::Index m = amplitudes.rows();
  stacked_.resize(2 * m, amplitudes.cols());
  stacked_.topRows(m) = amplitudes.real();
  stacked_.bottomRows(m) = amplitudes.imag();
  sample(stacked_, work);
  half_range.resize(amplitudes.cols());
  for (Eigen::Index s = 0; s < amplitudes.cols(); ++s) {
    const auto [lo, hi] = refine(work.col(s), stacked_.col(s));
    half_range[s] = 0.5 * (hi - lo);
  }
}

}  // namespace torsim::engine
