/// \file
/// The shaft line system's calls from the integrator (shaft_line_system.hpp, docs/time-domain.md):
/// right-hand side (1), Jacobian, Newton matrix M + γC + γ²K and its solve, the sampled outputs,
/// and the public ShaftLineSystem methods. The hot path, in one translation unit so that the
/// right-hand side and the Newton solve inline their helpers; the set-up is in
/// shaft_line_setup.cpp, the initial states in initial_state.cpp.

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "engine/analysis/time/shaft_line_system_impl.hpp"
#include "excitation/short_circuit.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"

namespace torsim::engine {

using models::Model;

namespace {

/// y = A x for a symmetric matrix with tree pattern (diagonal d, couplings e to the parent).
void tree_multiply(const std::vector<int>& parent, const Eigen::VectorXd& d,
                   const Eigen::VectorXd& e, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const Eigen::Index n = d.size();
  for (Eigen::Index v = 0; v < n; ++v) y[v] = d[v] * x[v];
  for (Eigen::Index v = 0; v < n; ++v) {
    const int p = parent[static_cast<std::size_t>(v)];
    if (p < 0) continue;
    y[v] += e[v] * x[p];
    y[p] += e[v] * x[v];
  }
}

/// y ← y − (A x + B z) for two symmetric matrices with the same tree pattern (diagonals a, b,
/// couplings ae, be to the parent): K q + C q̇ of the right-hand side, and M v − γ K q of the
/// Newton solve, in one pass over the tree.
void tree_subtract_two(const std::vector<int>& parent, const Eigen::VectorXd& a,
                       const Eigen::VectorXd& ae, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& b, const Eigen::VectorXd& be,
                       const Eigen::VectorXd& z, Eigen::VectorXd& y) {
  const Eigen::Index n = a.size();
  for (Eigen::Index v = 0; v < n; ++v) {
    double sum = a[v] * x[v] + b[v] * z[v];
    const int p = parent[static_cast<std::size_t>(v)];
    if (p >= 0) {
      sum += ae[v] * x[p] + be[v] * z[p];
      y[p] -= ae[v] * x[v] + be[v] * z[v];
    }
    y[v] -= sum;
  }
}

}  // namespace

double SpeedProfile::time_at_angle(double angle) const {
  if (acceleration == 0) return angle / initial_speed;
  // ½αt² + Ω₀t − φ = 0, in the form without cancellation for either sign of α.
  const double disc = initial_speed * initial_speed + 2.0 * acceleration * angle;
  return 2.0 * angle / (initial_speed + std::sqrt(std::max(0.0, disc)));
}

/// Tangent stiffness at the state y (interleaved) into kd_t/ke_t or k_dense_t.
inline void ShaftLineSystem::Impl::update_tangent(const double* y) {
  if (nonlinear.empty() && clutches.empty()) return;
  if (tree) {
    kd_t = kd;
    ke_t = ke;
  } else {
    k_dense_t = k_dense;
  }
  for (const Nonlinear& e : nonlinear) {
    const double d = e.fa * y[2 * e.da] - (e.db >= 0 ? e.fb * y[2 * e.db] : 0.0);
    const double dk = nonlinear_torque(e, d).second - e.k;
    if (tree) {
      kd_t[e.da] += dk * e.fa * e.fa;
      if (e.db >= 0) {
        kd_t[e.db] += dk * e.fb * e.fb;
        ke_t[e.off] -= dk * e.fa * e.fb;
      }
    } else {
      k_dense_t(e.da, e.da) += dk * e.fa * e.fa;
      if (e.db >= 0) {
        k_dense_t(e.db, e.db) += dk * e.fb * e.fb;
        k_dense_t(e.da, e.db) -= dk * e.fa * e.fb;
        k_dense_t(e.db, e.da) -= dk * e.fa * e.fb;
      }
    }
  }
  for (const Clutch& c : clutches) {
    // The clutch's torque k·e depends on its extension state, not on the twist: tangent 0.
    if (tree) {
      kd_t[c.da] -= c.k * c.fa * c.fa;
      kd_t[c.db] -= c.k * c.fb * c.fb;
      ke_t[c.off] += c.k * c.fa * c.fb;
    } else {
      k_dense_t(c.da, c.da) -= c.k * c.fa * c.fa;
      k_dense_t(c.db, c.db) -= c.k * c.fb * c.fb;
      k_dense_t(c.da, c.db) += c.k * c.fa * c.fb;
      k_dense_t(c.db, c.da) += c.k * c.fa * c.fb;
    }
  }
}

void ShaftLineSystem::Impl::multiply_mass(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  if (tree) {
    tree_multiply(parent, md, me, x, y);
    attached_multiply(mx, x, y);
  } else {
    y.noalias() = m_dense * x;
  }
}

void ShaftLineSystem::Impl::update_harmonics(double omega) {
  if (!load_dependent || omega == harmonics_speed) return;
  // p_mi follows the prescribed speed Ω (excitation/cylinder.hpp "Load").
  const excitation::GasLoad load = cylinder->gas_load(omega);
  const std::vector<models::TangentialHarmonic>& h = cylinder->harmonics();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const std::complex<double> a = cylinder->gas_amplitude(h[i].order, load, false);
    gas_re[harmonic_slot[i]] = a.real();
    gas_im[harmonic_slot[i]] = a.imag();
  }
  harmonics_speed = omega;
}

/// Generalized forces of (1) (right-hand side without −Kq − Cq̇) into f.
inline void ShaftLineSystem::Impl::forces(double t, const Eigen::VectorXd& qv,
                                          const Eigen::VectorXd& vv, Eigen::VectorXd& out) {
  const double phi = profile.angle(t);
  const double omega = profile.speed(t);
  const bool actual = options.excitation_angle == ExcitationAngle::kActual;
  if (profile.acceleration != 0) {
    out = -profile.acceleration * mu;  // −M u α
  } else {
    out.setZero();
  }
  if (cylinder != nullptr && !has_trace && !(governor && governor->harmonics)) {
    update_harmonics(omega);
  }
  // Mean gas torque of a firing cylinder with tangential harmonics (p_mi·V_s/Θ at Ω).
  const double harmonic_mean = has_trace ? 0.0 : mean_scale(omega) * mean_firing;
  if (cylinder != nullptr && shared_recurrence) {
    const std::size_t top_m = recurrence_c.size();
    const double x = throws.front().speed * phi / cycle_revolutions;
    const double c1 = std::cos(x), s1 = std::sin(x);
    double c = 1.0, sn = 0.0;
    for (std::size_t k = 1; k < top_m; ++k) {
      const double cn = c * c1 - sn * s1;
      sn = sn * c1 + c * s1;
      c = cn;
      // T̂_m e^{imsφ/P}, to be multiplied by each throw's e^{−imδ_j/P}.
      recurrence_c[k] = gas_re[k] * c - gas_im[k] * sn;
      recurrence_s[k] = gas_re[k] * sn + gas_im[k] * c;
    }
    for (std::size_t j = 0; j < throws.size(); ++j) {
      const Throw& th = throws[j];
      const double* re = throw_re.data() + j * top_m;
      const double* im = throw_im.data() + j * top_m;
      double torque = th.misfire ? 0.0 : harmonic_mean;
      for (std::size_t k = 1; k < top_m; ++k)
        torque += re[k] * recurrence_c[k] - im[k] * recurrence_s[k];
      if (has_inertia_torque) {
        torque += cylinder->inertia_torque(th.speed * phi - th.firing, th.speed * omega);
      }
      out[th.dof] += th.factor * th.sense * torque;
    }
  } else if (cylinder != nullptr) {
    const excitation::GasLoad load = has_trace ? cylinder->gas_load(omega) : excitation::GasLoad{};
    for (const Throw& th : throws) {
      // Crank angle from this cylinder's firing TDC and crank speed, in its sense of rotation.
      const double dq = actual ? th.sense * th.factor * qv[th.dof] : 0.0;
      const double dv = actual ? th.sense * th.factor * vv[th.dof] : 0.0;
      const double theta = th.speed * phi + dq - th.firing;
      const double crank_speed = th.speed * omega + dv;
      double torque = 0;
      if (has_trace) {
        torque = cylinder->gas_torque(theta, load, th.misfire);
      } else if (!th.misfire) {
        // T̄ + Σ_m Re(T̂_m e^{imθ/P}) (docs/scenario-format.md: p_q·A_p·r·cos(qθ + φ_q), q = m/P),
        // by the recurrence of e^{iθ/P} in real arithmetic: one sin/cos per throw.
        torque = harmonic_mean;
        const double x = theta / cycle_revolutions;
        const double c1 = std::cos(x), s1 = std::sin(x);
        double c = 1.0, sn = 0.0;
        for (std::size_t k = 1; k < gas_re.size(); ++k) {
          const double cn = c * c1 - sn * s1;
          sn = sn * c1 + c * s1;
          c = cn;
          torque += gas_re[k] * c - gas_im[k] * sn;
        }
      }
      if (has_inertia_torque) torque += cylinder->inertia_torque(theta, crank_speed);
      out[th.dof] += th.factor * th.sense * torque;  // virtual work f_s·T_s, common sense
    }
  }
  for (const Generic& g : generic) {
    // T = A·cos(q·φ_disc + phase), φ_disc = s_d·φ_ref + θ_d (engine_excitation.hpp)
    const double angle = g.g.speed_factor * phi + (actual ? g.factor * qv[g.dof] : 0.0);
    out[g.dof] += g.factor * g.g.amplitude_at(omega) * std::cos(g.g.order * angle + g.g.phase);
  }
  out[load_dof] += load_factor * load_torque(omega);
  for (const PropellerDamping& d : propeller_runup) {
    // c(Ω(t)) at the prescribed speed; C holds c(Ω₀) (models/load_line.hpp, docs/time-domain.md).
    const double c = model.load_line_damping_at(d.law, omega);
    out[d.dof] -= d.factor_sq * (c - d.initial) * vv[d.dof];
  }
  if (governor_stiffness > 0) {
    // Mean-speed governor at the load disc (docs/time-domain.md): on the rigid-body angle
    // θ_rb = uᵀMq/J_tot, the torque −(k_g θ_rb + c_g θ̇_rb), k_g = J_tot ω_g², c_g = 2 J_tot ω_g.
    const double angle = mu.dot(qv) / total_inertia;
    const double rate = mu.dot(vv) / total_inertia;
    out[load_dof] -=
        load_factor * (governor_stiffness * angle + governor_damping * rate) / load_speed;
  }
  for (const Event& ev : events) {
    // EventSpec: piecewise linear in t − start, 0 before, the last value after.
    const double tau = t - ev.spec->start;
    if (tau <= 0) continue;
    if (ev.spec->short_circuit) {  // the built-in short circuit (excitation/short_circuit.hpp)
      out[ev.dof] +=
          ev.factor * ev.sense * excitation::short_circuit_torque(*ev.spec->short_circuit, tau);
      continue;
    }
    const std::vector<double>& x = ev.spec->time;
    const std::vector<double>& y = ev.spec->torque;
    double torque = y.back();
    if (tau < x.back()) {
      const auto i =
          static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), tau) - x.begin());
      torque = y[i - 1] + (y[i] - y[i - 1]) * (tau - x[i - 1]) / (x[i] - x[i - 1]);
    }
    out[ev.dof] += ev.factor * torque;
  }
}

void ShaftLineSystem::Impl::update_harmonics_at(double pmi) {
  if (pmi == harmonics_pmi) return;
  excitation::GasLoad load;
  load.mean_indicated_pressure = pmi;
  const std::vector<models::TangentialHarmonic>& h = cylinder->harmonics();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const std::complex<double> a = cylinder->gas_amplitude(h[i].order, load, false);
    gas_re[harmonic_slot[i]] = a.real();
    gas_im[harmonic_slot[i]] = a.imag();
  }
  harmonics_pmi = pmi;
  harmonics_speed = -1;  // update_harmonics() recomputes from the speed's load when asked
}

/// The governor's law (models::GovernorSpec; docs/time-domain.md "Governor") at (t, y).
ShaftLineSystem::Impl::GovernorPoint ShaftLineSystem::Impl::governor_point(double t,
                                                                           const double* y) const {
  const Governor& g = *governor;
  const double* z = y + 2 * n;
  GovernorPoint p;
  // The sensor's speed, through the speed filter when there is one.
  const double omega =
      g.filter >= 0 ? z[g.filter]
                    : g.sensor_speed * profile.speed(t) + g.sensor_factor * y[2 * g.sensor_dof + 1];
  const double x = z[g.integrator];
  // Droop as feedback of the rack command: c = K_p(ω_set − ω − σc) + x_i.
  const double inv = 1.0 / (1.0 + g.sigma * g.kp);
  const double raw = (g.kp * (g.set_speed - omega) + x) * inv;
  double hi = g.hi;
  bool air = false;
  if (g.charge_air >= 0 && z[g.charge_air] + g.margin < hi) {
    hi = z[g.charge_air] + g.margin;  // charge-air (smoke) limiter
    air = true;
  }
  const double lo = std::min(g.lo, hi);
  if (raw > hi) {
    p.c = hi;
    p.dc_db = air ? 1.0 : 0.0;
  } else if (raw < lo) {
    p.c = lo;
  } else {
    p.c = raw;
    p.dc_domega = -g.kp * inv;
    p.dc_dx = inv;
  }
  p.e = g.set_speed - omega - g.sigma * p.c;
  p.de_domega = -1.0 - g.sigma * p.dc_domega;
  p.de_dx = -g.sigma * p.dc_dx;
  p.de_db = -g.sigma * p.dc_db;
  // Anti-windup: no integration while the command is clamped and the error drives it further.
  p.hold = (raw > hi && p.e > 0) || (raw < lo && p.e < 0);
  p.u = g.actuator >= 0 ? z[g.actuator] : p.c;
  return p;
}

/// ΔT of the governor and the ice torques into out (generalized forces), ż into zdot.
inline void ShaftLineSystem::Impl::transient_forces(double t, const double* y, Eigen::VectorXd& out,
                                                    double* zdot) {
  const double* z = y + 2 * n;
  if (governor) {
    const Governor& g = *governor;
    const GovernorPoint p = governor_point(t, y);
    const double delta = p.u - g.initial;
    for (const auto& [dof, weight] : g.drive) out[dof] += weight * delta;
    zdot[g.integrator] = p.hold ? 0.0 : g.ki * p.e;
    if (g.actuator >= 0) zdot[g.actuator] = (p.c - z[g.actuator]) / g.tau_a;
    if (g.charge_air >= 0) zdot[g.charge_air] = (p.u - z[g.charge_air]) / g.tau_ca;
    if (g.filter >= 0) {
      const double sensor =
          g.sensor_speed * profile.speed(t) + g.sensor_factor * y[2 * g.sensor_dof + 1];
      zdot[g.filter] = (sensor - z[g.filter]) / g.tau_f;
    }
  }
  for (const Clutch& c : clutches) {
    // T instead of the shaft's k·Δθ + c·w (in K and C): the difference with the shaft's signs
    // (−T·f_a on a, +T·f_b on b); ė = w − ṡ, Ė = T·ṡ.
    const double twist = c.fa * y[2 * c.da] - c.fb * y[2 * c.db];
    const double slip_speed = clutch_slip_speed(c, y);
    const ClutchPoint p = clutch_point(c, z[c.state], slip_speed, c.capacity(t));
    const double correction = c.k * twist + c.c * slip_speed - p.torque;
    out[c.da] += c.fa * correction;
    out[c.db] -= c.fb * correction;
    zdot[c.state] = slip_speed - p.slip;
    zdot[c.state + 1] = p.torque * p.slip;
  }
  const bool actual = options.excitation_angle == ExcitationAngle::kActual;
  for (const Ice& c : ice) {
    out[c.dof] += c.force * c.sequence.torque(z[c.state]).first;
    // ψ̇: the disc's own speed from the start of the sequence.
    zdot[c.state] = t < c.sequence.spec().start
                        ? 0.0
                        : c.speed * profile.speed(t) + (actual ? c.sense * y[2 * c.dof + 1] : 0.0);
  }
}

/// ∂f/∂z, B·gᵀ, ∂ż/∂z and ∂ż/∂q̇ of the extra states at (t, y) (shaft_line_system_impl.hpp).
void ShaftLineSystem::Impl::linearise_transients(double t, const double* y) {
  z_force.setZero();
  z_gain.setZero();
  z_zz.setZero();
  z_zv.setZero();
  const double* z = y + 2 * n;
  if (governor) {
    const Governor& g = *governor;
    const GovernorPoint p = governor_point(t, y);
    // ∂/∂ω of row `row` times `coeff`: ω is the filter's state, or the sensor's speed (q̇).
    auto omega_term = [&](int row, double coeff) {
      if (g.filter >= 0) {
        z_zz(row, g.filter) += coeff;
      } else {
        z_zv(row, g.sensor_dof) += coeff * g.sensor_factor;
      }
    };
    // The rack torque u: the actuator state, or c (then u depends on ω: without a filter on q̇
    // of the sensor, the rank-one B·gᵀ).
    const int iu = g.actuator;
    if (iu >= 0) {
      for (const auto& [dof, weight] : g.drive) z_force(dof, iu) += weight;
    } else {
      for (const auto& [dof, weight] : g.drive) {
        z_force(dof, g.integrator) += weight * p.dc_dx;
        if (g.charge_air >= 0) z_force(dof, g.charge_air) += weight * p.dc_db;
        if (g.filter >= 0) {
          z_force(dof, g.filter) += weight * p.dc_domega;
        } else {
          z_force(dof, nz) += weight;  // B
        }
      }
      if (g.filter < 0) z_gain[g.sensor_dof] = p.dc_domega * g.sensor_factor;
    }
    if (!p.hold) {
      omega_term(g.integrator, g.ki * p.de_domega);
      z_zz(g.integrator, g.integrator) += g.ki * p.de_dx;
      if (g.charge_air >= 0) z_zz(g.integrator, g.charge_air) += g.ki * p.de_db;
    }
    if (iu >= 0) {
      omega_term(iu, p.dc_domega / g.tau_a);
      z_zz(iu, g.integrator) += p.dc_dx / g.tau_a;
      z_zz(iu, iu) -= 1.0 / g.tau_a;
      if (g.charge_air >= 0) z_zz(iu, g.charge_air) += p.dc_db / g.tau_a;
    }
    if (g.charge_air >= 0) {
      const int ib = g.charge_air;
      if (iu >= 0) {
        z_zz(ib, iu) += 1.0 / g.tau_ca;
      } else {
        omega_term(ib, p.dc_domega / g.tau_ca);
        z_zz(ib, g.integrator) += p.dc_dx / g.tau_ca;
        z_zz(ib, ib) += p.dc_db / g.tau_ca;
      }
      z_zz(ib, ib) -= 1.0 / g.tau_ca;
    }
    if (g.filter >= 0) {
      // τ_f·ω̇_f = ω_s − ω_f.
      z_zv(g.filter, g.sensor_dof) += g.sensor_factor / g.tau_f;
      z_zz(g.filter, g.filter) -= 1.0 / g.tau_f;
    }
  }
  for (const Clutch& c : clutches) {
    // ∂f/∂e (the twist part of the torque is out of the tangent K), ∂ė/∂q̇, ∂ė/∂e, ∂Ė/∂e,
    // ∂Ė/∂q̇. (∂f/∂q̇ = c·∂ṡ/∂w while slipping is not modelled: the Newton matrix keeps C.)
    const ClutchPoint p = clutch_point(c, z[c.state], clutch_slip_speed(c, y), c.capacity(t));
    const double dt_de = c.k - c.c * p.dslip_de, dt_dw = c.c - c.c * p.dslip_dw;
    z_force(c.da, c.state) -= c.fa * dt_de;
    z_force(c.db, c.state) += c.fb * dt_de;
    const double de_dw = 1.0 - p.dslip_dw;
    z_zv(c.state, c.da) += c.fa * de_dw;
    z_zv(c.state, c.db) -= c.fb * de_dw;
    z_zz(c.state, c.state) -= p.dslip_de;
    z_zz(c.state + 1, c.state) += dt_de * p.slip + p.torque * p.dslip_de;
    const double denergy_dw = dt_dw * p.slip + p.torque * p.dslip_dw;
    z_zv(c.state + 1, c.da) += c.fa * denergy_dw;
    z_zv(c.state + 1, c.db) -= c.fb * denergy_dw;
  }
  const bool actual = options.excitation_angle == ExcitationAngle::kActual;
  for (const Ice& c : ice) {
    z_force(c.dof, c.state) += c.force * c.sequence.torque(z[c.state]).second;
    if (actual && t >= c.sequence.spec().start) z_zv(c.state, c.dof) = c.sense;
  }
}

inline void ShaftLineSystem::Impl::rhs(double t, const double* y, double* ydot) {
  unpack(y);
  if (governor && governor->harmonics) {
    // The harmonics at the p_mi of the rack: T̄_f = p_mi·V_s/Θ per firing cylinder.
    const double mean = governor->initial_cylinder_mean +
                        (governor_point(t, y).u - governor->initial) / governor->firing_cylinders;
    update_harmonics_at(std::max(0.0, mean / mean_firing));
  }
  forces(t, q, v, f);
  if (has_transients()) transient_forces(t, y, f, ydot + 2 * n);
  // f − K q − C q̇
  if (tree) {
    tree_subtract_two(parent, kd, ke, q, cd, ce, v, f);
    for (int a : attached) {  // the CB modes' couplings to their shaft's second end
      const int sc = tree->second(a);
      f[a] -= kx[a] * q[sc] + cx[a] * v[sc];
      f[sc] -= kx[a] * q[a] + cx[a] * v[a];
    }
  } else {
    f.noalias() -= k_dense * q;
    f.noalias() -= c_dense * v;
  }
  if (rank() > 0) {
    // Loss factors' rank-r part: −U(K_r Uᵀ(q − q̄(t)) + C_r Uᵀq̇).
    lr_a.noalias() = lr_u.transpose() * q;
    lr_b.noalias() = lr_k * lr_a;
    lr_a.noalias() = lr_u.transpose() * v;
    lr_b.noalias() += lr_c * lr_a;
    lr_b -= mean_scale(profile.speed(t)) * lr_static_gas +
            profile.acceleration * lr_static_acceleration;
    f.noalias() -= lr_u * lr_b;
  }
  // Nonlinear shafts: the elastic torque T(Δθ) instead of k·Δθ (virtual work: −T·f_a on a,
  // +T·f_b on b).
  for (const Nonlinear& e : nonlinear) {
    const double d = twist(e, q);
    const double correction = nonlinear_torque(e, d).first - e.k * d;
    f[e.da] -= e.fa * correction;
    if (e.db >= 0) f[e.db] += e.fb * correction;
  }
  solve_mass(f);  // q̈ = M⁻¹(…)
  for (int i = 0; i < n; ++i) {
    ydot[2 * i] = v[i];
    ydot[2 * i + 1] = f[i];
  }
}

/// x ← M⁻¹x: diagonal, tree LDLᵀ or Cholesky solves (never an inverse).
inline void ShaftLineSystem::Impl::solve_mass(Eigen::VectorXd& x) const {
  if (lumped && tree) {
    x.array() /= md.array();
  } else if (tree) {
    mass_ldl->solve(x);
  } else {
    mass_llt.matrixL().solveInPlace(x);
    mass_llt.matrixU().solveInPlace(x);
  }
}

/// Column j of M⁻¹A for A given by its action (for the dense/band Jacobian).
inline void ShaftLineSystem::Impl::jacobian(double t, const double* y,
                                            const integrators::JacobianWriter& set) {
  update_tangent(y);
  if (has_transients()) linearise_transients(t, y);
  for (int i = 0; i < n; ++i) set(2 * i, 2 * i + 1, 1.0);  // d q/dt = q̇
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < n; ++j) {
      w.setZero();
      w[j] = 1.0;
      if (tree) {
        tree_multiply(parent, pass == 0 ? kd_t : cd, pass == 0 ? ke_t : ce, w, r);
        attached_multiply(pass == 0 ? kx : cx, w, r);
      } else {
        r.noalias() = (pass == 0 ? k_dense_t : c_dense) * w;
      }
      if (rank() > 0) {  // the loss factors' U K_r Uᵀ, U C_r Uᵀ
        r.noalias() += lr_u * ((pass == 0 ? lr_k : lr_c) * lr_u.row(j).transpose());
      }
      if (pass == 1 && has_transients() && z_gain[j] != 0) {
        r -= z_gain[j] * z_force.col(nz);  // the governor's speed feedback B·gᵀ
      }
      solve_mass(r);
      // ∂q̈/∂q = −M⁻¹K, ∂q̈/∂q̇ = −M⁻¹C
      for (int i = 0; i < n; ++i) {
        if (r[i] != 0) set(2 * i + 1, 2 * j + pass, -r[i]);
      }
    }
  }
  // The extra states: ∂q̈/∂z = M⁻¹∂f/∂z, ∂ż/∂q̇, ∂ż/∂z.
  for (int a = 0; a < nz; ++a) {
    r = z_force.col(a);
    solve_mass(r);
    for (int i = 0; i < n; ++i) {
      if (r[i] != 0) set(2 * i + 1, 2 * n + a, r[i]);
    }
    for (int j = 0; j < n; ++j) {
      if (z_zv(a, j) != 0) set(2 * n + a, 2 * j + 1, z_zv(a, j));
    }
    for (int b = 0; b < nz; ++b) {
      if (z_zz(a, b) != 0) set(2 * n + a, 2 * n + b, z_zz(a, b));
    }
  }
}

inline void ShaftLineSystem::Impl::newton_factor(double t, const double* y, double g) {
  // I − γJ reduces to M + γC + γ²K (docs/time-domain.md, "Newton matrix"), K the tangent
  // stiffness at y for nonlinear shafts.
  update_tangent(y);
  gamma = g;
  w = md + g * cd + (g * g) * kd_t;
  r = me + g * ce + (g * g) * ke_t;
  if (attached.empty()) {
    newton_ldl->factor(w, r);
  } else {
    newton_ldl->factor(w, r, mx + g * cx + (g * g) * kx, 0.0);
  }
  if (newton_ldl->replaced_zero_pivot()) {
    throw NumericalError(
        fmt::format("time domain: the Newton matrix M + γC + γ²K is singular at γ = {:.6g} s", g));
  }
  if (rank() > 0) {
    // + U(γC_r + γ²K_r)Uᵀ of the loss factors, by Sherman–Morrison–Woodbury (O(n·r)).
    newton_lr.factor(lr_u, g * lr_c + (g * g) * lr_k,
                     [this](Eigen::VectorXd& x) { newton_ldl->solve(x); });
  }
  if (has_transients()) {
    // The extra states by block elimination (docs/time-domain.md "Governor"): with
    // N = M + γC + γ²K, W = N⁻¹[∂f/∂z, B] and ξ = (x_z, σ = gᵀx_v), x_v = w₀ + γWξ and
    //   (I − γA_zz − γ²A_zv W_z) x_z − γ²A_zv W_B σ = b_z + γA_zv w₀,
    //   −γ gᵀW_z x_z + (1 − γ gᵀW_B) σ = gᵀw₀.
    linearise_transients(t, y);
    for (int a = 0; a <= nz; ++a) {
      z_col = z_force.col(a);
      newton_ldl->solve(z_col);
      if (rank() > 0) newton_lr.correct(z_col);
      z_w.col(a) = z_col;
    }
    z_s.setZero();
    z_s.topLeftCorner(nz, nz).setIdentity();
    z_s.topLeftCorner(nz, nz) -= g * z_zz;
    z_s.topRows(nz).noalias() -= (g * g) * (z_zv * z_w);
    z_s.bottomRows(1).noalias() = -g * (z_gain.transpose() * z_w);
    z_s(nz, nz) += 1.0;
    z_lu.compute(z_s);
  }
}

inline void ShaftLineSystem::Impl::newton_solve(double* b) {
  // x_q − γ x_v = b_q;  (M + γC + γ²K) x_v = M b_v − γ K b_q;  x_q = b_q + γ x_v.
  unpack(b);
  // f = M b_v − γ K b_q = −((−M) b_v + K (γ b_q)): w = γ b_q, then one pass.
  w = gamma * q;
  f.setZero();
  tree_subtract_two(parent, kd_t, ke_t, w, negative_md, negative_me, v, f);
  for (int a : attached) {
    const int sc = tree->second(a);
    f[a] -= kx[a] * w[sc] + negative_mx[a] * v[sc];
    f[sc] -= kx[a] * w[a] + negative_mx[a] * v[a];
  }
  if (rank() > 0) {  // − γ U K_r Uᵀ b_q
    lr_a.noalias() = lr_u.transpose() * w;
    lr_b.noalias() = lr_k * lr_a;
    f.noalias() -= lr_u * lr_b;
  }
  newton_ldl->solve(f);
  if (rank() > 0) newton_lr.correct(f);
  if (has_transients()) {
    // f = w₀; ξ from the reduced system (newton_factor), then x_v = w₀ + γWξ.
    const double* bz = b + 2 * n;
    for (int a = 0; a < nz; ++a) z_rhs[a] = bz[a];
    z_rhs.head(nz).noalias() += gamma * (z_zv * f);
    z_rhs[nz] = z_gain.dot(f);
    z_xi = z_lu.solve(z_rhs);
    f.noalias() += gamma * (z_w * z_xi);
    for (int a = 0; a < nz; ++a) b[2 * n + a] = z_xi[a];
  }
  for (int i = 0; i < n; ++i) {
    b[2 * i] = q[i] + gamma * f[i];
    b[2 * i + 1] = f[i];
  }
}

ShaftLineSystem::ShaftLineSystem(const Model& model, const TimeDomainOptions& options,
                                 const SpeedProfile& profile, double max_excitation_frequency)
    : impl_(std::make_unique<Impl>(model, options, profile, max_excitation_frequency)) {}

ShaftLineSystem::~ShaftLineSystem() = default;

int ShaftLineSystem::size() const {
  return impl_->nt();
}

void ShaftLineSystem::rhs(double t, const double* y, double* ydot) {
  impl_->rhs(t, y, ydot);
}

void ShaftLineSystem::jacobian(double t, const double* y, const integrators::JacobianWriter& set) {
  impl_->jacobian(t, y, set);
}

bool ShaftLineSystem::jacobian_depends_on_state() const {
  return !impl_->nonlinear.empty() || impl_->has_transients();
}

std::string ShaftLineSystem::state_name(int i) const {
  const Model& m = impl_->model;
  int dof = i / 2;
  const char* kind = i % 2 == 0 ? "vibratory angle" : "vibratory speed";
  if (impl_->cb) {
    const CbReduction& cb = *impl_->cb;
    if (dof >= cb.kept) {
      const CbReduction::Modal& mo = cb.modal[static_cast<std::size_t>(dof - cb.kept)];
      return fmt::format("{} of fixed-interface mode {} ({:.5g} Hz) of shaft \"{}\"",
                         i % 2 == 0 ? "modal coordinate" : "modal velocity", mo.number,
                         units::rad_per_s_to_hz(mo.omega),
                         m.shafts[static_cast<std::size_t>(mo.shaft)].id);
    }
    dof = cb.model_dof[static_cast<std::size_t>(dof)];
  }
  // A coordinate may carry several stations (a gear group): name its first disc, else its
  // first FE inner node.
  const models::Station* node = nullptr;
  for (const models::Station& st : m.stations) {
    if (st.dof != dof) continue;
    if (st.disc >= 0) {
      return fmt::format("{} of disc \"{}\"", kind, m.discs[static_cast<std::size_t>(st.disc)].id);
    }
    if (node == nullptr) node = &st;
  }
  if (node != nullptr) {
    return fmt::format("{} of node {} of shaft \"{}\"", kind, node->node,
                       m.shafts[static_cast<std::size_t>(node->shaft)].id);
  }
  return fmt::format("{} of coordinate {}", kind, dof);
}

std::string ShaftLineSystem::describe_time(double t) const {
  return fmt::format("reference disc at {:.6g} rpm",
                     units::rad_per_s_to_rpm(impl_->profile.speed(t)));
}

bool ShaftLineSystem::is_affine() const {
  // (1) is affine in (q, q̇) when the excitation does not depend on the state (prescribed
  // angles: no crank-angle feedback, hence no governor either) and every shaft is linear; the
  // structured solver then solves the exact Newton matrix M + γC + γ²K.
  const Impl& s = *impl_;
  // A run-up's load-line propeller damping varies with Ω(t) outside the Newton matrix.
  return s.tree && s.nonlinear.empty() && s.governor_stiffness == 0 && s.propeller_runup.empty() &&
         !s.has_transients() && s.options.excitation_angle == ExcitationAngle::kPrescribed;
}

std::pair<int, int> ShaftLineSystem::bandwidths() const {
  // Interleaved states: coordinate coupling b gives lower 2b + 1, upper 2b (and ≥ 1 for q̇).
  int b = 0;
  for (const Eigen::SparseMatrix<double>* a :
       {&impl_->model.stiffness, &impl_->model.damping, &impl_->model.hysteretic}) {
    for (int col = 0; col < a->outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(*a, col); it; ++it) {
        b = std::max(b, std::abs(static_cast<int>(it.row()) - col));
      }
    }
  }
  return {2 * b + 1, std::max(1, 2 * b)};
}

bool ShaftLineSystem::has_newton_solver() const {
  return impl_->tree.has_value();
}

void ShaftLineSystem::newton_factor(double t, const double* y, double gamma) {
  impl_->newton_factor(t, y, gamma);
}

void ShaftLineSystem::newton_solve(double* b) {
  impl_->newton_solve(b);
}

const Model& ShaftLineSystem::model() const {
  return impl_->model;
}

const std::vector<ReducedShaft>& ShaftLineSystem::reduced_shafts() const {
  static const std::vector<ReducedShaft> none;
  return impl_->cb ? impl_->cb->shafts : none;
}

double ShaftLineSystem::fe_cutoff() const {
  return impl_->cb ? impl_->fe_cutoff : 0.0;
}

double ShaftLineSystem::hysteretic_frequency() const {
  return impl_->omega_eq;
}

const LossFactorModel& ShaftLineSystem::loss_factor_model() const {
  return impl_->loss;
}

std::optional<OptionProblem> TimeDomainOptions::validate(const models::Model& /*model*/) const {
  if (!(relative_tolerance > 0) || !std::isfinite(relative_tolerance))
    return OptionProblem{"relative_tolerance",
                         "a relative tolerance > 0",
                         fmt::format("{:g}", relative_tolerance),
                         {}};
  if (max_order && (*max_order < 1 || *max_order > 5))
    return OptionProblem{"max_order", "a BDF order of 1 to 5", fmt::format("{}", *max_order), {}};
  if (max_steps < 1)
    return OptionProblem{"max_steps", "a step limit > 0", fmt::format("{}", max_steps), {}};
  if (!(fe_cutoff_ratio >= 1) || !std::isfinite(fe_cutoff_ratio))
    return OptionProblem{
        "fe_cutoff_ratio", "a cutoff ratio >= 1", fmt::format("{:g}", fe_cutoff_ratio), {}};
  if (!(hysteretic_frequency >= 0) || !std::isfinite(hysteretic_frequency))
    return OptionProblem{"hysteretic_frequency",
                         "a frequency >= 0 rad/s (0: modal representation)",
                         fmt::format("{:g}", hysteretic_frequency),
                         {}};
  return std::nullopt;
}

integrators::LinearSolverKind ShaftLineSystem::solver_kind(TimeSolver requested) const {
  using K = integrators::LinearSolverKind;
  switch (requested) {
    case TimeSolver::kAuto:
      return impl_->tree ? K::kStructured : K::kDense;
    case TimeSolver::kStructured:
      if (!impl_->tree) {
        throw OptionError(
            "TimeDomainOptions",
            {"solver", "a model whose couplings form a tree, without modal damping (structured)",
             impl_->model.has_modal_damping() ? "modal_damping_ratio > 0" : "a loop of shafts",
             "use `solver` dense"});
      }
      return K::kStructured;
    case TimeSolver::kDense:
      return K::kDense;
    case TimeSolver::kBand:
      if (impl_->has_transients()) {
        throw OptionError(
            "TimeDomainOptions",
            {"solver", "a banded Newton matrix for the band solver",
             "a governor, ice impacts or clutches (their states couple distant coordinates)",
             "use `solver` structured or dense"});
      }
      if (impl_->rank() > 0) {
        throw OptionError(
            "TimeDomainOptions",
            {"solver", "a banded Newton matrix for the band solver",
             "loss factors (their modal representation couples every coordinate)",
             "use `solver` structured or dense, or `hysteretic_frequency` for the equivalent "
             "viscous model"});
      }
      if (!impl_->lumped || !impl_->tree) {
        throw OptionError("TimeDomainOptions",
                          {"solver", "lumped (diagonal) masses and a tree for the band solver",
                           "consistent-mass FE shafts or a dense damping matrix",
                           "use `solver` structured or dense"});
      }
      return K::kBand;
  }
  return K::kDense;
}

std::size_t ShaftLineSystem::signal_count() const {
  return impl_->model.elements.size() + 2 * impl_->model.discs.size() + impl_->transmitted.size();
}

bool ShaftLineSystem::outputs_need_rate() const {
  return !impl_->recovered_blocks.empty();
}

void ShaftLineSystem::outputs(double t, const double* y, const double* ydot,
                              std::span<double> signals) {
  Impl& s = *impl_;
  const Model& m = s.model;
  const std::size_t ne = m.elements.size(), nd = m.discs.size();
  double* torque = signals.data();
  for (const Impl::Twist& o : s.coupled_output) {
    torque[o.out] = o.k * (o.fa * y[o.ya] - o.fb * y[o.yb]);
  }
  for (const Impl::Twist& o : s.grounded_output) torque[o.out] = o.k * (o.fa * y[o.ya]);
  if (!s.recovered_blocks.empty()) {
    // Inner elements of reduced FE shafts: (6) with q̈ from the integrator's interpolated ẏ
    // (or, without one, from the right-hand side at (t, y)).
    if (ydot == nullptr) {
      s.rhs(t, y, s.output_rate.data());
      ydot = s.output_rate.data();
    }
    const int top = 2 * s.n;
    for (Impl::RecoveredBlock& block : s.recovered_blocks) {
      for (std::size_t c = 0; c < block.columns.size(); ++c) {
        const int j = block.columns[c];
        block.input[static_cast<Eigen::Index>(c)] = j < top ? y[j] : ydot[j - top];
      }
      block.output.noalias() = block.map * block.input;
      for (std::size_t r = 0; r < block.elements.size(); ++r) {
        torque[block.elements[r]] = block.output[static_cast<Eigen::Index>(r)];
      }
    }
  }
  for (const Impl::Nonlinear& nl : s.nonlinear) {
    // T(Δθ), not k·Δθ (a nonlinear shaft is never reduced: its ends are coordinates).
    double d = nl.fa * y[2 * nl.da];
    if (nl.db >= 0) d -= nl.fb * y[2 * nl.db];
    torque[nl.element] = Impl::nonlinear_torque(nl, d).first;
  }
  for (const Impl::Clutch& c : s.clutches) {
    // The elastic part of the clutch's torque, k·e (the transmitted torque adds c·w below);
    // T = k·e + c·(w − ṡ) is clutch_outputs()'s.
    torque[c.element] = c.k * y[2 * s.n + c.state];
  }
  double* angle = torque + ne;
  double* velocity = angle + nd;
  for (std::size_t d = 0; d < nd; ++d) {
    const Impl::DiscOutput& o = s.disc_output[d];
    angle[d] = o.f * y[o.y];
    velocity[d] = o.f * y[o.y + 1];
  }
  if (s.transmitted.empty()) return;
  // T = T_elastic + (c + ηk/ω_c)·Δθ̇ + Σ_r ηk·d_r·(1/ω_r − 1/ω_c)·ṗ_r (docs/time-domain.md).
  double* transmitted = velocity + nd;
  for (const Impl::Twist& o : s.coupled_transmitted) {
    transmitted[o.out] = torque[s.transmitted_element[static_cast<std::size_t>(o.out)]] +
                         o.k * (o.fa * y[o.ya + 1] - o.fb * y[o.yb + 1]);
  }
  for (const Impl::Twist& o : s.grounded_transmitted) {
    transmitted[o.out] =
        torque[s.transmitted_element[static_cast<std::size_t>(o.out)]] + o.k * (o.fa * y[o.ya + 1]);
  }
  for (const Impl::Clutch& c : s.clutches) {
    // A clutch's transmitted torque is its T (k·e + c·(w − ṡ)), not k·e + c·w.
    for (std::size_t j = 0; j < s.transmitted_element.size(); ++j) {
      if (s.transmitted_element[j] != c.element) continue;
      transmitted[j] =
          Impl::clutch_point(c, y[2 * s.n + c.state], Impl::clutch_slip_speed(c, y), c.capacity(t))
              .torque;
    }
  }
  if (s.transmitted_modal.size() > 0) {
    s.unpack(y);
    s.modal_velocity.noalias() = s.lr_u.transpose() * s.v;
    for (std::size_t j = 0; j < s.transmitted.size(); ++j) {
      transmitted[j] += s.transmitted_modal.row(static_cast<Eigen::Index>(j)).dot(s.modal_velocity);
    }
  }
}

bool ShaftLineSystem::has_governor() const {
  return impl_->governor.has_value();
}

std::size_t ShaftLineSystem::ice_count() const {
  return impl_->ice.size();
}

void ShaftLineSystem::transient_outputs(double t, const double* y,
                                        std::span<double> signals) const {
  const Impl& s = *impl_;
  signals[0] = signals[1] = 0.0;
  if (s.governor) {
    const Impl::Governor& g = *s.governor;
    signals[0] = s.governor_point(t, y).u;
    signals[1] = g.sensor_speed * s.profile.speed(t) + g.sensor_factor * y[2 * g.sensor_dof + 1];
  }
  for (std::size_t i = 0; i < s.ice.size(); ++i) {
    signals[2 + i] = s.ice[i].sequence.torque(y[2 * s.n + s.ice[i].state]).first;
  }
}

void ShaftLineSystem::transient_initial_state(std::vector<double>& y0,
                                              std::vector<double>& scale) const {
  const Impl& s = *impl_;
  const auto top = static_cast<std::size_t>(2 * s.n);
  y0.resize(top);
  scale.resize(top);
  y0.resize(static_cast<std::size_t>(s.nt()), 0.0);
  scale.resize(static_cast<std::size_t>(s.nt()), 0.0);
  if (s.governor) {
    // The balance of the start: x_i = u = b = u₀ (c = u₀ at ω = ω₀); scales T_rated [N·m].
    const Impl::Governor& g = *s.governor;
    for (const int i : {g.integrator, g.actuator, g.charge_air}) {
      if (i < 0) continue;
      y0[top + static_cast<std::size_t>(i)] = g.initial;
      scale[top + static_cast<std::size_t>(i)] = g.rated;
    }
    if (g.filter >= 0) {  // the filtered speed starts at the run's speed ω₀ [rad/s]
      y0[top + static_cast<std::size_t>(g.filter)] = g.set_speed - g.sigma * g.initial;
      scale[top + static_cast<std::size_t>(g.filter)] = std::max(1.0, std::abs(g.set_speed));
    }
  }
  for (const Impl::Ice& c : s.ice) {
    scale[top + static_cast<std::size_t>(c.state)] = 2.0 * units::kPi;  // ψ [rad]
  }
  for (const Impl::Clutch& c : s.clutches) {
    // e: the shaft's twist when engaged (its torque as K gives it), else 0 (open); scale
    // T_max/k [rad]. E: 0; scale T_max·2π [J] (one revolution of slip at the capacity).
    const auto ie = top + static_cast<std::size_t>(c.state);
    y0[ie] = c.spec->engaged ? c.fa * y0[static_cast<std::size_t>(2 * c.da)] -
                                   c.fb * y0[static_cast<std::size_t>(2 * c.db)]
                             : 0.0;
    scale[ie] = c.spec->capacity / c.k;
    y0[ie + 1] = 0.0;
    scale[ie + 1] = 2.0 * units::kPi * c.spec->capacity;
  }
}

std::size_t ShaftLineSystem::clutch_count() const {
  return impl_->clutches.size();
}

int ShaftLineSystem::clutch_shaft(std::size_t i) const {
  return impl_->model.elements[impl_->clutches[i].element].shaft;
}

void ShaftLineSystem::clutch_outputs(std::size_t i, double t, const double* y,
                                     std::span<double> signals) const {
  const Impl& s = *impl_;
  const Impl::Clutch& c = s.clutches[i];
  const double w = Impl::clutch_slip_speed(c, y);
  const double capacity = c.capacity(t);
  const Impl::ClutchPoint p = Impl::clutch_point(c, y[2 * s.n + c.state], w, capacity);
  signals[0] = p.torque;
  signals[1] = w;
  signals[2] = p.slip;
  signals[3] = capacity;
  signals[4] = y[2 * s.n + c.state + 1];
}

const std::vector<int>& ShaftLineSystem::transmitted_shafts() const {
  return impl_->transmitted_shafts;
}

}  // namespace torsim::engine
