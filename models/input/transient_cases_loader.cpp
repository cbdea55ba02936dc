/// \file
/// `analyses.transient_cases[]` (transient_cases_loader.hpp).

#include "models/input/transient_cases_loader.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/input/generator_loader.hpp"

namespace torsim::models {

namespace {

using json::Object;
using json::Value;

/// Longest case [s]: an hour of simulated time is far beyond any transient a rule asks for.
constexpr double kMaxCaseDuration = 3600.0;

bool valid_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

/// Indices into an array of `size` entries named `what`, each once.
std::vector<std::size_t> read_references(const Value& v, std::size_t size, const char* what) {
  std::vector<std::size_t> out;
  for (const Value& item : v.array(1)) {
    if (size == 0) item.fail(fmt::format("a reference to an entry of \"{}\" (it has none)", what));
    const json::Json& j = item.json();
    const double x = j.is_number() ? j.get<double>() : -1.0;
    if (!(x >= 0) || x != std::floor(x) || x > static_cast<double>(size - 1)) {
      item.fail(fmt::format("an index into \"{}\" as written there, 0 to {}", what, size - 1));
    }
    const auto i = static_cast<std::size_t>(x);
    if (std::find(out.begin(), out.end(), i) != out.end())
      item.fail(fmt::format("an index of \"{}\" not listed before in this case", what));
    out.push_back(i);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& transient_case_kinds() {
  static const std::vector<std::string> kinds = {"ice", "short_circuit", "load_step"};
  return kinds;
}

void read_transient_cases(const Object& root, const Object& analyses, Scenario& sc) {
  const auto list = analyses.optional("transient_cases");
  if (!list) return;
  // Scenario::events holds the tabulated events first, then the built-in ones (read_generator):
  // the index as written in `events` → the index in Scenario::events.
  std::vector<std::size_t> event_index;
  if (const auto ev = root.optional("events")) {
    const std::vector<Value> items = ev->array();
    std::size_t tabulated = 0;
    for (const Value& item : items) tabulated += is_builtin_event(item) ? 0 : 1;
    std::size_t t = 0, b = tabulated;
    for (const Value& item : items) event_index.push_back(is_builtin_event(item) ? b++ : t++);
  }
  std::set<std::string> names;
  for (const Value& item : list->array(1)) {
    const Object o(item, {"name", "kind", "speed_rpm", "duration_s", "events", "ice", "governor"});
    TransientCaseSpec c;
    c.path = item.path();
    c.name = o.string("name");
    if (!valid_name(c.name)) {
      o.fail_key("name", "a name of letters, digits, '_' and '-' (it names the case's files)");
    }
    if (!names.insert(c.name).second) o.fail_key("name", "a name not used by another case");
    c.kind = o.string("kind");
    const std::vector<std::string>& kinds = transient_case_kinds();
    if (std::find(kinds.begin(), kinds.end(), c.kind) == kinds.end()) {
      o.fail_key("kind", "one of \"ice\", \"short_circuit\", \"load_step\"");
    }
    if (const auto s = o.optional_number("speed_rpm", json::positive())) {
      c.speed = units::rpm_to_rad_per_s(*s);
    } else if (sc.operating) {
      c.speed = sc.operating->rated_speed;
    } else {
      throw InputError(sc.source_file, c.path + "/speed_rpm",
                       "the case's speed (no operating.rated_speed_rpm to default to)", "nothing");
    }
    c.duration = o.number("duration_s", json::Bound{0.0, true, kMaxCaseDuration, false});
    if (const auto ev = o.optional("events")) {
      for (const std::size_t i : read_references(*ev, event_index.size(), "events"))
        c.events.push_back(event_index[i]);
    }
    if (const auto ice = o.optional("ice")) {
      if (ice->json().is_boolean()) {
        if (ice->boolean()) {
          if (sc.ice.empty()) ice->fail("false (the scenario has no \"ice\" sequence)");
          for (std::size_t i = 0; i < sc.ice.size(); ++i) c.ice.push_back(i);
        }
      } else {
        c.ice = read_references(*ice, sc.ice.size(), "ice");
      }
    }
    c.governor = o.boolean_or("governor", true);
    o.finish();
    // The kind names what the case needs of its content.
    bool short_circuit = false, tabulated = false;
    for (const std::size_t i : c.events) {
      (sc.events[i].short_circuit ? short_circuit : tabulated) = true;
    }
    if (c.kind == "ice" && c.ice.empty()) {
      throw InputError(sc.source_file, c.path + "/ice",
                       "the case's ice sequences (true, or indices into \"ice\") for kind \"ice\"",
                       "none");
    }
    if (c.kind == "short_circuit" && !short_circuit) {
      throw InputError(sc.source_file, c.path + "/events",
                       "a reference to a built-in short-circuit event of \"events\" for kind "
                       "\"short_circuit\"",
                       c.events.empty() ? "none" : "tabulated events only");
    }
    if (c.kind == "load_step" && !tabulated) {
      throw InputError(sc.source_file, c.path + "/events",
                       "a reference to a tabulated event (time_s, torque_nm) of \"events\" for "
                       "kind \"load_step\"",
                       c.events.empty() ? "none" : "short-circuit events only");
    }
    sc.analyses.transient_cases.push_back(std::move(c));
  }
}

}  // namespace torsim::models
