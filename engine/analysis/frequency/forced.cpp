#include "engine/analysis/frequency/forced.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <exception>
#include <functional>
#include <limits>
#include <optional>
#include <thread>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "engine/analysis/frequency/dynamic_solver.hpp"
#include "engine/analysis/frequency/element_refinement.hpp"
#include "engine/analysis/frequency/forced_scan.hpp"
#include "engine/analysis/frequency/mesh_torques.hpp"
#include "engine/analysis/frequency/speed_response.hpp"
#include "engine/analysis/frequency/synthesis.hpp"
#include "engine/analysis/frequency/transfer_matrix.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/coupling_tables.hpp"
#include "models/section_stress.hpp"

namespace torsim::engine {

using models::Model;

namespace {

/// Below this many speeds per thread, starting a thread costs more than it saves.
constexpr Eigen::Index kMinSpeedsPerThread = 32;
/// Speeds handed to a scan thread at a time (scan_speeds).
constexpr Eigen::Index kSpeedBlock = 8;

/// The next block of speeds [first, last) of a scan thread; empty when none is left.
using NextBlock = std::function<std::pair<Eigen::Index, Eigen::Index>()>;
/// One scan thread: computes the blocks `next` gives, keeping in `current` the speed being
/// computed (for the error).
using ScanThread = std::function<void(const NextBlock& next, Eigen::Index& current)>;

/// Speeds are independent: blocks of kSpeedBlock speeds are handed out in increasing order to
/// `threads` workers as they become free (so a core shared with other work slows only its own
/// blocks), each with its own solver and synthesis scratch, writing only its own speeds'
/// entries of the result. The result does not depend on the number of threads; an error is the
/// one at the lowest speed (every block below it was handed out earlier and ran, or failed
/// lower). \param threads as ForcedOptions::threads.
void scan_speeds(Eigen::Index nv, int threads_wanted, const ScanThread& scan) {
  const int threads = static_cast<int>(std::clamp<Eigen::Index>(
      threads_wanted > 0 ? threads_wanted : std::thread::hardware_concurrency(), 1,
      std::max<Eigen::Index>(1, nv / kMinSpeedsPerThread)));
  if (threads == 1) {
    bool given = false;
    const NextBlock all = [&] {
      const Eigen::Index last = given ? 0 : nv;
      given = true;
      return std::pair<Eigen::Index, Eigen::Index>(0, last);
    };
    Eigen::Index current = 0;
    scan(all, current);
    return;
  }
  std::atomic<Eigen::Index> next_block{0};
  const NextBlock block = [&] {
    const Eigen::Index first = std::min(nv, kSpeedBlock * next_block.fetch_add(1));
    return std::pair<Eigen::Index, Eigen::Index>(first, std::min(nv, first + kSpeedBlock));
  };
  // Per worker: the speed of its error (if any) and the error.
  std::vector<std::pair<Eigen::Index, std::exception_ptr>> errors(static_cast<std::size_t>(threads),
                                                                  {nv, nullptr});
  const auto worker = [&](int t) {
    Eigen::Index current = 0;
    try {
      scan(block, current);
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = {current, std::current_exception()};
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
    worker(0);  // the calling thread is worker 0
  }
  const auto lowest = std::min_element(
      errors.begin(), errors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (lowest->second) std::rethrow_exception(lowest->second);
}

/// What compute_forced finds once and every scan thread reads.
struct ScanPlan {
  const Model& model;
  const ForcedOptions& options;
  const LoadFunction& loads;
  const Synthesis& synthesis;
  /// Stress factor per element: max 1/W_p over the sections it spans
  /// (models/section_stress.hpp).
  std::vector<double> inverse_modulus;
  std::vector<std::vector<Eigen::Index>> shaft_elements;  ///< shaft_element_groups()
  std::vector<Eigen::Index> damped;                       ///< transmitted_torque_elements()
  MeshTorques meshes;
  /// The shaft tree of ForcedMethod::kTmm (engine/analysis/frequency/transfer_matrix.hpp);
  /// empty for the matrix method.
  std::optional<TransferMatrixTree> transfer;
};

/// One scan thread's state: its synthesis (scratch buffers), solver and buffers; compute()
/// runs the steps of one speed.
class ScanWorker {
 public:
  explicit ScanWorker(const ScanPlan& plan)
      : plan_(plan),
        synthesis_(plan.synthesis),
        solve_(plan.model, static_cast<Eigen::Index>(plan.options.orders.size()),
               plan.transfer ? &*plan.transfer : nullptr),
        a_(plan.model, static_cast<Eigen::Index>(plan.options.orders.size())),
        refinement_(plan.model, synthesis_, plan.shaft_elements, plan.inverse_modulus),
        transmitted_(plan.model, plan.damped,
                     static_cast<Eigen::Index>(plan.options.orders.size())) {}

  /// The entries of speed v of r.
  void compute(Eigen::Index v, ForcedResult& r) {
    const ForcedOptions& options = plan_.options;
    a_.v = v;
    a_.speed = options.speeds[static_cast<std::size_t>(v)];
    for (Eigen::Index k = 0; k < a_.no; ++k) {
      a_.omegas[k] = options.orders[static_cast<std::size_t>(k)] * a_.speed;
      a_.half_omega[k] = 0.5 * a_.omegas[k];
      a_.half_omega2[k] = a_.half_omega[k] * a_.omegas[k];
    }
    if (a_.coupling_shaft.empty()) {
      solve_.solve(options.orders, plan_.loads, a_, r);
    } else {
      solve_with_couplings(r);
    }
    element_and_disc_signals(plan_.model, options.keep_orders, a_, r);
    if (options.keep_disc_phasors) disc_phasors(a_, r);
    plan_.meshes.compute(a_, options.keep_orders, r);
    refinement_.compute(a_);
    transmitted_.compute(synthesis_, a_, options.keep_orders, r);
    assemble_speed(plan_.model, options, plan_.inverse_modulus, a_, r);
  }

 private:
  /// The catalogue couplings at temperatures `temperature_` (per coupling, [K]) into a_: k and
  /// η·k of every order's frequency f = ω_q/2π (models/coupling_tables.hpp coupling_state).
  void set_coupling_orders() {
    const models::Model& model = plan_.model;
    for (std::size_t c = 0; c < a_.coupling_shaft.size(); ++c) {
      const models::ShaftData& sd = model.shafts[static_cast<std::size_t>(a_.coupling_shaft[c])];
      const models::Element& el = model.elements[static_cast<std::size_t>(a_.coupling_element[c])];
      const auto ci = static_cast<Eigen::Index>(c);
      for (Eigen::Index k = 0; k < a_.no; ++k) {
        const models::CouplingState st = models::coupling_state(
            *sd.coupling, units::rad_per_s_to_hz(a_.omegas[k]), temperature_[c]);
        a_.coupling_k(k, ci) = st.stiffness;
        a_.coupling_h(k, ci) = st.loss_factor * st.stiffness;
        a_.coupling_dk(k, ci) = st.stiffness - el.k;
        a_.coupling_dh(k, ci) = st.loss_factor * st.stiffness - el.eta * el.k;
      }
    }
  }

  /// The solve of a speed with catalogue couplings: each order at its own k(f), η(f); with
  /// thermal data, the thermal iteration (kThermalTolerance, ForcedResult::shafts temperature).
  void solve_with_couplings(ForcedResult& r) {
    const models::Model& model = plan_.model;
    const std::size_t nc = a_.coupling_shaft.size();
    temperature_.resize(nc);
    search_.assign(nc, RootSearch{});
    for (std::size_t c = 0; c < nc; ++c) {
      const models::CouplingData& cd =
          *model.shafts[static_cast<std::size_t>(a_.coupling_shaft[c])].coupling;
      temperature_[c] = models::nominal_temperature(cd);
      if (cd.thermal_dependent())
        search_[c].lo = search_[c].ambient = cd.thermal->ambient_temperature;
    }
    for (int iteration = 1;; ++iteration) {
      set_coupling_orders();
      solve_.solve(plan_.options.orders, plan_.loads, a_, r);
      // The damping power of each thermal coupling (element_damping_power, as the shaft's
      // dissipated_power) and the temperature it sets, T = T_amb + R_th·P.
      double residual = 0.0;
      next_.resize(nc);
      for (std::size_t c = 0; c < nc; ++c) {
        const models::ShaftData& sd = model.shafts[static_cast<std::size_t>(a_.coupling_shaft[c])];
        next_[c] = temperature_[c];
        if (!sd.coupling->thermal_dependent()) continue;
        const models::Element& el =
            model.elements[static_cast<std::size_t>(a_.coupling_element[c])];
        double power = 0.0;
        for (Eigen::Index k = 0; k < a_.no; ++k) {
          const std::complex<double> twist =
              a_.angle(el.a, k) - (el.b == models::kGround ? 0.0 : a_.angle(el.b, k));
          power += element_damping_power(a_.half_omega[k], a_.half_omega2[k], el.c,
                                         a_.coupling_h(k, static_cast<Eigen::Index>(c)),
                                         std::norm(twist));
        }
        next_[c] =
            sd.coupling->thermal->ambient_temperature + sd.coupling->thermal->resistance * power;
        residual = std::max(residual, std::abs(next_[c] - temperature_[c]));
      }
      if (residual < kThermalTolerance) {
        for (std::size_t c = 0; c < nc; ++c) {
          ShaftResponse& s = r.shafts[static_cast<std::size_t>(a_.coupling_shaft[c])];
          if (s.temperature.size() == 0) continue;
          s.temperature[a_.v] = next_[c];
          s.thermal_iterations[a_.v] = iteration;
        }
        return;
      }
      if (iteration == kThermalMaxIterations) {
        std::size_t worst = 0;
        for (std::size_t c = 0; c < nc; ++c)
          if (std::abs(next_[c] - temperature_[c]) > std::abs(next_[worst] - temperature_[worst]))
            worst = c;
        throw NumericalError(fmt::format(
            "forced: the thermal iteration of coupling \"{}\" did not converge at {:.6g} rpm: "
            "after {} solves its temperature still changes by {:.3g} K (tolerance {:g} K; "
            "T = {:.6g} °C, T_amb + R_th·P = {:.6g} °C)",
            model.shafts[static_cast<std::size_t>(a_.coupling_shaft[worst])].id,
            units::rad_per_s_to_rpm(a_.speed), iteration,
            std::abs(next_[worst] - temperature_[worst]), kThermalTolerance,
            temperature_[worst] - units::kCelsiusToKelvin, next_[worst] - units::kCelsiusToKelvin));
      }
      // The largest and second largest temperature change of the last update: the other
      // couplings' largest for each coupling. A bracket found while others moved by more than
      // the tolerance is not one of the function r has now.
      double largest = 0, second = 0;
      for (std::size_t c = 0; c < nc; ++c) {
        const double d = std::abs(search_[c].change);
        if (d > largest) {
          second = largest;
          largest = d;
        } else {
          second = std::max(second, d);
        }
      }
      for (std::size_t c = 0; c < nc; ++c) {
        if (!model.shafts[static_cast<std::size_t>(a_.coupling_shaft[c])]
                 .coupling->thermal_dependent()) {
          continue;
        }
        const double others = std::abs(search_[c].change) == largest ? second : largest;
        const double t = search_[c].next(temperature_[c], next_[c] - temperature_[c],
                                         others > kThermalTolerance);
        search_[c].change = t - temperature_[c];
        temperature_[c] = t;
      }
    }
  }

  /// The root search of one thermal coupling's r(T) = T_amb + R_th·P(T) − T (forced.hpp,
  /// kThermalTolerance): the others' temperatures are held at their current values.
  struct RootSearch {
    /// [K]: a bracket this narrow without |r| < kThermalTolerance holds no root of today's r.
    static constexpr double kCollapsedBracket = 1e-6 * kThermalTolerance;
    double ambient = 0;  ///< T_amb [K]: r(T) ≥ T_amb − T, so every root lies above it
    double lo = 0;  ///< the largest iterate with r ≥ 0 (T_amb at first, where r = R_th·P ≥ 0)
    double hi = std::numeric_limits<double>::infinity();  ///< the smallest iterate with r < 0
    double t_last = 0, r_last = 0;                        ///< the previous iterate
    bool has_last = false;
    /// hi − lo after the previous two iterates.
    double width_before_last = std::numeric_limits<double>::infinity();
    double width_last = std::numeric_limits<double>::infinity();

    double change = 0;  ///< of the temperature in the last update [K]

    /// The next temperature after the iterate (t, r); `others_moved`: the other couplings'
    /// temperatures changed by more than kThermalTolerance since the last iterate.
    double next(double t, double r, bool others_moved) {
      // The bracket from iterates of another function r (the others' temperatures moved), or
      // closed to below any tolerance without a root (the same): start one at t.
      if (others_moved || hi - lo < kCollapsedBracket) {
        lo = ambient;
        hi = std::numeric_limits<double>::infinity();
        width_before_last = width_last = std::numeric_limits<double>::infinity();
      }
      if (r >= 0) {
        lo = std::max(lo, t);
      } else {
        hi = std::min(hi, t);
      }
      if (!(lo < hi)) {  // t on the wrong side of the bracket: r changed all the same
        lo = r >= 0 ? std::max(ambient, t) : ambient;
        hi = r >= 0 ? std::numeric_limits<double>::infinity() : t;
        width_before_last = width_last = std::numeric_limits<double>::infinity();
      }
      double step = t + r;  // the plain step T ← T_amb + R_th·P(T)
      if (has_last && t != t_last && (r - r_last) / (t - t_last) < 0) {
        step = t - r * (t - t_last) / (r - r_last);  // secant through the last two iterates
      }
      // Bisection when the step leaves the bracket or the bracket has not halved in two steps
      // (secant steps that keep landing at one end; Dekker's safeguard).
      const double width = hi - lo;
      if (!(step >= lo && step <= hi) || width > 0.5 * width_before_last) {
        if (std::isfinite(width)) {
          step = 0.5 * (lo + hi);
        } else {
          step = std::max(step, t + r);  // hi unknown, so r ≥ 0: upwards
        }
      }
      width_before_last = width_last;
      width_last = width;
      t_last = t;
      r_last = r;
      has_last = true;
      return step;
    }
  };

  const ScanPlan& plan_;
  std::vector<double> temperature_, next_;
  std::vector<RootSearch> search_;
  const Synthesis synthesis_;  // its scratch buffers are per thread
  SpeedSolve solve_;
  SpeedAmplitudes a_;
  ElementRefinement refinement_;
  TransmittedTorques transmitted_;
};

}  // namespace

bool reports_transmitted_torque(const Model& model, std::size_t shaft,
                                const std::set<std::string>& limited_couplings) {
  const models::ShaftData& sd = model.shafts[shaft];
  if (sd.element_count != 1) return false;
  const models::Element& el = model.elements[static_cast<std::size_t>(sd.first_element)];
  return (el.c > 0 || el.eta > 0) && (el.k == 0 || limited_couplings.count(sd.id) > 0);
}

ForcedResult compute_forced(const Model& model, const ForcedOptions& options,
                            const LoadFunction& loads) {
  TORSIM_ASSERT(!options.orders.empty());
  std::optional<TransferMatrixTree> transfer;
  if (options.method == ForcedMethod::kTmm) {
    if (std::optional<InputError> why =
            transfer_matrix_rejection(model, "use the matrix method (ForcedMethod::kMatrix)")) {
      throw *why;
    }
    transfer.emplace(model);
  }
  const Synthesis synthesis(options.orders, options.revolutions_per_cycle);
  const ScanPlan plan{model,
                      options,
                      loads,
                      synthesis,
                      element_stress_factors(model),
                      shaft_element_groups(model),
                      transmitted_torque_elements(model, options.limited_couplings),
                      MeshTorques(model),
                      std::move(transfer)};
  ForcedResult r = zero_forced_result(model, options, synthesis, plan.damped);
  scan_speeds(static_cast<Eigen::Index>(options.speeds.size()), options.threads,
              [&](const NextBlock& next, Eigen::Index& current) {
                ScanWorker worker(plan);
                for (auto [first, last] = next(); first < last; std::tie(first, last) = next()) {
                  for (Eigen::Index v = first; v < last; ++v) {
                    current = v;
                    worker.compute(v, r);
                  }
                }
              });
  return r;
}

}  // namespace torsim::engine
