/// \file
/// Set-up of the shaft line system (shaft_line_system_impl.hpp): regularised and reduced
/// matrices, loss factors, rigid-body mode, excitation sources, nonlinear shafts, events,
/// governor, and the precomputed output maps.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <Eigen/LU>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/analysis/frequency/forced.hpp"
#include "engine/analysis/modes/modes.hpp"
#include "engine/analysis/time/craig_bampton.hpp"
#include "engine/analysis/time/run_common.hpp"
#include "engine/analysis/time/shaft_line_system_impl.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/coupling_tables.hpp"
#include "models/model_tree.hpp"

namespace torsim::engine {

using Complex = std::complex<double>;
using models::Model;

namespace {

/// Samples per working cycle for the mean gas torque of a trace (trapezoidal rule on the
/// periodic curve; the interpolated trace is piecewise smooth, so the error is O(h²) ≈ 1e-8).
constexpr int kMeanSamples = 8192;
/// Largest regularising inertia of a zero-inertia coordinate, relative to the smallest inertia of
/// the line: its inertia torque then errs a neighbour's by at most this share.
constexpr double kRegularisationInertia = 1e-6;
/// A zero-inertia coordinate's K_dd exceeds the sum of its couplings by more than this
/// fraction of K_dd only when a spring holds it to ground (rounding of the assembly: ~1e-16).
constexpr double kGroundSpringFraction = 1e-9;
/// Shift μ of K + μM for the static twist of free-free lines, relative to the largest K_dd/M_dd:
/// it only moves the (unloaded) rigid-body component; the elastic part is off by μ/ω_r².
constexpr double kStaticShift = 1e-12;

}  // namespace

/// The time domain's representation of catalogue couplings (models/coupling_tables.hpp;
/// docs/time-domain.md "Catalogue couplings"): constant k and η per coupling (the hysteretic η
/// then enters through the loss-factor model as every η does).
///  - At constant speed (`simulate`): k and η of the frequency of the coupling's largest order
///    at that speed and of its temperature there, both from the forced response at that speed
///    (run_forced, with the thermal iteration): the order that dominates the coupling's twist
///    is exact, the others see its stiffness.
///  - Through a run-up: k and η at the natural frequency (iterated, compute_modes) of the
///    elastic mode with the largest share of its strain energy in that coupling, at ambient
///    temperature (the resonance passage is what a run-up shows).
/// Null when the model has no catalogue coupling.
static std::unique_ptr<const Model> time_domain_coupling_model(const Model& m,
                                                               const TimeDomainOptions& o,
                                                               const SpeedProfile& p) {
  bool any = false;
  for (const models::ShaftData& sd : m.shafts) any = any || sd.coupling.has_value();
  if (!any) return nullptr;
  std::vector<std::pair<int, models::CouplingState>> states;
  if (p.acceleration == 0.0) {
    ForcedScanOptions fo;
    fo.threads = 1;
    fo.max_engine_order = o.max_engine_order;
    const ForcedResult r = run_forced(m, {p.initial_speed}, fo);
    for (std::size_t s = 0; s < m.shafts.size(); ++s) {
      const models::ShaftData& sd = m.shafts[s];
      if (!sd.coupling) continue;
      const ShaftResponse& sr = r.shafts[s];
      Eigen::Index k = 0;
      if (sr.order_torque.cols() > 0) sr.order_torque.row(0).maxCoeff(&k);
      const double f =
          units::rad_per_s_to_hz(r.orders[static_cast<std::size_t>(k)] * p.initial_speed);
      const double t =
          sr.temperature.size() > 0 ? sr.temperature[0] : models::nominal_temperature(*sd.coupling);
      states.emplace_back(static_cast<int>(s), models::coupling_state(*sd.coupling, f, t));
    }
    return std::make_unique<const Model>(models::with_coupling_states(m, states));
  }
  const ModesResult modes = compute_modes(m, {});
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    const models::ShaftData& sd = m.shafts[s];
    if (!sd.coupling) continue;
    const models::Element& el = m.elements[static_cast<std::size_t>(sd.first_element)];
    double best = -1, frequency = models::kCouplingReferenceFrequency;
    for (const Mode& mode : modes.modes) {
      if (mode.rigid_body) continue;
      // Strain energy share in this coupling: k(Δφ)² over Σ_e k_e(Δφ_e)² (½φᵀKφ).
      double total = 0, own = 0;
      for (const models::Element& e : m.elements) {
        const double d = mode.shape[e.a] - (e.b == models::kGround ? 0.0 : mode.shape[e.b]);
        total += e.k * d * d;
        if (&e == &el) own = e.k * d * d;
      }
      const double share = total > 0 ? own / total : 0.0;
      if (share > best) {
        best = share;
        frequency = units::rad_per_s_to_hz(mode.omega);
      }
    }
    states.emplace_back(
        static_cast<int>(s),
        models::coupling_state(*sd.coupling, frequency, models::nominal_temperature(*sd.coupling)));
  }
  return std::make_unique<const Model>(models::with_coupling_states(m, states));
}

ShaftLineSystem::Impl::Impl(const Model& m_given, const TimeDomainOptions& o, const SpeedProfile& p,
                            double max_frequency)
    : coupling_model(time_domain_coupling_model(m_given, o, p)),
      model(coupling_model ? *coupling_model : m_given),
      options(o),
      profile(p),
      n(m_given.dof_count) {
  const Model& m = model;
  // Loss factors (2): the modal representation, or c_eq = η·k/ω_eq with
  // --hysteretic-frequency-hz; its element-local part goes into C, the rank-r part below.
  loss = compute_loss_factor_model(m, max_frequency, o.hysteretic_frequency);
  omega_eq = loss.equivalent_frequency;
  Eigen::SparseMatrix<double> mass = regularised_mass(max_frequency);
  // Absolute dampers with the load-line propeller damping at the initial prescribed speed Ω₀
  // (models/load_line.hpp); a run-up follows Ω(t) in the right-hand side (propeller_runup).
  Eigen::SparseMatrix<double> damping = m.damping_at(p.initial_speed);
  if (loss.kind != LossFactorModel::Kind::kNone) damping += loss.local_damping;
  Eigen::SparseMatrix<double> stiffness = m.stiffness;
  const bool dense = m.has_modal_damping();
  if (!dense) {
    tree = models::tree_structure(m, models::TreePattern::kDamped);
  }
  if (tree && o.fe_reduction && o.solver != TimeSolver::kBand) {
    fe_cutoff = o.fe_cutoff_ratio * max_frequency;
    cb = craig_bampton(m, mass, damping, stiffness, fe_cutoff);
    if (cb) reduce(mass, damping, stiffness);
  }
  q.setZero(n);
  v.setZero(n);
  f.setZero(n);
  w.setZero(n);
  r.setZero(n);
  set_up_matrices(mass, damping, stiffness);
  if (loss.rank() > 0) {
    lr_u = cb ? Eigen::MatrixXd(cb->transform.transpose() * loss.basis) : loss.basis;
    lr_c = loss.damping;
    lr_k = loss.stiffness;
    lr_a.setZero(rank());
    lr_b.setZero(rank());
  }
  set_up_rigid_body_mode();
  set_up_excitation();
  set_up_nonlinear_and_events();
  set_up_transients();
  set_up_governor();
  if (rank() > 0) set_up_loss_factor_statics();
  set_up_transmitted();
  set_up_outputs();
  if (cb) output_rate.assign(static_cast<std::size_t>(nt()), 0.0);
}

/// The model's mass matrix with the regularising inertia of every zero-inertia coordinate.
Eigen::SparseMatrix<double> ShaftLineSystem::Impl::regularised_mass(double max_frequency) const {
  const Model& m = model;
  Eigen::SparseMatrix<double> mass = m.mass;
  // Zero-inertia coordinates: regularising inertia ε_d = k_soft/Ω_reg², k_soft the softest
  // spring at d (a coupling |K_dj|, or what K_dd has to ground). Its inertia torque then errs
  // the torque of that spring by ε_d·ω²/k_soft ≤ (ω/Ω_reg)² = 1e-6; with K_dd in its place the
  // error was (K_dd/k_soft)·(ω/Ω_reg)², 0.34 % for a hub between 4e7 and 2.7e4 N·m/rad
  // (found by tests/crosscheck/test_crosscheck.cpp; docs/time-domain.md).
  const double omega_reg = kRegularisationRatio * max_frequency;
  // ... and at most kRegularisationInertia × the smallest inertia of the line: the hub's
  // inertia torque ε_d·θ̈_d is a share ε_d/J of the torque that accelerates a neighbour of
  // inertia J, which the spring bound alone does not limit (a hub between two stiff springs
  // moves with its neighbours: 0.3 % with ε_d = 1.3e-3 next to 0.46 kg·m², docs/testing.md).
  double smallest_inertia = std::numeric_limits<double>::infinity();
  for (int d = 0; d < m.dof_count; ++d) {
    const double j = m.mass.coeff(d, d);
    if (j > 0) smallest_inertia = std::min(smallest_inertia, j);
  }
  for (int d : m.massless_dofs) {
    const double kdd = m.stiffness.coeff(d, d);
    double soft = kdd, coupled = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(m.stiffness, d); it; ++it) {
      if (it.row() == d || it.value() == 0) continue;
      soft = std::min(soft, std::abs(it.value()));
      coupled += std::abs(it.value());
    }
    const double to_ground = kdd - coupled;
    if (to_ground > kGroundSpringFraction * kdd) soft = std::min(soft, to_ground);
    mass.coeffRef(d, d) =
        std::min(soft / (omega_reg * omega_reg), kRegularisationInertia * smallest_inertia);
  }
  return mass;
}

/// The matrices in tree form (diagonals, couplings to the parent and to the second coordinate,
/// the mass factor) or dense (with the modal damping matrix; the mass's Cholesky factor).
void ShaftLineSystem::Impl::set_up_matrices(const Eigen::SparseMatrix<double>& mass,
                                            const Eigen::SparseMatrix<double>& damping,
                                            const Eigen::SparseMatrix<double>& stiffness) {
  const Model& m = model;
  for (int d = 0; d < n; ++d) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(mass, d); it; ++it) {
      if (it.row() != d && it.value() != 0) lumped = false;
    }
  }
  if (tree) {
    parent.resize(static_cast<std::size_t>(n));
    for (int d = 0; d < n; ++d) {
      parent[static_cast<std::size_t>(d)] = tree->parent(d);
      if (tree->second(d) >= 0) attached.push_back(d);
    }
    md = tree->diagonal(mass);
    me = tree->to_parent(mass);
    mx = tree->to_second(mass);
    cd = tree->diagonal(damping);
    ce = tree->to_parent(damping);
    cx = tree->to_second(damping);
    kd = tree->diagonal(stiffness);
    ke = tree->to_parent(stiffness);
    kx = tree->to_second(stiffness);
    negative_md = -md;
    negative_me = -me;
    negative_mx = -mx;
    mass_ldl.emplace(*tree);
    newton_ldl.emplace(*tree);
    mass_ldl->factor(md, me, mx, 0.0);
    if (mass_ldl->replaced_zero_pivot()) {
      throw NumericalError("time domain: the mass matrix is singular");
    }
  } else {
    m_dense = Eigen::MatrixXd(mass);
    c_dense = Eigen::MatrixXd(damping);
    k_dense = Eigen::MatrixXd(stiffness);
    if (m.has_modal_damping()) {
      c_dense += compute_modal_damping_matrix(m, compute_modal_basis(m));  // as dynamic_solver.cpp
    }
    mass_llt.compute(m_dense);
    if (mass_llt.info() != Eigen::Success) {
      throw NumericalError("time domain: the mass matrix is not positive definite");
    }
  }
}

/// Replaces the model's matrices by TᵀAT of the CB reduction and the model's tree by the
/// reduced one (reduce_matrices); keeps the full model (cb reset) when that fails.
void ShaftLineSystem::Impl::reduce(Eigen::SparseMatrix<double>& mass,
                                   Eigen::SparseMatrix<double>& damping,
                                   Eigen::SparseMatrix<double>& stiffness) {
  std::optional<CbReducedMatrices> reduced = reduce_matrices(*cb, model, mass, damping, stiffness);
  if (!reduced) {
    cb.reset();
    return;
  }
  n = static_cast<int>(cb->transform.cols());
  tree = std::move(reduced->tree);
  mass = std::move(reduced->mass);
  damping = std::move(reduced->damping);
  stiffness = std::move(reduced->stiffness);
}

/// The rigid-body mode u, M·u and J_tot = uᵀMu.
void ShaftLineSystem::Impl::set_up_rigid_body_mode() {
  // Rigid-body mode: u_d = s_s/f_s for a station s on coordinate d.
  u.setZero(n);
  for (const models::Station& st : model.stations) {
    // Condensed inner nodes move with their shaft's ends (the constraint modes reproduce the
    // rigid rotation); the modal coordinates have no rigid-body part.
    if (cb && cb->index[static_cast<std::size_t>(st.dof)] < 0) continue;
    u[coordinate(st.dof)] = st.speed_factor / st.dof_factor;
  }
  mu.setZero(n);
  multiply_mass(u, mu);
  total_inertia = u.dot(mu);
}

/// The engine's throws and its gas torque tables (tangential harmonics or the trace's means),
/// and the generic excitations.
void ShaftLineSystem::Impl::set_up_excitation() {
  const Model& m = model;
  // Excitation sources.
  line.emplace(m);
  if (line->engine()) {
    const excitation::EngineExcitation& e = *line->engine();
    cylinder = &e.cylinder();
    has_trace = cylinder->has_trace();
    has_inertia_torque = m.engine->reciprocating_mass > 0;
    cycle_revolutions = cylinder->revolutions_per_cycle();
    for (int j = 0; j < e.cylinder_count(); ++j) {
      const auto js = static_cast<std::size_t>(j);
      const models::Station& st = m.stations[static_cast<std::size_t>(e.throw_discs()[js])];
      Throw t;
      t.dof = coordinate(st.dof);
      t.factor = st.dof_factor;
      t.speed = std::abs(e.speed_factors()[js]);
      t.sense = sign_of(e.speed_factors()[js]);
      t.firing = e.firing_angles()[js];
      t.misfire = std::find(e.scenario_misfire().begin(), e.scenario_misfire().end(), j + 1) !=
                  e.scenario_misfire().end();
      throws.push_back(t);
    }
    if (!has_trace) {
      set_up_harmonic_tables();
    } else {
      set_up_trace_means();
    }
  }
  for (const excitation::GenericExcitation& g : line->generic()) {
    const models::Station& st = m.stations[static_cast<std::size_t>(g.disc)];
    generic.push_back(Generic{coordinate(st.dof), st.dof_factor, g});
  }
}

/// Tangential harmonics of the gas torque per order, and the per-throw coefficients of the shared
/// recurrence (prescribed angles, one crank speed).
void ShaftLineSystem::Impl::set_up_harmonic_tables() {
  const Model& m = model;
  // Tangential harmonics: T_g(θ) = Σ Re(T̂_q e^{iqθ}), q = m/P, evaluated by powers of
  // e^{iθ/P} (one sin/cos per cylinder instead of one per order).
  int top = 0;
  for (const models::TangentialHarmonic& h : m.engine->tangential_harmonics) {
    top = std::max(top, static_cast<int>(std::lround(h.order * cycle_revolutions)));
  }
  gas_harmonics.assign(static_cast<std::size_t>(top) + 1, Complex{});
  const excitation::GasLoad load = cylinder->gas_load(profile.initial_speed);
  for (const models::TangentialHarmonic& h : m.engine->tangential_harmonics) {
    const auto k = static_cast<std::size_t>(std::lround(h.order * cycle_revolutions));
    gas_harmonics[k] = cylinder->gas_amplitude(h.order, load, false);
    harmonic_slot.push_back(k);
  }
  for (const Complex& a : gas_harmonics) {
    gas_re.push_back(a.real());
    gas_im.push_back(a.imag());
  }
  load_dependent = cylinder->load_dependent_harmonics();
  harmonics_speed = profile.initial_speed;
  // The mean gas torque p_mi·V_s/Θ per unit p_mi (mean_scale), none when misfiring
  // (excitation/cylinder.hpp).
  mean_firing = cylinder->swept_volume() / cylinder->cycle_angle();
  mean_misfire = 0;
  for (const Throw& t : throws) mean_unit += t.speed * (t.misfire ? mean_misfire : mean_firing);
  // Prescribed angles, one crank speed: θ_j = s·φ − δ_j, so T_j = Σ_m Re(T̂_m e^{−imδ_j/P}
  // e^{imsφ/P}): one recurrence of e^{isφ/P} serves every throw, each with its own
  // coefficients (0 for a misfiring cylinder's tangential harmonics).
  shared_recurrence = options.excitation_angle == ExcitationAngle::kPrescribed && !throws.empty();
  for (const Throw& t : throws) {
    shared_recurrence = shared_recurrence && t.speed == throws.front().speed;
  }
  if (shared_recurrence) {
    const std::size_t top_m = gas_harmonics.size();
    for (const Throw& t : throws) {
      for (std::size_t k = 0; k < top_m; ++k) {
        const Complex c =
            t.misfire ? Complex{}
                      : std::polar(1.0, -static_cast<double>(k) * t.firing / cycle_revolutions);
        throw_re.push_back(c.real());
        throw_im.push_back(c.imag());
      }
    }
    recurrence_c.assign(top_m, 0.0);
    recurrence_s.assign(top_m, 0.0);
  }
}

/// Mean torques (3) of a gas torque trace, firing and misfiring, per unit gas scale.
void ShaftLineSystem::Impl::set_up_trace_means() {
  // Mean torque (3) of the interpolated trace, exactly as integrated (kMeanSamples).
  const excitation::GasLoad unit;  // s = 1
  for (int misfire = 0; misfire < 2; ++misfire) {
    double sum = 0;
    for (int i = 0; i < kMeanSamples; ++i) {
      sum += cylinder->gas_torque(cylinder->cycle_angle() * i / kMeanSamples, unit, misfire == 1);
    }
    (misfire == 1 ? mean_misfire : mean_firing) = sum / kMeanSamples;
  }
  for (const Throw& t : throws) mean_unit += t.speed * (t.misfire ? mean_misfire : mean_firing);
}

/// The nonlinear shafts (their tangent stiffness starts as K), the events and the load disc.
void ShaftLineSystem::Impl::set_up_nonlinear_and_events() {
  const Model& m = model;
  for (const models::ShaftData& sh : m.shafts) {
    if (sh.backlash <= 0 && !sh.characteristic) continue;
    const models::Element& el = m.elements[static_cast<std::size_t>(sh.first_element)];
    const models::Station& a = m.stations[static_cast<std::size_t>(el.a)];
    Nonlinear e;
    e.da = coordinate(a.dof);
    e.fa = a.dof_factor;
    if (el.b != models::kGround) {
      const models::Station& b = m.stations[static_cast<std::size_t>(el.b)];
      e.db = coordinate(b.dof);
      e.fb = b.dof_factor;
    }
    e.k = el.k;
    e.element = static_cast<std::size_t>(sh.first_element);
    e.half_play = 0.5 * sh.backlash;
    e.table = sh.characteristic ? &*sh.characteristic : nullptr;
    if (tree && e.db >= 0) e.off = parent[static_cast<std::size_t>(e.da)] == e.db ? e.da : e.db;
    nonlinear.push_back(e);
  }
  kd_t = kd;
  ke_t = ke;
  k_dense_t = k_dense;
  for (const models::EventSpec& ev : m.events) {
    const models::Station& st = m.stations[static_cast<std::size_t>(m.disc_index(ev.disc))];
    events.push_back(
        Event{coordinate(st.dof), st.dof_factor, &ev, st.speed_factor < 0 ? 1.0 : -1.0});
  }
  if (profile.acceleration != 0) {
    for (std::size_t i = 0; i < m.load_line_damping.size(); ++i) {
      const models::LoadLineDamping& d = m.load_line_damping[i];
      propeller_runup.push_back(PropellerDamping{coordinate(d.dof), i, d.dof_factor_squared,
                                                 m.load_line_damping_at(i, profile.initial_speed)});
    }
  }
  const models::Station& load = m.stations[static_cast<std::size_t>(m.load_disc)];
  load_dof = coordinate(load.dof);
  load_factor = load.dof_factor;
  load_speed = load.speed_factor;
}

/// The mean-speed governor of free lines with the excitation at the actual angles.
void ShaftLineSystem::Impl::set_up_governor() {
  const Model& m = model;
  // Not with a physical governor or ice impacts either (docs/time-domain.md "Governor").
  if (options.excitation_angle == ExcitationAngle::kActual && m.rigid_body_modes > 0 &&
      m.events.empty() && !has_transients()) {
    // With the excitation at the actual crank angles, its mean over a cycle differs from T̄ at
    // second order in the vibration, and the rigid-body mode would drift. A weak governor pulls
    // it back: ω_g = kGovernorRatio × the lowest excitation frequency, critically damped.
    // Not with events: a transient's response must not depend on a numerical device (a net
    // event torque changes the mean speed as it would without a governor; the slow second-
    // order drift is then left as it is, docs/time-domain.md).
    double lowest = 0;
    for (const excitation::OrderLoad& l :
         line->harmonic_loads(profile.initial_speed, options.max_engine_order)) {
      lowest = lowest == 0 ? l.order : std::min(lowest, l.order);
    }
    const double omega_g = kGovernorRatio * lowest * profile.initial_speed;
    governor_stiffness = total_inertia * omega_g * omega_g;
    governor_damping = 2.0 * total_inertia * omega_g;
  }
}

/// The governor and the ice sequences (docs/time-domain.md "Governor", "Ice impacts"): their
/// states after the mechanical ones, drive and sensor coordinates, the governor's balance.
void ShaftLineSystem::Impl::set_up_transients() {
  const Model& m = model;
  auto station_of = [&](const std::string& id) -> const models::Station& {
    return m.stations[static_cast<std::size_t>(m.disc_index(id))];
  };
  if (m.governor && options.governor) {
    const models::GovernorSpec& g = *m.governor;
    Governor gv;
    gv.integrator = nz++;
    if (g.actuator_time_constant > 0) gv.actuator = nz++;
    if (g.charge_air_time_constant > 0) gv.charge_air = nz++;
    if (g.speed_filter_time_constant > 0) gv.filter = nz++;
    gv.tau_f = g.speed_filter_time_constant;
    gv.kp = g.proportional_gain;
    gv.ki = g.integral_gain;
    gv.rated = g.rated_torque;
    gv.lo = g.rack_min * g.rated_torque;
    gv.hi = g.rack_max * g.rated_torque;
    gv.margin = g.charge_air_margin * g.rated_torque;
    gv.tau_a = g.actuator_time_constant;
    gv.tau_ca = g.charge_air_time_constant;
    // Sensor: `sensor_disc`, else the governor's disc, else the engine's first throw.
    const std::string sensor = !g.sensor_disc.empty() ? g.sensor_disc
                               : !g.disc.empty()
                                   ? g.disc
                                   : m.discs[static_cast<std::size_t>(m.throw_discs.front())].id;
    const models::Station& ss = station_of(sensor);
    gv.sensor_dof = coordinate(ss.dof);
    gv.sensor_factor = sign_of(ss.speed_factor) * ss.dof_factor;
    gv.sensor_speed = std::abs(ss.speed_factor);
    if (cylinder != nullptr) {
      // The rack is the engine's mean crank torque; its change acts on the firing cylinders,
      // equally (excitation/cylinder.hpp: T̄ = p_mi·V_s/Θ each).
      double firing = 0;
      for (const Throw& t : throws) {
        gv.initial += mean_scale(profile.initial_speed) * (t.misfire ? mean_misfire : mean_firing);
        if (!t.misfire) firing += 1;
      }
      if (firing == 0) {
        throw InputError(m.source_file, "/governor",
                         "an engine with a firing cylinder for the governor",
                         "every one misfiring");
      }
      gv.firing_cylinders = firing;
      gv.initial_cylinder_mean = mean_scale(profile.initial_speed) * mean_firing;
      for (const Throw& t : throws) {
        if (!t.misfire) gv.drive.emplace_back(t.dof, t.factor * t.sense / firing);
      }
      gv.harmonics = !has_trace && load_dependent;
    } else {
      const models::Station& ds = station_of(g.disc);
      gv.drive.emplace_back(coordinate(ds.dof), ds.dof_factor * sign_of(ds.speed_factor));
    }
    const double omega0 = gv.sensor_speed * profile.initial_speed;
    gv.sigma = g.droop * omega0 / g.rated_torque;
    gv.set_speed = omega0 + gv.sigma * gv.initial;
    // The rack must hold the start's balance (rounding: 1e-9 of the rated torque).
    const double slack = 1e-9 * gv.rated;
    if (gv.initial > gv.hi + slack || gv.initial < gv.lo - slack) {
      throw InputError(
          m.source_file,
          gv.initial > gv.hi ? "/governor/rack_max_percent" : "/governor/rack_min_percent",
          fmt::format("rack limits that hold the start's mean torque {:.6g} N·m ({:.4g} % of "
                      "rated_torque_nm)",
                      gv.initial, 100.0 * gv.initial / g.rated_torque),
          fmt::format("{:.6g} … {:.6g} N·m", gv.lo, gv.hi));
    }
    governor = gv;
  }
  if (options.ice) {
    for (const models::IceSpec& spec : m.ice) {
      const models::Station& st = station_of(spec.disc);
      const double sense = sign_of(st.speed_factor);
      ice.push_back(Ice{coordinate(st.dof), st.dof_factor * sense, std::abs(st.speed_factor),
                        sense * st.dof_factor, nz++, excitation::IceSequence(spec)});
    }
  }
  if (options.clutches && !m.clutches.empty()) {
    // A clutch separates the line's halves; what is formulated on the engaged line would
    // couple them (docs/time-domain.md "Clutch"): the loss factors' modal representation and
    // modal damping (modes of the engaged line), and absolute dampers (and a generator's
    // electromagnetic spring and damper) of a disc that does not start at its prescribed speed
    // (they act about the prescribed rotation, (1), and would drive a disc at rest).
    if (rank() > 0 || m.has_modal_damping()) {
      throw InputError(m.source_file, "/clutches",
                       "a line without modal_damping_ratio and, with loss factors, their "
                       "element-wise equivalent viscous model in a run with clutches",
                       rank() > 0 ? "loss factors in the modal representation (2), which "
                                    "couples the clutch's halves through the engaged line's modes"
                                  : "modal_damping_ratio (modes of the engaged line)",
                       "run simulate with --hysteretic-frequency-hz F (c = η·k/(2πF) on each "
                       "element), F the frequency that matters, e.g. the lowest natural frequency");
    }
    if (profile.initial_speed != 0 && m.initial) {
      for (const auto& [id, speed] : m.initial->speed) {
        const int d = m.disc_index(id);
        const models::DiscData& disc = m.discs[static_cast<std::size_t>(d)];
        const bool propeller =
            std::any_of(m.load_line_damping.begin(), m.load_line_damping.end(),
                        [&](const models::LoadLineDamping& l) { return l.disc == d; });
        if (speed != 0 && (disc.damping > 0 || disc.electromagnetic_damping > 0 ||
                           disc.electromagnetic_stiffness > 0 || propeller)) {
          throw InputError(
              m.source_file, "/initial/speeds_rad_s/" + id,
              "no initial speed of a disc with absolute damping (or a generator's "
              "electromagnetic spring and damper) in a run with clutches at a speed > 0",
              fmt::format("{:g} rad/s at disc \"{}\"", speed, id),
              "the time domain's absolute dampers act on the speed about the prescribed "
              "rotation (docs/time-domain.md (1)): at rest the disc would be driven; remove "
              "the damper or run at speed 0 with the speeds as initial speeds");
        }
      }
    }
  }
  if (options.clutches) {
    // The slip speed scale of the regularisation: the clutch's prescribed speed, every initial
    // disc speed (a clutch-in of a line at rest) and 1 rad/s.
    double omega_ref = 1.0;
    if (m.initial) {
      for (const auto& entry : m.initial->speed)
        omega_ref = std::max(omega_ref, std::abs(entry.second));
    }
    for (const models::ClutchSpec& spec : m.clutches) {
      const auto it =
          std::find_if(m.shafts.begin(), m.shafts.end(),
                       [&](const models::ShaftData& sd) { return sd.id == spec.shaft; });
      TORSIM_ASSERT(it != m.shafts.end());  // the loader checked the id
      const models::Element& el = m.elements[static_cast<std::size_t>(it->first_element)];
      TORSIM_ASSERT(el.b != models::kGround && it->element_count == 1);
      const models::Station& a = m.stations[static_cast<std::size_t>(el.a)];
      const models::Station& b = m.stations[static_cast<std::size_t>(el.b)];
      Clutch c;
      c.da = coordinate(a.dof);
      c.db = coordinate(b.dof);
      c.fa = a.dof_factor;
      c.fb = b.dof_factor;
      c.k = el.k;
      c.c = el.c;
      c.element = static_cast<std::size_t>(it->first_element);
      if (tree) c.off = parent[static_cast<std::size_t>(c.da)] == c.db ? c.da : c.db;
      const double omega =
          std::max(omega_ref, std::abs(a.speed_factor) * std::abs(profile.initial_speed));
      c.c_reg = kClutchRegularisation * spec.capacity / omega;
      c.state = nz;
      nz += 2;
      c.spec = &spec;
      clutches.push_back(c);
    }
  }
  if (nz == 0) return;
  z_force.setZero(n, nz + 1);
  z_gain.setZero(n);
  z_zz.setZero(nz, nz);
  z_zv.setZero(nz, n);
  z_w.setZero(n, nz + 1);
  z_s.setZero(nz + 1, nz + 1);
  z_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(nz + 1);
  z_rhs.setZero(nz + 1);
  z_xi.setZero(nz + 1);
  z_col.setZero(n);
}

/// Shift μ of K + μM for the static twist of free lines (kStaticShift × the largest K_dd/M_dd),
/// 0 for lines held to ground.
double ShaftLineSystem::Impl::static_shift() const {
  if (model.rigid_body_modes == 0) return 0.0;
  double top = 0;
  for (int i = 0; i < n; ++i) {
    const double mi = tree ? md[i] : m_dense(i, i);
    const double ki = tree ? kd[i] : k_dense(i, i);
    if (mi > 0) top = std::max(top, ki / mi);
  }
  return kStaticShift * top;
}

/// The stiffness term (L2) of the loss factors acts on the vibration about the static twist:
/// K_r Uᵀq̄ of the static solutions q̄ = K⁺f̄ of the mean loads of (1) per unit gas scale (the
/// cylinders' mean torques and the load's share of (3)) and per unit α (−Mu and the load's
/// J_tot share), subtracted in rhs(), so that the mean twist and torques are those of K.
void ShaftLineSystem::Impl::set_up_loss_factor_statics() {
  Eigen::VectorXd gas = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd acceleration = -mu;
  for (const Throw& t : throws) {
    gas[t.dof] += t.factor * t.sense * (t.misfire ? mean_misfire : mean_firing);
  }
  gas[load_dof] -= load_factor * mean_unit / load_speed;
  acceleration[load_dof] += load_factor * total_inertia / load_speed;
  // Free lines: the loads are balanced; the shift makes K regular.
  const double shift = static_shift();
  if (tree) {
    models::TreeLdl<double> st(*tree);
    st.factor(kd + shift * md, ke + shift * me, kx + shift * mx, 0.0);
    st.solve(gas);
    st.solve(acceleration);
  } else {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(k_dense + shift * m_dense);
    gas = lu.solve(gas).eval();
    acceleration = lu.solve(acceleration).eval();
  }
  lr_static_gas = lr_k * (lr_u.transpose() * gas);
  lr_static_acceleration = lr_k * (lr_u.transpose() * acceleration);
}
/// The transmitted torques' coefficients (docs/time-domain.md "Transmitted torque"). The loss
/// factors' damping C_η = H/ω_c + V(C̃ − H̃/ω_c)Vᵀ is linear in H = Σ_e H_e; element e's share
/// is its hysteretic torque η_e·k_e applied to the twist of the modal quadrature velocity
/// L q̇ = q̇/ω_c + Φ(Ω⁻¹ − 1/ω_c)Vᵀq̇ (each kept mode's velocity over its own ω_r, the rest
/// over ω_c): for a harmonic at ω_r that is iΔθ̂, so the share is iη_e·k_e·Δθ̂, exact at
/// resonance. The stiffness term V K̃'V ᵀ (O(η²), quadratic in H) is not apportioned.
void ShaftLineSystem::Impl::set_up_transmitted() {
  const double local = loss.kind == LossFactorModel::Kind::kModal ? 1.0 / loss.cutoff
                       : loss.kind == LossFactorModel::Kind::kEquivalentViscous
                           ? 1.0 / loss.equivalent_frequency
                           : 0.0;
  std::vector<Eigen::Index> modal_rows;
  for (std::size_t sh = 0; sh < model.shafts.size(); ++sh) {
    if (!reports_transmitted_torque(model, sh, options.limited_couplings)) continue;
    const models::ShaftData& sd = model.shafts[sh];
    const models::Element& el = model.elements[static_cast<std::size_t>(sd.first_element)];
    const models::Station& a = model.stations[static_cast<std::size_t>(el.a)];
    Transmitted t;
    t.shaft = static_cast<int>(sh);
    t.element = static_cast<std::size_t>(sd.first_element);
    t.da = a.dof;
    t.ya = 2 * coordinate(a.dof);  // discs: never condensed
    t.fa = a.dof_factor;
    if (el.b != models::kGround) {
      const models::Station& b = model.stations[static_cast<std::size_t>(el.b)];
      t.db = b.dof;
      t.yb = 2 * coordinate(b.dof);
      t.fb = b.dof_factor;
    }
    t.damping = el.c + el.eta * el.k * local;
    transmitted.push_back(t);
    transmitted_shafts.push_back(t.shaft);
  }
  if (rank() == 0 || transmitted.empty()) return;
  // d_r = f_a φ_r(a) − f_b φ_r(b), the twist of the element in mode r.
  transmitted_modal.setZero(static_cast<Eigen::Index>(transmitted.size()), rank());
  for (std::size_t j = 0; j < transmitted.size(); ++j) {
    const Transmitted& t = transmitted[j];
    const models::Element& el = model.elements[t.element];
    if (el.eta <= 0) continue;
    for (Eigen::Index mode = 0; mode < rank(); ++mode) {
      double d = t.fa * loss.shapes(t.da, mode);
      if (t.db >= 0) d -= t.fb * loss.shapes(t.db, mode);
      transmitted_modal(static_cast<Eigen::Index>(j), mode) =
          el.eta * el.k * d * (1.0 / loss.omega[mode] - 1.0 / loss.cutoff);
    }
  }
  modal_velocity.setZero(rank());
}
/// The output map (coupled_output, grounded_output, recovered_blocks, disc_output and the
/// transmitted lists).
void ShaftLineSystem::Impl::set_up_outputs() {
  std::vector<Eigen::Triplet<double>> difference;  // rows: recovered elements, cols: model dofs
  std::vector<std::size_t> recovered;
  for (std::size_t e = 0; e < model.elements.size(); ++e) {
    const models::Element& el = model.elements[e];
    const models::Station& a = model.stations[static_cast<std::size_t>(el.a)];
    Twist o;
    o.out = static_cast<int>(e);
    o.k = el.k;
    o.fa = a.dof_factor;
    o.ya = state_index(a);
    const models::Station* b = nullptr;
    if (el.b != models::kGround) {
      b = &model.stations[static_cast<std::size_t>(el.b)];
      o.fb = b->dof_factor;
      o.yb = state_index(*b);
    }
    if (o.ya < 0 || (b != nullptr && o.yb < 0)) {
      const auto row = static_cast<int>(recovered.size());
      difference.emplace_back(row, a.dof, el.k * a.dof_factor);
      if (b != nullptr) difference.emplace_back(row, b->dof, -el.k * b->dof_factor);
      recovered.push_back(e);
    } else {
      (b != nullptr ? coupled_output : grounded_output).push_back(o);
    }
  }
  if (!recovered.empty()) {
    // Rows k·(f_a e_a − f_b e_b)ᵀ[T | R_v | R_a] over x = (q, q̇, q̈), then one dense block per
    // shaft over the columns its rows use.
    const auto rows = static_cast<Eigen::Index>(recovered.size());
    Eigen::SparseMatrix<double> d(rows, model.dof_count);
    d.setFromTriplets(difference.begin(), difference.end());
    std::vector<Eigen::Triplet<double>> map;
    int offset = 0;
    for (const Eigen::SparseMatrix<double>* part :
         {&cb->transform, &cb->recover_v, &cb->recover_a}) {
      const Eigen::SparseMatrix<double> product = d * *part;
      for (int col = 0; col < product.outerSize(); ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(product, col); it; ++it) {
          if (it.value() != 0) map.emplace_back(it.row(), offset + col, it.value());
        }
      }
      offset += n;
    }
    Eigen::SparseMatrix<double, Eigen::RowMajor> rowwise(rows, 3 * n);
    rowwise.setFromTriplets(map.begin(), map.end());
    std::map<int, std::vector<Eigen::Index>> by_shaft;
    for (Eigen::Index row = 0; row < rows; ++row) {
      by_shaft[model.elements[recovered[static_cast<std::size_t>(row)]].shaft].push_back(row);
    }
    for (const auto& entry : by_shaft) {
      const std::vector<Eigen::Index>& members = entry.second;
      RecoveredBlock block;
      std::vector<int> x_columns;
      for (const Eigen::Index member : members) {
        block.elements.push_back(recovered[static_cast<std::size_t>(member)]);
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(rowwise, member); it;
             ++it) {
          x_columns.push_back(static_cast<int>(it.col()));
        }
      }
      std::sort(x_columns.begin(), x_columns.end());
      x_columns.erase(std::unique(x_columns.begin(), x_columns.end()), x_columns.end());
      std::vector<int> position(static_cast<std::size_t>(3 * n), -1);
      for (std::size_t c = 0; c < x_columns.size(); ++c) {
        position[static_cast<std::size_t>(x_columns[c])] = static_cast<int>(c);
        const int j = x_columns[c];  // x = (q, q̇, q̈): y[2i], y[2i + 1], ẏ[2i + 1]
        block.columns.push_back(j < n       ? 2 * j
                                : j < 2 * n ? 2 * (j - n) + 1
                                            : 2 * n + 2 * (j - 2 * n) + 1);
      }
      const auto block_rows = static_cast<Eigen::Index>(members.size());
      const auto block_cols = static_cast<Eigen::Index>(x_columns.size());
      block.map.setZero(block_rows, block_cols);
      for (Eigen::Index i = 0; i < block_rows; ++i) {
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(
                 rowwise, members[static_cast<std::size_t>(i)]);
             it; ++it) {
          block.map(i, position[static_cast<std::size_t>(it.col())]) = it.value();
        }
      }
      block.input.setZero(block_cols);
      block.output.setZero(block_rows);
      recovered_blocks.push_back(std::move(block));
    }
  }
  for (std::size_t d = 0; d < model.discs.size(); ++d) {
    const models::Station& st = model.stations[d];
    disc_output.push_back({state_index(st), st.dof_factor});
  }
  for (std::size_t j = 0; j < transmitted.size(); ++j) {
    const Transmitted& t = transmitted[j];
    const Twist o{static_cast<int>(j), t.ya, t.yb, t.fa, t.fb, t.damping};
    (t.yb >= 0 ? coupled_transmitted : grounded_transmitted).push_back(o);
    transmitted_element.push_back(t.element);
  }
}
}  // namespace torsim::engine
