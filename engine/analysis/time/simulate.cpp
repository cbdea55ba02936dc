/// \file
/// Time-domain steady state at constant speed (simulate.hpp, docs/time-domain.md): set-up,
/// sampling of the whole run or of consecutive working cycles, half-ranges and peaks.

#include "engine/analysis/time/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <ostream>
#include <span>
#include <string>

#include <fmt/format.h>
#include <Eigen/Core>

#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/time/extremes.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

using Complex = std::complex<double>;
using models::Model;

namespace {

/// Samples per working cycle of the steady-state analysis (orders up to N/(2P) resolved;
/// the synthesis then finds the extremes of the resolved signal exactly).
constexpr int kSteadySamples = 256;
/// Samples handed to the whole run's extremes at a time (simulate --duration).
constexpr int kExtremesBlock = 64;
/// With a duration, SimulateOptions::progress every this many samples (4 working cycles).
constexpr long kProgressSamples = 4 * kSteadySamples;
/// Event-only runs (no working cycle): samples per period of the highest natural frequency, so
/// that the fastest mode's extremes, refined by parabolas, are within ≈ (2π/32)⁴/24 ≈ 6e-5 of
/// its amplitude.
constexpr double kEventSamplesPerPeriod = 32;
/// ... and at most this many samples per run (a stiff FE model over a long duration); the
/// interval used is in the result (sample_interval_s).
constexpr double kMaxEventSamples = 1e6;
/// Highest harmonic of the grid frequency resolved in runs with a short circuit (the
/// line-to-line torque's 3ω and 4ω content of salient machines included).
constexpr double kShortCircuitHarmonics = 4;

/// An upper bound of the highest natural frequency [rad/s]: Gershgorin's bound on M_d⁻¹K over
/// the coordinates with inertia, max_i Σ_j |K_ij| / M_ii (M's diagonal only, which for
/// consistent-mass FE elements is 2/3 of the row sum, so the bound only grows).
double highest_frequency_bound(const Model& model) {
  double top = 0;
  for (int i = 0; i < model.dof_count; ++i) {
    const double mi = model.mass.coeff(i, i);
    if (!(mi > 0)) continue;
    double row = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(model.stiffness, i); it; ++it)
      row += std::abs(it.value());
    top = std::max(top, row / mi);
  }
  if (!(top > 0)) {
    throw InputError(model.source_file, "/shafts",
                     "an elastic element for an event-only run (its sampling follows the highest "
                     "natural frequency)",
                     "none with stiffness");
  }
  return std::sqrt(top);
}

/// The sampling of one simulate run. One sample at time tk: the signals
/// (ShaftLineSystem::outputs) into a block of rows, which the whole run's extremes take
/// kExtremesBlock at a time (fixed duration), into row `row` of the cycle's samples (row < 0:
/// none), the peaks (without a fixed duration: with one they are the extremes'), and the CSV
/// row. The state comes from Integrator::sample (one call of CVODE's normal mode per sample, not
/// one per internal step); reduced FE shafts need q̈: the integrator's interpolated derivative
/// (no right-hand side per sample).
struct Sampling {
  const Model& model;
  ShaftLineSystem& system;
  integrators::Integrator& integrator;
  double speed = 0;
  bool fixed = false;    // a stated duration: the whole run's extremes
  bool history = false;  // events or a CSV history: peaks over every cycle
  std::size_t ne = 0, nd = 0, nt = 0;
  std::size_t nsig = 0;    // element torques, disc angles, disc speeds, transmitted torques
  std::size_t stride = 0;  // rows padded to whole groups of 4 signals
  Eigen::MatrixXd samples;
  std::vector<double> y;
  std::vector<double> peak, peak_transmitted;
  std::ostream* csv = nullptr;  // the time history (SimulateOptions::csv)
  std::vector<double> block;
  int filled = 0;
  RunningExtremes extremes;  // the padding repeats the last signal
  bool rate = false;
  std::vector<double> ydot;
  // Governor and ice sequences (ShaftLineSystem::transient_outputs): their signals, the
  // histories, and the time of each shaft's largest sampled |torque| (also with events).
  bool transients = false;
  std::vector<double> transient;
  std::vector<double> sample_peak, sample_peak_transmitted;  // largest sampled |T| per shaft
  std::vector<double> peak_time, peak_sign, peak_transmitted_time;
  std::optional<GovernorHistory> governor;
  std::vector<double> ice_peak, ice_sum;
  long transient_samples = 0;
  // Clutches (ShaftLineSystem::clutch_outputs): signals of the sample, their histories, and
  // the slip rate and time of each clutch's last two slipping samples (lock-up extrapolation).
  std::vector<double> clutch_signal;
  std::vector<ClutchHistory> clutches;
  struct SlipTrack {
    bool slipping = false;
    double t1 = -1, r1 = 0, t0 = -1, r0 = 0;  // last and previous slipping sample
  };
  std::vector<SlipTrack> slip;
  double system_initial_torque = 0;  // u₀ (the state at t = 0)

  Sampling(const Model& m, ShaftLineSystem& s, integrators::Integrator& i, double run_speed,
           bool fixed_duration, bool with_history, std::size_t states)
      : model(m),
        system(s),
        integrator(i),
        speed(run_speed),
        fixed(fixed_duration),
        history(with_history),
        ne(m.elements.size()),
        nd(m.discs.size()),
        nt(s.transmitted_shafts().size()),
        nsig(ne + 2 * nd + nt),
        stride((nsig + 3) / 4 * 4),
        samples(kSteadySamples, static_cast<Eigen::Index>(nsig)),
        y(states),
        peak(m.shafts.size(), 0.0),
        peak_transmitted(nt, 0.0),
        block(static_cast<std::size_t>(fixed ? kExtremesBlock : 1) * stride),
        extremes(fixed ? stride : 0),
        rate(s.outputs_need_rate()),
        ydot(rate ? states : 0),
        transients(s.has_governor() || s.ice_count() > 0 || s.clutch_count() > 0 ||
                   !m.events.empty()),
        transient(2 + s.ice_count(), 0.0),
        sample_peak(transients ? m.shafts.size() : 0, -1.0),
        sample_peak_transmitted(transients ? nt : 0, -1.0),
        peak_time(sample_peak.size(), -1.0),
        peak_sign(sample_peak.size(), 0.0),
        peak_transmitted_time(nt, -1.0),
        ice_peak(s.ice_count(), 0.0),
        ice_sum(s.ice_count(), 0.0),
        clutch_signal(ShaftLineSystem::kClutchSignals * s.clutch_count()),
        slip(s.clutch_count()) {
    for (std::size_t c = 0; c < s.clutch_count(); ++c) {
      const models::ClutchSpec& spec = m.clutches[c];
      ClutchHistory h;
      h.shaft = s.clutch_shaft(c);
      h.capacity = spec.capacity;
      h.engagement_start = spec.engaged ? 0.0 : spec.engagement_start;
      clutches.push_back(h);
    }
  }

  /// The CSV time history (time, shaft torques, disc speeds, transmitted torques) into `sink`.
  void start_csv(std::ostream* sink) {
    csv = sink;
    if (csv == nullptr) return;
    *csv << "time_s";
    for (const models::ShaftData& sd : model.shafts) *csv << ",torque_" << sd.id << "_nm";
    for (const models::DiscData& d : model.discs) *csv << ",speed_" << d.id << "_rpm";
    for (const int sh : system.transmitted_shafts()) {
      *csv << ",transmitted_torque_" << model.shafts[static_cast<std::size_t>(sh)].id << "_nm";
    }
    if (system.has_governor()) *csv << ",governor_torque_nm,governor_speed_rpm";
    for (std::size_t i = 0; i < system.ice_count(); ++i) *csv << ",ice_torque_" << i + 1 << "_nm";
    for (const ClutchHistory& c : clutches) {
      const std::string& id = model.shafts[static_cast<std::size_t>(c.shaft)].id;
      *csv << ",clutch_" << id << "_torque_nm,clutch_" << id << "_slip_rpm,clutch_" << id
           << "_capacity_nm,clutch_" << id << "_energy_j";
    }
    *csv << '\n';
  }

  void write_csv_row(double tk, const double* signal) {
    *csv << fmt::format("{:.9g}", tk);
    for (const models::ShaftData& sd : model.shafts) {
      *csv << fmt::format(",{:.6g}", signal[static_cast<std::size_t>(sd.first_element)]);
    }
    for (std::size_t d = 0; d < nd; ++d) {
      const double own = std::abs(model.stations[d].speed_factor) * speed +
                         sign_of(model.stations[d].speed_factor) * signal[ne + nd + d];
      *csv << fmt::format(",{:.9g}", units::rad_per_s_to_rpm(own));
    }
    for (std::size_t j = 0; j < nt; ++j) *csv << fmt::format(",{:.6g}", signal[ne + 2 * nd + j]);
    if (system.has_governor()) {
      *csv << fmt::format(",{:.9g},{:.9g}", transient[0], units::rad_per_s_to_rpm(transient[1]));
    }
    for (std::size_t i = 0; i < system.ice_count(); ++i) {
      *csv << fmt::format(",{:.6g}", transient[2 + i]);
    }
    for (std::size_t i = 0; i < clutches.size(); ++i) {
      const double* c = clutch_signal.data() + ShaftLineSystem::kClutchSignals * i;
      *csv << fmt::format(",{:.6g},{:.9g},{:.6g},{:.9g}", c[0], units::rad_per_s_to_rpm(c[1]), c[3],
                          c[4]);
    }
    *csv << '\n';
  }

  /// The governor's and ice sequences' histories and the times of the shafts' peaks.
  void track_transients(double tk, const double* signal) {
    system.transient_outputs(tk, y.data(), transient);
    for (std::size_t e = 0; e < ne; ++e) {
      const auto sh = static_cast<std::size_t>(model.elements[e].shaft);
      if (std::abs(signal[e]) > sample_peak[sh]) {
        sample_peak[sh] = std::abs(signal[e]);
        peak_time[sh] = tk;
        peak_sign[sh] = signal[e] < 0 ? -1.0 : 1.0;
      }
    }
    for (std::size_t j = 0; j < nt; ++j) {
      const double x = std::abs(signal[ne + 2 * nd + j]);
      if (x > sample_peak_transmitted[j]) {
        sample_peak_transmitted[j] = x;
        peak_transmitted_time[j] = tk;
      }
    }
    if (system.has_governor()) {
      const double u = transient[0], w = transient[1];
      if (!governor) {
        governor = GovernorHistory{w, tk, w, tk, w, u, u, tk, u, tk, u};
      }
      GovernorHistory& g = *governor;
      if (w < g.min_speed) g.min_speed = w, g.min_speed_time = tk;
      if (w > g.max_speed) g.max_speed = w, g.max_speed_time = tk;
      if (u > g.max_torque) g.max_torque = u, g.max_torque_time = tk;
      if (u < g.min_torque) g.min_torque = u, g.min_torque_time = tk;
      g.final_speed = w;
      g.final_torque = u;
    }
    for (std::size_t i = 0; i < ice_peak.size(); ++i) {
      ice_peak[i] = std::max(ice_peak[i], std::abs(transient[2 + i]));
      ice_sum[i] += transient[2 + i];
    }
    for (std::size_t i = 0; i < clutches.size(); ++i) track_clutch(i, tk);
    ++transient_samples;
  }

  /// Clutch i at sample tk: peak torque, slip phases and their lock-up times, energy.
  void track_clutch(std::size_t i, double tk) {
    const std::span<double> c(clutch_signal.data() + ShaftLineSystem::kClutchSignals * i,
                              ShaftLineSystem::kClutchSignals);
    system.clutch_outputs(i, tk, y.data(), c);
    ClutchHistory& h = clutches[i];
    SlipTrack& st = slip[i];
    if (std::abs(c[0]) > h.peak_torque) h.peak_torque = std::abs(c[0]), h.peak_time = tk;
    h.dissipated_energy = c[4];
    const bool slipping = c[3] > 0 && c[2] != 0;
    if (slipping) {
      if (!st.slipping) {
        ++h.slip_phases;
        st.t0 = -1;
      } else {
        st.t0 = st.t1, st.r0 = st.r1;
      }
      st.t1 = tk, st.r1 = c[2];
      h.max_slip_speed = std::max(h.max_slip_speed, std::abs(c[1]));
    } else if (st.slipping) {
      // Lock-up: ṡ extrapolated to 0 from the last two slipping samples, within (t1, tk].
      double lock = tk;
      if (st.t0 >= 0 && st.r0 != st.r1 && st.r1 / (st.r0 - st.r1) >= 0) {
        lock = std::min(tk, st.t1 + st.r1 * (st.t1 - st.t0) / (st.r0 - st.r1));
      }
      if (h.first_lock_up < 0) h.first_lock_up = lock;
      h.last_lock_up = lock;
    }
    st.slipping = slipping;
    h.slipping_at_end = slipping;
  }

  void sample(double tk, double stop, int row) {
    integrator.sample(tk, stop, y);
    if (rate) integrator.derivative_at(tk, ydot);
    double* signal = block.data() + static_cast<std::size_t>(filled) * stride;
    system.outputs(tk, y.data(), rate ? ydot.data() : nullptr, {signal, nsig});
    std::fill(signal + nsig, signal + stride, signal[nsig - 1]);
    if (transients) track_transients(tk, signal);
    if (!fixed && history) {
      for (std::size_t e = 0; e < ne; ++e) {
        const auto sh = static_cast<std::size_t>(model.elements[e].shaft);
        peak[sh] = std::max(peak[sh], std::abs(signal[e]));
      }
      for (std::size_t j = 0; j < nt; ++j) {
        peak_transmitted[j] = std::max(peak_transmitted[j], std::abs(signal[ne + 2 * nd + j]));
      }
    }
    if (row >= 0) {
      for (std::size_t i = 0; i < nsig; ++i) samples(row, static_cast<Eigen::Index>(i)) = signal[i];
    }
    if (csv != nullptr) write_csv_row(tk, signal);
    if (fixed && ++filled == kExtremesBlock) {
      extremes.add_block(block.data(), filled, stride);
      filled = 0;
    }
  }

  /// The samples not yet handed to the extremes.
  void flush() {
    if (filled > 0) extremes.add_block(block.data(), filled, stride);
  }
};

/// A fixed duration: the whole run sampled (Sampling::sample), sample interval and cycles into
/// `result`.
void sample_duration(Sampling& s, const SimulateOptions& options, bool event_only,
                     double cycle_time, double max_frequency, SimulateResult& result) {
  const int ns = kSteadySamples;
  // The whole duration on one uniform grid of ns samples per working cycle that ends at the
  // duration: t_k = D − k·h, k = K … 0, the first sample in [0, h). The leading partial cycle
  // is sampled like the others; the last full cycle [D − T, D) also fills the DFT samples.
  double h =
      event_only ? 2.0 * units::kPi / (kEventSamplesPerPeriod * max_frequency) : cycle_time / ns;
  if (event_only && options.duration / h > kMaxEventSamples)
    h = options.duration / kMaxEventSamples;
  result.sample_interval = h;
  const auto count = static_cast<long>(std::floor(options.duration / h * (1.0 + 1e-12)));
  for (long k = count; k >= 0; --k) {
    const double tk = std::max(0.0, options.duration - static_cast<double>(k) * h);
    const int row = !event_only && k >= 1 && k <= ns ? ns - static_cast<int>(k) : -1;
    s.sample(tk, options.duration, row);
    if (options.progress && k % kProgressSamples == 0) options.progress(tk);
  }
  s.flush();
  // Working cycles sampled: the whole ones and a leading partial one (none without a cycle).
  result.cycles =
      event_only ? 0 : static_cast<int>(std::ceil(options.duration / cycle_time * (1.0 - 1e-12)));
}

/// Without a duration: working cycle after working cycle until the half-ranges of consecutive
/// cycles agree (options.cycle_tolerance) or options.max_cycles.
void sample_until_steady(Sampling& s, const SimulateOptions& options, double cycle_time,
                         SimulateResult& result) {
  const int ns = kSteadySamples;
  const std::size_t ne = s.ne;
  std::vector<double> previous(ne, -1.0), current(ne);
  for (int c = 0; c < options.max_cycles; ++c) {
    const double cycle_start = c * cycle_time, stop = cycle_start + cycle_time;
    for (int k = 0; k < ns; ++k) s.sample(cycle_start + cycle_time * k / ns, stop, k);
    if (s.integrator.time() < stop) s.integrator.advance_to(stop);
    result.cycles = c + 1;
    result.duration = stop;
    if (options.progress) options.progress(stop);
    // Convergence: half-ranges of the element torques, relative to the largest.
    double top = 0, change = 0;
    for (std::size_t e = 0; e < ne; ++e) {
      const auto col = s.samples.col(static_cast<Eigen::Index>(e));
      current[e] = 0.5 * (col.maxCoeff() - col.minCoeff());
      top = std::max(top, current[e]);
    }
    for (std::size_t e = 0; e < ne; ++e) {
      change = std::max(change, previous[e] < 0 ? 1.0 : std::abs(current[e] - previous[e]));
    }
    result.cycle_change = top > 0 ? change / top : 0.0;
    if (c > 0 && result.cycle_change < options.cycle_tolerance) break;
    previous = current;
    if (c == options.max_cycles - 1) result.converged = false;
  }
}

/// A fixed duration: the peaks and half-ranges of the whole run from the refined extremes; the
/// means of the last whole working cycle (without a cycle: of the whole run).
void whole_run_half_ranges(Sampling& s, bool event_only, Eigen::VectorXd& half_range,
                           Eigen::VectorXd& means) {
  const std::size_t ne = s.ne, nd = s.nd;
  // Peaks of the whole run from the refined extremes (the samples alone miss up to
  // 1 − cos(π/16) of a fast mode's peak at 32 samples per period).
  for (std::size_t e = 0; e < ne; ++e) {
    double& p = s.peak[static_cast<std::size_t>(s.model.elements[e].shaft)];
    p = std::max({p, s.extremes.high(e), -s.extremes.low(e)});
  }
  for (std::size_t j = 0; j < s.nt; ++j) {
    const std::size_t i = ne + 2 * nd + j;
    s.peak_transmitted[j] =
        std::max({s.peak_transmitted[j], s.extremes.high(i), -s.extremes.low(i)});
  }
  // A fixed duration (events, a start from rest): the half-ranges of the whole run; the means
  // of the last whole working cycle (without a cycle: of the whole run).
  for (std::size_t i = 0; i < s.nsig; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    half_range[ii] = s.extremes.half_range(i);
    means[ii] = event_only ? s.extremes.mean(i) : s.samples.col(ii).mean();
  }
}

/// Steady state: the harmonics of the last cycle's samples (DFT), then the phase-correct
/// synthesis of their extremes.
void cycle_half_ranges(const Eigen::MatrixXd& samples, double revolutions,
                       Eigen::VectorXd& half_range, Eigen::VectorXd& means) {
  const int ns = kSteadySamples;
  // Harmonics of the last cycle (DFT), then the phase-correct synthesis of their extremes.
  const int top_harmonic = ns / 2 - 1;
  std::vector<double> orders;
  for (int h = 1; h <= top_harmonic; ++h) orders.push_back(h / revolutions);
  // X̂_h = (2/N) Σ_k x_k e^{−2πihk/N}, real and imaginary parts by two real products (the
  // samples are real: a complex product would cost twice as much).
  Eigen::MatrixXd cosine(top_harmonic, ns), sine(top_harmonic, ns);
  for (int h = 1; h <= top_harmonic; ++h) {
    for (int k = 0; k < ns; ++k) {
      const Complex b = std::polar(2.0 / ns, -2.0 * units::kPi * h * k / ns);
      cosine(h - 1, k) = b.real();
      sine(h - 1, k) = b.imag();
    }
  }
  Eigen::MatrixXcd amplitudes(top_harmonic, samples.cols());
  amplitudes.real().noalias() = cosine * samples;
  amplitudes.imag().noalias() = sine * samples;
  means = samples.colwise().mean();
  const Synthesis synthesis(orders, revolutions);
  Eigen::MatrixXd work;
  synthesis.half_ranges(amplitudes, half_range, work);
}

/// Shafts (largest half-range over their elements, its mean, stress, transmitted torque and
/// peaks) and discs (amplitude, cyclic irregularity) of the result.
void fill_result(const Sampling& s, const Eigen::VectorXd& half_range, const Eigen::VectorXd& means,
                 SimulateResult& result) {
  const Model& model = s.model;
  const std::size_t ne = s.ne, nd = s.nd;
  const std::vector<double> inverse_modulus = element_stress_factors(model);
  result.shafts.resize(model.shafts.size());
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    if (model.shafts[i].has_geometry()) result.shafts[i].stress = 0;
  }
  std::vector<double> best(model.shafts.size(), -1.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const models::Element& el = model.elements[e];
    ShaftSteady& sh = result.shafts[static_cast<std::size_t>(el.shaft)];
    const double hr = half_range[static_cast<Eigen::Index>(e)];
    if (hr > best[static_cast<std::size_t>(el.shaft)]) {
      best[static_cast<std::size_t>(el.shaft)] = hr;
      sh.vibratory_torque = hr;
      sh.mean_torque = means[static_cast<Eigen::Index>(e)];
    }
    if (sh.stress >= 0) sh.stress = std::max(sh.stress, hr * inverse_modulus[e]);
  }
  result.discs.resize(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    const double mean_speed = std::abs(model.stations[d].speed_factor) * s.speed;
    result.discs[d].amplitude = half_range[static_cast<Eigen::Index>(ne + d)];
    // (ω_max − ω_min)/ω_mean: undefined without rotation (an event-only run at rest).
    result.discs[d].cyclic_irregularity =
        mean_speed > 0 ? 2.0 * half_range[static_cast<Eigen::Index>(ne + nd + d)] / mean_speed
                       : std::numeric_limits<double>::quiet_NaN();
  }
  const std::vector<int>& transmitted_shafts = s.system.transmitted_shafts();
  for (std::size_t j = 0; j < s.nt; ++j) {
    ShaftSteady& sh = result.shafts[static_cast<std::size_t>(transmitted_shafts[j])];
    sh.transmitted_torque = half_range[static_cast<Eigen::Index>(ne + 2 * nd + j)];
    if (s.fixed || s.history) sh.peak_transmitted_torque = s.peak_transmitted[j];
  }
  if (s.fixed || s.history) {
    for (std::size_t i = 0; i < model.shafts.size(); ++i) result.shafts[i].peak_torque = s.peak[i];
  }
  if (s.transients) {
    for (std::size_t i = 0; i < model.shafts.size(); ++i) {
      result.shafts[i].peak_time = s.peak_time[i];
      result.shafts[i].peak_sign = s.peak_sign[i];
    }
    for (std::size_t j = 0; j < s.nt; ++j) {
      result.shafts[static_cast<std::size_t>(transmitted_shafts[j])].peak_transmitted_time =
          s.peak_transmitted_time[j];
    }
    result.governor = s.governor;
    if (result.governor) result.governor->initial_torque = s.system_initial_torque;
    result.clutches = s.clutches;
    for (std::size_t i = 0; i < s.ice_peak.size(); ++i) {
      result.ice.push_back(IceHistory{
          s.ice_peak[i],
          s.transient_samples > 0 ? s.ice_sum[i] / static_cast<double>(s.transient_samples) : 0.0});
    }
  }
}

}  // namespace

namespace {
/// A line driven by events only (no engine, no excitations) has no working cycle and may stand
/// still.
bool driven_by_events_only(const Model& model, const TimeDomainOptions& td) {
  return !model.engine && model.excitations.empty() &&
         (!model.events.empty() || (td.ice && !model.ice.empty()) ||
          (td.clutches && !model.clutches.empty()));
}
}  // namespace

std::optional<OptionProblem> SimulateOptions::validate(const Model& model) const {
  if (auto p = time_domain.validate(model)) return nested_option_problem("time_domain", *p);
  const bool event_only = driven_by_events_only(model, time_domain);
  if (event_only ? !(speed >= 0) : !(speed > 0) || !std::isfinite(speed)) {
    return OptionProblem{"speed",
                         event_only ? "a speed >= 0 rpm" : "a speed > 0 rpm",
                         fmt::format("{:g}", units::rad_per_s_to_rpm(speed)),
                         {}};
  }
  if (!(duration >= 0) || !std::isfinite(duration))
    return OptionProblem{"duration", "a duration >= 0 s", fmt::format("{:g} s", duration), {}};
  if (event_only && duration <= 0)
    return OptionProblem{
        "duration",
        "a duration (the scenario is driven by \"events\", \"ice\" or \"clutches\" only)",
        "none",
        {}};
  // Without engine and excitations run_setup names the missing drive (run_simulate).
  if (!event_only && (model.engine || !model.excitations.empty()) && duration > 0) {
    const RunSetup setup = run_setup(model, speed, time_domain.max_engine_order, "simulate");
    const double cycle_time = 2.0 * units::kPi * setup.revolutions / speed;
    if (duration < cycle_time) {
      return OptionProblem{"duration",
                           fmt::format("at least one working cycle ({:.6g} s at {:.6g} rpm)",
                                       cycle_time, units::rad_per_s_to_rpm(speed)),
                           fmt::format("{:g} s", duration),
                           {}};
    }
  }
  if (!model.events.empty() && duration <= 0) {
    return OptionProblem{"duration",
                         "a duration (the scenario has \"events\": the response is not periodic)",
                         "none",
                         {}};
  }
  if (time_domain.ice && !model.ice.empty()) {
    if (duration <= 0) {
      return OptionProblem{"duration",
                           "a duration (the scenario has \"ice\": the response is not periodic)",
                           "none",
                           {}};
    }
    if (!(speed > 0)) {
      return OptionProblem{"speed",
                           "a speed > 0 rpm (the ice impacts follow the propeller's rotation)",
                           fmt::format("{:g}", units::rad_per_s_to_rpm(speed)),
                           {}};
    }
  }
  if (!(cycle_tolerance > 0))
    return OptionProblem{
        "cycle_tolerance", "a relative tolerance > 0", fmt::format("{:g}", cycle_tolerance), {}};
  if (max_cycles < 2)
    return OptionProblem{"max_cycles", "at least 2 cycles", fmt::format("{}", max_cycles), {}};
  return std::nullopt;
}

SimulateResult run_simulate(const Model& model, const SimulateOptions& options) {
  if (auto p = options.validate(model)) throw OptionError("SimulateOptions", *p);
  const double speed = options.speed;
  // Clutches slip and stick in runs with a duration; the periodic steady state has them engaged
  // (their shafts, as the frequency domain; docs/time-domain.md "Clutch").
  TimeDomainOptions td = options.time_domain;
  if (!(options.duration > 0)) td.clutches = false;
  // A line driven by events only (no engine, no excitations) has no working cycle and may stand
  // still: the duration is sampled at kEventSamplesPerPeriod per period of the highest natural
  // frequency (a bound), and the system's highest frequency is that bound.
  const bool event_only = driven_by_events_only(model, options.time_domain);
  const RunSetup setup =
      event_only ? RunSetup{}
                 : run_setup(model, speed, options.time_domain.max_engine_order, "simulate");
  const double cycle_time = event_only ? 0.0 : 2.0 * units::kPi * setup.revolutions / speed;
  const bool history = !model.events.empty() || options.csv != nullptr ||
                       (options.time_domain.ice && !model.ice.empty());
  double max_frequency = event_only ? highest_frequency_bound(model) : setup.max_order * speed;
  for (const models::EventSpec& ev : model.events) {
    // A short circuit's torque has harmonics of the grid frequency (2ω and, line-to-line,
    // higher): sample and resolve up to kShortCircuitHarmonics·ω (docs/time-domain.md).
    if (ev.short_circuit)
      max_frequency =
          std::max(max_frequency, kShortCircuitHarmonics * ev.short_circuit->electrical_frequency);
  }
  const SpeedProfile profile{speed, 0.0};
  ShaftLineSystem system(model, td, profile, max_frequency);
  std::vector<double> y0, scale;
  system.steady_state(y0, scale);
  if (options.initial == InitialState::kRest) {
    std::fill(y0.begin(), y0.end(), 0.0);
    system.transient_initial_state(y0, scale);  // the governor's balance, the ice angles
  }
  if (options.initial == InitialState::kScenario) system.initial_state(y0, scale);
  integrators::Integrator integrator(system, 0.0, y0,
                                     integrator_options(system, options.time_domain, scale));

  const bool fixed = options.duration > 0;
  Sampling sampling(model, system, integrator, speed, fixed, history, y0.size());
  if (system.has_governor()) {
    std::vector<double> start(2 + system.ice_count());
    system.transient_outputs(0.0, y0.data(), start);
    sampling.system_initial_torque = start[0];
  }
  sampling.start_csv(options.csv);
  SimulateResult result;
  result.speed = speed;
  result.revolutions_per_cycle = setup.revolutions;
  if (fixed) {
    sample_duration(sampling, options, event_only, cycle_time, max_frequency, result);
  } else {
    sample_until_steady(sampling, options, cycle_time, result);
  }
  if (fixed) result.duration = options.duration;

  Eigen::VectorXd half_range(static_cast<Eigen::Index>(sampling.nsig)), means(half_range.size());
  if (fixed) {
    whole_run_half_ranges(sampling, event_only, half_range, means);
  } else {
    cycle_half_ranges(sampling.samples, setup.revolutions, half_range, means);
  }
  fill_result(sampling, half_range, means, result);
  result.solver = statistics(integrator, system, options.time_domain);
  return result;
}

}  // namespace torsim::engine
