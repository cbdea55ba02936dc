#pragma once
/// \file
/// Frequency-domain steady state: for every speed Ω of the reference disc and every order q
///
///   (K + i·H + i·qΩ·C − (qΩ)²·M) Θ̂_q = F̂_q                          (Tiwari §damping; eq. 58-66)
///
/// on the reduced model, solved by the O(n) tree factorization (chains and branched gear
/// trees; sparse LU for looped lines, dense LU with modal damping). Physical angles of
/// every station follow from θ̂_s = f_s·Θ̂_dof, elastic shaft torque T̂ = k·(θ̂_from − θ̂_to)
/// per element; the orders are then synthesised phase-correctly over one working cycle
/// (engine/analysis/frequency/synthesis.hpp).

#include <complex>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/core/errors.hpp"
#include "models/model.hpp"

namespace torsim::engine {

/// How compute_forced finds the station amplitudes of every speed and order; everything after
/// them (torques, synthesis, stresses, powers) is the same code for both.
enum class ForcedMethod {
  /// The dynamic stiffness K + iH + iωC − ω²M of the assembled matrices, factored (the tree
  /// LDLᵀ, sparse LU for looped lines, dense LU with modal damping).
  kMatrix,
  /// Damped transfer matrices along the shaft tree from the discs, elements and gears (Tiwari
  /// eqs. 54–66; engine/analysis/frequency/transfer_matrix.hpp): an independent check of the
  /// matrix method. Chains and branched gear trees, viscous and hysteretic damping, FE shafts;
  /// no loops, no modal damping.
  kTmm,
};

/// Writes the complex torque amplitudes at one speed: `torque(station, k)` [N·m] of order
/// orders[k], meaning T_s(t) = Re(T̂ e^{i q θ_ref(t)}). Must only assign entries.
using LoadFunction = std::function<void(double speed, Eigen::MatrixXcd& torque)>;

struct ForcedOptions {
  std::vector<double> speeds;        ///< reference-disc speeds [rad/s], > 0.
  std::vector<double> orders;        ///< per reference revolution, > 0.
  double revolutions_per_cycle = 1;  ///< P: 2 for four-stroke engines (synthesis window).
  bool keep_orders = true;           ///< keep per-order amplitudes (for Campbell-like plots, CSV).
  /// Keep the complex torques T̂_q per shaft (with the element they are of) and per gear
  /// (time traces, `forced --per-order`; memory!).
  bool keep_phasors = false;
  /// Keep the complex angles θ̂_q per disc (`forced --per-order`; memory!).
  bool keep_disc_phasors = false;
  int threads = 0;  ///< speeds in parallel; 0: all cores. Results are identical.
  /// Ids of the shafts with coupling limits (models::limited_couplings of the study's limits):
  /// their transmitted torque is reported (reports_transmitted_torque).
  std::set<std::string> limited_couplings;
  ForcedMethod method = ForcedMethod::kMatrix;
};

/// Results per shaft, over speeds. Torques [N·m], stresses [Pa], powers [W].
struct ShaftResponse {
  Eigen::VectorXd
      vibratory_torque;           ///< half-range of the synthesis (max over the shaft's elements)
  Eigen::VectorXd amplitude_sum;  ///< Σ_q |T̂_q|, an upper bound of the half-range
  Eigen::VectorXd stress;  ///< largest nominal τ = T/W_p over its sections (section_stress.hpp),
                           ///< empty without geometry
  /// Half-range of the torque in each section (speeds × sections; a lumped shaft's one torque
  /// in every section, an FE shaft's largest over the section's elements); empty without
  /// geometry.
  Eigen::MatrixXd section_torque;
  Eigen::VectorXd dissipated_power;  ///< Σ_q ½·ω·(c·ω + η·k)·|Δθ̂|² over its elements
  Eigen::MatrixXd order_torque;  ///< |T̂_q| (speeds × orders) at the element of largest torque
  Eigen::MatrixXd order_power;   ///< dissipated power per order (speeds × orders)
  /// T̂_q (speeds × orders) at the element of largest half-range, only with keep_phasors:
  /// T(θ) = Σ_q Re(T̂_q e^{iqθ}), θ the reference disc's angle.
  Eigen::MatrixXcd order_phasor;
  /// With keep_phasors: per speed, the element (index into Model::elements) that order_phasor
  /// is of, the shaft's element of largest half-range (the last of equal ones).
  Eigen::VectorXi order_element;
  /// A lumped shaft (one element) with damping (c > 0 or η > 0) that has coupling limits or
  /// stiffness 0 (a viscous damper or coupling): the half-range of the torque it transmits,
  /// elastic plus damping, per order T̂_q = (k·(1 + iη) + iω_q·c)·Δθ̂_q (docs/notation.md,
  /// "Transmitted torque"). Empty for every other shaft.
  Eigen::VectorXd transmitted_torque;
  Eigen::MatrixXd transmitted_order_torque;  ///< its |T̂_q| (speeds × orders), with keep_orders
  /// A catalogue coupling with thermal data (models/coupling_tables.hpp): its temperature [K]
  /// per speed from the thermal iteration, T = T_amb + R_th·P with P its dissipated_power.
  /// Empty for every other shaft.
  Eigen::VectorXd temperature;
  /// Its iterations of the thermal fixed point per speed (with temperature).
  Eigen::VectorXi thermal_iterations;
};

/// The thermal iteration of catalogue couplings (compute_forced): at each speed the fixed point
/// T = T_amb + R_th·P(T) of every thermal coupling, as the root of r(T) = T_amb + R_th·P(T) − T
/// searched per coupling (the others at their current temperatures): the first step is the
/// plain one T ← T + r(T), then secant steps on the last two (T, r) while r decreases through
/// them, inside the bracket [lo, hi] of the iterates with r > 0 and r < 0 (lo starts at T_amb,
/// where r = R_th·P ≥ 0), bisection of the bracket when a step leaves it or the bracket has not
/// halved in two steps (Dekker's safeguard). With the factor curves held at their end values
/// P(T) is bounded and continuous, so a root exists in [T_amb, T_amb + R_th·max P] and the
/// bracket closes on one. A coupling's bracket starts again when the others' temperatures moved
/// by more than the tolerance (it bracketed another function). Until the largest |r| over the
/// couplings is below kThermalTolerance.
inline constexpr double kThermalTolerance = 0.01;  ///< [K], of a coupling temperature
inline constexpr int kThermalMaxIterations = 100;  ///< solves per speed; then NumericalError

struct DiscResponse {
  Eigen::VectorXd amplitude;            ///< half-range of the angle [rad], own coordinates
  Eigen::VectorXd cyclic_irregularity;  ///< (ω_max − ω_min)/ω_mean [-]
  Eigen::VectorXd dissipated_power;     ///< by its absolute damper [W]
  Eigen::MatrixXd order_amplitude;      ///< |θ̂_q| (speeds × orders) [rad]
  /// θ̂_q (speeds × orders) [rad], own coordinates, only with keep_disc_phasors:
  /// θ(t) = Σ_q Re(θ̂_q e^{iqθ_ref(t)}).
  Eigen::MatrixXcd order_phasor;
};

/// A rigid gear mesh: the torque the mesh exerts on its "from" wheel, in that wheel's own
/// coordinates and sense, from the dynamic equilibrium of the wheels on the "from" side (the
/// virtual work of a rigid train: T_mesh = Σ_w (f_w/f_from)·M_w over the wheels w reached from
/// "from" without this mesh, M_w = −ω²J_wθ̂_w + iωc_wθ̂_w − T̂_ext,w − Σ T̂_elements→w).
struct GearResponse {
  Eigen::VectorXd vibratory_torque;  ///< half-range of the synthesis [N·m]
  Eigen::MatrixXd order_torque;      ///< |T̂_q| (speeds × orders), with keep_orders
  Eigen::MatrixXcd order_phasor;     ///< T̂_q (speeds × orders), only with keep_phasors
};

/// Whether shaft `shaft` has a transmitted torque in the results of both domains
/// (docs/notation.md, "Transmitted torque"): a lumped shaft (one element, not an FE shaft) with
/// viscous damping c > 0 or a loss factor η > 0 that has coupling limits (its id in
/// `limited_couplings`, models::limited_couplings of the study's `limits.couplings`) or
/// stiffness 0 (a viscous damper or coupling, whose elastic torque is 0).
bool reports_transmitted_torque(const models::Model& model, std::size_t shaft,
                                const std::set<std::string>& limited_couplings);

struct ForcedResult {
  std::vector<double> speeds;
  std::vector<double> orders;
  double revolutions_per_cycle = 1;
  bool periodic = true;  ///< every order whole in the synthesis window
  std::vector<ShaftResponse> shafts;
  std::vector<DiscResponse> discs;
  std::vector<GearResponse> gears;   ///< per model gear
  Eigen::MatrixXd input_power;       ///< ½·Re(Σ T̂·conj(iωθ̂)) (speeds × orders) [W]
  Eigen::MatrixXd dissipated_power;  ///< all dampers, modal damping included (speeds × orders) [W]
};

/// Why ForcedMethod::kTmm cannot serve `model` (a closed loop of shafts: the path of a shaft
/// closing it; modal damping), as an InputError with `hint`; nullopt when it can.
std::optional<InputError> transfer_matrix_rejection(const models::Model& model,
                                                    const std::string& hint);

/// The steady state at every speed and order.
/// \throws InputError when options.method is kTmm and transfer_matrix_rejection() says why not.
/// \throws NumericalError when the dynamic stiffness is singular (an undamped resonance
///         exactly on a scan point) or the solution is not finite.
ForcedResult compute_forced(const models::Model& model, const ForcedOptions& options,
                            const LoadFunction& loads);

}  // namespace torsim::engine
