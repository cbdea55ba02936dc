#pragma once
/// \file
/// Assessment of computed results against the scenario's `limits` (docs/scenario-format.md,
/// "assessment"; docs/assessment.md). Pure functions over results already computed: the
/// per-speed series of a forced scan (AssessmentInput, built from a ForcedResult by
/// make_assessment_input()) go in, checks {kind, element, pass, worst_ratio, at_speed},
/// barred speed ranges and the M68 limit curves come out.
///
/// Limits split into two kinds (docs/references.md §1.7, §2.3–2.5):
///  - continuous limits (M68 τ_C, coupling T_KW(f) and P_KW, gear hammering, generator cyclic
///    irregularity and electrical angle, damper heat): the speeds where one is exceeded form
///    barred speed ranges, widened by AssessmentOptions::barred_margin and merged; the
///    continuous check is then taken over the speeds outside every *permitted* barred range
///    (one that stays below λ_max), so exceedances that cannot be barred fail it;
///  - limits that hold at every speed, barred ranges included (M68 τ_T for λ <= 0.8, coupling
///    T_Kmax, allowable stress or torque of a shaft: the engine maker's crankshaft limit holds
///    "including barred-range passage", docs/references.md §2.2).
/// A barred range reaching above λ = 0.8 is a failure (check "barred_range"; M68, §1.7).

#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/analysis/frequency/forced.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/model.hpp"
#include "models/model_tree.hpp"
#include "models/numerics/tree_solver.hpp"
#include "models/scenario.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

// ----------------------------------------------------------------------------------------------
// IACS UR M68 (docs/references.md §1.3)

/// Size factor C_D = 0.35 + 0.93·d^(−0.2), d in mm (docs/references.md §1.3, [SRC S2]).
/// \param diameter minimum outer diameter d [m]; > 0.
double m68_size_factor(double diameter);

/// What M68 needs of one shaft (from models::ShaftLimit).
struct M68Shaft {
  double tensile_strength = 0;  ///< σ_B [Pa]; > 0.
  double ck = 1;                ///< C_K [-]; in (0, 1].
  double diameter = 0;          ///< outer diameter d of the section checked [m]; > 0.
};

/// Permissible continuous stress amplitude τ_C(λ) [Pa] (docs/references.md §1.3, [SRC S5]):
///   (σ_B + 160)/18 · C_K · C_D · (3 − 2λ²)   for λ < 0.9,
///   (σ_B + 160)/18 · C_K · C_D · 1.38        for 0.9 <= λ <= 1.05   (σ_B in N/mm²).
/// Continuous at λ = 0.9 (3 − 2·0.81 = 1.38). The rule stops at λ = 1.05; above it torsim keeps
/// the 1.38 plateau (an extrapolation, reported in Assessment::assumptions).
/// \param lambda speed ratio n/n_rated; >= 0.
double m68_continuous_limit(const M68Shaft& shaft, double lambda);

/// Permissible transient stress amplitude τ_T = 1.7·τ_C/√C_K [Pa] for λ <= 0.8 (docs/references.md
/// §1.3, [SRC S5]); quiet NaN for λ > 0.8, where no barred range is permitted (§1.7).
double m68_transient_limit(const M68Shaft& shaft, double lambda);

/// Minimum diameter of IACS UR M68.3 [m] (docs/references.md §1.6, [MEM] unverified; every
/// factor is the user's):
///   d = F·k·[P/(n0·(1 − (dᵢ/d)⁴))·560/(σ_B + 160)]^(1/3)   (d mm, P kW, n0 rpm, σ_B N/mm²).
/// \param power P [W]; \param shaft_speed n0 [rad/s]; \param tensile_strength σ_B [Pa];
/// \param bore_ratio dᵢ/d of the shaft as built, in [0, 1).
double m68_minimum_diameter(double f, double k, double power, double shaft_speed,
                            double tensile_strength, double bore_ratio);

/// M68 limit curves over speed (docs/scenario-format.md "limit_curves").
struct LimitCurves {
  std::vector<double> speeds;  ///< [rad/s] of the reference disc.
  std::vector<double> tau_c;   ///< τ_C [Pa] per speed.
  std::vector<double> tau_t;   ///< τ_T [Pa] per speed; NaN for λ > 0.8 (write null in JSON).
};

/// τ_C and τ_T at every speed, λ = speed/rated_speed.
/// \param rated_speed n_rated [rad/s]; > 0.
LimitCurves m68_limit_curves(const M68Shaft& shaft, std::span<const double> speeds,
                             double rated_speed);

// ----------------------------------------------------------------------------------------------
// Elastic couplings (docs/references.md §2.4, [MEM] DIN 740-2 / catalogue notation)

/// Frequency of the catalogue value T_KW [Hz].
inline constexpr double kCouplingReferenceFrequency = 10.0;

/// Permissible continuous vibratory torque at frequency f [N·m]:
///   T_KW(f) = T_KW·√(10 Hz/f) for f > 10 Hz, T_KW for f <= 10 Hz (docs/references.md §2.4 [MEM]).
/// \param tkw T_KW at 10 Hz [N·m]; \param frequency f [Hz]; >= 0.
double coupling_permissible_vibratory_torque(double tkw, double frequency);

// ----------------------------------------------------------------------------------------------
// Barred speed ranges (docs/references.md §1.7)

struct SpeedRange {
  double from = 0;  ///< [rad/s]
  double to = 0;    ///< [rad/s]; >= from.
};

/// The contiguous speed ranges where ratio > 1 (a limit is exceeded). Each edge lies where the
/// linear interpolation of ratio between the two neighbouring grid speeds crosses 1; an
/// exceedance at the first or last grid speed starts or ends there. NaN ratios count as not
/// exceeded. \param speeds ascending [rad/s]; \param ratio actual/allowable, same size.
std::vector<SpeedRange> exceedance_ranges(std::span<const double> speeds,
                                          std::span<const double> ratio);

/// Widens every range to [from·(1 − margin), to·(1 + margin)], clips it to [lo, hi], sorts and
/// merges the ranges that overlap or touch.
std::vector<SpeedRange> widen_and_merge(std::vector<SpeedRange> ranges, double margin, double lo,
                                        double hi);

/// Sorts and merges overlapping or touching ranges.
std::vector<SpeedRange> merge_ranges(std::vector<SpeedRange> ranges);

// ----------------------------------------------------------------------------------------------
// Mean torques (static load case: the engine's mean torque absorbed at the load disc)

/// Mean torque in every shaft and gear mesh of one static load case.
struct MeanTorques {
  std::vector<double> shaft;  ///< per model shaft, k·(θ_from − θ_to) [N·m] (docs/notation.md).
  std::vector<double> gear;   ///< per model gear, torque of the mesh on its "from" wheel [N·m],
                              ///< common sense; NaN when the wheels carry several meshes.
};

/// Static distribution of mean torques, K·q = F on the reduced model (K factorised once):
/// disc d carries the mean torque T_d (common sense) and the load disc also the reaction that
/// balances the power, T_load −= Σ_d s_d·T_d / s_load (s the speed factors), so that the
/// rigid-body mode is not excited. Shaft torques follow from the elastic twist; a mesh torque
/// from the equilibrium of a wheel with exactly one mesh. Keeps a reference to the model.
/// On a tree (chains, geared branches) K is factorised by the O(n) tree LDLᵀ
/// (models::TreeLdl) with every singular pivot (a free rigid-body coordinate) pinned to 0 —
/// any particular solution gives the same elastic twists; loops take a dense complete
/// orthogonal decomposition.
class MeanTorqueSolver {
 public:
  explicit MeanTorqueSolver(const models::Model& model);
  MeanTorqueSolver(const MeanTorqueSolver&) = delete;  // the factor refers to tree_
  MeanTorqueSolver& operator=(const MeanTorqueSolver&) = delete;
  /// \param disc_torque mean torque on every disc [N·m], common sense, size model.discs.size().
  /// \throws NumericalError when the mean torque cannot reach the load disc elastically (e.g. a
  ///   pure viscous coupling in the power path).
  MeanTorques solve(std::span<const double> disc_torque) const;

 private:
  const models::Model& model_;
  std::optional<models::TreeStructure> tree_;
  std::optional<models::TreeLdl<double>> ldl_;  // of K, singular pivots pinned (trees only)
  Eigen::MatrixXd stiffness_;                   // loops only
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> factor_;
};

/// Mean torque of each throw disc at reference speed Ω [rad/s], sign(s_j)·T_mean,j in the
/// common sense, 0 on the other discs (size model.discs.size()); `misfiring` cylinders
/// (1-based) carry the compression-only mean torque.
std::vector<double> engine_mean_disc_torques(const models::Model& model,
                                             const excitation::EngineExcitation& engine,
                                             double speed, std::span<const int> misfiring);

/// Mean torques at every speed [rad/s] from the model's engine: the throws' mean torques
/// (engine_mean_disc_torques) distributed by MeanTorqueSolver; all zero without an engine.
/// \param misfiring cylinders (1-based); nullopt: the scenario's engine.misfire.
/// \throws InputError as EngineExcitation; NumericalError as MeanTorqueSolver::solve.
std::vector<MeanTorques> compute_mean_torques(
    const models::Model& model, std::span<const double> speeds,
    const std::optional<std::vector<int>>& misfiring = std::nullopt);

// ----------------------------------------------------------------------------------------------
// Inputs and results

/// The torque of one section of a shaft over speed (its stress: nominal_shear_stress).
struct SectionSeries {
  StressSection where;
  std::vector<double> vibratory_torque;  ///< half-range per speed [N·m]; >= 0.
};

/// Per-speed results of one shaft (all vectors per speed of AssessmentInput::speeds).
struct ShaftSeries {
  std::vector<double> vibratory_torque;  ///< half-range of the synthesis [N·m]; >= 0.
  std::vector<double> mean_torque;       ///< [N·m], sign free (|·| is used); empty: 0.
  double speed_ratio = 1;  ///< |ω_shaft/ω_reference| (its stations' speed factor) [-].
  std::vector<double> dissipated_power;  ///< [W]; empty: not available.
  std::vector<double> frequency;  ///< dominant vibration frequency [Hz]; empty: not available.
  /// Half-range of the transmitted torque, elastic plus damping [N·m] (ShaftResponse::
  /// transmitted_torque); empty when it is the elastic one (no damping, or an FE shaft).
  /// Coupling limits compare with it.
  std::vector<double> transmitted_torque;
  /// Each section of the shaft with its own torque (make_assessment_input: from
  /// ShaftResponse::section_torque); empty without geometry. Stress limits check every one.
  std::vector<SectionSeries> sections;
  /// A catalogue coupling with thermal data: its temperature per speed [K] (ShaftResponse::
  /// temperature, the thermal iteration) and its ambient temperature [K]; empty: none.
  std::vector<double> temperature;
  double ambient_temperature = 0;
};

/// The sections a stress limit of shaft `id` checks: the limit's own diameter (with the shaft's
/// vibratory torque), or every section of the shaft with its own geometry and torque
/// (models/section_stress.hpp); the frequency domain's, the passages' and the transient cases'
/// choice (defined with the M68 rule, engine/assessment/rules/iacs_m68.cpp). \throws InputError
/// when there is neither.
std::vector<SectionSeries> checked_sections(const std::string& id, const models::ShaftLimit& l,
                                            const ShaftSeries& s);

/// Per-speed results of one disc.
struct DiscSeries {
  std::vector<double> amplitude;            ///< half-range of the angle [rad], own coordinates.
  std::vector<double> cyclic_irregularity;  ///< (ω_max − ω_min)/ω_mean [-].
  std::vector<double> dissipated_power;     ///< by its absolute damper [W]; empty: n/a.
};

/// Per-speed results of one gear mesh, both referred to its "from" wheel.
struct GearSeries {
  std::vector<double> vibratory_torque;  ///< half-range of the mesh torque [N·m]; >= 0.
  std::vector<double> mean_torque;       ///< [N·m], sign free (|·| is used).
  bool exact = true;  ///< false: vibratory mesh torque approximated (check note says how).
  std::string note;   ///< how it was obtained when not exact.
};

struct AssessmentInput {
  /// Reference-disc speeds [rad/s], strictly ascending, > 0: the passage range, where the limits
  /// that hold at every speed are evaluated (docs/assessment.md "Continuous and passage range").
  std::vector<double> speeds;
  double rated_speed = 0;  ///< n_rated of the reference disc [rad/s]; > 0 (λ = n/n_rated).
  /// The continuous operating range [rad/s] (models::OperatingSpec speed_min..speed_max):
  /// continuous limits are evaluated and barred ranges formed only at the speeds within it (at
  /// least one); nullopt: every speed (continuous range = passage range).
  std::optional<SpeedRange> continuous_range;
  /// A constant-speed set (operating.constant_speed): no barred range; an exceedance of a
  /// continuous limit in its governor band fails that limit's check.
  bool constant_speed = false;
  std::map<std::string, ShaftSeries> shafts;  ///< by shaft id (couplings are shafts).
  std::map<std::string, DiscSeries> discs;    ///< by disc id.
  std::map<std::string, GearSeries> gears;    ///< by gear id.
};

/// Damper heat limit (not yet a scenario key; proposed `limits.dampers.<id>.max_power_kw`,
/// docs/assessment.md). The id is a shaft (relative damper, e.g. a viscous damper modelled
/// as a shaft of stiffness 0) or a disc (absolute damper).
struct DamperLimit {
  double max_power = 0;  ///< permissible dissipated power [W]; > 0.
};
using DamperLimits = std::map<std::string, DamperLimit>;

struct AssessmentOptions {
  /// Barred ranges are widened by this fraction of their edge speeds on both sides [-]; >= 0.
  /// Default 0.03: the upper end of the "±(2–3) % of the critical speed" tolerance for
  /// tachometer inaccuracy, docs/references.md §1.7 [MEM] unverified.
  double barred_margin = 0.03;
  /// No barred range may reach above this λ on an M68 shaft: 0.8 (docs/references.md §1.7 [MEM]).
  double max_barred_lambda_m68 = 0.8;
  /// The same for every other element's barred ranges: 0.8, torsim's choice (mirrors M68; no
  /// rule read for couplings, gears, generators, dampers). Set > the scan's λ to disable.
  double max_barred_lambda_other = 0.8;
};

/// The options a scenario's `analyses` set (barred_speed_margin, max_barred_lambda; the M68
/// λ_max stays the rule's 0.8).
inline AssessmentOptions assessment_options(const models::AnalysesSpec& analyses) {
  AssessmentOptions o;
  o.barred_margin = analyses.barred_speed_margin;
  o.max_barred_lambda_other = analyses.max_barred_lambda;
  return o;
}

/// One check (docs/scenario-format.md assessment "checks").
struct Check {
  std::string kind;  ///< e.g. "m68_continuous" (docs/assessment.md lists every kind).
  std::string element;
  bool pass = true;                                            ///< worst_ratio <= 1.
  double worst_ratio = 0;                                      ///< actual/allowable, max.
  double at_speed = std::numeric_limits<double>::quiet_NaN();  ///< where it is worst [rad/s].
  /// Largest ratio over every speed, barred ranges included (= worst_ratio for limits that
  /// hold at every speed): how far a continuous limit is exceeded inside a barred range.
  double peak_ratio = 0;
  double peak_at_speed = std::numeric_limits<double>::quiet_NaN();  ///< [rad/s]
  std::string note;  ///< approximations or assumptions that apply to this check.
  /// The speeds it was evaluated over: "continuous" (the continuous range, outside the
  /// permitted barred ranges), "passage" (every speed of the scan) or "rated" (at rated speed).
  std::string speed_range;
  /// Stress checks: the section where the ratio is worst (StressSection::label); else empty.
  std::string section;
  /// Checks of a time-domain passage (engine/assessment/passage.hpp): "run-up" or "run-down",
  /// the passage of the worst point, and the time of that point in it [s]; else empty, NaN.
  std::string passage;
  double at_time = std::numeric_limits<double>::quiet_NaN();
};

/// The stress a stress limit compared, over speed: for M68 that of the section with the largest
/// continuous ratio (whose limit curves Assessment::limit_curves holds), for an allowable stress
/// the largest over the sections at each speed.
struct SectionStressSeries {
  std::string section;         ///< StressSection::label, or a phrase when it varies with speed.
  std::vector<double> stress;  ///< nominal τ per speed [Pa].
};

/// The torque a coupling's T_KW check compared, and the permissible T_KW(f) at each speed.
struct CouplingTorqueSeries {
  std::string quantity;             ///< "transmitted torque" or "elastic torque".
  std::vector<double> torque;       ///< per speed [N·m].
  std::vector<double> permissible;  ///< T_KW(f) per speed [N·m].
};

struct Assessment {
  std::vector<Check> checks;
  std::vector<SpeedRange> barred_ranges;  ///< all elements, merged; inside continuous_range.
  /// The continuous range the continuous limits were evaluated over (its first and last scan
  /// speeds) and the passage range of the every-speed limits (the scan's first and last) [rad/s].
  SpeedRange continuous_range;
  SpeedRange passage_range;
  bool constant_speed = false;  ///< AssessmentInput::constant_speed: no barred range possible.
  std::map<std::string, LimitCurves> limit_curves;  ///< per M68 shaft (its governing section).
  std::map<std::string, SectionStressSeries> section_stress;    ///< per stress-limited shaft.
  std::map<std::string, CouplingTorqueSeries> coupling_torque;  ///< per coupling with T_KW.
  std::vector<std::string> assumptions;  ///< [MEM] values and choices used, for the report.
  /// Every check passes.
  bool pass() const;
};

/// Per-speed series from a forced scan (ForcedResult, same speeds):
///  - shafts: vibratory torque, transmitted torque (damped lumped shafts), dissipated power;
///    dominant frequency f = q*·Ω/2π with q* the order of largest |T̂_q| of the transmitted
///    torque (needs ForcedOptions::keep_orders); mean torque from `mean`;
///  - discs: amplitude, cyclic irregularity, dissipated power;
///  - gears: mean mesh torque from `mean`; the vibratory mesh torque from ForcedResult::gears
///    (exact, engine/analysis/frequency/forced.hpp GearResponse); only when those are missing, the
///    vibratory torque of the single shaft at a wheel carrying only that mesh (× speed_ratio on the
///    "to" wheel), flagged approximate unless that wheel has no inertia, no excitation and one
///    undamped element.
/// \param mean one MeanTorques per speed, or empty for zero mean torque everywhere.
/// \param rated_speed n_rated [rad/s].
/// \throws NumericalError when the orders were not kept or sizes disagree.
AssessmentInput make_assessment_input(const models::Model& model, const ForcedResult& forced,
                                      std::span<const MeanTorques> mean, double rated_speed);

/// Assesses the series against the limits (file doc; docs/assessment.md).
/// \throws InputError (path /limits/...) when a limited element has no series or a series lacks
///   what its limit needs (e.g. P_KW without dissipated power).
Assessment assess(const models::LimitsSpec& limits, const DamperLimits& dampers,
                  const AssessmentInput& input, const AssessmentOptions& options = {});

}  // namespace torsim::engine
