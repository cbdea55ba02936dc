#include "excitation/slider_crank.hpp"

#include <cmath>

#include "models/core/errors.hpp"

namespace torsim::excitation {

SliderCrank::SliderCrank(double crank_radius, double conrod_length)
    : r_(crank_radius), l_(conrod_length), lambda_(crank_radius / conrod_length) {
  TORSIM_ASSERT(crank_radius > 0 && conrod_length > crank_radius);
}

double SliderCrank::displacement(double theta) const {
  const double s = std::sin(theta);
  // docs/references.md §4.1: x = r(1 − cos θ) + l(1 − sqrt(1 − λ² sin²θ))
  return r_ * (1.0 - std::cos(theta)) + l_ * (1.0 - std::sqrt(1.0 - lambda_ * lambda_ * s * s));
}

double SliderCrank::velocity_ratio(double theta) const {
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  const double root = std::sqrt(1.0 - lambda_ * lambda_ * s * s);
  // docs/references.md §4.1: dx/dθ = r [sin θ + λ sin θ cos θ / sqrt(1 − λ² sin²θ)] = r
  // sin(θ+β)/cos β
  return r_ * (s + lambda_ * s * c / root);
}

double SliderCrank::acceleration_ratio(double theta) const {
  const double s = std::sin(theta);
  const double s2 = s * s;
  const double root = std::sqrt(1.0 - lambda_ * lambda_ * s2);
  // d/dθ of dx/dθ: r [cos θ + λ (cos 2θ (1 − λ² sin²θ) + λ² sin²θ cos²θ)/S³]
  //              = r [cos θ + λ (cos 2θ + λ² sin⁴θ)/S³]
  return r_ * (std::cos(theta) + lambda_ * (std::cos(2.0 * theta) + lambda_ * lambda_ * s2 * s2) /
                                     (root * root * root));
}

SliderCrank::Ratios SliderCrank::ratios(double theta) const {
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  // The expressions of velocity_ratio and acceleration_ratio, operation for operation (the two
  // square roots are grouped differently there, so both are kept): identical results.
  const double root_v = std::sqrt(1.0 - lambda_ * lambda_ * s * s);
  const double s2 = s * s;
  const double root_a = std::sqrt(1.0 - lambda_ * lambda_ * s2);
  return {r_ * (s + lambda_ * s * c / root_v),
          r_ * (c + lambda_ * (std::cos(2.0 * theta) + lambda_ * lambda_ * s2 * s2) /
                        (root_a * root_a * root_a))};
}

}  // namespace torsim::excitation
