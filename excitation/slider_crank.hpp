#pragma once
/// \file
/// Exact slider-crank kinematics of one cylinder (docs/references.md §4.1), no truncated series.
///
/// With θ the crank angle from the cylinder's TDC, r the crank radius, l the con-rod length,
/// λ = r/l and the con-rod obliquity β (sin β = λ sin θ), the piston travel from TDC is
///
///   x(θ)      = r(1 − cos θ) + l(1 − sqrt(1 − λ² sin²θ))                 (docs/references.md §4.1)
///   dx/dθ     = r [sin θ + λ sin θ cos θ / S] = r sin(θ + β)/cos β,   S = sqrt(1 − λ² sin²θ)
///   d²x/dθ²   = r [cos θ + λ (cos 2θ + λ² sin⁴θ)/S³]                  (derivative of dx/dθ)
///
/// dx/dθ is the velocity ratio: a piston force F gives the crank torque F·dx/dθ
/// (virtual work; docs/references.md §4.1, T_g = F_g·r·sin(θ+β)/cos β).

namespace torsim::excitation {

class SliderCrank {
 public:
  /// \param crank_radius r [m]; > 0.
  /// \param conrod_length l [m]; > r (the loader enforces both).
  SliderCrank(double crank_radius, double conrod_length);

  double crank_radius() const { return r_; }   ///< r [m].
  double conrod_length() const { return l_; }  ///< l [m].
  double lambda() const { return lambda_; }    ///< λ = r/l [-], in (0, 1).

  /// Piston travel from TDC x(θ) [m], in [0, 2r]; θ [rad] from TDC.
  double displacement(double theta) const;
  /// Velocity ratio dx/dθ [m/rad] (piston speed per unit crank speed).
  double velocity_ratio(double theta) const;
  /// d²x/dθ² [m/rad²]; the piston acceleration at constant crank speed ω is ω²·d²x/dθ².
  double acceleration_ratio(double theta) const;
  /// velocity_ratio(θ) and acceleration_ratio(θ) together, bit for bit the same values, with one
  /// sin θ and cos θ for both (the sampling of the inertia torque, Cylinder).
  struct Ratios {
    double velocity;      ///< dx/dθ [m/rad].
    double acceleration;  ///< d²x/dθ² [m/rad²].
  };
  Ratios ratios(double theta) const;

 private:
  double r_;
  double l_;
  double lambda_;
};

}  // namespace torsim::excitation
