#pragma once
/// \file
/// Campbell diagram and critical speeds (docs/references.md §4.6): natural frequency f_m meets
/// excitation order q at the reference-disc speed n = 60·f_m/q. The strength of the meeting
/// is the relative excitation, the phase vector sum over all cylinders (every bank) of the
/// mode-shape amplitude at each cylinder's throw, |Σ_j a_{t(j),m}·e^{−i q δ_j}| (δ_j the firing
/// angle of cylinder j after cylinder 1, t(j) its throw; models/engine_cylinders.hpp); major
/// orders are those where all N cylinders act in phase (|Σ_j e^{−i q δ_j}| = N).

#include <string>
#include <vector>

#include "engine/analysis/modes/modes.hpp"
#include "models/model.hpp"

namespace torsim::engine {

struct CriticalSpeed {
  int mode = 0;      ///< 1-based, as in `torsim modes` (rigid-body modes counted)
  double omega = 0;  ///< natural frequency [rad/s]
  double order = 0;  ///< per reference revolution
  double speed = 0;  ///< reference-disc speed [rad/s]
  double relative_excitation = 0;
  bool major = false;
  std::string source;  ///< "engine", or "excitation:<disc id>"
};

struct CampbellOptions {
  double max_engine_order =
      12;                ///< engine orders 0.5 (four-stroke) or 1 ... this, per crank revolution
  double speed_min = 0;  ///< [rad/s]; the range where critical speeds are listed
  double speed_max = 0;
};

struct CampbellResult {
  std::vector<double> natural_frequencies;  ///< elastic modes [rad/s] (horizontal lines)
  std::vector<double> orders;               ///< order lines, per reference revolution
  std::vector<std::string> order_sources;   ///< per order line
  double speed_min = 0;
  double speed_max = 0;
  std::vector<CriticalSpeed> critical_speeds;  ///< ascending speed
};

/// Critical speeds inside [speed_min, speed_max] for the engine orders and the generic
/// excitations of the model, from its modes.
CampbellResult compute_campbell(const models::Model& model, const ModesResult& modes,
                                const CampbellOptions& options);

}  // namespace torsim::engine
