#include "engine/output/results_json.hpp"

#include <cmath>
#include <complex>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/output/json_writer.hpp"
#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/referred.hpp"

namespace torsim::engine {

using models::Model;

namespace {

/// check's "referred" block (docs/cli.md): the mass-elastic table at the reference disc's speed.
Json referred_to_json(const Model& model) {
  const models::ReferredSystem r = models::referred_system(model);
  Json j;
  j["reference_disc"] = model.discs[static_cast<std::size_t>(r.reference_disc)].id;
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    discs[model.discs[i].id] = {{"speed_ratio", r.discs[i].speed_ratio},
                                {"inertia_referred", r.discs[i].inertia_referred}};
  }
  j["discs"] = discs;
  Json shafts = Json::object();
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const models::ReferredShaft& s = r.shafts[i];
    Json e = {{"speed_ratio", s.speed_ratio}, {"stiffness_referred", s.stiffness_referred}};
    if (model.shafts[i].inertia > 0) e["inertia_referred"] = s.inertia_referred;
    if (s.equivalent_length) {
      e["equivalent_length_mm"] = *s.equivalent_length / units::kMmToM;
      e["reference_diameter_mm"] = *s.reference_diameter / units::kMmToM;
    }
    shafts[model.shafts[i].id] = e;
  }
  j["shafts"] = shafts;
  j["total_inertia"] = r.total_inertia;
  return j;
}

}  // namespace

Json check_to_json(const Model& model) {
  Json j;
  j["name"] = model.name;
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    const models::DiscData& d = model.discs[i];
    discs[d.id] = {{"inertia", d.inertia},
                   {"damping", d.damping},
                   {"speed_factor", model.stations[i].speed_factor}};
  }
  for (const models::LoadLineDamping& l : model.load_line_damping) {
    // discs[].propeller_damping: c(n) = factor·Q̄(n)/ω(n); "damping" above is its constant 0.
    discs[model.discs[static_cast<std::size_t>(l.disc)].id]["propeller_damping"] = {
        {"law", "load_line"}, {"factor", l.factor}};
  }
  j["discs"] = discs;
  Json shafts = Json::object();
  for (const models::ShaftData& s : model.shafts) {
    Json e = {{"stiffness", s.stiffness},
              {"from", model.discs[static_cast<std::size_t>(s.from)].id},
              {"to", s.to == models::kGround ? std::string(models::kGroundId)
                                             : model.discs[static_cast<std::size_t>(s.to)].id},
              {"damping", s.damping},
              {"loss_factor", s.loss_factor}};
    if (s.inertia > 0) {
      e["inertia"] = s.inertia;
      e["elements"] = s.element_count;
    }
    if (s.has_geometry()) e["length_m"] = s.length();
    shafts[s.id] = e;
  }
  j["shafts"] = shafts;
  Json gears = Json::object();
  for (const models::GearData& g : model.gears) {
    gears[g.id] = {{"from", model.discs[static_cast<std::size_t>(g.from)].id},
                   {"to", model.discs[static_cast<std::size_t>(g.to)].id},
                   {"speed_ratio", g.speed_ratio},
                   {"reverses", g.reverses}};
  }
  j["gears"] = gears;
  j["dofs"] = model.dynamic_dofs.size();
  j["condensed_dofs"] = model.massless_dofs.size();
  j["rigid_body_modes"] = model.rigid_body_modes;
  j["total_inertia"] = model.total_inertia();
  j["reference_disc"] = model.discs[static_cast<std::size_t>(model.reference_disc)].id;
  j["load_disc"] = model.discs[static_cast<std::size_t>(model.load_disc)].id;
  j["referred"] = referred_to_json(model);
  return j;
}

Json modes_to_json(const Model& model, const ModesResult& result) {
  Json j;
  j["name"] = model.name;
  j["method"] = result.method == ModesMethod::kEigen ? "eigen" : "holzer";
  Json modes = Json::array();
  for (std::size_t i = 0; i < result.modes.size(); ++i) {
    const Mode& m = result.modes[i];
    Json e;
    e["mode"] = i + 1;
    e["frequency_hz"] = units::rad_per_s_to_hz(m.omega);
    e["omega_rad_s"] = m.omega;
    e["rigid_body"] = m.rigid_body;
    Json shape = Json::object();
    for (std::size_t d = 0; d < model.discs.size(); ++d)
      shape[model.discs[d].id] = m.shape[static_cast<Eigen::Index>(d)];
    e["shape"] = shape;
    // Inner nodes of distributed-inertia shafts, from "from" to "to".
    Json inner = Json::object();
    for (std::size_t s = model.discs.size(); s < model.stations.size(); ++s) {
      const models::Station& st = model.stations[s];
      inner[model.shafts[static_cast<std::size_t>(st.shaft)].id].push_back(
          m.shape[static_cast<Eigen::Index>(s)]);
    }
    if (!inner.empty()) e["shaft_inner_shape"] = inner;
    Json nodes = Json::array();
    for (const ModeNode& n : m.nodes) {
      Json node = {{"shaft", model.shafts[static_cast<std::size_t>(n.shaft)].id},
                   {"flexibility_fraction", n.flexibility_fraction}};
      if (n.position >= 0) node["position_m"] = n.position;
      nodes.push_back(node);
    }
    e["nodes"] = nodes;
    modes.push_back(e);
  }
  j["modes"] = modes;
  return j;
}

double phase_deg(std::complex<double> z) {
  if (z == 0.0) return 0.0;
  const double deg = std::arg(z) / units::kDegToRad;
  return deg <= -180.0 ? deg + 360.0 : deg;
}

namespace {
std::vector<double> rpm(const std::vector<double>& speeds) {
  std::vector<double> out;
  for (double w : speeds) out.push_back(units::rad_per_s_to_rpm(w));
  return out;
}

/// One curve per order over the speeds: rows[k][v] for order k at speed v.
using OrderRows = std::vector<std::vector<double>>;

/// A named series of the per_order block.
struct PerOrderSeries {
  const char* key;
  OrderRows rows;
};

/// One shaft, disc or gear of the per_order block; `element` (shafts only) per speed, along the
/// shaft from its "from" end, 0-based.
struct PerOrderEntry {
  std::string id;
  std::vector<int> element;
  std::vector<PerOrderSeries> series;
};

/// The per_order block, written by both write_forced_json and forced_to_json.
struct PerOrderBlock {
  std::vector<PerOrderEntry> shafts, discs, gears;
};

/// |z| of every entry of x (speeds × orders), times ω_k = q_k·Ω with `times_omega` (the
/// velocity amplitude of an angle), and phase_deg(z).
void amplitude_and_phase(const Eigen::MatrixXcd& x, const ForcedResult& r, bool times_omega,
                         OrderRows& amplitude, OrderRows& phase) {
  const auto nv = static_cast<std::size_t>(x.rows());
  const auto no = static_cast<std::size_t>(x.cols());
  amplitude.assign(no, std::vector<double>(nv));
  phase.assign(no, std::vector<double>(nv));
  for (std::size_t k = 0; k < no; ++k) {
    for (std::size_t v = 0; v < nv; ++v) {
      const std::complex<double> z = x(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(k));
      const double scale = times_omega ? r.orders[k] * r.speeds[v] : 1.0;
      amplitude[k][v] = std::abs(z) * scale;
      phase[k][v] = phase_deg(z);
    }
  }
}

PerOrderBlock per_order_block(const Model& model, const ForcedResult& r) {
  // Without the phasors (a programming error) the block's rows would be empty: every loop
  // below runs over the sizes of what it reads.
  [[maybe_unused]] const auto nv = static_cast<Eigen::Index>(r.speeds.size());
  [[maybe_unused]] const auto no = static_cast<Eigen::Index>(r.orders.size());
  const auto sized = [&](const Eigen::MatrixXcd& x) -> const Eigen::MatrixXcd& {
    TORSIM_ASSERT(x.rows() == nv && x.cols() == no);  // the phasors were kept
    return x;
  };
  PerOrderBlock b;
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const ShaftResponse& s = r.shafts[i];
    TORSIM_ASSERT(s.order_element.size() == nv);
    PerOrderEntry e{model.shafts[i].id, {}, {{"amplitude_nm", {}}, {"phase_deg", {}}}};
    for (Eigen::Index v = 0; v < s.order_element.size(); ++v)
      e.element.push_back(s.order_element[v] - model.shafts[i].first_element);
    amplitude_and_phase(sized(s.order_phasor), r, false, e.series[0].rows, e.series[1].rows);
    b.shafts.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    const Eigen::MatrixXcd& x = sized(r.discs[i].order_phasor);
    PerOrderEntry e{model.discs[i].id,
                    {},
                    {{"amplitude_rad", {}}, {"phase_deg", {}}, {"velocity_amplitude_rad_s", {}}}};
    amplitude_and_phase(x, r, false, e.series[0].rows, e.series[1].rows);
    OrderRows unused;
    amplitude_and_phase(x, r, true, e.series[2].rows, unused);
    b.discs.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < model.gears.size(); ++i) {
    PerOrderEntry e{model.gears[i].id, {}, {{"amplitude_nm", {}}, {"phase_deg", {}}}};
    amplitude_and_phase(sized(r.gears[i].order_phasor), r, false, e.series[0].rows,
                        e.series[1].rows);
    b.gears.push_back(std::move(e));
  }
  return b;
}

/// The per_order block into `w` (its key written by the caller).
void write_per_order(JsonWriter& w, const PerOrderBlock& b) {
  const auto group = [&w](const char* name, const std::vector<PerOrderEntry>& entries,
                          bool shafts) {
    w.key(name);
    w.begin_object();
    for (const PerOrderEntry& e : entries) {
      w.key(e.id);
      w.begin_object();
      if (shafts) {
        w.key("element");
        w.begin_array();
        for (int n : e.element) w.integer(n);
        w.end_array();
      }
      for (const PerOrderSeries& s : e.series) {
        w.key(s.key);
        w.begin_array();
        for (const std::vector<double>& row : s.rows) w.numbers(row);
        w.end_array();
      }
      w.end_object();
    }
    w.end_object();
  };
  w.begin_object();
  group("shafts", b.shafts, true);
  group("discs", b.discs, false);
  group("gears", b.gears, false);
  w.end_object();
}

/// The per_order block as a value.
Json per_order_json(const PerOrderBlock& b) {
  const auto group = [](const std::vector<PerOrderEntry>& entries, bool shafts) {
    Json g = Json::object();
    for (const PerOrderEntry& e : entries) {
      Json j = Json::object();
      if (shafts) j["element"] = e.element;
      for (const PerOrderSeries& s : e.series) j[s.key] = s.rows;
      g[e.id] = j;
    }
    return g;
  };
  Json j;
  j["shafts"] = group(b.shafts, true);
  j["discs"] = group(b.discs, false);
  j["gears"] = group(b.gears, false);
  return j;
}
}  // namespace

void write_forced_json(std::ostream& out, const Model& model, const ForcedResult& r,
                       bool per_order) {
  JsonWriter w(out);
  w.begin_object();
  w.key("name");
  w.value(model.name);
  w.key("speeds_rpm");
  w.numbers(rpm(r.speeds));
  w.key("orders");
  w.numbers(r.orders);
  w.key("revolutions_per_cycle");
  w.value(r.revolutions_per_cycle);
  w.key("periodic");
  w.value(r.periodic);
  const auto series = [&w](const char* name, const Eigen::VectorXd& v, double scale = 1.0) {
    w.key(name);
    w.numbers(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())), scale);
  };
  w.key("shafts");
  w.begin_object();
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const ShaftResponse& s = r.shafts[i];
    w.key(model.shafts[i].id);
    w.begin_object();
    series("vibratory_torque_nm", s.vibratory_torque);
    if (s.transmitted_torque.size() > 0) series("transmitted_torque_nm", s.transmitted_torque);
    series("amplitude_sum_nm", s.amplitude_sum);
    if (s.stress.size() > 0) series("stress_mpa", s.stress, 1e-6);
    series("dissipated_power_w", s.dissipated_power);
    if (s.temperature.size() > 0) {  // a catalogue coupling's thermal iteration
      const Eigen::VectorXd celsius = s.temperature.array() - units::kCelsiusToKelvin;
      series("temperature_c", celsius);
    }
    w.end_object();
  }
  w.end_object();
  w.key("discs");
  w.begin_object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    const DiscResponse& d = r.discs[i];
    w.key(model.discs[i].id);
    w.begin_object();
    series("amplitude_rad", d.amplitude);
    series("cyclic_irregularity", d.cyclic_irregularity);
    w.end_object();
  }
  w.end_object();
  if (per_order) {
    w.key("per_order");
    write_per_order(w, per_order_block(model, r));
  }
  w.end_object();
}

Json forced_to_json(const Model& model, const ForcedResult& r, bool per_order) {
  // The document write_forced_json streams, built directly (the same values; nlohmann's dump
  // may print a number with one digit more than the stream).
  const auto series = [](const Eigen::VectorXd& v, double scale = 1.0) {
    std::vector<double> out;
    out.reserve(static_cast<std::size_t>(v.size()));
    for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(v[k] * scale);
    return out;
  };
  Json j;
  j["name"] = model.name;
  j["speeds_rpm"] = rpm(r.speeds);
  j["orders"] = r.orders;
  j["revolutions_per_cycle"] = r.revolutions_per_cycle;
  j["periodic"] = r.periodic;
  Json shafts = Json::object();
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const ShaftResponse& s = r.shafts[i];
    Json e;
    e["vibratory_torque_nm"] = series(s.vibratory_torque);
    if (s.transmitted_torque.size() > 0) e["transmitted_torque_nm"] = series(s.transmitted_torque);
    e["amplitude_sum_nm"] = series(s.amplitude_sum);
    if (s.stress.size() > 0) e["stress_mpa"] = series(s.stress, 1e-6);
    e["dissipated_power_w"] = series(s.dissipated_power);
    if (s.temperature.size() > 0) {  // a catalogue coupling's thermal iteration
      const Eigen::VectorXd celsius = s.temperature.array() - units::kCelsiusToKelvin;
      e["temperature_c"] = series(celsius);
    }
    shafts[model.shafts[i].id] = e;
  }
  j["shafts"] = shafts;
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    const DiscResponse& d = r.discs[i];
    discs[model.discs[i].id] = {{"amplitude_rad", series(d.amplitude)},
                                {"cyclic_irregularity", series(d.cyclic_irregularity)}};
  }
  j["discs"] = discs;
  if (per_order) j["per_order"] = per_order_json(per_order_block(model, r));
  return j;
}

Json campbell_to_json(const Model& model, const CampbellResult& r) {
  Json j;
  j["name"] = model.name;
  Json list = Json::array();
  for (const CriticalSpeed& c : r.critical_speeds) {
    list.push_back({{"mode", c.mode},
                    {"frequency_hz", units::rad_per_s_to_hz(c.omega)},
                    {"order", c.order},
                    {"speed_rpm", units::rad_per_s_to_rpm(c.speed)},
                    {"relative_excitation", c.relative_excitation},
                    {"major", c.major},
                    {"source", c.source}});
  }
  j["critical_speeds"] = list;
  Json diagram;
  diagram["speed_range_rpm"] = {units::rad_per_s_to_rpm(r.speed_min),
                                units::rad_per_s_to_rpm(r.speed_max)};
  std::vector<double> hz;
  for (double w : r.natural_frequencies) hz.push_back(units::rad_per_s_to_hz(w));
  diagram["natural_frequencies_hz"] = hz;
  diagram["orders"] = r.orders;
  diagram["order_sources"] = r.order_sources;
  j["diagram"] = diagram;
  return j;
}

Json excitation_to_json(const excitation::CylinderHarmonics& h, double mean_engine_torque) {
  Json j;
  j["speed_rpm"] = units::rad_per_s_to_rpm(h.reference_speed);
  j["crank_speed_rpm"] = units::rad_per_s_to_rpm(h.crank_speed);
  j["orders"] = h.orders;
  auto amplitudes = [](const std::vector<std::complex<double>>& v) {
    std::vector<double> out;
    for (const auto& z : v) out.push_back(std::abs(z));
    return out;
  };
  auto phases = [](const std::vector<std::complex<double>>& v) {
    std::vector<double> out;
    for (const auto& z : v) out.push_back(std::arg(z) / units::kDegToRad);
    return out;
  };
  j["gas_nm"] = amplitudes(h.gas);
  j["inertia_nm"] = amplitudes(h.inertia);
  j["total_nm"] = amplitudes(h.total);
  j["gas_phase_deg"] = phases(h.gas);
  j["inertia_phase_deg"] = phases(h.inertia);
  j["total_phase_deg"] = phases(h.total);
  j["mean_torque_nm"] = h.mean_torque;
  j["mean_engine_torque_nm"] = mean_engine_torque;
  j["gas_scale"] = h.gas_scale;
  j["mean_indicated_pressure_bar"] = h.mean_indicated_pressure / units::kBarToPa;
  j["misfire"] = h.misfire;
  return j;
}

Json cylinders_to_json(const models::Model& model) {
  Json a = Json::array();
  for (const models::CylinderData& c : model.cylinders) {
    const auto t = static_cast<std::size_t>(c.throw_index);
    a.push_back({{"name", c.name},
                 {"bank", c.bank_name},
                 {"throw", c.throw_index + 1},
                 {"disc", model.discs[static_cast<std::size_t>(model.throw_discs[t])].id},
                 {"bank_angle_deg", c.bank_angle / units::kDegToRad},
                 {"firing_angle_deg", c.firing_angle / units::kDegToRad}});
  }
  return a;
}

Json excitation_to_json(const models::Model& model, const excitation::CylinderHarmonics& h,
                        double mean_engine_torque,
                        const std::optional<excitation::ThrowHarmonics>& throws) {
  Json j = excitation_to_json(h, mean_engine_torque);
  if (!throws) return j;
  j["cylinders"] = cylinders_to_json(model);
  Json a = Json::array();
  for (std::size_t t = 0; t < throws->discs.size(); ++t) {
    Json names = Json::array();
    for (const models::CylinderData& c : model.cylinders) {
      if (c.throw_index == static_cast<int>(t)) names.push_back(c.name);
    }
    std::vector<double> amplitude, phase;
    for (const auto& z : throws->total[t]) {
      amplitude.push_back(std::abs(z));
      phase.push_back(std::arg(z) / units::kDegToRad);
    }
    a.push_back({{"disc", model.discs[static_cast<std::size_t>(throws->discs[t])].id},
                 {"cylinders", names},
                 {"total_nm", amplitude},
                 {"total_phase_deg", phase}});
  }
  j["throws"] = a;
  return j;
}

namespace {

Json solver_to_json(const SolverStatistics& s) {
  const integrators::IntegratorStatistics& c = s.counts;
  Json j = {{"steps", c.steps},
            {"rhs_evaluations", c.rhs_evaluations},
            {"jacobian_evaluations", c.jacobian_evaluations},
            {"linear_solver", s.linear_solver},
            {"linear_solver_setups", c.linear_solver_setups},
            {"linear_solves", c.linear_solves},
            {"nonlinear_iterations", c.nonlinear_iterations},
            {"nonlinear_convergence_failures", c.nonlinear_convergence_failures},
            {"error_test_failures", c.error_test_failures},
            {"relative_tolerance", s.relative_tolerance}};
  if (s.hysteretic_frequency > 0) {
    j["hysteretic_equivalent_frequency_hz"] = units::rad_per_s_to_hz(s.hysteretic_frequency);
  }
  if (!s.loss_factor_model.empty()) j["loss_factor_model"] = s.loss_factor_model;
  if (!s.reduced_shafts.empty()) {  // Craig–Bampton reduced FE shafts (docs/time-domain.md)
    Json reduced = Json::array();
    for (const ReducedShaft& r : s.reduced_shafts) {
      reduced.push_back({{"shaft", r.id},
                         {"inner_nodes", r.inner_nodes},
                         {"modes", r.modes},
                         {"highest_kept_hz", units::rad_per_s_to_hz(r.highest_kept)},
                         {"first_omitted_hz", units::rad_per_s_to_hz(r.first_omitted)}});
    }
    j["fe_reduction"] = {{"cutoff_hz", units::rad_per_s_to_hz(s.fe_cutoff)}, {"shafts", reduced}};
  }
  return j;
}

}  // namespace

Json transient_checks_to_json(const std::vector<TransientCheck>& checks) {
  Json out = Json::array();
  for (const TransientCheck& t : checks) {
    // Torques in N·m, M68 stresses in MPa.
    const double unit = t.stress ? 1e-6 : 1.0;
    const char* suffix = t.stress ? "_mpa" : "_nm";
    Json j = {{"shaft", t.check.element}, {"limit", t.limit}, {"kind", t.check.kind}};
    j[std::string("allowed") + suffix] = t.allowed * unit;
    j[std::string(t.stress ? "stress" : "peak") + suffix] = t.actual * unit;
    j["peak_time_s"] = t.time >= 0 ? Json(t.time) : Json(nullptr);
    j["ratio"] = t.check.worst_ratio;
    j["pass"] = t.check.pass;
    if (!t.check.section.empty()) j["section"] = t.check.section;
    out.push_back(j);
  }
  return out;
}

Json simulate_to_json(const Model& model, const SimulateResult& r,
                      const models::LimitsSpec* limits) {
  Json j;
  j["speed_rpm"] = units::rad_per_s_to_rpm(r.speed);
  j["duration_s"] = r.duration;
  j["cycles"] = r.cycles;
  if (r.sample_interval > 0) j["sample_interval_s"] = r.sample_interval;
  j["revolutions_per_cycle"] = r.revolutions_per_cycle;
  j["converged"] = r.converged;
  j["cycle_change"] = r.cycle_change;
  Json shafts = Json::object();
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const ShaftSteady& s = r.shafts[i];
    Json e = {{"vibratory_torque_nm", s.vibratory_torque}};
    if (s.transmitted_torque >= 0) e["transmitted_torque_nm"] = s.transmitted_torque;
    e["mean_torque_nm"] = s.mean_torque;
    if (s.stress >= 0) e["stress_mpa"] = s.stress * 1e-6;
    if (s.peak_torque >= 0) e["peak_torque_nm"] = s.peak_torque;
    if (s.peak_transmitted_torque >= 0) {
      e["peak_transmitted_torque_nm"] = s.peak_transmitted_torque;
    }
    if (s.peak_time >= 0) {
      e["peak_time_s"] = s.peak_time;
      e["peak_sign"] = s.peak_sign;
    }
    if (s.peak_transmitted_time >= 0) e["peak_transmitted_time_s"] = s.peak_transmitted_time;
    shafts[model.shafts[i].id] = e;
  }
  j["shafts"] = shafts;
  if (r.governor || !r.ice.empty() || !r.clutches.empty() || !model.events.empty()) {
    Json tr = Json::object();
    if (r.governor) {
      const GovernorHistory& g = *r.governor;
      tr["governor"] = {{"min_speed_rpm", units::rad_per_s_to_rpm(g.min_speed)},
                        {"min_speed_time_s", g.min_speed_time},
                        {"max_speed_rpm", units::rad_per_s_to_rpm(g.max_speed)},
                        {"max_speed_time_s", g.max_speed_time},
                        {"final_speed_rpm", units::rad_per_s_to_rpm(g.final_speed)},
                        {"initial_torque_nm", g.initial_torque},
                        {"max_torque_nm", g.max_torque},
                        {"max_torque_time_s", g.max_torque_time},
                        {"min_torque_nm", g.min_torque},
                        {"min_torque_time_s", g.min_torque_time},
                        {"final_torque_nm", g.final_torque}};
    }
    Json ice = Json::array();
    for (const IceHistory& h : r.ice) {
      ice.push_back({{"peak_torque_nm", h.peak_torque}, {"mean_torque_nm", h.mean_torque}});
    }
    if (!r.ice.empty()) tr["ice"] = ice;
    if (!r.clutches.empty()) {  // docs/time-domain.md "Clutch"
      Json clutches = Json::array();
      auto time_or_null = [](double t) { return t >= 0 ? Json(t) : Json(nullptr); };
      for (const ClutchHistory& c : r.clutches) {
        clutches.push_back(
            {{"shaft", model.shafts[static_cast<std::size_t>(c.shaft)].id},
             {"torque_capacity_nm", c.capacity},
             {"engagement_start_s", c.engagement_start},
             {"lock_up_s", time_or_null(c.first_lock_up)},
             {"slip_time_s",
              c.first_lock_up >= 0 ? Json(c.first_lock_up - c.engagement_start) : Json(nullptr)},
             {"last_lock_up_s", time_or_null(c.last_lock_up)},
             {"slip_phases", c.slip_phases},
             {"slipping_at_end", c.slipping_at_end},
             {"peak_torque_nm", c.peak_torque},
             {"peak_time_s", c.peak_time},
             {"max_slip_speed_rpm", units::rad_per_s_to_rpm(c.max_slip_speed)},
             {"dissipated_energy_j", c.dissipated_energy}});
      }
      tr["clutches"] = clutches;
    }
    if (limits != nullptr) {
      // The peaks against the limits that hold for transients (engine/jobs/transient_cases.hpp
      // transient_peak_checks; without the study's rated speed no M68 τ_T).
      tr["assessment"] =
          transient_checks_to_json(transient_peak_checks(model, *limits, r, std::nan("")));
    }
    j["transient"] = tr;
  }
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    discs[model.discs[i].id] = {{"cyclic_irregularity", r.discs[i].cyclic_irregularity},
                                {"amplitude_rad", r.discs[i].amplitude}};
  }
  j["discs"] = discs;
  j["solver"] = solver_to_json(r.solver);
  return j;
}

Json runup_to_json(const Model& model, const RunupResult& r) {
  Json j;
  Json speeds = Json::array();
  for (double s : r.speeds) speeds.push_back(units::rad_per_s_to_rpm(s));
  j["speeds_rpm"] = speeds;
  j["duration_s"] = r.duration;
  j["revolutions_per_cycle"] = r.revolutions_per_cycle;
  j["warnings"] = r.warnings;
  Json shafts = Json::object();
  for (std::size_t i = 0; i < model.shafts.size(); ++i) {
    const RunupResult::Shaft& s = r.shafts[i];
    Json e = {{"vibratory_torque_nm", s.vibratory_torque}};
    if (!s.transmitted_torque.empty()) e["transmitted_torque_nm"] = s.transmitted_torque;
    e["peak_vibratory_torque_nm"] = s.peak;
    e["peak_at_rpm"] = units::rad_per_s_to_rpm(s.peak_speed);
    if (!s.transmitted_torque.empty()) {
      e["peak_transmitted_torque_nm"] = s.peak_transmitted;
      e["peak_transmitted_at_rpm"] = units::rad_per_s_to_rpm(s.peak_transmitted_speed);
    }
    if (!s.stress.empty()) {
      Json stress = Json::array();
      for (double x : s.stress) stress.push_back(x * 1e-6);
      e["stress_mpa"] = stress;
    }
    shafts[model.shafts[i].id] = e;
  }
  j["shafts"] = shafts;
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    discs[model.discs[i].id] = {{"cyclic_irregularity", r.cyclic_irregularity[i]}};
  }
  j["discs"] = discs;
  j["solver"] = solver_to_json(r.solver);
  return j;
}

}  // namespace torsim::engine
