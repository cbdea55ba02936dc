#pragma once
/// \file
/// The scenario as the user described it, after validation and conversion to SI
/// (STYLE.md 4). Nothing here is derived: build_model() derives stiffnesses, inertias
/// and the assembled matrices. Every key of docs/scenario-format.md has a field here;
/// docs/scenario-format.md documents them one by one.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "models/generator.hpp"  // GeneratorSpec, ShortCircuitSpec (`generator`)

namespace torsim::models {

/// One section of a stepped, possibly hollow shaft. All lengths [m].
struct ShaftSection {
  double length = 0;          ///< [m]; > 0.
  double outer_diameter = 0;  ///< [m]; > 0.
  double inner_diameter = 0;  ///< [m]; >= 0 and < outer_diameter.
};

enum class CrankThrowFormula { kCarter, kKerWilson };

/// Crank-throw geometry for the equivalent-length formulas (docs/references.md §6). Lengths [m].
struct CrankThrowGeometry {
  CrankThrowFormula formula = CrankThrowFormula::kCarter;
  double journal_diameter = 0;  ///< D_j [m]; > 0.
  double journal_bore = 0;      ///< d_j [m]; >= 0, < D_j.
  double journal_length = 0;    ///< L_j, both half-journals of the throw [m]; > 0.
  double pin_diameter = 0;      ///< D_p [m]; > 0.
  double pin_bore = 0;          ///< d_p [m]; >= 0, < D_p.
  double pin_length = 0;        ///< L_p [m]; > 0.
  double web_thickness = 0;     ///< h, axial [m]; > 0.
  double web_width = 0;         ///< B [m]; > 0.
  double crank_radius = 0;      ///< R [m]; > 0.
};

/// A propeller's linearised damping that follows the load line (`discs[].propeller_damping`,
/// docs/scenario-format.md): c(n) = factor·Q̄(n)/ω(n) at the load disc, Q̄ the load line's mean
/// torque there (models/load_line.hpp).
struct PropellerDampingSpec {
  double factor = 2.0;  ///< K of c = K·Q̄/ω [-]; (0, 10]. 2: the slope of Q ∝ ω².
};

struct DiscSpec {
  std::string id;
  std::optional<double>
      inertia;         ///< [kg·m²]; >= 0. Absent only for throws derived from engine data.
  double damping = 0;  ///< absolute viscous damping to ground [N·m·s/rad]; >= 0.
  /// Damping to ground that follows the load line instead of `damping` (not both).
  std::optional<PropellerDampingSpec> propeller_damping;
};

/// Index used for the fixed end in from/to references.
inline constexpr const char* kGroundId = "ground";

/// Tabulated nonlinear torque–twist characteristic of an elastic coupling (time domain only).
/// T(Δθ) by linear interpolation, extrapolated with the end slopes.
struct TorqueCharacteristic {
  std::vector<double> twist;   ///< Δθ [rad], strictly ascending, at least 2, 0 within the range.
  std::vector<double> torque;  ///< T [N·m], strictly ascending (a spring), T(0) = 0.
};

/// A catalogue curve y(x) of an elastic coupling (docs/scenario-format.md "Rubber couplings"):
/// linear between the points, the end values outside (models/coupling_tables.hpp table_value).
struct CouplingCurve {
  std::vector<double> x;  ///< abscissae, strictly ascending, at least 1.
  std::vector<double> y;  ///< one value per abscissa.
};

/// Temperature of an elastic coupling (`shafts[].thermal`): the damping power P heats it to
/// T = T_amb + R_th·P (steady state), and T scales its stiffness and ψ by the factor curves.
struct CouplingThermalSpec {
  double resistance = 0;           ///< R_th to ambient [K/W]; > 0.
  double ambient_temperature = 0;  ///< T_amb [K]; in [173.15, 473.15] (−100 … 200 °C).
  /// Factors on the stiffness (> 0) and on ψ (>= 0) against the coupling temperature [K]
  /// (x strictly ascending); empty: factor 1 at every temperature.
  CouplingCurve stiffness_factor;
  CouplingCurve relative_damping_factor;
};

struct ShaftSpec {
  std::string id;
  std::string from;  ///< disc id.
  std::string to;    ///< disc id or "ground".
  std::optional<double>
      stiffness;           ///< [N·m/rad]; >= 0. Exactly one of stiffness/sections/crank_throw.
  double damping = 0;      ///< relative viscous damping [N·m·s/rad]; >= 0.
  double loss_factor = 0;  ///< hysteretic η [-]; >= 0.
  double relative_damping = 0;         ///< ψ (DIN 740) [-]; >= 0; η = ψ/2π.
  std::vector<ShaftSection> sections;  ///< stepped shaft, sections in series from "from" to "to".
  double shear_modulus = 80e9;         ///< G [Pa]; > 0.
  double density = 7850;               ///< ρ [kg/m³]; > 0.
  bool distributed_inertia = false;    ///< consistent-mass FE elements (Tiwari eqs. 105-108).
  int elements = 1;                    ///< number of FE elements; >= 1.
  std::optional<CrankThrowGeometry> crank_throw;
  /// Total free play [rad]; >= 0 (time domain only): dead zone ±backlash/2 around zero twist,
  /// torque k·(|Δθ| − backlash/2) outside. Gear backlash: a shaft for the mesh compliance.
  double backlash = 0;
  std::optional<TorqueCharacteristic> characteristic;  ///< replaces k·Δθ in the time domain.
  /// Dynamic stiffness C_Tdyn(f): x frequency [Hz] (>= 0, ascending), y [N·m/rad] (> 0);
  /// empty: `stiffness`. In place of stiffness/sections/crank_throw.
  CouplingCurve dynamic_stiffness_vs_frequency;
  /// ψ(f): x frequency [Hz] (>= 0, ascending), y ψ [-] (>= 0); empty: relative_damping or
  /// loss_factor. Excludes both.
  CouplingCurve relative_damping_vs_frequency;
  std::optional<CouplingThermalSpec> thermal;
};

struct GearSpec {
  std::string id;
  std::string from;
  std::string to;
  double speed_ratio = 1;  ///< |ω_to/ω_from| [-]; > 0.
  /// The mesh reverses the sense of rotation (an external mesh); false for a stage that keeps
  /// it (an idler train or a planetary stage given as one gear).
  bool reverses = true;
};

enum class EngineCycle { kFourStroke, kTwoStroke };

struct PeakPressureTable {
  std::vector<double> speed;          ///< [rad/s], strictly ascending, > 0.
  std::vector<double> peak_pressure;  ///< [Pa] absolute, > 0.
};

/// One working cycle of absolute cylinder pressure.
struct GasPressureTrace {
  std::vector<double> crank_angle;  ///< [rad], strictly ascending, within one working cycle.
  std::vector<double> pressure;     ///< [Pa] absolute, >= 0.
  double firing_tdc = 0;            ///< crank angle of firing TDC in the trace [rad].
  std::optional<PeakPressureTable> peak_pressure_vs_speed;
};

struct TangentialHarmonic {
  double order =
      0;  ///< q per crankshaft revolution; > 0 (multiple of 0.5 four-stroke, integer two-stroke).
  double amplitude = 0;  ///< tangential pressure amplitude [Pa]; >= 0. Torque = p·A_piston·r.
  double phase = 0;      ///< [rad].
  /// On the p_mi grid (EngineSpec::harmonics_mean_indicated_pressure): amplitude [Pa] (>= 0) and
  /// phase [rad] per grid point, both of the grid's size; empty: the scalars above at every load.
  std::vector<double> amplitude_on_grid;
  std::vector<double> phase_on_grid;
};

/// p_mi over speed (`engine.load_line`, docs/scenario-format.md).
struct LoadLineSpec {
  enum class Kind { kPropeller, kConstant, kTable };
  Kind kind = Kind::kConstant;
  /// kPropeller: p_mi at rated speed [Pa], > 0; p_mi(n) = rated·(n/rated_speed)².
  double rated_mean_indicated_pressure = 0;
  /// kPropeller: the rated speed of the reference disc [rad/s] (operating.rated_speed_rpm).
  double rated_speed = 0;
  /// kConstant: p_mi [Pa], > 0.
  double mean_indicated_pressure = 0;
  /// kTable: speeds of the reference disc [rad/s], strictly ascending, > 0, at least 2, and p_mi
  /// [Pa] >= 0 at each; linear in between, end values outside.
  std::vector<double> speed;
  std::vector<double> table_mean_indicated_pressure;
};

/// One bank of cylinders (a V engine has two, an in-line engine one). Side-by-side con-rods: a
/// cylinder of this bank reaches its TDC `angle` of crank rotation after the cylinder of the same
/// throw on a bank at angle 0 (docs/scenario-format.md "engine.banks").
struct BankSpec {
  std::string name;  ///< non-empty, not ending in a digit, unique among the banks.
  double angle = 0;  ///< [rad]; in [0, 2π).
};

struct EngineSpec {
  EngineCycle cycle = EngineCycle::kFourStroke;
  std::vector<std::string> throws;  ///< disc ids, throw 1 (cylinder 1) first.
  /// The banks as given (`engine.banks`); empty: one bank "A" at 0 with cylinders numbered
  /// 1..z, as an in-line engine is described (models/engine_cylinders.hpp names them).
  std::vector<BankSpec> banks;
  /// Cylinder numbers 1..N in firing order, N = banks × throws (empty if firing_angles given).
  /// A cylinder's number is its 1-based position in the cylinder list of
  /// models/engine_cylinders.hpp: bank by bank, throws in the order of `throws`.
  std::vector<int> firing_order;
  /// [rad] per cylinder (same order as the cylinder list) after cylinder 1's firing TDC, in
  /// [0, cycle) (derived from firing_order if not given).
  std::vector<double> firing_angles;
  double bore = 0;                      ///< [m]; > 0.
  double stroke = 0;                    ///< [m]; > 0.
  double conrod_length = 0;             ///< [m]; > stroke/2.
  double reciprocating_mass = 0;        ///< [kg] per cylinder; >= 0.
  std::optional<double> crank_inertia;  ///< [kg·m²]; >= 0. When given, throw inertias are derived.
  double rotating_mass = 0;             ///< [kg] per cylinder; >= 0 (used with crank_inertia).
  double crankcase_pressure = 1e5;      ///< [Pa]; >= 0.
  std::optional<GasPressureTrace> gas_pressure;
  std::vector<TangentialHarmonic> tangential_harmonics;  ///< alternative to gas_pressure.
  /// p_mi [Pa] with tangential_harmonics: the mean (order-0) gas torque p_mi·V_s/(2π·P), P the
  /// revolutions per cycle (docs/references.md §4.4, W_i = p_mi·V_s); absent: mean torque 0.
  std::optional<double> mean_indicated_pressure;
  /// p_mi grid of the tangential-harmonic tables [Pa], strictly ascending, >= 0 (empty: the
  /// harmonics are scalars, the same at every load).
  std::vector<double> harmonics_mean_indicated_pressure;
  /// p_mi over speed; with tangential harmonics the mean torque and (on a grid) the harmonics
  /// follow it, with a trace it scales the trace (excitation/cylinder.hpp "Load").
  std::optional<LoadLineSpec> load_line;
  std::vector<int> misfire;  ///< cylinder numbers (as firing_order) without combustion.
};

enum class ExcitationScaling { kConstant, kSpeedSquared };

/// Generic harmonic torque T = A·cos(q·φ + phase) at a disc.
struct ExcitationSpec {
  std::string disc;
  double order = 0;      ///< q per revolution of the disc it acts on; > 0.
  double amplitude = 0;  ///< [N·m]; >= 0.
  double phase = 0;      ///< [rad].
  ExcitationScaling scaling = ExcitationScaling::kConstant;
  double reference_speed = 0;  ///< [rad/s] of the reference disc; > 0 with speed_squared.
};

/// A time-defined torque at a disc (load step, short-circuit pulse), time domain only:
/// T(t) = torque interpolated linearly in t − start over `time`, 0 before the first point and the
/// last value after the last point (a step that holds).
struct EventSpec {
  std::string disc;
  double start = 0;            ///< [s]; >= 0.
  std::vector<double> time;    ///< [s] after start, strictly ascending from 0, at least 2.
  std::vector<double> torque;  ///< [N·m] in the line's common positive sense; torque[0] = 0.
  /// Built-in short circuit (time and torque then unused): the air-gap torque of
  /// excitation/short_circuit.hpp at the generator's disc, braking its rotation.
  std::optional<ShortCircuitSpec> short_circuit;
};

/// A speed governor of the prime mover (`governor`, time domain; docs/time-domain.md
/// "Governor"): PI with droop on the rack, rack limits, an actuator lag and a charge-air
/// limiter. The rack u is the prime mover's mean torque [N·m] at its own shaft (the engine's
/// crank, or the disc `disc` without an engine):
///   c = clamp((K_p·(ω_set − ω) + x_i)/(1 + σK_p), u_min, u_hi),  e = ω_set − ω − σ·c,
///   ẋ_i = K_i·e (held while c is clamped and e pushes further),  τ_a·u̇ = c − u (u = c at τ_a = 0),
///   τ_ca·ḃ = u − b, u_hi = min(u_max, b + Δ_ca·T_rated) (no limiter at τ_ca = 0),
/// σ = droop·ω₀/T_rated, ω the sensor disc's speed (or its filtered value), ω_set = ω₀ + σ·u₀ (ω₀,
/// u₀ the run's speed of the sensor and the prime mover's mean torque at the start).
struct GovernorSpec {
  std::string disc;         ///< without an engine: where the torque acts; with one: empty.
  std::string sensor_disc;  ///< speed measured here; empty: `disc`, or the engine's first throw.
  double rated_torque = 0;  ///< T_rated [N·m] of the prime mover at its own shaft; > 0.
  double proportional_gain = 0;         ///< K_p [N·m·s/rad]; >= 0.
  double integral_gain = 0;             ///< K_i [N·m/rad]; >= 0; K_p + K_i > 0.
  double droop = 0;                     ///< steady speed drop at T_rated / ω₀ [-]; in [0, 0.2].
  double rack_min = 0;                  ///< u_min / T_rated [-]; in [-1, rack_max).
  double rack_max = 1;                  ///< u_max / T_rated [-]; in (rack_min, 3].
  double actuator_time_constant = 0;    ///< τ_a [s]; in [0, 10].
  double charge_air_time_constant = 0;  ///< τ_ca [s]; in [0, 100]; 0: no charge-air limiter.
  double charge_air_margin = 0;  ///< Δ_ca: rack above the charge-air state / T_rated [-]; [0, 3].
  /// τ_f [s] of a first-order filter of the measured speed (τ_f·ω̇_f = ω − ω_f, the governor
  /// then sees ω_f); in [0, 10]; 0: no filter.
  double speed_filter_time_constant = 0;
};

/// One sequence of propeller ice impacts (`ice[]`, time domain; CONTRACT "Additions of
/// 2026-12-17"): blade k (0..Z−1) is struck when the disc's angle since `start`, less
/// k·2π/Z + blade_phase, lies in [0, α) of a revolution, for `revolutions` turns: the torque
/// −cq·q_max·sin(π·φ′/α), against the disc's rotation (excitation/ice.hpp).
struct IceSpec {
  std::string disc;
  int blades = 0;     ///< Z; 1..12.
  double q_max = 0;   ///< Q_max [N·m]; > 0.
  double cq = 0;      ///< C_q [-]; > 0, <= 2.
  double alpha = 0;   ///< α [rad]; > 0, <= 2π.
  int rule_case = 0;  ///< 1..4 when given as `case` (the table in docs/time-domain.md), else 0.
  double start = 0;   ///< [s]; >= 0.
  double revolutions = 1;  ///< N_Q [revolutions]; > 0, <= 1000.
  double blade_phase = 0;  ///< [rad]; in [0, 2π).
};

/// A friction clutch on a shaft (`clutches[]`, time domain; docs/time-domain.md "Clutch"): the
/// shaft's spring (stiffness k, the engaged clutch's torsional stiffness) in series with a
/// friction interface of capacity T_c(t) = T_max·φ(t − start): φ = 0 before the start, then the
/// ramp (linear over `engagement_time`, or the table), then 1. The frequency domain and the modes
/// see the shaft (the clutch engaged).
struct ClutchSpec {
  std::string shaft;    ///< the shaft carrying the clutch (a lumped spring, both ends discs).
  double capacity = 0;  ///< T_max [N·m]; > 0.
  double engagement_start = 0;        ///< [s]; >= 0.
  double engagement_time = 0;         ///< linear ramp [s]; >= 0 (0: a step); not with the table.
  std::vector<double> ramp_time;      ///< table: times after the start [s], first 0, ascending.
  std::vector<double> ramp_fraction;  ///< table: φ in [0, 1] at each time (the last holds).
  bool engaged = false;               ///< initially engaged: T_max from t = 0 (no ramp).
  /// φ(τ) at τ = t − engagement_start (0 before; 1 when engaged from the start).
  double fraction(double tau) const;
};

/// Initial state of a time-domain run other than rest or the steady state (`initial`): the
/// vibratory angles and speeds of discs about the prescribed rotation, in each disc's own
/// coordinates (docs/notation.md). Discs not named start at rest; FE inner nodes and zero-inertia
/// discs not named take their static positions between the named ones.
struct InitialSpec {
  std::map<std::string, double> angle;  ///< by disc id [rad]; finite.
  std::map<std::string, double> speed;  ///< by disc id [rad/s]; finite.
};

/// The operating speeds (`operating`, docs/scenario-format.md; docs/assessment.md "Continuous
/// and passage range"), all of the reference disc. Two ranges: the continuous operating range,
/// where the set runs for long (its continuous limits and barred ranges), and the passage range of
/// starts and stops around it (Campbell list, forced scan, run-up, every-speed limits).
struct OperatingSpec {
  std::string reference_disc;  ///< speeds in inputs and outputs are this disc's speed.
  /// Continuous operating range [rad/s]: speed_min_rpm..speed_max_rpm, or with constant_speed
  /// rated_speed·(1 ∓ governor_band); 0 < speed_min < speed_max.
  double speed_min = 0;
  double speed_max = 0;
  double rated_speed = 0;  ///< [rad/s]; within [speed_min, speed_max].
  /// Passage range of starts and stops [rad/s]: 0 < passage_min <= speed_min and passage_max >=
  /// speed_max (the loader sets both, by default to the continuous range; 0 on a hand-built
  /// spec: the continuous range, passage_from()/passage_to()).
  double passage_min = 0;
  double passage_max = 0;
  /// Constant-speed set (operating.constant_speed): its governor band b [-] in (0, 0.2]; the
  /// continuous range is rated_speed·(1 ± b) and has no barred range. nullopt: variable speed.
  std::optional<double> governor_band;
  std::string
      load_disc;  ///< absorbs the mean engine torque; empty: the disc farthest from the engine.

  /// Lower end of the passage range [rad/s] (passage_min, or speed_min when it is 0).
  double passage_from() const { return passage_min > 0 ? passage_min : speed_min; }
  /// Upper end of the passage range [rad/s] (passage_max, or speed_max when it is 0).
  double passage_to() const { return passage_max > 0 ? passage_max : speed_max; }
};

enum class ShaftRule { kNone, kIacsM68 };

struct ShaftLimit {
  ShaftRule rule = ShaftRule::kNone;
  double tensile_strength = 0;  ///< σ_B [Pa] (M68); > 0.
  double ck = 1;                ///< C_K [-] (M68); > 0, <= 1.
  double diameter = 0;          ///< d [m] of diameter_mm; 0: each section of the shaft is checked.
  double inner_diameter = 0;    ///< d_i [m] of inner_diameter_mm; >= 0, < d.
  std::optional<double> allowable_stress;  ///< [Pa]; > 0.
  std::optional<double> allowable_torque;  ///< [N·m]; > 0.
  /// Allowable peak |torque| of transients (time domain: ice impacts, load steps) [N·m]; > 0
  /// (allowable_peak_torque_nm; the user's, e.g. from the ice class rule's dimensioning).
  std::optional<double> allowable_peak_torque;
  /// Static check: allowable nominal shear stress of the mean torque [Pa]; > 0
  /// (allowable_mean_stress_mpa; no rule value, the user's).
  std::optional<double> allowable_mean_stress;
  /// Minimum diameter by IACS UR M68.3 (docs/references.md §1.6 [MEM] unverified, hence every
  /// factor the user's): d >= F·k·[P/(n0·(1 − (dᵢ/d)⁴))·560/(σ_B + 160)]^(1/3). With the rule.
  struct MinimumDiameter {
    double f = 0;  ///< F: 95 or 100 by the kind of installation; > 0.
    double k = 0;  ///< k: by the shaft's design feature; > 0.
    /// P [W] and n0 [rad/s of the shaft] at maximum continuous rating; absent: the mean
    /// torque at rated speed times the shaft's rated speed (computed).
    std::optional<double> power, speed;
  };
  std::optional<MinimumDiameter> minimum_diameter;
};

struct CouplingLimit {
  std::optional<double> tkw;    ///< T_KW permissible vibratory torque at 10 Hz [N·m]; > 0.
  std::optional<double> pkw;    ///< P_KW permissible damping power [W]; > 0.
  std::optional<double> tkmax;  ///< T_Kmax [N·m]; > 0.
  /// Permissible coupling temperature [K]; > 0 (given as °C > −273.15); needs the shaft's
  /// `thermal` data (the temperature of the thermal iteration is checked against it).
  std::optional<double> max_temperature;
};

struct GearLimit {
  bool hammering = false;  ///< vibratory mesh torque must stay below mean mesh torque.
};

struct DiscLimit {
  std::optional<double> max_cyclic_irregularity;  ///< [-]; > 0.
  std::optional<int> pole_pairs;                  ///< >= 1.
  std::optional<double> max_electrical_angle;     ///< [rad]; > 0.
};

struct LimitsSpec {
  std::map<std::string, ShaftLimit> shafts;
  std::map<std::string, CouplingLimit> couplings;
  std::map<std::string, GearLimit> gears;
  std::map<std::string, DiscLimit> discs;
  /// Permissible dissipated power [W] of a damper, by the id of its shaft (a damper between two
  /// discs) or disc (a damper to ground); > 0.
  std::map<std::string, double> damper_max_power;
};

/// One transient case of `torsim run` and `torsim sweep` (`analyses.transient_cases[]`,
/// docs/run.md "Transient cases"): `simulate` at `speed` for `duration` from the steady state,
/// with the scenario's `events` and `ice` sequences it names and, unless `governor` is false, the
/// scenario's `governor` (engine/jobs/transient_cases.hpp).
struct TransientCaseSpec {
  std::string name;  ///< [A-Za-z0-9_-]+, unique among the cases; names its files.
  /// What it is: "ice" (needs an ice sequence), "short_circuit" (a built-in short-circuit
  /// event), "load_step" (a tabulated event). Open for further kinds (a clutch-in).
  std::string kind;
  double speed = 0;     ///< reference-disc speed [rad/s]; > 0 (speed_rpm, default rated speed).
  double duration = 0;  ///< [s]; > 0.
  std::vector<std::size_t> events;  ///< indices into Scenario::events (as loaded, not as written).
  std::vector<std::size_t> ice;     ///< indices into Scenario::ice.
  bool governor = true;             ///< with the scenario's governor (when it has one).
  std::string path;                 ///< JSON path of the case, "/analyses/transient_cases/0".
};

/// Options of the analyses (the scenario key "analyses", torsim's own, docs/scenario-format.md).
struct AnalysesSpec {
  int mode_count = 0;     ///< modes to report; 0: all.
  double speed_step = 0;  ///< forced-scan step [rad/s]; 0: 400 speeds over the operating range.
  double max_order = 12;  ///< highest engine order per crank revolution; > 0.
  bool misfire_cases = false;  ///< run: forced scan and assessment with each cylinder misfiring.
  bool time_domain = true;     ///< run: steady state at rated speed and run-up (CVODE).
  double runup_rate = 0;       ///< run: run-up rate [rad/s²]; 0: the range in 20 s.
  /// run: window of the run-up's per-window results [reference revolutions]; > 0; 0: the
  /// engine's working cycle (engine::RunupOptions::window_revolutions).
  double runup_window_revolutions = 0;
  int time_domain_max_steps = 0;      ///< CVODE steps per time-domain analysis; 0: the default.
  double barred_speed_margin = 0.03;  ///< widening of barred ranges, fraction of their edges.
  /// No barred range of a non-M68 element may reach above this λ (engine::AssessmentOptions::
  /// max_barred_lambda_other; docs/assessment.md); > 0.
  double max_barred_lambda = 0.8;
  /// run, misfire cases: every allowable value of `limits` is multiplied by this factor [-]
  /// (docs/assessment.md "Misfire cases"; 1, torsim's choice: the normal-firing limits); > 0.
  double misfire_limit_factor = 1.0;
  /// Time domain: Craig–Bampton reduction of FE shafts (engine::TimeDomainOptions::fe_reduction;
  /// `--fe-reduction` overrides) and its cutoff ratio (engine::kFeCutoffRatio is the default).
  bool fe_reduction = true;
  double fe_cutoff_ratio = 4.0;
  /// run: part-load cases (`part_load_percent` / 100), strictly ascending, each in [0.01, 1.5]:
  /// p_mi = fraction × p_mi of the load line at rated speed, constant over the continuous range
  /// (engine/jobs/load_case.hpp part_load_model); empty: none.
  std::vector<double> part_load_fractions;
  /// run, sweep: the transient cases (TransientCaseSpec), in the order given; empty: none.
  std::vector<TransientCaseSpec> transient_cases;
};

struct Scenario {
  std::string source_file;  ///< where it was read from (used in error messages).
  std::string name;
  std::string description;
  std::vector<DiscSpec> discs;
  std::vector<ShaftSpec> shafts;
  std::vector<GearSpec> gears;
  /// ζ [-] of the elastic modes, each >= 0, < 1: one value for every mode, or one per elastic
  /// mode in ascending order, the last for all higher ones; empty: none.
  std::vector<double> modal_damping_ratio;
  std::optional<EngineSpec> engine;
  std::vector<ExcitationSpec> excitations;
  std::vector<EventSpec> events;       ///< transient torques (time domain).
  std::optional<InitialSpec> initial;  ///< time domain's initial state; none: rest or steady.
  std::optional<GovernorSpec>
      governor;                      ///< time domain's speed governor; none: docs/time-domain.md.
  std::vector<IceSpec> ice;          ///< propeller ice impact sequences (time domain).
  std::vector<ClutchSpec> clutches;  ///< friction clutches on shafts (time domain).
  std::optional<OperatingSpec> operating;
  std::optional<GeneratorSpec> generator;  ///< electrical machine data (`generator`).
  LimitsSpec limits;
  AnalysesSpec analyses;
};

}  // namespace torsim::models
