/// \file
/// Time-domain speed ramp (runup.hpp, docs/time-domain.md "runup"): the ramp and its windows,
/// sampling uniform in angle per window, half-ranges, stresses, irregularity and peaks.

#include "engine/analysis/time/runup.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>

#include <fmt/format.h>

#include "engine/analysis/time/extremes.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

using models::Model;

namespace {

/// Every kCsvDecimation-th run-up sample goes to the CSV time history.
constexpr int kCsvDecimation = 8;
/// A run-up with fewer windows than this says so (RunupResult::warnings): each window then
/// spans more than 2 % of the ramp's speed range, eight times the step of the default
/// 400-speed forced scan, enough to merge a resonance passage with its flanks.
constexpr int kMinRunupWindows = 50;

/// The ramp of a run-up and its windows (docs/time-domain.md "runup").
struct RunupPlan {
  RunSetup setup;
  double top_speed = 0;  // [rad/s]
  SpeedProfile profile;  // Ω₀ = from, α signed from → to
  double end_time = 0;   // [s]
  double window = 0;     // [reference revolutions]
  std::string window_text;
  double cycle_angle = 0;  // of one window [rad]
  int cycles = 0;          // whole windows in the ramp (≥ 1)
};

/// The ramp from → to at the rate and its windows, for options whose speeds and rate are valid
/// (RunupOptions::validate); `cycles` may be 0 (a ramp shorter than one window).
/// \throws InputError without engine and excitations (run_setup).
RunupPlan plan_runup(const Model& model, const RunupOptions& options) {
  const double top_speed = std::max(options.from, options.to);
  const RunSetup setup = run_setup(model, top_speed, options.time_domain.max_engine_order, "runup");
  const double alpha = options.to > options.from ? options.rate : -options.rate;
  const SpeedProfile profile{options.from, alpha};
  const double end_time = (options.to - options.from) / alpha;
  // The window of the per-window results: the engine's working cycle (or one reference
  // revolution without an engine), or the stated one. Not the common period of every order
  // (setup.revolutions, simulate's window): for orders that are not commensurate with the
  // engine's (a propeller's blade order behind a gear) it reaches tens of revolutions, over
  // which a run-up changes speed so much that the half-ranges mix speeds.
  const double window =
      options.window_revolutions > 0 ? options.window_revolutions : setup.working_cycle;
  const std::string window_text =
      options.window_revolutions > 0
          ? fmt::format("the stated window of {:g} revolutions", window)
          : fmt::format("{} of {:g} revolutions", model.engine ? "the working cycle" : "a window",
                        window);
  const double cycle_angle = 2.0 * units::kPi * window;
  const double total_angle = profile.angle(end_time);
  const auto cycles = static_cast<int>(std::floor(total_angle / cycle_angle * (1.0 + 1e-12)));
  return RunupPlan{setup, top_speed, profile, end_time, window, window_text, cycle_angle, cycles};
}

/// The CSV time history of a run-up: time, reference speed, shaft torques, disc speeds,
/// transmitted torques.
void write_csv_header(std::ostream& csv, const Model& model,
                      const std::vector<int>& transmitted_shafts) {
  csv << "time_s,speed_rpm";
  for (const models::ShaftData& s : model.shafts) csv << ",torque_" << s.id << "_nm";
  for (const models::DiscData& d : model.discs) csv << ",speed_" << d.id << "_rpm";
  for (const int sh : transmitted_shafts) {
    csv << ",transmitted_torque_" << model.shafts[static_cast<std::size_t>(sh)].id << "_nm";
  }
  csv << '\n';
}

/// The samples of one window, rows of `width` = element torques, disc speeds, transmitted
/// torques: its results (half-ranges, stresses, irregularity, peaks) into `result`.
void add_window(const Model& model, const std::vector<double>& buffer, std::size_t width, int ns,
                std::size_t nt, const std::vector<int>& transmitted_shafts,
                const std::vector<double>& inverse_modulus, double mean_speed, double mid_time,
                RunupResult& result) {
  const std::size_t ne = model.elements.size(), nd = model.discs.size();
  result.speeds.push_back(mean_speed);
  result.times.push_back(mid_time);
  const auto stride = static_cast<int>(width);
  std::vector<double> shaft_hr(model.shafts.size(), 0.0), shaft_stress(model.shafts.size(), 0.0),
      shaft_abs(model.shafts.size(), 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const auto [hi, lo] = refined_extremes(buffer.data() + e, ns + 1, stride);
    const double hr = 0.5 * (hi - lo);
    const auto s = static_cast<std::size_t>(model.elements[e].shaft);
    shaft_hr[s] = std::max(shaft_hr[s], hr);
    shaft_stress[s] = std::max(shaft_stress[s], hr * inverse_modulus[e]);
    shaft_abs[s] = std::max({shaft_abs[s], std::abs(hi), std::abs(lo)});
    result.element_vibratory_torque[e].push_back(hr);
  }
  for (std::size_t s = 0; s < model.shafts.size(); ++s) {
    RunupResult::Shaft& sh = result.shafts[s];
    sh.vibratory_torque.push_back(shaft_hr[s]);
    if (model.shafts[s].has_geometry()) sh.stress.push_back(shaft_stress[s]);
    sh.peak_torque.push_back(shaft_abs[s]);
    if (shaft_hr[s] > sh.peak) {
      sh.peak = shaft_hr[s];
      sh.peak_speed = mean_speed;
    }
  }
  for (std::size_t d = 0; d < nd; ++d) {
    const auto [hi, lo] = refined_extremes(buffer.data() + ne + d, ns + 1, stride);
    result.cyclic_irregularity[d].push_back(
        (hi - lo) / (std::abs(model.stations[d].speed_factor) * mean_speed));
  }
  for (std::size_t j = 0; j < nt; ++j) {
    const auto [hi, lo] = refined_extremes(buffer.data() + ne + nd + j, ns + 1, stride);
    RunupResult::Shaft& sh = result.shafts[static_cast<std::size_t>(transmitted_shafts[j])];
    sh.transmitted_torque.push_back(0.5 * (hi - lo));
    // The transmitted torque replaces the elastic one's peak (pushed above).
    sh.peak_torque.back() = std::max(std::abs(hi), std::abs(lo));
    if (0.5 * (hi - lo) > sh.peak_transmitted) {
      sh.peak_transmitted = 0.5 * (hi - lo);
      sh.peak_transmitted_speed = mean_speed;
    }
  }
}

}  // namespace

std::optional<OptionProblem> RunupOptions::validate(const Model& model) const {
  if (auto p = time_domain.validate(model)) return nested_option_problem("time_domain", *p);
  if (!(from > 0) || !std::isfinite(from))
    return OptionProblem{
        "from", "a speed > 0 rpm", fmt::format("{:g}", units::rad_per_s_to_rpm(from)), {}};
  if (!(to > 0) || !std::isfinite(to) || to == from) {
    return OptionProblem{"to",
                         "a speed > 0 rpm other than `from`",
                         fmt::format("{:g}", units::rad_per_s_to_rpm(to)),
                         {}};
  }
  if (!(rate > 0) || !std::isfinite(rate))
    return OptionProblem{
        "rate", "a rate > 0 rpm/s", fmt::format("{:g}", units::rad_per_s_to_rpm(rate)), {}};
  if (samples_per_cycle < 16) {
    return OptionProblem{"samples_per_cycle",
                         "at least 16 samples per window",
                         fmt::format("{}", samples_per_cycle),
                         {}};
  }
  if (!(window_revolutions >= 0) || !std::isfinite(window_revolutions)) {
    return OptionProblem{"window_revolutions",
                         "a window >= 0 revolutions (0: the working cycle)",
                         fmt::format("{:g}", window_revolutions),
                         {}};
  }
  // Without engine and excitations run_setup names the missing drive (run_runup).
  if (!model.engine && model.excitations.empty()) return std::nullopt;
  const RunupPlan plan = plan_runup(model, *this);
  // The results are per window: a ramp shorter than one has none (found by fuzz_cli).
  if (plan.cycles < 1) {
    return OptionProblem{
        "rate",
        "a ramp of at least one window of the results (lower `rate`, widen `from`/`to` or state "
        "a shorter `window_revolutions`)",
        fmt::format("{:g} → {:g} rpm at {:g} rpm/s: {:.3g} s, {:.3g} of {}",
                    units::rad_per_s_to_rpm(from), units::rad_per_s_to_rpm(to),
                    units::rad_per_s_to_rpm(rate), plan.end_time,
                    plan.profile.angle(plan.end_time) / plan.cycle_angle, plan.window_text),
        {}};
  }
  return std::nullopt;
}

RunupResult run_runup(const Model& model, const RunupOptions& options) {
  if (auto p = options.validate(model)) throw OptionError("RunupOptions", *p);
  const RunupPlan plan = plan_runup(model, options);
  const SpeedProfile& profile = plan.profile;
  const double end_time = plan.end_time, cycle_angle = plan.cycle_angle;
  const int cycles = plan.cycles;
  // The ramp is prescribed: no governor and no ice impacts (docs/time-domain.md "Governor").
  TimeDomainOptions td = options.time_domain;
  td.governor = false;
  td.ice = false;
  td.clutches = false;  // engaged: the clutches' shafts (docs/time-domain.md "Clutch")
  ShaftLineSystem system(model, td, profile, plan.setup.max_order * plan.top_speed);
  std::vector<double> y0, scale;
  system.steady_state(y0, scale);
  if (options.initial == InitialState::kRest) std::fill(y0.begin(), y0.end(), 0.0);
  if (options.initial == InitialState::kScenario) system.initial_state(y0, scale);
  integrators::Integrator integrator(system, 0.0, y0,
                                     integrator_options(system, options.time_domain, scale));

  const std::size_t ne = model.elements.size(), nd = model.discs.size();
  const int ns = options.samples_per_cycle;
  const std::vector<double> inverse_modulus = element_stress_factors(model);
  RunupResult result;
  result.revolutions_per_cycle = plan.window;
  if (cycles < kMinRunupWindows) {
    result.warnings.push_back(fmt::format(
        "run-up {:g} → {:g} rpm at {:g} rpm/s: only {} windows ({}), fewer than {}: each "
        "window spans about {:.3g} rpm, so its half-range mixes speeds and a resonance passage "
        "is smeared (lower the rate or state a shorter window)",
        units::rad_per_s_to_rpm(options.from), units::rad_per_s_to_rpm(options.to),
        units::rad_per_s_to_rpm(options.rate), cycles, plan.window_text, kMinRunupWindows,
        std::abs(units::rad_per_s_to_rpm(options.to - options.from)) / cycles));
  }
  result.duration = end_time;
  result.shafts.resize(model.shafts.size());
  result.cyclic_irregularity.assign(nd, {});
  result.element_vibratory_torque.assign(ne, {});
  const std::vector<int>& transmitted_shafts = system.transmitted_shafts();
  const std::size_t nt = transmitted_shafts.size();
  for (const int sh : transmitted_shafts) {
    result.shafts[static_cast<std::size_t>(sh)].transmitted_torque.reserve(
        static_cast<std::size_t>(cycles));
  }
  // ns + 1 samples per cycle: both ends included, so that an extreme at a cycle boundary (a
  // growing envelope) is not missed. Per sample: element torques, disc speeds, transmitted.
  const std::size_t width = ne + nd + nt;
  std::vector<double> buffer(static_cast<std::size_t>(ns + 1) * width);
  std::vector<double> y(y0.size()), signal(system.signal_count());
  const bool rate = system.outputs_need_rate();
  std::vector<double> ydot(rate ? y0.size() : 0);
  std::ostream* const csv = options.csv;
  if (csv != nullptr) write_csv_header(*csv, model, transmitted_shafts);
  for (int c = 0; c < cycles; ++c) {
    const double t0 = profile.time_at_angle(c * cycle_angle);
    const double t1 = std::min(end_time, profile.time_at_angle((c + 1) * cycle_angle));
    for (int k = 0; k <= ns; ++k) {
      // Clamped: the last cycle may end a rounding error after the end of the ramp.
      const double tk = std::min(
          end_time, profile.time_at_angle((c + static_cast<double>(k) / ns) * cycle_angle));
      while (integrator.time() < tk) integrator.step(end_time);
      integrator.state_at(tk, y);
      if (rate) integrator.derivative_at(tk, ydot);
      system.outputs(tk, y.data(), rate ? ydot.data() : nullptr, signal);
      // Row: element torques, disc speeds, transmitted torques (no angles).
      const double* torque = signal.data();
      const double* velocity = torque + ne + nd;
      const double* transmitted = velocity + nd;
      double* row = buffer.data() + static_cast<std::size_t>(k) * width;
      std::copy(torque, torque + ne, row);
      std::copy(velocity, velocity + nd, row + ne);
      std::copy(transmitted, transmitted + nt, row + ne + nd);
      if (csv != nullptr && k % kCsvDecimation == 0 && k < ns) {
        *csv << fmt::format("{:.9g},{:.6g}", tk, units::rad_per_s_to_rpm(profile.speed(tk)));
        for (const models::ShaftData& s : model.shafts) {
          *csv << fmt::format(",{:.6g}", torque[static_cast<std::size_t>(s.first_element)]);
        }
        for (std::size_t d = 0; d < nd; ++d) {
          const double own = std::abs(model.stations[d].speed_factor) * profile.speed(tk) +
                             sign_of(model.stations[d].speed_factor) * velocity[d];
          *csv << fmt::format(",{:.9g}", units::rad_per_s_to_rpm(own));
        }
        for (std::size_t j = 0; j < nt; ++j) *csv << fmt::format(",{:.6g}", transmitted[j]);
        *csv << '\n';
      }
    }
    const double mean_speed = cycle_angle / (t1 - t0);
    add_window(model, buffer, width, ns, nt, transmitted_shafts, inverse_modulus, mean_speed,
               0.5 * (t0 + t1), result);
    if (options.progress) options.progress(static_cast<double>(c + 1) / cycles, mean_speed);
  }
  result.solver = statistics(integrator, system, options.time_domain);
  return result;
}

}  // namespace torsim::engine
