#pragma once
/// \file
/// The SWEEP file of `torsim sweep` (docs/sweep.md): a base scenario, variations addressed by
/// JSON pointer into the scenario JSON (grids of values, ranges and factors; seeded Monte Carlo
/// with normal or uniform distributions and bounds) and the misfire enumeration, expanded into
/// numbered cases. A case is the base scenario JSON with the case's values written at the
/// pointers, loaded by the ordinary scenario loader.
///
/// Cases: the cartesian product of the grid axes (first variation slowest), times the Monte
/// Carlo samples (when there are random variations), times the misfire cases (fastest):
///   index = (grid_index · samples + sample) · misfire_cases + misfire.
///
/// Random numbers (fixed here so that a sweep gives the same cases on every platform and with
/// every C++ library; std::normal_distribution is implementation-defined): for sample s and
/// variation v the generator is xoshiro256** (Blackman & Vigna 2018) seeded with four outputs of
/// splitmix64 (Steele, Lea & Flood 2014) started at seed ⊕ (0x9E3779B97F4A7C15 · (65536·s + v +
/// 1)) mod 2^64; a uniform u ∈ [0, 1) is (x >> 11)·2^−53; a normal deviate is Box–Muller
/// (Box & Muller 1958) z = √(−2 ln(1 − u₁))·cos(2π u₂), one per pair; bounds by rejection
/// (draw again), at most kMaxRejections draws.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/input/json_pointer.hpp"
#include "models/model.hpp"
#include "models/study.hpp"

namespace torsim::engine {

/// Largest number of cases of one sweep.
inline constexpr std::size_t kMaxSweepCases = 1000000;
/// Draws of a bounded random variation before the bounds are called unreasonable.
inline constexpr int kMaxRejections = 10000;

enum class VariationKind { kGrid, kNormal, kUniform };

struct SweepVariation {
  std::string name;     ///< column name in the outputs (default: the pointer).
  std::string path;     ///< JSON path in the SWEEP file, "/variations/3".
  JsonPointer pointer;  ///< into the scenario JSON.
  VariationKind kind = VariationKind::kGrid;
  std::vector<double> values;  ///< grid: the values written (factors already applied).
  double mean = 0;             ///< normal: μ (scenario units).
  double sd = 0;               ///< normal: σ > 0.
  double min = 0;              ///< normal: lower bound (−∞: none); uniform: lower end.
  double max = 0;              ///< normal: upper bound (+∞: none); uniform: upper end.
};

enum class MisfireMode { kNone, kEach, kNoneAndEach };

struct SweepPlan {
  std::string file;  ///< the SWEEP file, as given.
  std::string name;
  std::string description;
  std::string scenario_file;  ///< the base scenario, relative to the working directory.
  nlohmann::json base;        ///< the base scenario JSON.
  std::vector<SweepVariation> variations;
  std::uint64_t seed = 0;
  std::size_t samples = 1;     ///< Monte Carlo samples (1 without random variations).
  std::size_t grid_cases = 1;  ///< product of the grid axes' sizes.
  MisfireMode misfire = MisfireMode::kNone;
  /// Every case also runs its scenario's analyses.transient_cases (`"transient_cases": true`);
  /// their checks join the case's, element "CASE/SHAFT" (docs/sweep.md).
  bool transient_cases = false;
  /// Misfire case → misfiring cylinder (1-based number in the cylinder list of
  /// models/engine_cylinders.hpp: every cylinder of every bank), 0 for the scenario's own
  /// engine.misfire.
  std::vector<int> misfire_cylinders = {0};
  /// Names of the base engine's cylinders by number − 1 ("3", or "B3" with engine.banks).
  std::vector<std::string> cylinder_names;
  bool named_cylinders = false;  ///< the base engine has engine.banks (outputs give names).
  std::vector<std::vector<double>> random_values;  ///< [sample][variation], NaN for grid ones.
  std::string hash;  ///< FNV-1a 64 of the SWEEP and base scenario JSON, 16 hex digits.

  std::size_t case_count() const { return grid_cases * samples * misfire_cylinders.size(); }
};

/// One case: the value written at each variation's pointer and the misfiring cylinder.
struct SweepCase {
  std::size_t index = 0;
  std::vector<double> values;  ///< per variation.
  int misfire_cylinder = 0;    ///< 1-based; 0: the scenario's own engine.misfire.
};

/// Reads and validates a SWEEP file and its base scenario (every case is checked by
/// validate_sweep_cases). \throws InputError (file, JSON path, expected, found).
SweepPlan load_sweep(const std::string& path);

/// Case `index` < plan.case_count().
SweepCase sweep_case(const SweepPlan& plan, std::size_t index);

/// The case's scenario JSON text (the base with the case's values).
std::string sweep_case_text(const SweepPlan& plan, const SweepCase& c);

/// A case's model and study, from one scenario.
struct SweepCaseModel {
  models::Model model;
  models::Study study;
};

/// Loads and builds the case's model (and its study) through the scenario loader; the file
/// named in its messages is "<scenario> (case N of <sweep>: <values>)". \throws InputError as
/// the loader.
SweepCaseModel sweep_case_model(const SweepPlan& plan, const SweepCase& c);

/// The misfiring cylinder of case c for the outputs: its name with engine.banks ("B3"), else
/// its number; 0 for the scenario's own engine.misfire.
nlohmann::json misfire_cylinder_json(const SweepPlan& plan, const SweepCase& c);
/// The same as text ("B3", "3", "0").
std::string misfire_cylinder_text(const SweepPlan& plan, const SweepCase& c);

/// "coupling_k = 6e5, misfire 3" (for messages and the report).
std::string describe_case(const SweepPlan& plan, const SweepCase& c);

/// Loads every case: the first that the loader rejects is its InputError (naming the case, see
/// sweep_case_model); one whose speed grid differs from case 0's (the envelopes need one grid)
/// is an InputError of the SWEEP file.
void validate_sweep_cases(const SweepPlan& plan);

// The fixed generators (file doc), exposed for tests.
std::uint64_t splitmix64_next(std::uint64_t& state);
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed);  ///< four splitmix64 outputs from `seed`.
  std::uint64_t next();
  double uniform();  ///< [0, 1), 53 bits.
  double normal();   ///< Box–Muller, cos branch.

 private:
  std::uint64_t s_[4];
};
/// The stream seed of sample s, variation v (file doc).
std::uint64_t sweep_stream_seed(std::uint64_t seed, std::size_t sample, std::size_t variation);

/// FNV-1a 64 of text.
std::uint64_t fnv1a64(const std::string& text);

}  // namespace torsim::engine
