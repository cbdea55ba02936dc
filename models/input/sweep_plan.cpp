#include "models/input/sweep_plan.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/input/json_reader.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/speed_grid.hpp"

namespace torsim::engine {

namespace fs = std::filesystem;
using models::json::Object;
using models::json::Value;

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
/// Largest axis of a grid (values, range or factor count).
constexpr int kMaxAxis = 100000;
/// Largest sample count of a Monte Carlo sweep.
constexpr int kMaxSamples = 1000000;

/// from..to in `count` equal steps, both ends exact.
std::vector<double> linspace(const Object& o, const std::string& key) {
  const Object r(o.required(key), {"from", "to", "count"});
  const double from = r.number("from", models::json::any_number());
  const double to = r.number("to", models::json::any_number());
  const int count = r.integer_or("count", 0, 1, kMaxAxis);
  if (count == 0) r.required("count");  // reports the missing key
  if (count == 1 && from != to) {
    r.fail_key("count", "a count >= 2 when from != to (1 only for a single value)");
  }
  std::vector<double> v;
  for (int i = 0; i < count; ++i) {
    v.push_back(i + 1 == count ? to : from + (to - from) * i / (count - 1));
  }
  return v;
}

SweepVariation read_variation(const Value& v, const nlohmann::json& base,
                              const std::string& scenario_file) {
  const Object o(
      v, {"pointer", "name", "values", "range", "factors", "factor_range", "normal", "uniform"});
  SweepVariation var;
  var.path = v.path();
  const Value pv = o.required("pointer");
  if (!pv.json().is_string()) pv.fail("a JSON pointer (RFC 6901), e.g. \"/shafts/9/stiffness\"");
  var.pointer = parse_json_pointer(pv.json().get<std::string>(), v.file(), pv.path());
  if (var.pointer.tokens.empty()) pv.fail("a pointer to a number in the scenario, not \"\"");
  var.name = o.string_or("name", var.pointer.text);

  // The value at the pointer in the base scenario: a number, or a member that does not exist
  // yet in an existing object (then only absolute values can be given).
  std::string why;
  const nlohmann::json* at = resolve_json_pointer(base, var.pointer, why);
  std::optional<double> base_value;
  if (at) {
    if (!at->is_number()) {
      throw InputError(
          v.file(), pv.path(), "a pointer to a number in the base scenario " + scenario_file,
          fmt::format("\"{}\", which holds {}", var.pointer.text, models::json::describe(*at)));
    }
    base_value = at->get<double>();
  } else {
    nlohmann::json probe = base;
    std::string why_create;
    if (!resolve_json_pointer(probe, var.pointer, why_create, true)) {
      throw InputError(v.file(), pv.path(),
                       "a pointer that resolves in the base scenario " + scenario_file,
                       fmt::format("\"{}\": {}", var.pointer.text, why));
    }
  }

  int given = 0;
  for (const char* k : {"values", "range", "factors", "factor_range", "normal", "uniform"})
    given += o.has(k) ? 1 : 0;
  if (given != 1) {
    o.self().fail(
        "exactly one of \"values\", \"range\", \"factors\", \"factor_range\" (grids), "
        "\"normal\", \"uniform\" (Monte Carlo)");
  }
  const auto need_base = [&](const char* key) {
    if (!base_value) {
      o.fail_key(key, fmt::format("absolute values: \"{}\" is not in the base scenario, so "
                                  "there is no value to scale",
                                  var.pointer.text));
    }
    return *base_value;
  };
  using models::json::any_number;
  using models::json::positive;
  if (o.has("values")) {
    var.values = o.required("values").number_array(any_number(), 1);
  } else if (o.has("range")) {
    var.values = linspace(o, "range");
  } else if (o.has("factors") || o.has("factor_range")) {
    const char* key = o.has("factors") ? "factors" : "factor_range";
    const double b = need_base(key);
    const std::vector<double> f = o.has("factors")
                                      ? o.required("factors").number_array(any_number(), 1)
                                      : linspace(o, "factor_range");
    for (double x : f) var.values.push_back(b * x);
  } else if (o.has("normal")) {
    var.kind = VariationKind::kNormal;
    const Object n(o.required("normal"), {"mean", "sd", "sd_factor", "min", "max"});
    if (n.has("sd") == n.has("sd_factor")) {
      n.self().fail("exactly one of \"sd\" (absolute) and \"sd_factor\" (times the base value)");
    }
    var.mean = n.has("mean") ? n.number("mean", any_number()) : need_base("normal");
    var.sd = n.has("sd") ? n.number("sd", positive())
                         : n.number("sd_factor", positive()) * std::abs(need_base("normal"));
    if (!(var.sd > 0)) n.fail_key("sd_factor", "a factor giving sd > 0 (the base value is 0)");
    var.min = n.number_or("min", -std::numeric_limits<double>::infinity(), any_number());
    var.max = n.number_or("max", std::numeric_limits<double>::infinity(), any_number());
    if (!(var.min < var.max)) n.fail_key("max", fmt::format("a bound > min ({:g})", var.min));
    n.finish();
  } else {
    var.kind = VariationKind::kUniform;
    const Object u(o.required("uniform"), {"min", "max", "min_factor", "max_factor"});
    const bool absolute = u.has("min") || u.has("max");
    if (absolute) {
      var.min = u.number("min", any_number());
      var.max = u.number("max", any_number());
    } else {
      const double b = need_base("uniform");
      var.min = b * u.number("min_factor", any_number());
      var.max = b * u.number("max_factor", any_number());
      if (var.min > var.max) std::swap(var.min, var.max);
    }
    if (!(var.min < var.max)) {
      u.self().fail(fmt::format("min < max (found {:g} and {:g})", var.min, var.max));
    }
    u.finish();
  }
  o.finish();
  return var;
}

}  // namespace

std::uint64_t splitmix64_next(std::uint64_t& state) {
  // Steele, Lea & Flood (2014), the reference constants.
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

Xoshiro256::Xoshiro256(std::uint64_t seed) {
  for (std::uint64_t& s : s_) s = splitmix64_next(seed);
}

std::uint64_t Xoshiro256::next() {
  // xoshiro256** 1.0 (Blackman & Vigna, "Scrambled linear pseudorandom number generators").
  const auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Xoshiro256::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

double Xoshiro256::normal() {
  // Box & Muller (1958): z = √(−2 ln u₁)·cos(2π u₂), u₁ ∈ (0, 1].
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

std::uint64_t sweep_stream_seed(std::uint64_t seed, std::size_t sample, std::size_t variation) {
  return seed ^ (0x9E3779B97F4A7C15ULL * (65536ULL * sample + variation + 1ULL));
}

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

SweepPlan load_sweep(const std::string& path) {
  SweepPlan plan;
  plan.file = path;
  const std::string text = models::read_input_file(path, "sweep file");
  const models::json::Json doc = models::json::parse_strict(text, path);
  const Value root(doc, "", path);
  const Object o(root, {"torsim_sweep", "name", "description", "scenario", "variations", "samples",
                        "seed", "misfire", "transient_cases"});
  const Value version = o.required("torsim_sweep");
  if (!version.json().is_number() || version.json().get<double>() != 1.0) {
    version.fail("1 (the sweep format version this torsim reads)");
  }
  plan.name = o.string("name");
  plan.description = o.string_or("description", "");
  const std::string scenario = o.string("scenario");
  const fs::path rel(scenario);
  plan.scenario_file = rel.is_absolute()
                           ? scenario
                           : (fs::path(path).parent_path() / rel).lexically_normal().string();

  // The base scenario must itself be valid: the loader's message if not.
  const std::string scenario_text = models::read_input_file(plan.scenario_file, "scenario file");
  const models::Scenario base_scenario = models::parse_scenario(scenario_text, plan.scenario_file);
  const models::Model base_model = models::build_model(base_scenario);
  plan.base = models::json::parse_strict(scenario_text, plan.scenario_file);
  default_speed_grid(models::study_of(base_scenario), "sweep");  // needs "operating"

  if (const auto vars = o.optional("variations")) {
    for (const Value& v : vars->array()) {
      plan.variations.push_back(read_variation(v, plan.base, plan.scenario_file));
      // Names are the columns of the outputs, pointers what is written: both unique.
      for (std::size_t k = 0; k + 1 < plan.variations.size(); ++k) {
        const SweepVariation& a = plan.variations[k];
        const SweepVariation& b = plan.variations.back();
        if (a.name == b.name || a.pointer.text == b.pointer.text) {
          throw InputError(path, b.path,
                           "a variation with its own name and pointer (they name the columns "
                           "of the outputs and the value written)",
                           fmt::format("\"{}\" at \"{}\", as {}", b.name, b.pointer.text, a.path));
        }
      }
    }
  }
  if (plan.variations.size() > 65535) {
    o.fail_key("variations", "at most 65535 variations");
  }
  bool random = false;
  for (const SweepVariation& v : plan.variations) {
    if (v.kind == VariationKind::kGrid) {
      if (plan.grid_cases * v.values.size() > kMaxSweepCases) {
        throw InputError(path, v.path, fmt::format("at most {} cases in all", kMaxSweepCases),
                         "a grid larger than that");
      }
      plan.grid_cases *= v.values.size();
    } else {
      random = true;
    }
  }
  if (random) {
    const Value s = o.required("samples");
    plan.samples = static_cast<std::size_t>(s.integer(1, kMaxSamples));
    const Value seed = o.required("seed");
    plan.seed = static_cast<std::uint64_t>(seed.integer(0, std::numeric_limits<int>::max()));
  } else if (o.has("samples") || o.has("seed")) {
    o.fail_key(o.has("samples") ? "samples" : "seed",
               "no \"samples\" or \"seed\" without a \"normal\" or \"uniform\" variation");
  }

  const std::string misfire = o.string_or("misfire", "none");
  if (misfire == "each" || misfire == "none_and_each") {
    if (!base_model.engine) {
      o.fail_key("misfire", "\"none\": the base scenario has no engine, so nothing can misfire");
    }
    plan.misfire = misfire == "each" ? MisfireMode::kEach : MisfireMode::kNoneAndEach;
    plan.misfire_cylinders.clear();
    if (plan.misfire == MisfireMode::kNoneAndEach) plan.misfire_cylinders.push_back(0);
    // Every cylinder of every bank (models/engine_cylinders.hpp).
    for (const models::CylinderData& cyl : base_model.cylinders)
      plan.misfire_cylinders.push_back(cyl.number);
  } else if (misfire != "none") {
    o.fail_key("misfire", "\"none\", \"each\" or \"none_and_each\"");
  }
  // The base scenario's analyses.transient_cases in every case (docs/sweep.md).
  plan.transient_cases = o.boolean_or("transient_cases", false);
  if (plan.transient_cases && base_scenario.analyses.transient_cases.empty()) {
    o.fail_key("transient_cases",
               "false: the base scenario has no analyses.transient_cases to run");
  }
  if (base_model.engine) {
    for (const models::CylinderData& cyl : base_model.cylinders)
      plan.cylinder_names.push_back(cyl.name);
    plan.named_cylinders = models::has_named_cylinders(*base_model.engine);
  }
  if (plan.case_count() > kMaxSweepCases) {
    throw InputError(path, "/", fmt::format("at most {} cases", kMaxSweepCases),
                     fmt::format("{} grid points × {} samples × {} misfire cases", plan.grid_cases,
                                 plan.samples, plan.misfire_cylinders.size()));
  }

  // The random values, sample by sample (each sample and variation its own stream).
  plan.random_values.assign(random ? plan.samples : 0, {});
  for (std::size_t s = 0; s < plan.random_values.size(); ++s) {
    std::vector<double>& row = plan.random_values[s];
    row.assign(plan.variations.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t v = 0; v < plan.variations.size(); ++v) {
      const SweepVariation& var = plan.variations[v];
      if (var.kind == VariationKind::kGrid) continue;
      Xoshiro256 rng(sweep_stream_seed(plan.seed, s, v));
      int draws = 0;
      double x = 0;
      do {
        if (++draws > kMaxRejections) {
          throw InputError(path, var.path + "/normal",
                           "bounds that hold a reasonable part of the distribution",
                           fmt::format("no draw of N({:g}, {:g}²) within [{:g}, {:g}] in {} tries",
                                       var.mean, var.sd, var.min, var.max, kMaxRejections));
        }
        x = var.kind == VariationKind::kUniform ? var.min + (var.max - var.min) * rng.uniform()
                                                : var.mean + var.sd * rng.normal();
      } while (var.kind == VariationKind::kNormal && !(x >= var.min && x <= var.max));
      row[v] = x;
    }
  }
  plan.hash = fmt::format("{:016x}", fnv1a64(doc.dump() + "\n" + plan.base.dump()));
  return plan;
}

SweepCase sweep_case(const SweepPlan& plan, std::size_t index) {
  SweepCase c;
  c.index = index;
  const std::size_t nm = plan.misfire_cylinders.size();
  c.misfire_cylinder = plan.misfire_cylinders[index % nm];
  std::size_t rest = index / nm;
  const std::size_t sample = rest % plan.samples;
  std::size_t grid = rest / plan.samples;
  c.values.assign(plan.variations.size(), 0.0);
  // Grid: the last grid variation varies fastest.
  for (std::size_t v = plan.variations.size(); v-- > 0;) {
    const SweepVariation& var = plan.variations[v];
    if (var.kind == VariationKind::kGrid) {
      c.values[v] = var.values[grid % var.values.size()];
      grid /= var.values.size();
    } else {
      c.values[v] = plan.random_values[sample][v];
    }
  }
  return c;
}

std::string sweep_case_text(const SweepPlan& plan, const SweepCase& c) {
  nlohmann::json j = plan.base;
  for (std::size_t v = 0; v < plan.variations.size(); ++v) {
    std::string why;
    nlohmann::json* at = resolve_json_pointer(j, plan.variations[v].pointer, why, true);
    TORSIM_ASSERT(at != nullptr);  // checked by load_sweep
    *at = c.values[v];
  }
  return j.dump();
}

SweepCaseModel sweep_case_model(const SweepPlan& plan, const SweepCase& c) {
  const std::string file = fmt::format("{} (case {} of {}: {})", plan.scenario_file, c.index,
                                       plan.file, describe_case(plan, c));
  const models::Scenario scenario = models::parse_scenario(sweep_case_text(plan, c), file);
  return {models::build_model(scenario), models::study_of(scenario)};
}

nlohmann::json misfire_cylinder_json(const SweepPlan& plan, const SweepCase& c) {
  if (c.misfire_cylinder == 0 || !plan.named_cylinders) return c.misfire_cylinder;
  return plan.cylinder_names[static_cast<std::size_t>(c.misfire_cylinder - 1)];
}

std::string misfire_cylinder_text(const SweepPlan& plan, const SweepCase& c) {
  if (c.misfire_cylinder == 0 || !plan.named_cylinders) return std::to_string(c.misfire_cylinder);
  return plan.cylinder_names[static_cast<std::size_t>(c.misfire_cylinder - 1)];
}

std::string describe_case(const SweepPlan& plan, const SweepCase& c) {
  std::string s;
  for (std::size_t v = 0; v < plan.variations.size(); ++v) {
    s += fmt::format("{}{} = {:.6g}", s.empty() ? "" : ", ", plan.variations[v].name, c.values[v]);
  }
  if (c.misfire_cylinder > 0)
    s += fmt::format("{}cylinder {} misfiring", s.empty() ? "" : ", ",
                     misfire_cylinder_text(plan, c));
  return s.empty() ? std::string("the base scenario") : s;
}

void validate_sweep_cases(const SweepPlan& plan) {
  std::vector<double> speeds;
  for (std::size_t i = 0; i < plan.case_count(); ++i) {
    const SweepCase c = sweep_case(plan, i);
    // A misfire case changes nothing the loader sees: one misfire case per point is enough.
    if (c.misfire_cylinder != plan.misfire_cylinders.front()) continue;
    // The loader's message names the case (sweep_case_model's file name).
    const SweepCaseModel m = sweep_case_model(plan, c);
    const std::vector<double> s = default_speed_grid(m.study, "sweep").speeds();
    if (i == 0) {
      speeds = s;
    } else if (s != speeds) {
      throw InputError(plan.file, "/variations",
                       "variations that keep the speed grid of case 0 (the envelopes are over "
                       "one grid)",
                       fmt::format("case {} ({}) with another operating range or speed step", i,
                                   describe_case(plan, c)));
    }
  }
}

}  // namespace torsim::engine
