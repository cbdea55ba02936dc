#include "models/input/scenario_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/engine_cylinders.hpp"
#include "models/input/clutch_loader.hpp"
#include "models/input/generator_loader.hpp"
#include "models/input/json_reader.hpp"
#include "models/input/transient_cases_loader.hpp"

namespace torsim::models {

namespace {

using json::Bound;
using json::Object;
using json::Value;

constexpr double kMm = units::kMmToM;

/// What every id-referencing key may point at.
enum class IdKind { kDisc, kShaft, kGear };

struct IdTable {
  std::map<std::string, std::pair<IdKind, std::string>> ids;  // id -> kind, path of definition

  void add(const Value& v, const std::string& id, IdKind kind) {
    if (id == kGroundId) v.fail("an id other than \"ground\" (reserved for the fixed end)");
    const auto [it, inserted] = ids.emplace(id, std::make_pair(kind, v.path()));
    if (!inserted) {
      v.fail("an id unique across discs, shafts and gears",
             fmt::format("\"{}\" is already used at {}", id, it->second.second));
    }
  }
  bool is(const std::string& id, IdKind kind) const {
    const auto it = ids.find(id);
    return it != ids.end() && it->second.first == kind;
  }
  /// Reads a string that must name an existing id of the given kind.
  std::string reference(const Value& v, IdKind kind, bool allow_ground = false) const {
    if (!v.json().is_string()) v.fail(expected(kind, allow_ground));
    const std::string id = v.json().get<std::string>();
    if (allow_ground && id == kGroundId) return id;
    if (!is(id, kind)) v.fail(expected(kind, allow_ground), hint_for(id, kind));
    return id;
  }
  static std::string expected(IdKind kind, bool allow_ground) {
    const char* what = kind == IdKind::kDisc    ? "the id of a disc"
                       : kind == IdKind::kShaft ? "the id of a shaft"
                                                : "the id of a gear";
    return allow_ground ? fmt::format("{} or \"ground\"", what) : std::string(what);
  }
  std::string hint_for(const std::string& id, IdKind kind) const {
    const auto it = ids.find(id);
    if (it == ids.end()) return "no disc, shaft or gear has this id";
    (void)kind;
    const char* actual = it->second.first == IdKind::kDisc    ? "disc"
                         : it->second.first == IdKind::kShaft ? "shaft"
                                                              : "gear";
    return fmt::format("\"{}\" is a {} (defined at {})", id, actual, it->second.second);
  }
};

ShaftSection read_section(const Value& v) {
  const Object o(v, {"length_mm", "outer_diameter_mm", "inner_diameter_mm"});
  ShaftSection s;
  s.length = o.number("length_mm", json::positive()) * kMm;
  s.outer_diameter = o.number("outer_diameter_mm", json::positive()) * kMm;
  const double di_mm = o.number_or("inner_diameter_mm", 0.0, json::non_negative());
  if (!(di_mm < s.outer_diameter / kMm)) {
    o.fail_key("inner_diameter_mm",
               fmt::format("a bore smaller than outer_diameter_mm ({:g})", s.outer_diameter / kMm));
  }
  s.inner_diameter = di_mm * kMm;
  o.finish();
  return s;
}

CrankThrowGeometry read_crank_throw(const Value& v) {
  const Object o(v, {"formula", "journal_diameter_mm", "journal_bore_mm", "journal_length_mm",
                     "pin_diameter_mm", "pin_bore_mm", "pin_length_mm", "web_thickness_mm",
                     "web_width_mm", "crank_radius_mm"});
  CrankThrowGeometry g;
  const std::string formula = o.string_or("formula", "carter");
  if (formula == "carter") {
    g.formula = CrankThrowFormula::kCarter;
  } else if (formula == "wilson") {
    g.formula = CrankThrowFormula::kKerWilson;
  } else {
    o.fail_key("formula", "\"carter\" or \"wilson\"");
  }
  const Bound pos = json::positive();
  g.journal_diameter = o.number("journal_diameter_mm", pos) * kMm;
  g.journal_length = o.number("journal_length_mm", pos) * kMm;
  g.pin_diameter = o.number("pin_diameter_mm", pos) * kMm;
  g.pin_length = o.number("pin_length_mm", pos) * kMm;
  g.web_thickness = o.number("web_thickness_mm", pos) * kMm;
  g.web_width = o.number("web_width_mm", pos) * kMm;
  g.crank_radius = o.number("crank_radius_mm", pos) * kMm;
  g.journal_bore =
      o.number_or("journal_bore_mm", 0.0, json::half_open(0.0, g.journal_diameter / kMm)) * kMm;
  g.pin_bore = o.number_or("pin_bore_mm", 0.0, json::half_open(0.0, g.pin_diameter / kMm)) * kMm;
  if (g.formula == CrankThrowFormula::kKerWilson &&
      !(g.crank_radius > 0.2 * (g.journal_diameter + g.pin_diameter))) {
    o.fail_key("crank_radius_mm",
               fmt::format("a crank radius > 0.2·(journal + pin diameter) = {:g} mm for Ker "
                           "Wilson's web term",
                           0.2 * (g.journal_diameter + g.pin_diameter) / kMm),
               "use formula \"carter\" or give the stiffness");
  }
  o.finish();
  return g;
}

/// discs[].propeller_damping (docs/scenario-format.md): c(n) = factor·Q̄(n)/ω(n) of the load
/// line. Whether the disc is the load disc and the engine has a load line is checked where both
/// are known (models/assembly.cpp).
PropellerDampingSpec read_propeller_damping(const Value& v) {
  const Object o(v, {"law", "factor"});
  PropellerDampingSpec p;
  const std::string law = o.string("law");
  if (law != "load_line") {
    o.fail_key("law", "\"load_line\"", "c(n) = factor·Q(n)/ω(n) along engine.load_line");
  }
  p.factor = o.number_or("factor", 2.0, json::Bound{0.0, true, 10.0, false});
  o.finish();
  return p;
}

DiscSpec read_disc(const Value& v, IdTable& ids) {
  const Object o(v, {"id", "inertia", "damping", "propeller_damping"});
  DiscSpec d;
  const Value id = o.required("id");
  d.id = id.string();
  ids.add(id, d.id, IdKind::kDisc);
  d.inertia = o.optional_number("inertia", json::non_negative());
  d.damping = o.number_or("damping", 0.0, json::non_negative());
  if (const auto p = o.optional("propeller_damping")) {
    if (o.has("damping")) {
      p->fail("no \"propeller_damping\" with \"damping\" on the same disc",
              "propeller_damping replaces the constant damping c = 2Q/ω; give one of the two");
    }
    d.propeller_damping = read_propeller_damping(*p);
  }
  o.finish();
  return d;
}

/// A catalogue curve {x_key: [...], y_key: [...]} of an elastic coupling: x strictly ascending
/// within x_bound, one y within y_bound per x. `scale` converts x to SI (°C → K: offset).
CouplingCurve read_coupling_curve(const Value& v, const char* x_key, const Bound& x_bound,
                                  const char* y_key, const Bound& y_bound, double x_offset = 0) {
  const Object co(v, {x_key, y_key});
  const Value xv = co.required(x_key);
  const Value yv = co.required(y_key);
  CouplingCurve c;
  c.x = xv.number_array(x_bound, 1);
  c.y = yv.number_array(y_bound, 1);
  if (c.y.size() != c.x.size())
    yv.fail(fmt::format("an array of {} values, one per entry of {}", c.x.size(), x_key));
  for (std::size_t i = 1; i < c.x.size(); ++i) {
    if (!(c.x[i] > c.x[i - 1])) {
      Value(xv.json()[i], json::child_path(xv.path(), i), v.file())
          .fail(fmt::format("a value > {:g} (strictly ascending)", c.x[i - 1]));
    }
  }
  for (double& x : c.x) x += x_offset;
  co.finish();
  return c;
}

/// `shafts[].thermal` (docs/scenario-format.md "Rubber couplings").
CouplingThermalSpec read_coupling_thermal(const Value& v) {
  const Object o(v, {"thermal_resistance_k_per_w", "ambient_temperature_c",
                     "stiffness_factor_vs_temperature", "relative_damping_factor_vs_temperature"});
  CouplingThermalSpec t;
  t.resistance = o.number("thermal_resistance_k_per_w", json::positive());
  t.ambient_temperature =
      o.number("ambient_temperature_c", json::closed(-100.0, 200.0)) + units::kCelsiusToKelvin;
  if (const auto f = o.optional("stiffness_factor_vs_temperature")) {
    t.stiffness_factor = read_coupling_curve(*f, "temperature_c", json::closed(-100.0, 300.0),
                                             "factor", json::positive(), units::kCelsiusToKelvin);
  }
  if (const auto f = o.optional("relative_damping_factor_vs_temperature")) {
    t.relative_damping_factor =
        read_coupling_curve(*f, "temperature_c", json::closed(-100.0, 300.0), "factor",
                            json::non_negative(), units::kCelsiusToKelvin);
  }
  o.finish();
  return t;
}

ShaftSpec read_shaft(const Value& v, IdTable& ids) {
  const Object o(v, {"id", "from", "to", "stiffness", "sections", "crank_throw", "damping",
                     "loss_factor", "relative_damping", "shear_modulus", "density",
                     "distributed_inertia", "elements", "backlash_deg", "characteristic",
                     "dynamic_stiffness_vs_frequency", "relative_damping_vs_frequency", "thermal"});
  ShaftSpec s;
  const Value id = o.required("id");
  s.id = id.string();
  ids.add(id, s.id, IdKind::kShaft);
  // Ends are resolved in parse_scenario, once all ids are known.
  o.required("from");
  o.required("to");

  const int given = int(o.has("stiffness")) + int(o.has("sections")) + int(o.has("crank_throw")) +
                    int(o.has("dynamic_stiffness_vs_frequency"));
  if (given != 1) {
    throw InputError(v.file(), v.path(),
                     "exactly one of \"stiffness\", \"sections\", \"crank_throw\" or "
                     "\"dynamic_stiffness_vs_frequency\"",
                     given == 0 ? std::string("none of them") : fmt::format("{} of them", given));
  }
  s.stiffness = o.optional_number("stiffness", json::non_negative());
  if (const auto sections = o.optional("sections")) {
    for (const Value& sv : sections->array(1)) s.sections.push_back(read_section(sv));
  }
  if (const auto ct = o.optional("crank_throw")) s.crank_throw = read_crank_throw(*ct);

  s.damping = o.number_or("damping", 0.0, json::non_negative());
  s.loss_factor = o.number_or("loss_factor", 0.0, json::non_negative());
  s.relative_damping = o.number_or("relative_damping", 0.0, json::non_negative());
  if (s.loss_factor > 0 && s.relative_damping > 0) {
    o.fail_key("relative_damping", "either loss_factor or relative_damping, not both",
               "η = ψ/2π: they describe the same hysteretic damping");
  }
  // Rubber couplings as the catalogue gives them (docs/scenario-format.md "Rubber couplings").
  if (const auto t = o.optional("dynamic_stiffness_vs_frequency")) {
    s.dynamic_stiffness_vs_frequency = read_coupling_curve(*t, "frequency_hz", json::non_negative(),
                                                           "stiffness", json::positive());
  }
  if (const auto t = o.optional("relative_damping_vs_frequency")) {
    if (o.has("relative_damping") || o.has("loss_factor")) {
      o.fail_key("relative_damping_vs_frequency",
                 "either relative_damping_vs_frequency or relative_damping/loss_factor, not both",
                 "the table gives ψ at every frequency");
    }
    s.relative_damping_vs_frequency =
        read_coupling_curve(*t, "frequency_hz", json::non_negative(), "psi", json::non_negative());
  }
  if (const auto t = o.optional("thermal")) s.thermal = read_coupling_thermal(*t);
  const bool catalogue = !s.dynamic_stiffness_vs_frequency.x.empty() ||
                         !s.relative_damping_vs_frequency.x.empty() || s.thermal.has_value();
  if (catalogue) {
    const char* key = o.has("dynamic_stiffness_vs_frequency")  ? "dynamic_stiffness_vs_frequency"
                      : o.has("relative_damping_vs_frequency") ? "relative_damping_vs_frequency"
                                                               : "thermal";
    if (o.has("sections") || o.has("crank_throw") || o.has("distributed_inertia") ||
        o.has("backlash_deg") || o.has("characteristic")) {
      o.fail_key(key,
                 "catalogue coupling data only on a lumped coupling (\"stiffness\" or "
                 "\"dynamic_stiffness_vs_frequency\"; no sections, crank_throw, "
                 "distributed_inertia, backlash_deg or characteristic)",
                 "model a geometric shaft and the coupling as two shafts");
    }
    if (s.stiffness && !(*s.stiffness > 0)) {
      o.fail_key(key, "a shaft with \"stiffness\" > 0");
    }
  }
  const bool geometric = !s.sections.empty() || s.crank_throw.has_value();
  if (const auto g = o.optional("shear_modulus")) {
    if (!geometric) g->fail("no shear_modulus (it is used only with sections or crank_throw)");
    s.shear_modulus = g->number(json::positive());
  }
  s.distributed_inertia = o.boolean_or("distributed_inertia", false);
  if (s.distributed_inertia && s.sections.empty()) {
    o.fail_key("distributed_inertia", "false, or \"sections\" giving the shaft's geometry",
               "distributed inertia is computed from the sections and the density");
  }
  if (const auto d = o.optional("density")) {
    if (!s.distributed_inertia) d->fail("no density (it is used only with distributed_inertia)");
    s.density = d->number(json::positive());
  }
  if (s.distributed_inertia)
    s.elements = static_cast<int>(s.sections.size());  // default: one per section
  if (const auto e = o.optional("elements")) {
    if (!s.distributed_inertia) e->fail("no elements (used only with distributed_inertia)");
    s.elements = e->integer(1, 100000);
    if (s.elements < static_cast<int>(s.sections.size())) {
      e->fail(fmt::format("at least one element per section ({})", s.sections.size()));
    }
  }
  if (s.stiffness && *s.stiffness == 0.0 && s.damping == 0.0) {
    o.fail_key("stiffness", "a stiffness > 0, or a damping > 0 for a viscous coupling",
               "a shaft with neither stiffness nor damping connects nothing");
  }
  // Nonlinear elements (time domain): on single-element shafts with a stiffness.
  const bool nonlinear = o.has("backlash_deg") || o.has("characteristic");
  if (nonlinear && s.distributed_inertia) {
    o.fail_key(o.has("backlash_deg") ? "backlash_deg" : "characteristic",
               "no nonlinear characteristic on a shaft with distributed_inertia",
               "model the nonlinear coupling as its own shaft between two discs");
  }
  if (nonlinear && !(s.stiffness && *s.stiffness > 0)) {
    o.fail_key(o.has("backlash_deg") ? "backlash_deg" : "characteristic",
               "a shaft with \"stiffness\" > 0 (the linear stiffness the frequency domain uses)");
  }
  if (o.has("backlash_deg") && o.has("characteristic")) {
    o.fail_key("characteristic", "either backlash_deg or characteristic, not both",
               "a characteristic can include a dead zone itself");
  }
  s.backlash = o.number_or("backlash_deg", 0.0, json::closed(0.0, 360.0)) * units::kDegToRad;
  if (const auto c = o.optional("characteristic")) {
    const Object co(*c, {"twist_deg", "torque_nm"});
    const Value twist = co.required("twist_deg");
    const Value torque = co.required("torque_nm");
    TorqueCharacteristic t;
    t.twist = twist.number_array(json::closed(-360.0, 360.0), 2);
    t.torque = torque.number_array(json::any_number(), 2);
    if (t.twist.size() != t.torque.size()) {
      torque.fail(fmt::format("an array of {} torques, one per twist", t.twist.size()));
    }
    for (std::size_t i = 1; i < t.twist.size(); ++i) {
      if (!(t.twist[i] > t.twist[i - 1])) {
        Value(twist.json()[i], json::child_path(twist.path(), i), c->file())
            .fail(fmt::format("a twist > {:g} (strictly ascending)", t.twist[i - 1]));
      }
      if (!(t.torque[i] > t.torque[i - 1])) {
        Value(torque.json()[i], json::child_path(torque.path(), i), c->file())
            .fail(fmt::format("a torque > {:g} (strictly ascending: a spring)", t.torque[i - 1]));
      }
    }
    if (!(t.twist.front() <= 0.0 && t.twist.back() >= 0.0)) {
      twist.fail("twists from <= 0 to >= 0 (the characteristic around the unloaded state)");
    }
    // T(0) = 0 by interpolation.
    std::size_t i = 1;
    while (i + 1 < t.twist.size() && t.twist[i] < 0.0) ++i;
    const double w = (0.0 - t.twist[i - 1]) / (t.twist[i] - t.twist[i - 1]);
    const double t0 = t.torque[i - 1] + w * (t.torque[i] - t.torque[i - 1]);
    const double scale = std::max(std::abs(t.torque.front()), std::abs(t.torque.back()));
    if (std::abs(t0) > 1e-9 * scale) {
      torque.fail("torques through T = 0 at zero twist",
                  fmt::format("the table gives {:g} N·m at 0°", t0));
    }
    for (double& x : t.twist) x *= units::kDegToRad;
    co.finish();
    s.characteristic = t;
  }
  o.finish();
  return s;
}

EventSpec read_event(const Value& v, const IdTable& ids) {
  const Object o(v, {"disc", "start_s", "time_s", "torque_nm"});
  EventSpec e;
  e.disc = ids.reference(o.required("disc"), IdKind::kDisc);
  e.start = o.number("start_s", json::non_negative());
  const Value time = o.required("time_s");
  const Value torque = o.required("torque_nm");
  e.time = time.number_array(json::non_negative(), 2);
  e.torque = torque.number_array(json::any_number(), 2);
  if (e.time.size() != e.torque.size()) {
    torque.fail(fmt::format("an array of {} torques, one per time", e.time.size()));
  }
  if (e.time.front() != 0.0) {
    Value(time.json()[0], json::child_path(time.path(), 0), v.file())
        .fail("0 (times are counted from start_s)");
  }
  for (std::size_t i = 1; i < e.time.size(); ++i) {
    if (!(e.time[i] > e.time[i - 1])) {
      Value(time.json()[i], json::child_path(time.path(), i), v.file())
          .fail(fmt::format("a time > {:g} (strictly ascending)", e.time[i - 1]));
    }
  }
  if (e.torque.front() != 0.0) {
    Value(torque.json()[0], json::child_path(torque.path(), 0), v.file())
        .fail("0 (the torque starts from zero: ramp it up over the first interval)");
  }
  o.finish();
  return e;
}

InitialSpec read_initial(const Value& v, const IdTable& ids) {
  const Object o(v, {"angles_rad", "speeds_rad_s"});
  InitialSpec init;
  for (const auto& [key, target] :
       {std::pair{"angles_rad", &init.angle}, std::pair{"speeds_rad_s", &init.speed}}) {
    const auto m = o.optional(key);
    if (!m) continue;
    const Object mo(*m);
    for (const auto& item : m->json().items()) {
      const Value entry = mo.required(item.key());
      if (!ids.is(item.key(), IdKind::kDisc)) {
        throw InputError(v.file(), entry.path(),
                         std::string("a key that is ") + IdTable::expected(IdKind::kDisc, false),
                         fmt::format("\"{}\"", item.key()),
                         ids.hint_for(item.key(), IdKind::kDisc));
      }
      (*target)[item.key()] = entry.number(json::any_number());
    }
  }
  o.finish();
  return init;
}

/// The governor (`governor`, docs/scenario-format.md); `disc` against the engine is checked in
/// parse_scenario.
GovernorSpec read_governor(const Value& v, const IdTable& ids) {
  const Object o(v, {"disc", "sensor_disc", "rated_torque_nm", "proportional_gain_nm_s_per_rad",
                     "integral_gain_nm_per_rad", "droop_percent", "rack_min_percent",
                     "rack_max_percent", "actuator_time_constant_s", "charge_air_time_constant_s",
                     "charge_air_margin_percent", "speed_filter_time_constant_s"});
  GovernorSpec g;
  if (const auto d = o.optional("disc")) g.disc = ids.reference(*d, IdKind::kDisc);
  if (const auto d = o.optional("sensor_disc")) g.sensor_disc = ids.reference(*d, IdKind::kDisc);
  g.rated_torque = o.number("rated_torque_nm", json::positive());
  g.proportional_gain = o.number_or("proportional_gain_nm_s_per_rad", 0.0, json::non_negative());
  g.integral_gain = o.number_or("integral_gain_nm_per_rad", 0.0, json::non_negative());
  if (!(g.proportional_gain + g.integral_gain > 0)) {
    o.fail_key(o.has("integral_gain_nm_per_rad") ? "integral_gain_nm_per_rad"
                                                 : "proportional_gain_nm_s_per_rad",
               "a proportional or an integral gain > 0", "a governor without gain holds nothing");
  }
  g.droop = o.number_or("droop_percent", 0.0, json::closed(0.0, 20.0)) / 100.0;
  g.rack_min = o.number_or("rack_min_percent", 0.0, json::closed(-100.0, 300.0)) / 100.0;
  g.rack_max = o.number_or("rack_max_percent", 100.0, json::closed(-100.0, 300.0)) / 100.0;
  if (!(g.rack_max > g.rack_min)) {
    o.fail_key("rack_max_percent",
               fmt::format("a rack limit > rack_min_percent ({:g})", 100.0 * g.rack_min));
  }
  g.actuator_time_constant = o.number_or("actuator_time_constant_s", 0.0, json::closed(0.0, 10.0));
  g.charge_air_time_constant =
      o.number_or("charge_air_time_constant_s", 0.0, json::closed(0.0, 100.0));
  const auto margin = o.optional_number("charge_air_margin_percent", json::closed(0.0, 300.0));
  if (g.charge_air_time_constant > 0 && !margin) {
    o.required("charge_air_margin_percent");  // fails: the limiter needs its margin
  }
  if (margin && !(g.charge_air_time_constant > 0)) {
    o.fail_key("charge_air_margin_percent",
               "no margin without charge_air_time_constant_s > 0 (there is no limiter)");
  }
  g.charge_air_margin = margin.value_or(0.0) / 100.0;
  g.speed_filter_time_constant =
      o.number_or("speed_filter_time_constant_s", 0.0, json::closed(0.0, 10.0));
  o.finish();
  return g;
}

/// C_q and α [deg] of the ice torque excitation cases 1..4 for Z = 3..6 blades: IACS UR I3 and
/// the Finnish-Swedish ice class rules, table of the ice torque excitation cases [MEM, not read
/// in the rule text: /docs/time-domain.md "Ice impacts" cites it as unverified]. Case 4 is two
/// ice blocks: two sequences, the second shifted by 360°/(2Z).
std::pair<double, double> ice_rule_excitation(int rule_case, int blades) {
  const double alpha13[4] = {90, 90, 72, 60};  // case 1, Z = 3, 4, 5, 6
  const double alpha34[4] = {45, 45, 36, 30};  // cases 3 and 4
  const auto z = static_cast<std::size_t>(blades - 3);
  switch (rule_case) {
    case 1:
      return {0.75, alpha13[z]};
    case 2:
      return {1.0, 135.0};
    default:
      return {0.5, alpha34[z]};
  }
}

/// One `ice[]` entry: one sequence, two for `case` 4 (two ice blocks).
void read_ice(const Value& v, const IdTable& ids, std::vector<IceSpec>& out) {
  const Object o(
      v, {"disc", "blades", "q_max_nm", "excitation", "start_s", "revolutions", "blade_phase_deg"});
  IceSpec s;
  s.disc = ids.reference(o.required("disc"), IdKind::kDisc);
  s.blades = o.required("blades").integer(1, 12);
  s.q_max = o.number("q_max_nm", json::positive());
  s.start = o.number_or("start_s", 0.0, json::non_negative());
  s.revolutions = o.number_or("revolutions", 1.0, json::Bound{0.0, true, 1000.0, false});
  s.blade_phase =
      o.number_or("blade_phase_deg", 0.0, json::half_open(0.0, 360.0)) * units::kDegToRad;
  const Value ex = o.required("excitation");
  const Object eo(ex, {"cq", "alpha_deg", "case"});
  if (eo.has("case")) {
    if (eo.has("cq") || eo.has("alpha_deg")) {
      eo.fail_key(eo.has("cq") ? "cq" : "alpha_deg",
                  "either \"case\" or \"cq\" with \"alpha_deg\", not both");
    }
    s.rule_case = eo.required("case").integer(1, 4);
    if (s.blades < 3 || s.blades > 6) {
      o.fail_key("blades", "3 to 6 blades for an excitation \"case\" (the rule's table)",
                 "give \"cq\" and \"alpha_deg\" for other propellers");
    }
    const auto [cq, alpha_deg] = ice_rule_excitation(s.rule_case, s.blades);
    s.cq = cq;
    s.alpha = alpha_deg * units::kDegToRad;
  } else {
    s.cq = eo.number("cq", json::Bound{0.0, true, 2.0, false});
    s.alpha = eo.number("alpha_deg", json::Bound{0.0, true, 360.0, false}) * units::kDegToRad;
  }
  eo.finish();
  o.finish();
  out.push_back(s);
  if (s.rule_case == 4) {
    // Two ice blocks: the second sequence shifted by 360°/(2Z).
    IceSpec second = s;
    second.blade_phase = std::fmod(s.blade_phase + units::kPi / s.blades, 2.0 * units::kPi);
    out.push_back(second);
  }
}

GearSpec read_gear(const Value& v, IdTable& ids) {
  const Object o(v, {"id", "from", "to", "speed_ratio", "reverses"});
  GearSpec g;
  const Value id = o.required("id");
  g.id = id.string();
  ids.add(id, g.id, IdKind::kGear);
  // Ends are resolved in parse_scenario, once all ids are known.
  o.required("from");
  o.required("to");
  g.speed_ratio = o.number("speed_ratio", json::positive());
  g.reverses = o.boolean_or("reverses", true);
  o.finish();
  return g;
}

PeakPressureTable read_peak_table(const Value& v) {
  const Object o(v, {"speed_rpm", "peak_pressure_bar"});
  PeakPressureTable t;
  const Value speeds = o.required("speed_rpm");
  const Value peaks = o.required("peak_pressure_bar");
  t.speed = speeds.number_array(json::positive(), 1);
  t.peak_pressure = peaks.number_array(json::positive(), 1);
  if (t.speed.size() != t.peak_pressure.size()) {
    peaks.fail(fmt::format("an array of {} pressures, one per speed", t.speed.size()));
  }
  for (std::size_t i = 1; i < t.speed.size(); ++i) {
    if (!(t.speed[i] > t.speed[i - 1])) {
      Value(speeds.json()[i], json::child_path(speeds.path(), i), v.file())
          .fail(fmt::format("a speed > {:g} (speeds strictly ascending)", t.speed[i - 1]));
    }
  }
  for (double& s : t.speed) s = units::rpm_to_rad_per_s(s);
  for (double& p : t.peak_pressure) p *= units::kBarToPa;
  o.finish();
  return t;
}

GasPressureTrace read_gas_pressure(const Value& v, double cycle_deg) {
  const Object o(
      v, {"crank_angle_deg", "pressure_bar", "firing_tdc_deg", "peak_pressure_bar_vs_speed"});
  GasPressureTrace g;
  const Value angles = o.required("crank_angle_deg");
  const Value pressures = o.required("pressure_bar");
  const std::vector<double> a = angles.number_array(json::closed(0.0, cycle_deg), 8);
  const std::vector<double> p = pressures.number_array(json::non_negative(), 8);
  if (a.size() != p.size()) {
    pressures.fail(fmt::format("an array of {} pressures, one per crank angle", a.size()));
  }
  for (std::size_t i = 1; i < a.size(); ++i) {
    if (!(a[i] > a[i - 1])) {
      Value(angles.json()[i], json::child_path(angles.path(), i), v.file())
          .fail(fmt::format("an angle > {:g} (crank angles strictly ascending)", a[i - 1]));
    }
  }
  if (!(a.back() - a.front() > 0.5 * cycle_deg)) {
    angles.fail(
        fmt::format("crank angles spanning at least half of the {:g}° working cycle", cycle_deg),
        "the trace is repeated every working cycle; gaps, also across the cycle's end, "
        "are interpolated linearly");
  }
  g.firing_tdc =
      o.number_or("firing_tdc_deg", 360.0, json::closed(0.0, cycle_deg)) * units::kDegToRad;
  for (double x : a) g.crank_angle.push_back(x * units::kDegToRad);
  for (double x : p) g.pressure.push_back(x * units::kBarToPa);
  if (const auto t = o.optional("peak_pressure_bar_vs_speed")) {
    g.peak_pressure_vs_speed = read_peak_table(*t);
  }
  o.finish();
  return g;
}

/// engine.banks: at least one bank, names unique, non-empty and not ending in a digit (so that
/// bank name + throw position names one cylinder), angles in [0, 360°).
std::vector<BankSpec> read_banks(const Value& v) {
  std::vector<BankSpec> banks;
  std::map<std::string, std::string> seen;  // name -> path of its definition
  for (const Value& b : v.array(1)) {
    const Object bo(b, {"name", "angle_deg"});
    const Value name = bo.required("name");
    BankSpec bank;
    bank.name = name.string();
    if (std::isdigit(static_cast<unsigned char>(bank.name.back()))) {
      name.fail("a bank name that does not end in a digit",
                "cylinder names are bank name + throw position, e.g. \"A1\"");
    }
    const auto [it, inserted] = seen.emplace(bank.name, b.path());
    if (!inserted) {
      name.fail("a bank name not already used",
                fmt::format("\"{}\" is already the name of {}", bank.name, it->second));
    }
    bank.angle = bo.number("angle_deg", json::half_open(0.0, 360.0)) * units::kDegToRad;
    bo.finish();
    banks.push_back(bank);
  }
  return banks;
}

/// "A1", "A2", … "B6" or "1".."6", for messages.
std::string name_list(const EngineSpec& e) {
  const std::vector<std::string> n = cylinder_names(e);
  if (n.size() == 1) return fmt::format("\"{}\"", n.front());
  return fmt::format("\"{}\" … \"{}\"", n.front(), n.back());
}

/// A cylinder reference: a number 1..z without engine.banks, a name ("B3") with them; returns
/// the cylinder's number (its 1-based position in the cylinder list).
int read_cylinder(const Value& item, const EngineSpec& e) {
  const int n = static_cast<int>(cylinder_count(e));
  if (e.banks.empty()) return item.integer(1, n);  // numbers, as before engine.banks
  const std::vector<std::string> names = cylinder_names(e);
  const std::string expected =
      fmt::format("a cylinder name (bank name + throw position), one of {}", name_list(e));
  if (!item.json().is_string()) item.fail(expected);
  const std::string name = item.json().get<std::string>();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) item.fail(expected, "no such cylinder");
  return static_cast<int>(it - names.begin()) + 1;
}

/// firing_order or firing_angles_deg into e.firing_order and e.firing_angles (per cylinder),
/// then the check of every firing angle against its throw's and bank's angles.
void read_firing(const Object& o, const Value& v, double cycle_deg, EngineSpec& e) {
  const std::size_t n = cylinder_count(e);
  const bool named = !e.banks.empty();
  const bool has_order = o.has("firing_order");
  const bool has_angles = o.has("firing_angles_deg");
  if (has_order == has_angles) {
    throw InputError(v.file(), v.path(), "exactly one of \"firing_order\" or \"firing_angles_deg\"",
                     has_order ? std::string("both") : std::string("neither"));
  }
  // Where each cylinder's angle came from (for the consistency message).
  std::vector<std::string> source(n);
  e.firing_angles.assign(n, 0.0);
  if (has_order) {
    const Value fo = o.required("firing_order");
    const auto items = fo.array();
    if (items.size() != n) {
      fo.fail(named ? fmt::format("an array of exactly {} cylinder names, each cylinder once", n)
                    : fmt::format("an array of exactly {} cylinder numbers, one per throw", n));
    }
    std::set<int> used;
    for (const Value& item : items) {
      const int c = read_cylinder(item, e);
      if (!used.insert(c).second) {
        item.fail(named ? "a cylinder not already in the firing order"
                        : "a cylinder number not already in the firing order");
      }
      e.firing_order.push_back(c);
    }
    if (e.firing_order.front() != 1) {
      items.front().fail(
          named ? fmt::format("\"{}\" (the firing order starts with cylinder 1, the crank-angle "
                              "reference)",
                              cylinder_name(e, 0, 0))
                : std::string("1 (the firing order starts with cylinder 1, the crank-angle "
                              "reference)"));
    }
    // Even firing intervals: the cylinder at position p fires p·cycle/N after cylinder 1.
    for (std::size_t p = 0; p < n; ++p) {
      const auto c = static_cast<std::size_t>(e.firing_order[p] - 1);
      e.firing_angles[c] =
          static_cast<double>(p) * cycle_deg / static_cast<double>(n) * units::kDegToRad;
      source[c] = items[p].path();
    }
  } else if (!named) {
    const Value fa = o.required("firing_angles_deg");
    const auto items = fa.array();
    if (items.size() != n)
      fa.fail(fmt::format("an array of exactly {} firing angles, one per throw", n));
    for (std::size_t c = 0; c < n; ++c) {
      e.firing_angles[c] = items[c].number(json::half_open(0.0, cycle_deg)) * units::kDegToRad;
    }
    if (e.firing_angles.front() != 0.0) items.front().fail("0 (angles are after cylinder 1)");
  } else {
    // With banks: an object cylinder name -> angle, one entry per cylinder.
    const Value fa = o.required("firing_angles_deg");
    if (!fa.json().is_object()) {
      fa.fail("an object of firing angles by cylinder name, e.g. {\"A1\": 0, \"B1\": 420, ...}",
              "with engine.banks cylinders are named bank + throw position");
    }
    const Object ao(fa);
    const std::vector<std::string> names = cylinder_names(e);
    for (const auto& item : fa.json().items()) {
      const Value entry = ao.required(item.key());
      const auto it = std::find(names.begin(), names.end(), item.key());
      if (it == names.end()) {
        throw InputError(v.file(), entry.path(),
                         fmt::format("a key that is a cylinder name, one of {}", name_list(e)),
                         fmt::format("\"{}\"", item.key()), "no such cylinder");
      }
      const auto c = static_cast<std::size_t>(it - names.begin());
      e.firing_angles[c] = entry.number(json::half_open(0.0, cycle_deg)) * units::kDegToRad;
      source[c] = entry.path();
    }
    ao.finish();
    for (std::size_t c = 0; c < n; ++c) {
      if (source[c].empty()) {
        throw InputError(v.file(), fa.path(), "a firing angle for every cylinder",
                         fmt::format("no entry for \"{}\"", names[c]),
                         "firing_angles_deg has one entry per cylinder of every bank");
      }
    }
    if (e.firing_angles.front() != 0.0) {
      Value(fa.json()[names.front()], source.front(), v.file())
          .fail(fmt::format("0 (angles are after cylinder {})", names.front()));
    }
  }
  if (!named) return;
  // Consistency (docs/scenario-format.md "engine.banks"): cylinder c of bank b on throw t
  // fires at its own TDC, δ_c ≡ throw angle + β_b (mod 360°), the throw angle being the angle of
  // that throw's cylinder on the first bank less the first bank's angle, δ_(0,t) − β_0.
  // Angles in degrees; 1e-6° separates rounding of p·cycle/N from a wrong input.
  constexpr double kSameAngleDeg = 1e-6;
  const std::size_t z = e.throws.size();
  for (std::size_t b = 1; b < e.banks.size(); ++b) {
    for (std::size_t t = 0; t < z; ++t) {
      const std::size_t c = b * z + t;
      const double first = e.firing_angles[t] / units::kDegToRad;
      const double throw_deg = first - e.banks[0].angle / units::kDegToRad;
      const double want = throw_deg + e.banks[b].angle / units::kDegToRad;
      const double got = e.firing_angles[c] / units::kDegToRad;
      double diff = std::fmod(got - want, 360.0);
      if (diff < 0) diff += 360.0;
      if (std::min(diff, 360.0 - diff) <= kSameAngleDeg) continue;
      double want_mod = std::fmod(want, 360.0);
      if (want_mod < 0) want_mod += 360.0;
      const std::string allowed = cycle_deg > 360.0
                                      ? fmt::format("{:g}° or {:g}°", want_mod, want_mod + 360.0)
                                      : fmt::format("{:g}°", want_mod);
      const std::string name = cylinder_name(e, b, t);
      throw InputError(
          v.file(), source[c],
          fmt::format("cylinder {} firing at throw angle + bank angle (mod 360°): {}", name,
                      allowed),
          has_order ? fmt::format("\"{}\" at this position of the firing order, firing at {:g}°",
                                  name, got)
                    : fmt::format("{:g}°", got),
          fmt::format(
              "throw {} is at {:g}° ({}'s firing angle mod 360°{}), bank {} at {:g}°: "
              "with side-by-side con-rods {} reaches TDC {:g}° of crank rotation after {}",
              t + 1, std::fmod(std::fmod(throw_deg, 360.0) + 360.0, 360.0), cylinder_name(e, 0, t),
              e.banks[0].angle > 0 ? fmt::format(" less bank {}'s {:g}°", e.banks[0].name,
                                                 e.banks[0].angle / units::kDegToRad)
                                   : std::string(),
              e.banks[b].name, e.banks[b].angle / units::kDegToRad, name,
              (e.banks[b].angle - e.banks[0].angle) / units::kDegToRad, cylinder_name(e, 0, t)));
    }
  }
}

/// Fails at the first value of `array` not above its predecessor (`what`: "a speed", ...).
void check_ascending(const Value& array, const std::vector<double>& values, const char* what) {
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (!(values[i] > values[i - 1])) {
      Value(array.json()[i], json::child_path(array.path(), i), array.file())
          .fail(fmt::format("{} > {:g} (strictly ascending)", what, values[i - 1]));
    }
  }
}

/// A per-grid-point array of a tangential harmonic (amplitude_bar or phase_deg as an array):
/// needs the p_mi grid and its length.
std::vector<double> grid_values(const Value& v, std::size_t grid_size, const json::Bound& bound,
                                const char* what) {
  if (grid_size == 0) {
    v.fail("a number (an array needs engine.harmonics_mean_indicated_pressure_bar, the p_mi grid)");
  }
  std::vector<double> values = v.number_array(bound, 1);
  if (values.size() != grid_size) {
    v.fail(
        fmt::format("an array of {} {}, one per point of "
                    "harmonics_mean_indicated_pressure_bar",
                    grid_size, what));
  }
  return values;
}

/// engine.load_line (docs/scenario-format.md). The propeller law's rated speed is resolved from
/// operating.rated_speed_rpm after the whole scenario is read (parse_scenario).
LoadLineSpec read_load_line(const Value& v) {
  const Object o(
      v, {"kind", "rated_mean_indicated_pressure_bar", "mean_indicated_pressure_bar", "speed_rpm"});
  LoadLineSpec l;
  const std::string kind = o.string("kind");
  // Each kind's own keys only.
  auto only = [&](std::initializer_list<const char*> keys) {
    for (const char* k :
         {"rated_mean_indicated_pressure_bar", "mean_indicated_pressure_bar", "speed_rpm"}) {
      if (!o.has(k)) continue;
      if (std::find_if(keys.begin(), keys.end(),
                       [&](const char* x) { return std::string(x) == k; }) == keys.end()) {
        o.required(k).fail(fmt::format("no \"{}\" with \"kind\": \"{}\"", k, kind));
      }
    }
  };
  if (kind == "propeller") {
    only({"rated_mean_indicated_pressure_bar"});
    l.kind = LoadLineSpec::Kind::kPropeller;
    l.rated_mean_indicated_pressure =
        o.number("rated_mean_indicated_pressure_bar", json::positive()) * units::kBarToPa;
  } else if (kind == "constant") {
    only({"mean_indicated_pressure_bar"});
    l.kind = LoadLineSpec::Kind::kConstant;
    l.mean_indicated_pressure =
        o.number("mean_indicated_pressure_bar", json::positive()) * units::kBarToPa;
  } else if (kind == "table") {
    only({"speed_rpm", "mean_indicated_pressure_bar"});
    l.kind = LoadLineSpec::Kind::kTable;
    const Value speeds = o.required("speed_rpm");
    const Value pmi = o.required("mean_indicated_pressure_bar");
    l.speed = speeds.number_array(json::positive(), 2);
    check_ascending(speeds, l.speed, "a speed");
    if (!pmi.json().is_array()) pmi.fail("an array of p_mi [bar], one per speed");
    l.table_mean_indicated_pressure = pmi.number_array(json::non_negative(), 1);
    if (l.table_mean_indicated_pressure.size() != l.speed.size()) {
      pmi.fail(fmt::format("an array of {} p_mi values, one per speed", l.speed.size()));
    }
    for (double& s : l.speed) s = units::rpm_to_rad_per_s(s);
    for (double& p : l.table_mean_indicated_pressure) p *= units::kBarToPa;
  } else {
    o.fail_key("kind", "\"propeller\", \"constant\" or \"table\"");
  }
  o.finish();
  return l;
}

EngineSpec read_engine(const Value& v, const IdTable& ids) {
  const Object o(
      v, {"cycle", "throws", "banks", "firing_order", "firing_angles_deg", "bore_mm", "stroke_mm",
          "conrod_length_mm", "reciprocating_mass", "crank_inertia", "rotating_mass",
          "crankcase_pressure_bar", "gas_pressure", "tangential_harmonics", "misfire",
          "mean_indicated_pressure_bar", "harmonics_mean_indicated_pressure_bar", "load_line"});
  EngineSpec e;
  const std::string cycle = o.string_or("cycle", "four-stroke");
  if (cycle == "four-stroke") {
    e.cycle = EngineCycle::kFourStroke;
  } else if (cycle == "two-stroke") {
    e.cycle = EngineCycle::kTwoStroke;
  } else {
    o.fail_key("cycle", "\"four-stroke\" or \"two-stroke\"");
  }
  const double cycle_deg = e.cycle == EngineCycle::kFourStroke ? 720.0 : 360.0;

  const Value throws = o.required("throws");
  std::set<std::string> seen;
  for (const Value& t : throws.array(1)) {
    const std::string id = ids.reference(t, IdKind::kDisc);
    if (!seen.insert(id).second) t.fail("a disc not already listed as a throw");
    e.throws.push_back(id);
  }

  if (const auto banks = o.optional("banks")) e.banks = read_banks(*banks);
  read_firing(o, v, cycle_deg, e);
  e.bore = o.number("bore_mm", json::positive()) * kMm;
  e.stroke = o.number("stroke_mm", json::positive()) * kMm;
  e.conrod_length = o.number("conrod_length_mm", json::positive()) * kMm;
  if (!(e.conrod_length > 0.5 * e.stroke)) {
    o.fail_key("conrod_length_mm", fmt::format("a con-rod longer than the crank radius ({:g} mm)",
                                               0.5 * e.stroke / kMm));
  }
  e.reciprocating_mass = o.number_or("reciprocating_mass", 0.0, json::non_negative());
  e.crank_inertia = o.optional_number("crank_inertia", json::non_negative());
  if (const auto rm = o.optional("rotating_mass")) {
    if (!e.crank_inertia) rm->fail("no rotating_mass (it is used only with crank_inertia)");
    e.rotating_mass = rm->number(json::non_negative());
  }
  e.crankcase_pressure =
      o.number_or("crankcase_pressure_bar", 1.0, json::non_negative()) * units::kBarToPa;

  const bool has_trace = o.has("gas_pressure");
  const bool has_harmonics = o.has("tangential_harmonics");
  if (has_trace == has_harmonics) {
    throw InputError(v.file(), v.path(),
                     "exactly one of \"gas_pressure\" or \"tangential_harmonics\"",
                     has_trace ? std::string("both") : std::string("neither"));
  }
  if (has_trace) e.gas_pressure = read_gas_pressure(o.required("gas_pressure"), cycle_deg);
  if (const auto grid = o.optional("harmonics_mean_indicated_pressure_bar")) {
    if (!has_harmonics) {
      grid->fail(
          "no p_mi grid with a \"gas_pressure\" trace (the grid belongs to the "
          "tangential_harmonics tables)");
    }
    e.harmonics_mean_indicated_pressure = grid->number_array(json::non_negative(), 1);
    check_ascending(*grid, e.harmonics_mean_indicated_pressure, "a p_mi");
    for (double& p : e.harmonics_mean_indicated_pressure) p *= units::kBarToPa;
  }
  const std::size_t grid_size = e.harmonics_mean_indicated_pressure.size();
  if (has_harmonics) {
    std::set<double> orders;
    for (const Value& h : o.required("tangential_harmonics").array(1)) {
      const Object ho(h, {"order", "amplitude_bar", "phase_deg"});
      TangentialHarmonic th;
      const Value order = ho.required("order");
      th.order = order.number(json::positive());
      const double step = e.cycle == EngineCycle::kFourStroke ? 0.5 : 1.0;
      if (std::abs(th.order / step - std::round(th.order / step)) > 1e-9) {
        order.fail(e.cycle == EngineCycle::kFourStroke
                       ? "an order that is a multiple of 0.5 (four-stroke)"
                       : "a whole order (two-stroke)");
      }
      th.order = std::round(th.order / step) * step;
      if (th.order <= 0.0) order.fail(fmt::format("an order >= {:g}", step));
      if (!orders.insert(th.order).second) order.fail("an order not already listed");
      // A number (the same at every load) or, with the p_mi grid, one value per grid point.
      const Value amplitude = ho.required("amplitude_bar");
      if (amplitude.json().is_array()) {
        th.amplitude_on_grid =
            grid_values(amplitude, grid_size, json::non_negative(), "amplitudes");
        for (double& a : th.amplitude_on_grid) a *= units::kBarToPa;
      } else {
        th.amplitude = amplitude.number(json::non_negative()) * units::kBarToPa;
      }
      if (const auto phase = ho.optional("phase_deg"); phase && phase->json().is_array()) {
        th.phase_on_grid = grid_values(*phase, grid_size, json::any_number(), "phases");
        for (double& a : th.phase_on_grid) a *= units::kDegToRad;
      } else {
        th.phase = ho.number_or("phase_deg", 0.0, json::any_number()) * units::kDegToRad;
      }
      // One of the two on the grid: the other is the same at every grid point.
      if (!th.amplitude_on_grid.empty() && th.phase_on_grid.empty())
        th.phase_on_grid.assign(grid_size, th.phase);
      if (th.amplitude_on_grid.empty() && !th.phase_on_grid.empty())
        th.amplitude_on_grid.assign(grid_size, th.amplitude);
      ho.finish();
      e.tangential_harmonics.push_back(th);
    }
  }
  if (const auto pmi = o.optional("mean_indicated_pressure_bar")) {
    if (!has_harmonics)
      pmi->fail(
          "no \"mean_indicated_pressure_bar\" with a \"gas_pressure\" trace (its mean torque comes "
          "from the trace)");
    if (o.has("load_line")) {
      pmi->fail("no \"mean_indicated_pressure_bar\" with a \"load_line\"",
                "the load line gives p_mi at each speed; a constant one is {\"kind\": "
                "\"constant\", \"mean_indicated_pressure_bar\": ...}");
    }
    e.mean_indicated_pressure = pmi->number(json::positive()) * units::kBarToPa;
  }
  if (const auto line = o.optional("load_line")) {
    if (has_trace && e.gas_pressure->peak_pressure_vs_speed) {
      line->fail("no load_line with gas_pressure.peak_pressure_bar_vs_speed (both scale the trace)",
                 "give one of them: the peak-pressure table or the p_mi load line");
    }
    e.load_line = read_load_line(*line);
  }
  if (grid_size > 0 && !e.load_line && !e.mean_indicated_pressure) {
    throw InputError(v.file(), v.path(),
                     "a \"load_line\" or \"mean_indicated_pressure_bar\" with "
                     "harmonics_mean_indicated_pressure_bar",
                     "neither", "the harmonic tables are read at the p_mi of each speed");
  }
  if (const auto mf = o.optional("misfire")) {
    std::set<int> used;
    for (const Value& item : mf->array()) {
      const int c = read_cylinder(item, e);
      if (!used.insert(c).second) {
        item.fail(e.banks.empty() ? "a cylinder number not already listed"
                                  : "a cylinder not already listed");
      }
      e.misfire.push_back(c);
    }
  }
  o.finish();
  return e;
}

ExcitationSpec read_excitation(const Value& v, const IdTable& ids) {
  const Object o(v, {"disc", "order", "amplitude", "phase_deg", "scaling", "reference_speed_rpm"});
  ExcitationSpec x;
  x.disc = ids.reference(o.required("disc"), IdKind::kDisc);
  x.order = o.number("order", json::positive());
  x.amplitude = o.number("amplitude", json::non_negative());
  x.phase = o.number_or("phase_deg", 0.0, json::any_number()) * units::kDegToRad;
  const std::string scaling = o.string_or("scaling", "constant");
  if (scaling == "constant") {
    x.scaling = ExcitationScaling::kConstant;
  } else if (scaling == "speed_squared") {
    x.scaling = ExcitationScaling::kSpeedSquared;
  } else {
    o.fail_key("scaling", "\"constant\" or \"speed_squared\"");
  }
  if (const auto r = o.optional("reference_speed_rpm")) {
    if (x.scaling != ExcitationScaling::kSpeedSquared) {
      r->fail("no reference_speed_rpm (it is used only with \"scaling\": \"speed_squared\")");
    }
    x.reference_speed = units::rpm_to_rad_per_s(r->number(json::positive()));
  } else if (x.scaling == ExcitationScaling::kSpeedSquared) {
    o.required("reference_speed_rpm");
  }
  o.finish();
  return x;
}

/// Largest governor band of operating.constant_speed [%]: a wider band is a range of speeds
/// the set runs at, to be given as speed_min_rpm..speed_max_rpm (torsim's bound; ISO 8528-5
/// droops are a few per cent).
constexpr double kMaxGovernorBandPercent = 20.0;

/// `operating`: the continuous range (speed_min_rpm..speed_max_rpm, or constant_speed with its
/// governor band about rated_speed_rpm) and the passage range around it (docs/scenario-format.md).
OperatingSpec read_operating(const Value& v, const IdTable& ids) {
  const Object o(v, {"reference_disc", "speed_min_rpm", "speed_max_rpm", "rated_speed_rpm",
                     "constant_speed", "passage_min_rpm", "passage_max_rpm", "load_disc"});
  OperatingSpec op;
  if (const auto r = o.optional("reference_disc"))
    op.reference_disc = ids.reference(*r, IdKind::kDisc);
  if (const auto l = o.optional("load_disc")) op.load_disc = ids.reference(*l, IdKind::kDisc);
  double lo = 0, hi = 0, rated = 0;
  if (const auto cs = o.optional("constant_speed")) {
    // A constant-speed set: the governor band about the rated speed is the continuous range.
    for (const char* key : {"speed_min_rpm", "speed_max_rpm"}) {
      if (o.has(key)) {
        o.fail_key(key, fmt::format("no {} with \"constant_speed\"", key),
                   "the governor band about rated_speed_rpm sets the continuous range; give "
                   "either constant_speed or speed_min_rpm and speed_max_rpm");
      }
    }
    rated = o.number("rated_speed_rpm", json::positive());
    const Object c(*cs, {"governor_band_percent"});
    const double band = c.number("governor_band_percent", Bound{0, true, kMaxGovernorBandPercent});
    c.finish();
    op.governor_band = band / 100.0;
    lo = rated * (1.0 - *op.governor_band);
    hi = rated * (1.0 + *op.governor_band);
  } else {
    if (!o.has("speed_min_rpm")) {
      throw InputError(v.file(), json::child_path(v.path(), "speed_min_rpm"),
                       "the required key \"speed_min_rpm\"", "nothing",
                       "or \"constant_speed\" for a constant-speed set");
    }
    lo = o.number("speed_min_rpm", json::positive());
    const Value hi_v = o.required("speed_max_rpm");
    hi = hi_v.number(Bound{lo, true});
    rated = o.number("rated_speed_rpm", json::closed(lo, hi));
  }
  // The passage range of starts and stops contains the continuous range.
  const char* lo_key = op.governor_band ? "the governor band's lower end" : "speed_min_rpm";
  const char* hi_key = op.governor_band ? "the governor band's upper end" : "speed_max_rpm";
  double passage_lo = lo, passage_hi = hi;
  if (const auto p = o.optional("passage_min_rpm")) {
    passage_lo = p->number(json::positive());
    if (!(passage_lo <= lo)) {
      p->fail(fmt::format("a number > 0 and <= {:g}", lo),
              fmt::format("the passage range contains the continuous range, which starts at {} "
                          "{:g} rpm",
                          lo_key, lo));
    }
  }
  if (const auto p = o.optional("passage_max_rpm")) {
    passage_hi = p->number(json::positive());
    if (!(passage_hi >= hi)) {
      p->fail(fmt::format("a number >= {:g}", hi),
              fmt::format("the passage range contains the continuous range, which ends at {} "
                          "{:g} rpm",
                          hi_key, hi));
    }
  }
  op.speed_min = units::rpm_to_rad_per_s(lo);
  op.speed_max = units::rpm_to_rad_per_s(hi);
  op.rated_speed = units::rpm_to_rad_per_s(rated);
  op.passage_min = units::rpm_to_rad_per_s(passage_lo);
  op.passage_max = units::rpm_to_rad_per_s(passage_hi);
  o.finish();
  return op;
}

LimitsSpec read_limits(const Value& v, const Scenario& sc, const IdTable& ids) {
  const Object o(v, {"shafts", "couplings", "gears", "discs", "dampers"});
  LimitsSpec lim;
  // Map-like objects: each key is an element id.
  auto each = [&](const char* key, IdKind kind, auto&& read) {
    const auto m = o.optional(key);
    if (!m) return;
    const Object mo(*m);
    for (const auto& item : m->json().items()) {
      const Value entry = mo.required(item.key());
      if (!ids.is(item.key(), kind)) {
        throw InputError(v.file(), entry.path(),
                         std::string("a key that is ") + IdTable::expected(kind, false),
                         fmt::format("\"{}\"", item.key()), ids.hint_for(item.key(), kind));
      }
      read(item.key(), entry);
    }
  };
  each("shafts", IdKind::kShaft, [&](const std::string& id, const Value& e) {
    const Object so(e, {"rule", "tensile_strength_mpa", "ck", "diameter_mm", "inner_diameter_mm",
                        "allowable_stress_mpa", "allowable_torque_nm", "allowable_mean_stress_mpa",
                        "minimum_diameter", "allowable_peak_torque_nm"});
    ShaftLimit l;
    const ShaftSpec& shaft = *std::find_if(sc.shafts.begin(), sc.shafts.end(),
                                           [&](const ShaftSpec& s) { return s.id == id; });
    const int kinds = int(so.has("rule")) + int(so.has("allowable_stress_mpa")) +
                      int(so.has("allowable_torque_nm"));
    // A transient peak limit alone (time domain: ice, load steps) needs none of the three.
    const bool peak_only = kinds == 0 && so.has("allowable_peak_torque_nm") &&
                           !so.has("allowable_mean_stress_mpa") && !so.has("minimum_diameter");
    if (kinds != 1 && !peak_only) {
      throw InputError(
          e.file(), e.path(),
          "exactly one of \"rule\", \"allowable_stress_mpa\" or \"allowable_torque_nm\"",
          kinds == 0 ? std::string("none of them") : fmt::format("{} of them", kinds));
    }
    if (so.has("rule")) {
      if (so.string("rule") != "iacs-m68") so.fail_key("rule", "\"iacs-m68\"");
      l.rule = ShaftRule::kIacsM68;
      l.tensile_strength = so.number("tensile_strength_mpa", json::positive()) * units::kMpaToPa;
      l.ck = so.number_or("ck", 1.0, Bound{0.0, true, 1.0, false});
    }
    for (const char* key : {"tensile_strength_mpa", "ck", "minimum_diameter"}) {
      if (l.rule == ShaftRule::kNone && so.has(key))
        so.fail_key(key, fmt::format("no {} without \"rule\"", key));
    }
    if (const auto md = so.optional("minimum_diameter")) {
      // M68.3 (docs/references.md §1.6): [MEM] unverified, so F and k have no default.
      const Object mo(*md, {"f", "k", "power_kw", "speed_rpm"});
      ShaftLimit::MinimumDiameter m;
      m.f = mo.number("f", json::positive());
      m.k = mo.number("k", json::positive());
      if (mo.has("power_kw") != mo.has("speed_rpm")) {
        mo.fail_key(mo.has("power_kw") ? "speed_rpm" : "power_kw",
                    "both power_kw and speed_rpm, or neither (then computed at rated speed)");
      }
      if (mo.has("power_kw")) {
        m.power = mo.number("power_kw", json::positive()) * 1e3;
        m.speed = units::rpm_to_rad_per_s(mo.number("speed_rpm", json::positive()));
      }
      mo.finish();
      l.minimum_diameter = m;
    }
    l.allowable_mean_stress = so.optional_number("allowable_mean_stress_mpa", json::positive());
    if (l.allowable_mean_stress) *l.allowable_mean_stress *= units::kMpaToPa;
    l.allowable_stress = so.optional_number("allowable_stress_mpa", json::positive());
    if (l.allowable_stress) *l.allowable_stress *= units::kMpaToPa;
    l.allowable_torque = so.optional_number("allowable_torque_nm", json::positive());
    l.allowable_peak_torque = so.optional_number("allowable_peak_torque_nm", json::positive());
    // Diameter for the nominal stress: given here, else every section of the shaft is checked
    // with its own geometry (models/section_stress.hpp).
    if (const auto d = so.optional("diameter_mm")) {
      l.diameter = d->number(json::positive()) * kMm;
      l.inner_diameter =
          so.number_or("inner_diameter_mm", 0.0, json::half_open(0.0, l.diameter / kMm)) * kMm;
    } else if (so.has("inner_diameter_mm")) {
      so.fail_key("inner_diameter_mm", "no inner_diameter_mm without diameter_mm");
    } else if (shaft.sections.empty() && !peak_only &&
               (!l.allowable_torque || l.allowable_mean_stress || l.minimum_diameter)) {
      so.fail_key("diameter_mm", "the shaft diameter (or \"sections\" on the shaft)",
                  "the nominal stress τ = 16·T·d/(π(d⁴ − dᵢ⁴)) needs it");
    }
    so.finish();
    lim.shafts.emplace(id, l);
  });
  each("couplings", IdKind::kShaft, [&](const std::string& id, const Value& e) {
    const Object co(e, {"tkw_nm", "pkw_w", "tkmax_nm", "max_temperature_c"});
    CouplingLimit l;
    l.tkw = co.optional_number("tkw_nm", json::positive());
    l.pkw = co.optional_number("pkw_w", json::positive());
    l.tkmax = co.optional_number("tkmax_nm", json::positive());
    l.max_temperature = co.optional_number(
        "max_temperature_c",
        Bound{-units::kCelsiusToKelvin, true, std::numeric_limits<double>::infinity(), false});
    if (l.max_temperature) {
      *l.max_temperature += units::kCelsiusToKelvin;
      const ShaftSpec& shaft = *std::find_if(sc.shafts.begin(), sc.shafts.end(),
                                             [&](const ShaftSpec& s) { return s.id == id; });
      if (!shaft.thermal) {
        co.fail_key("max_temperature_c",
                    fmt::format("no max_temperature_c: shaft \"{}\" has no \"thermal\" data", id),
                    "give shafts[].thermal (thermal_resistance_k_per_w, ambient_temperature_c) so "
                    "that the coupling temperature is computed");
      }
      if (!(*l.max_temperature > shaft.thermal->ambient_temperature)) {
        co.fail_key("max_temperature_c",
                    fmt::format("a temperature > the coupling's ambient temperature {:g} °C",
                                shaft.thermal->ambient_temperature - units::kCelsiusToKelvin));
      }
    }
    if (!l.tkw && !l.pkw && !l.tkmax && !l.max_temperature)
      e.fail("at least one of tkw_nm, pkw_w, tkmax_nm, max_temperature_c");
    co.finish();
    lim.couplings.emplace(id, l);
  });
  each("gears", IdKind::kGear, [&](const std::string& id, const Value& e) {
    const Object go(e, {"hammering"});
    GearLimit l;
    l.hammering = go.boolean_or("hammering", false);
    go.finish();
    lim.gears.emplace(id, l);
  });
  each("discs", IdKind::kDisc, [&](const std::string& id, const Value& e) {
    const Object dob(e, {"max_cyclic_irregularity", "pole_pairs", "max_electrical_deg"});
    DiscLimit l;
    l.max_cyclic_irregularity = dob.optional_number("max_cyclic_irregularity", json::positive());
    if (const auto p = dob.optional("pole_pairs")) l.pole_pairs = p->integer(1, 1000);
    if (const auto a = dob.optional("max_electrical_deg")) {
      if (!l.pole_pairs) a->fail("no max_electrical_deg without pole_pairs");
      l.max_electrical_angle = a->number(json::positive()) * units::kDegToRad;
    }
    if (!l.max_cyclic_irregularity && !l.max_electrical_angle) {
      e.fail("at least one of max_cyclic_irregularity, max_electrical_deg");
    }
    dob.finish();
    lim.discs.emplace(id, l);
  });
  if (const auto m = o.optional("dampers")) {
    // Keyed by a shaft id (damper between discs) or a disc id (damper to ground).
    const Object mo(*m);
    for (const auto& item : m->json().items()) {
      const Value entry = mo.required(item.key());
      if (!ids.is(item.key(), IdKind::kShaft) && !ids.is(item.key(), IdKind::kDisc)) {
        throw InputError(v.file(), entry.path(), "a key that is the id of a shaft or a disc",
                         fmt::format("\"{}\"", item.key()),
                         ids.hint_for(item.key(), IdKind::kShaft));
      }
      const Object eo(entry, {"max_power_kw"});
      lim.damper_max_power.emplace(item.key(), eo.number("max_power_kw", json::positive()) * 1e3);
      eo.finish();
    }
  }
  o.finish();
  return lim;
}

AnalysesSpec read_analyses(const Value& v) {
  const Object o(v, {"mode_count", "speed_step_rpm", "max_order", "misfire_cases", "time_domain",
                     "runup_rate_rpm_per_s", "barred_speed_margin", "time_domain_max_steps",
                     "fe_reduction", "fe_cutoff_ratio", "max_barred_lambda", "misfire_limit_factor",
                     "runup_window_revolutions", "part_load_percent", "transient_cases"});
  AnalysesSpec a;
  a.mode_count = o.integer_or("mode_count", 0, 0, 1000000);
  a.speed_step = units::rpm_to_rad_per_s(o.number_or("speed_step_rpm", 0.0, json::positive()));
  a.max_order = o.number_or("max_order", 12.0, json::closed(0.5, 100.0));
  a.misfire_cases = o.boolean_or("misfire_cases", false);
  a.time_domain = o.boolean_or("time_domain", true);
  // rpm/s of the reference disc -> rad/s².
  a.runup_rate =
      units::rpm_to_rad_per_s(o.number_or("runup_rate_rpm_per_s", 0.0, json::positive()));
  a.barred_speed_margin = o.number_or("barred_speed_margin", 0.03, json::half_open(0.0, 0.5));
  a.runup_window_revolutions = o.number_or("runup_window_revolutions", 0.0, json::positive());
  a.max_barred_lambda = o.number_or("max_barred_lambda", 0.8, json::positive());
  a.misfire_limit_factor = o.number_or("misfire_limit_factor", 1.0, json::positive());
  a.time_domain_max_steps = o.integer_or("time_domain_max_steps", 0, 1, 2'000'000'000);
  a.fe_reduction = o.boolean_or("fe_reduction", true);
  a.fe_cutoff_ratio = o.number_or("fe_cutoff_ratio", 4.0, json::closed(1.0, 1e6));
  if (const auto pl = o.optional("part_load_percent")) {
    // Percent of p_mi at rated speed, strictly ascending (docs/scenario-format.md "analyses").
    const std::vector<double> percent = pl->number_array(json::closed(1.0, 150.0), 1);
    check_ascending(*pl, percent, "a percentage");
    for (const double p : percent) a.part_load_fractions.push_back(p / 100.0);
  }
  (void)o.optional("transient_cases");  // read by read_transient_cases (parse_scenario)
  o.finish();
  return a;
}

std::string resolve_end(const Value& shaft, const char* key, const IdTable& ids,
                        bool allow_ground) {
  const Object o(shaft);
  return ids.reference(o.required(key), IdKind::kDisc, allow_ground);
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file) {
  const json::Json doc = json::parse_strict(text, file);
  const Value root(doc, "", file);
  const Object o(
      root, {"torsim", "name", "description", "discs", "shafts", "gears", "modal_damping_ratio",
             "engine", "excitations", "events", "initial", "governor", "ice", "clutches",
             "operating", "generator", "limits", "analyses"});
  Scenario sc;
  sc.source_file = file;

  const Value version = o.required("torsim");
  if (!version.json().is_number() || version.json().get<double>() != 1.0) {
    version.fail("1 (the scenario format version this torsim reads)");
  }
  sc.name = o.string("name");
  sc.description = o.string_or("description", "");

  IdTable ids;
  for (const Value& d : o.required("discs").array(1)) sc.discs.push_back(read_disc(d, ids));
  std::vector<Value> shaft_values;
  if (const auto shafts = o.optional("shafts")) {
    shaft_values = shafts->array();
    for (const Value& s : shaft_values) sc.shafts.push_back(read_shaft(s, ids));
  }
  std::vector<Value> gear_values;
  if (const auto gears = o.optional("gears")) {
    gear_values = gears->array();
    for (const Value& g : gear_values) sc.gears.push_back(read_gear(g, ids));
  }
  // References between elements, now that all ids are known.
  for (std::size_t i = 0; i < sc.shafts.size(); ++i) {
    sc.shafts[i].from = resolve_end(shaft_values[i], "from", ids, false);
    sc.shafts[i].to = resolve_end(shaft_values[i], "to", ids, true);
    if (sc.shafts[i].from == sc.shafts[i].to) {
      Object(shaft_values[i]).fail_key("to", "a disc other than \"from\"");
    }
  }
  for (std::size_t i = 0; i < sc.gears.size(); ++i) {
    const Object go(gear_values[i]);
    sc.gears[i].from = ids.reference(go.required("from"), IdKind::kDisc);
    sc.gears[i].to = ids.reference(go.required("to"), IdKind::kDisc);
    if (sc.gears[i].from == sc.gears[i].to) go.fail_key("to", "a disc other than \"from\"");
  }

  // A number (every elastic mode) or a list, one ζ per elastic mode in ascending order.
  if (const auto z = o.optional("modal_damping_ratio")) {
    if (z->json().is_array()) {
      sc.modal_damping_ratio = z->number_array(json::half_open(0.0, 1.0), 1);
    } else if (!z->json().is_number()) {
      z->fail("a number >= 0 and < 1, or a list of them (one per elastic mode)");
    } else {
      sc.modal_damping_ratio = {z->number(json::half_open(0.0, 1.0))};
    }
  }

  if (const auto e = o.optional("engine")) sc.engine = read_engine(*e, ids);
  // Throw inertias: either every disc gives "inertia", or engine.crank_inertia derives the throws'.
  for (std::size_t i = 0; i < sc.discs.size(); ++i) {
    const DiscSpec& d = sc.discs[i];
    const bool derived = sc.engine && sc.engine->crank_inertia &&
                         std::find(sc.engine->throws.begin(), sc.engine->throws.end(), d.id) !=
                             sc.engine->throws.end();
    const std::string path = json::child_path(json::child_path("/discs", i), "inertia");
    if (derived && d.inertia) {
      throw InputError(file, path, "no inertia on a throw disc when engine.crank_inertia is given",
                       json::describe(doc["discs"][i]["inertia"]),
                       "its inertia is crank_inertia + m_rot·r² + ½·m_rec·r²");
    }
    if (!derived && !d.inertia) {
      throw InputError(
          file, path, "the required key \"inertia\"", "nothing",
          sc.engine ? "only throw discs may omit it, when engine.crank_inertia is given" : "");
    }
  }

  if (const auto x = o.optional("excitations")) {
    for (const Value& item : x->array()) sc.excitations.push_back(read_excitation(item, ids));
  }
  if (const auto ev = o.optional("events")) {
    for (const Value& item : ev->array()) {
      if (!is_builtin_event(item)) sc.events.push_back(read_event(item, ids));
    }
  }
  if (const auto in = o.optional("initial")) sc.initial = read_initial(*in, ids);
  if (const auto gv = o.optional("governor")) {
    sc.governor = read_governor(*gv, ids);
    // With an engine the governor's torque is the engine's mean torque; without one it acts at
    // `disc` (docs/scenario-format.md "governor").
    const Object go(*gv);
    if (sc.engine && go.has("disc")) {
      go.fail_key("disc",
                  "no \"disc\" with an engine (the governor sets the engine's mean torque)");
    }
    if (!sc.engine && !go.has("disc")) {
      throw InputError(file, "/governor/disc",
                       "the required key \"disc\" (without an engine: where the governor's "
                       "torque acts)",
                       "nothing");
    }
  }
  if (const auto ic = o.optional("ice")) {
    for (const Value& item : ic->array(1)) read_ice(item, ids, sc.ice);
  }
  if (const auto op = o.optional("operating")) sc.operating = read_operating(*op, ids);
  // The propeller law is relative to the rated speed (engine.load_line, docs/scenario-format.md).
  if (sc.engine && sc.engine->load_line &&
      sc.engine->load_line->kind == LoadLineSpec::Kind::kPropeller) {
    if (!sc.operating) {
      throw InputError(file, "/engine/load_line/kind",
                       "an \"operating\" section with rated_speed_rpm for \"kind\": \"propeller\"",
                       "no operating section",
                       "the propeller law is p_mi(n) = rated·(n/operating.rated_speed_rpm)²");
    }
    sc.engine->load_line->rated_speed = sc.operating->rated_speed;
  }
  read_generator(o, sc);  // `generator` and the built-in events (models/input/generator_loader)
  read_clutches(o, sc);   // `clutches` (models/input/clutch_loader)
  if (const auto lim = o.optional("limits")) sc.limits = read_limits(*lim, sc, ids);
  if (const auto an = o.optional("analyses")) {
    sc.analyses = read_analyses(*an);
    read_transient_cases(o, Object(*an), sc);  // models/input/transient_cases_loader.hpp
  }
  if (!sc.analyses.part_load_fractions.empty()) {
    // A part-load case sets p_mi (engine/jobs/load_case.hpp part_load_model): the excitation must
    // depend on it, through a load line or a p_mi grid of the harmonics.
    const bool load_dependent =
        sc.engine &&
        (sc.engine->load_line.has_value() || !sc.engine->harmonics_mean_indicated_pressure.empty());
    if (!load_dependent || !sc.operating) {
      throw InputError(file, "/analyses/part_load_percent",
                       "an engine with engine.load_line or engine.harmonics_mean_indicated_"
                       "pressure_bar, and an \"operating\" section (rated speed)",
                       !sc.engine        ? "no engine"
                       : !load_dependent ? "an engine whose excitation does not depend on p_mi"
                                         : "no operating section",
                       "the cases are fractions of p_mi of the load line at rated speed");
    }
  }
  o.finish();
  return sc;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(read_input_file(path, "scenario file"), path);
}

}  // namespace torsim::models
