#pragma once
/// \file
/// Transient assessment of passages (docs/assessment.md "Passages in the time domain"): the
/// limits that hold while a barred range is passed, IACS UR M68 τ_T (docs/references.md §1.3,
/// §1.7) and a coupling's T_Kmax (§2.4), against the time history of a run-up and a run-down
/// (engine::RunupResult, per window of the time history) rather than against the steady state
/// at each speed (assess(), kinds m68_transient and coupling_max_torque).
///
///  - m68_transient_passage: per window and section, τ = T_v/W_p (nominal_shear_stress, the one
///    function of every stress), T_v the half-range (max − min)/2 of the section's elastic
///    torque in the window, against τ_T(λ) of that section (m68_transient_limit) with λ the
///    window's mean speed over n_rated; windows with λ > 0.8 (τ_T not defined) are not
///    evaluated.
///  - coupling_peak_torque_passage: per window the largest |T| of the transmitted torque (mean
///    plus vibratory, as T_Kmax is defined: T_mean + T_vib) against T_Kmax.
/// One check per kind and element, the worst over the passages, with the passage, speed and
/// time of the worst window; every passage's worst point in PassageAssessment::points.

#include <limits>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "engine/assessment/assessment.hpp"
#include "models/scenario.hpp"

namespace torsim::engine {

/// One shaft's time-domain series over the windows of a passage.
struct PassageShaft {
  /// vibratory_torque: the shaft's largest half-range per window [N·m]; sections: each section's
  /// half-range per window (the other fields of ShaftSeries are not used).
  ShaftSeries series;
  /// Per window, the largest |T| of the compared torque [N·m] (RunupResult::Shaft::peak_torque).
  std::vector<double> peak_torque;
  bool transmitted = false;  ///< peak_torque is the transmitted torque (else the elastic one).
};

/// One passage through the speed range, per window of its time history.
struct PassageSeries {
  std::string direction;       ///< "run-up" or "run-down".
  std::vector<double> speeds;  ///< mean speed of each window [rad/s], in time order.
  std::vector<double> times;   ///< mid time of each window [s], same size.
  std::map<std::string, PassageShaft> shafts;  ///< by shaft id.
};

/// The worst window of one check in one passage.
struct PassagePoint {
  std::string kind;
  std::string element;
  std::string direction;
  std::string section;  ///< m68: StressSection::label of the worst window; else empty.
  /// actual/allowable of the worst window; NaN: no window where the limit is defined.
  double ratio = std::numeric_limits<double>::quiet_NaN();
  double actual = std::numeric_limits<double>::quiet_NaN();     ///< τ [Pa] or |T| [N·m]
  double allowable = std::numeric_limits<double>::quiet_NaN();  ///< τ_T(λ) [Pa] or T_Kmax [N·m]
  double speed = std::numeric_limits<double>::quiet_NaN();      ///< window mean speed [rad/s]
  double time = std::numeric_limits<double>::quiet_NaN();       ///< window mid time [s]
};

struct PassageAssessment {
  /// One per kind and element (speed_range "passage", `passage` and `at_time` of the worst).
  std::vector<Check> checks;
  std::vector<PassagePoint> points;  ///< per check and passage, in that order.
};

/// Assesses the passages against `limits` (file doc): shafts with rule iacs-m68 and couplings
/// with tkmax_nm. \param rated_speed n_rated [rad/s]; > 0.
/// \throws InputError (path /limits/...) as assess() when a limited element has no series or an
///   M68 shaft has neither a diameter_mm nor sections.
PassageAssessment assess_passages(const models::LimitsSpec& limits,
                                  std::span<const PassageSeries> passages, double rated_speed);

}  // namespace torsim::engine
