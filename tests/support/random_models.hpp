#pragma once
/// \file
/// A seeded generator of random, physical scenarios for the cross-method suite
/// (tests/crosscheck/test_crosscheck.cpp, docs/testing.md): chains and branched gear trees, lumped
/// shafts given by stiffness or by stepped hollow sections, FE shafts (distributed inertia),
/// zero-inertia coupling hubs, viscous (relative and absolute), hysteretic (loss factor or relative
/// damping) and modal damping, generic excitations and events.
///
/// Deterministic (STYLE.md 16): the model depends only on (seed, index) and the options; the
/// random numbers come from std::mt19937_64, whose output sequence the C++ standard fixes, turned
/// into doubles by this file (not by std::uniform_real_distribution, whose algorithm is left to
/// the library), so every platform generates the same scenario text.

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace torsim::testing {

/// What the generator may put into a model. Values stay physical: inertias 0.01–100 kg·m²,
/// stiffnesses 1e4–1e8 N·m/rad (lumped), shaft sections Ø40–400 mm with bores up to 0.8·D.
struct RandomModelOptions {
  int min_discs = 2;  ///< discs with inertia (zero-inertia hubs come on top).
  int max_discs = 30;
  double gear_probability = 0.3;      ///< per new disc: meshed to its parent instead of a shaft.
  bool nice_gear_ratios = false;      ///< ratios from {1/4, 1/2, 2, 3, 4} (periodic orders).
  double branch_probability = 0.4;    ///< per new disc: parent drawn among all, not the last.
  double sections_probability = 0.3;  ///< per shaft: lumped, given by stepped hollow sections.
  double fe_probability = 0.15;       ///< per shaft: FE (distributed inertia) by sections.
  int max_fe_elements = 12;
  double hub_probability = 0.15;    ///< per shaft: a zero-inertia hub in the middle (two springs).
  double ground_probability = 0.4;  ///< a spring from a random disc to ground.
  bool viscous = true;              ///< relative damping of shafts, absolute damping of discs.
  bool viscous_at_hubs = true;      ///< viscous damping on the springs of zero-inertia hubs.
  bool hysteretic = false;          ///< loss_factor or relative_damping on shafts.
  double max_loss_factor = 0.3;     ///< largest η (ψ ≤ min(1.5, 2π·this)).
  bool modal = false;               ///< modal_damping_ratio.
  /// modal_damping_ratio as a list of 1–4 per-mode values (from a stream of their own, so the
  /// rest of the model is the one drawn without it).
  bool modal_lists = false;
  bool anchored = false;      ///< ground spring or absolute damper: no free undamped rigid body.
  int max_excitations = 3;    ///< generic excitations (0: none); integer orders 1–8 of the disc.
  bool events = false;        ///< 1–2 events (time domain).
  bool operating = false;     ///< an "operating" range 300–1500 rpm around a rated speed.
  bool all_sections = false;  ///< every shaft by sections (lumped or FE): stress limits.
};

/// One generated scenario, with what is needed to reproduce it.
struct RandomModel {
  std::uint64_t seed = 0;
  int index = 0;
  nlohmann::ordered_json scenario;
  /// For each shaft (in file order): its sections as {D, d, L} in mm; empty without geometry.
  std::vector<std::vector<std::array<double, 3>>> sections;
  /// Scenario text (compact JSON), as the loader reads it.
  std::string text() const;
  /// "seed S, model I: {json}" for failure messages.
  std::string describe() const;
};

/// Deterministic uniform numbers from a std::mt19937_64.
class Random {
 public:
  Random(std::uint64_t seed, int index);
  double uniform(double lo, double hi);      ///< in [lo, hi).
  double log_uniform(double lo, double hi);  ///< log-uniform in [lo, hi).
  int integer(int lo, int hi);               ///< in [lo, hi].
  bool chance(double p);                     ///< true with probability p.
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

/// The scenario number `index` of the stream `seed`.
RandomModel random_model(std::uint64_t seed, int index, const RandomModelOptions& options);

}  // namespace torsim::testing
