#pragma once
/// \file
/// Independent reference for speed ramps of a single-degree-of-freedom line (a disc J on a
/// shaft k, c to ground, torque F·cos φ(t) at the disc, φ = Ω₀t + ½αt²): a classical fixed-step
/// RK4 integration of J·x'' + c·x' + k·x = F·cos φ(t), started from the steady state at Ω₀, with
/// per revolution of φ the half-range (max − min)/2 of the shaft torque k·x over the steps in it
/// and the largest |k·x + c·x'|, and the revolution's mean speed 2π/Δt from the closed form of
/// φ(t). Used by
/// tests/verification/test_runup.cpp and test_passage.cpp; it shares no code with torsim.

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

namespace torsim::testing {

struct SdofLine {
  double inertia = 1;    ///< J [kg·m²]
  double stiffness = 1;  ///< k [N·m/rad]
  double damping = 0;    ///< c [N·m·s/rad]
  double amplitude = 1;  ///< F [N·m]
};

struct SdofRevolutions {
  std::vector<double> half_range;  ///< of k·x per revolution [N·m]
  std::vector<double> mean_speed;  ///< 2π/Δt of each revolution [rad/s]
  /// The largest |k·x + c·x'| (the transmitted torque) over the steps of each revolution [N·m]
  std::vector<double> peak_transmitted;
};

/// The ramp from `from` [rad/s] at `alpha` [rad/s², signed] for `t_end` s, RK4 step dt [s].
inline SdofRevolutions sdof_rk4_revolutions(const SdofLine& l, double from, double alpha,
                                            double t_end, double dt) {
  const double w0 = from;
  // Steady state at Ω₀ (frequency response of the SDOF).
  const std::complex<double> x0 =
      l.amplitude / std::complex<double>(l.stiffness - l.inertia * w0 * w0, l.damping * w0);
  double x = x0.real(), v = (std::complex<double>(0, w0) * x0).real();
  auto accel = [&](double t, double xx, double vv) {
    const double phi = w0 * t + 0.5 * alpha * t * t;
    return (l.amplitude * std::cos(phi) - l.damping * vv - l.stiffness * xx) / l.inertia;
  };
  // Time at which φ reaches 2π·n (the root of ½αt² + Ω₀t − 2πn on the ramp).
  auto time_at = [&](int n) {
    const double a = 2 * M_PI * n;
    return std::abs(alpha) < 1e-300 ? a / w0 : (-w0 + std::sqrt(w0 * w0 + 2 * alpha * a)) / alpha;
  };
  SdofRevolutions out;
  double hi = l.stiffness * x, lo = l.stiffness * x;
  double peak = std::abs(l.stiffness * x + l.damping * v);
  int revolution = 0;
  for (double t = 0; t < t_end; t += dt) {
    const double k1x = v, k1v = accel(t, x, v);
    const double k2x = v + 0.5 * dt * k1v, k2v = accel(t + 0.5 * dt, x + 0.5 * dt * k1x, k2x);
    const double k3x = v + 0.5 * dt * k2v, k3v = accel(t + 0.5 * dt, x + 0.5 * dt * k2x, k3x);
    const double k4x = v + dt * k3v, k4v = accel(t + dt, x + dt * k3x, k4x);
    x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double tn = t + dt;
    const auto rev = static_cast<int>(std::floor((w0 * tn + 0.5 * alpha * tn * tn) / (2 * M_PI)));
    if (rev != revolution) {
      out.half_range.push_back(0.5 * (hi - lo));
      out.mean_speed.push_back(2 * M_PI / (time_at(revolution + 1) - time_at(revolution)));
      out.peak_transmitted.push_back(peak);
      revolution = rev;
      hi = lo = l.stiffness * x;
      peak = std::abs(l.stiffness * x + l.damping * v);
    }
    hi = std::max(hi, l.stiffness * x);
    lo = std::min(lo, l.stiffness * x);
    peak = std::max(peak, std::abs(l.stiffness * x + l.damping * v));
  }
  return out;
}

}  // namespace torsim::testing
