#include "models/input/clutch_loader.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/json_path.hpp"
#include "models/core/units.hpp"

namespace torsim::models {

namespace {

using json::Bound;
using json::Object;
using json::Value;

/// The shaft a clutch sits on: a lumped spring between two discs (its stiffness is the engaged
/// clutch's) without a loss factor, whose modal representation could not be switched off while
/// the clutch slips (docs/time-domain.md "Clutch").
void check_shaft(const Value& ref, const ShaftSpec& sh) {
  auto fail = [&](const std::string& found) {
    ref.fail(
        "a shaft with a \"stiffness\" > 0 between two discs, without loss factor, "
        "relative damping, sections, crank throw, catalogue curves, backlash or characteristic",
        fmt::format("shaft \"{}\" has {} (its stiffness is the engaged clutch's; the clutch "
                    "replaces its elastic torque in the time domain)",
                    sh.id, found));
  };
  if (!sh.stiffness || !sh.sections.empty() || sh.crank_throw) fail("no plain \"stiffness\"");
  if (!(*sh.stiffness > 0)) fail("stiffness 0");
  if (sh.to == "ground") fail("\"to\": \"ground\"");
  if (sh.loss_factor > 0 || sh.relative_damping > 0 || !sh.relative_damping_vs_frequency.x.empty())
    fail("a loss factor");
  if (!sh.dynamic_stiffness_vs_frequency.x.empty() || sh.thermal) fail("catalogue curves");
  if (sh.backlash > 0 || sh.characteristic) fail("a nonlinear characteristic");
  if (sh.distributed_inertia) fail("distributed inertia");
}

ClutchSpec read_clutch(const Value& v, const Scenario& sc) {
  const Object o(v, {"shaft", "torque_capacity_nm", "friction", "engagement_start_s",
                     "engagement_time_s", "engagement_profile", "initial"});
  ClutchSpec c;
  const Value shaft = o.required("shaft");
  c.shaft = shaft.string();
  const auto it = std::find_if(sc.shafts.begin(), sc.shafts.end(),
                               [&](const ShaftSpec& s) { return s.id == c.shaft; });
  if (it == sc.shafts.end()) shaft.fail("the id of a shaft", "the shaft that carries the clutch");
  check_shaft(shaft, *it);
  if (o.has("torque_capacity_nm") == o.has("friction")) {
    o.self().fail("exactly one of \"torque_capacity_nm\" or \"friction\"");
  }
  if (o.has("torque_capacity_nm")) {
    c.capacity = o.number("torque_capacity_nm", json::positive());
  } else {
    // T = N·μ·F·r_m, r_m = (r_o + r_i)/2 (uniform wear; Modelica's Clutch cgeo).
    const Object f(o.required("friction"), {"coefficient", "clamp_force_n", "inner_radius_mm",
                                            "outer_radius_mm", "surfaces"});
    const double mu = f.number("coefficient", Bound{0.0, true, 2.0, false});
    const double force = f.number("clamp_force_n", json::positive());
    const double ri = f.number("inner_radius_mm", json::non_negative()) * 1e-3;
    const double ro = f.number("outer_radius_mm", json::positive()) * 1e-3;
    if (!(ro > ri)) {
      f.fail_key("outer_radius_mm", fmt::format("a radius > inner_radius_mm = {:g}", ri * 1e3));
    }
    const int surfaces = f.integer_or("surfaces", 2, 1, 100);
    f.finish();
    c.capacity = surfaces * mu * force * 0.5 * (ro + ri);
  }
  std::string initial = "disengaged";
  if (const auto in = o.optional("initial")) {
    initial = in->string();
    if (initial != "disengaged" && initial != "engaged") in->fail("\"disengaged\" or \"engaged\"");
  }
  c.engaged = initial == "engaged";
  if (c.engaged) {
    for (const char* k : {"engagement_start_s", "engagement_time_s", "engagement_profile"}) {
      if (o.has(k)) {
        o.fail_key(k, "no engagement with \"initial\": \"engaged\"",
                   "an engaged clutch has its full capacity from the start");
      }
    }
  }
  c.engagement_start = o.number_or("engagement_start_s", 0.0, json::non_negative());
  if (o.has("engagement_time_s") && o.has("engagement_profile")) {
    o.fail_key("engagement_profile", "not both with engagement_time_s");
  }
  c.engagement_time = o.number_or("engagement_time_s", 0.0, json::non_negative());
  if (const auto p = o.optional("engagement_profile")) {
    const Object po(*p, {"time_s", "fraction"});
    const Value times = po.required("time_s");
    c.ramp_time = times.number_array(json::non_negative(), 2);
    if (c.ramp_time.front() != 0) times.fail("times from the start, the first exactly 0");
    for (std::size_t i = 1; i < c.ramp_time.size(); ++i) {
      if (!(c.ramp_time[i] > c.ramp_time[i - 1])) times.fail("strictly ascending times");
    }
    const Value fr = po.required("fraction");
    c.ramp_fraction = fr.number_array(json::closed(0.0, 1.0), 2);
    if (c.ramp_fraction.size() != c.ramp_time.size()) {
      fr.fail(fmt::format("one fraction per time ({})", c.ramp_time.size()));
    }
    po.finish();
  }
  o.finish();
  return c;
}

}  // namespace

void read_clutches(const json::Object& root, Scenario& sc) {
  const auto list = root.optional("clutches");
  if (!list) return;
  for (const Value& item : list->array(1)) {
    ClutchSpec c = read_clutch(item, sc);
    for (const ClutchSpec& other : sc.clutches) {
      if (other.shaft == c.shaft) {
        Object(item).fail_key("shaft", "a shaft without another clutch");
      }
    }
    sc.clutches.push_back(std::move(c));
  }
}

}  // namespace torsim::models
