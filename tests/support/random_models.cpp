#include "tests/support/random_models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace torsim::testing {

Random::Random(std::uint64_t seed, int index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index)};
  engine_.seed(seq);
}

double Random::uniform(double lo, double hi) {
  // 53 random bits: uniform on [0, 1) with every double of the form k·2⁻⁵³.
  const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

double Random::log_uniform(double lo, double hi) {
  return std::exp(uniform(std::log(lo), std::log(hi)));
}

int Random::integer(int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
  return lo + static_cast<int>(engine_() % span);
}

bool Random::chance(double p) {
  return uniform(0, 1) < p;
}

std::string RandomModel::text() const {
  return scenario.dump();
}

std::string RandomModel::describe() const {
  return fmt::format("seed {}, model {}: {}", seed, index, scenario.dump());
}

namespace {

/// Rounds to 6 significant digits, so that the scenario text reads as it was meant.
double round6(double x) {
  if (x == 0) return 0;
  return std::stod(fmt::format("{:.6g}", x));
}

}  // namespace

RandomModel random_model(std::uint64_t seed, int index, const RandomModelOptions& options) {
  Random rng(seed, index);
  RandomModel out;
  out.seed = seed;
  out.index = index;
  using Json = nlohmann::ordered_json;
  Json discs = Json::array(), shafts = Json::array(), gears = Json::array();
  std::vector<double> speed;    // |speed factor| of each disc
  std::vector<double> inertia;  // of each disc
  std::vector<int> massive;     // discs with inertia > 0 (excitation and parent candidates)
  int shaft_count = 0;

  auto add_disc = [&](double j, double s) {
    const int i = static_cast<int>(discs.size());
    Json d{{"id", fmt::format("d{}", i)}, {"inertia", round6(j)}};
    discs.push_back(d);
    speed.push_back(s);
    inertia.push_back(j);
    if (j > 0) massive.push_back(i);
    return i;
  };
  // Relative viscous damping c = β·k, β log-uniform 1e-5–1e-3 s: ζ = βω/2 of a mode at ω.
  auto viscous_of = [&](double k) { return round6(rng.log_uniform(1e-5, 1e-3) * k); };
  auto add_damping = [&](Json& s, double k, bool at_hub) {
    if (options.viscous && (!at_hub || options.viscous_at_hubs) && rng.chance(0.6)) {
      s["damping"] = viscous_of(k);
    }
    if (options.hysteretic && rng.chance(0.6)) {
      if (rng.chance(0.5)) {
        s["loss_factor"] = round6(rng.uniform(0.01, options.max_loss_factor));
      } else {
        s["relative_damping"] =
            round6(rng.uniform(0.1, std::min(1.5, 2 * std::numbers::pi * options.max_loss_factor)));
      }
    }
  };
  auto next_shaft_id = [&]() { return fmt::format("s{}", shaft_count++); };
  // A plain spring between two discs (or to ground) of stiffness k.
  auto add_spring = [&](const std::string& from, const std::string& to, double k, bool at_hub) {
    Json s{{"id", next_shaft_id()}, {"from", from}, {"to", to}, {"stiffness", round6(k)}};
    add_damping(s, k, at_hub);
    shafts.push_back(s);
    out.sections.emplace_back();
  };
  // A stepped hollow shaft by sections, lumped or FE; returns nothing (its stiffness is derived).
  auto add_sectioned = [&](const std::string& from, const std::string& to, bool fe) {
    Json s{{"id", next_shaft_id()}, {"from", from}, {"to", to}};
    Json secs = Json::array();
    std::vector<std::array<double, 3>> geometry;
    const int n = rng.integer(1, 4);
    double stiffness_inv = 0;
    for (int i = 0; i < n; ++i) {
      const double d_out = round6(rng.log_uniform(40, 400));
      const double bore = rng.chance(0.5) ? round6(rng.uniform(0.1, 0.8) * d_out) : 0.0;
      const double length = round6(rng.log_uniform(100, 3000));
      Json sec{{"length_mm", length}, {"outer_diameter_mm", d_out}};
      if (bore > 0) sec["inner_diameter_mm"] = bore;
      secs.push_back(sec);
      geometry.push_back({d_out, bore, length});
      const double ip = M_PI * (std::pow(d_out * 1e-3, 4) - std::pow(bore * 1e-3, 4)) / 32.0;
      stiffness_inv += length * 1e-3 / (80e9 * ip);  // Tiwari eq. 1, G = 80 GPa (the default)
    }
    s["sections"] = secs;
    if (fe) {
      s["distributed_inertia"] = true;
      s["elements"] = rng.integer(n, std::max(n, options.max_fe_elements));
    }
    add_damping(s, 1.0 / stiffness_inv, false);
    shafts.push_back(s);
    out.sections.push_back(geometry);
  };

  const int n = rng.integer(options.min_discs, options.max_discs);
  add_disc(rng.log_uniform(0.01, 100), 1.0);
  static constexpr double kNiceRatios[] = {0.25, 0.5, 2.0, 3.0, 4.0};
  for (int i = 1; i < n; ++i) {
    const int parent = rng.chance(options.branch_probability)
                           ? massive[static_cast<std::size_t>(
                                 rng.integer(0, static_cast<int>(massive.size()) - 1))]
                           : massive.back();
    const std::string pid = discs[static_cast<std::size_t>(parent)]["id"];
    const double ps = speed[static_cast<std::size_t>(parent)];
    if (rng.chance(options.gear_probability)) {
      // A mesh: keep every |speed factor| within 0.2–5 (ratio 0.2–5 per mesh).
      double ratio = 1;
      for (int attempt = 0; attempt < 20; ++attempt) {
        ratio = options.nice_gear_ratios ? kNiceRatios[rng.integer(0, 4)]
                                         : round6(rng.log_uniform(0.2, 5.0));
        if (ps * ratio >= 0.2 && ps * ratio <= 5.0) break;
        ratio = 1.0 / ps;
      }
      // The wheel: sometimes of zero inertia (its group keeps the parent's inertia).
      const double j = rng.chance(0.2) ? 0.0 : rng.log_uniform(0.01, 100);
      const int w = add_disc(j, ps * ratio);
      // A zero-inertia wheel is locked to its parent's inertia: not a massless coordinate.
      if (j == 0) massive.push_back(w);
      gears.push_back(Json{{"id", fmt::format("g{}", gears.size())},
                           {"from", pid},
                           {"to", fmt::format("d{}", w)},
                           {"speed_ratio", ratio}});
      continue;
    }
    const double j = rng.log_uniform(0.01, 100);
    const bool sectioned = options.all_sections || rng.chance(options.sections_probability);
    const bool fe = rng.chance(options.fe_probability);
    if (!options.all_sections && !fe && rng.chance(options.hub_probability)) {
      // Coupling with a zero-inertia hub: parent —k1— hub (J = 0) —k2— child.
      const int h = add_disc(0.0, ps);
      const int c = add_disc(j, ps);
      add_spring(pid, fmt::format("d{}", h), rng.log_uniform(1e4, 1e8), true);
      add_spring(fmt::format("d{}", h), fmt::format("d{}", c), rng.log_uniform(1e4, 1e8), true);
      continue;
    }
    const int c = add_disc(j, ps);
    if (fe) {
      add_sectioned(pid, fmt::format("d{}", c), true);
    } else if (sectioned) {
      add_sectioned(pid, fmt::format("d{}", c), false);
    } else {
      add_spring(pid, fmt::format("d{}", c), rng.log_uniform(1e4, 1e8), false);
    }
  }
  bool anchored = false;
  if (rng.chance(options.ground_probability)) {
    const int g =
        massive[static_cast<std::size_t>(rng.integer(0, static_cast<int>(massive.size()) - 1))];
    add_spring(fmt::format("d{}", g), "ground", rng.log_uniform(1e4, 1e8), false);
    anchored = true;
  }
  // Absolute dampers on discs with inertia: c = r·J·ω₀, ω₀ = 100 rad/s, r log-uniform 0.01–1.
  if (options.viscous) {
    for (int d : massive) {
      if (inertia[static_cast<std::size_t>(d)] > 0 && rng.chance(0.3)) {
        discs[static_cast<std::size_t>(d)]["damping"] =
            round6(rng.log_uniform(0.01, 1.0) * inertia[static_cast<std::size_t>(d)] * 100.0);
        anchored = true;
      }
    }
  }
  if (options.anchored && !anchored) {
    const int d =
        massive[static_cast<std::size_t>(rng.integer(0, static_cast<int>(massive.size()) - 1))];
    if (options.viscous && inertia[static_cast<std::size_t>(d)] > 0) {
      discs[static_cast<std::size_t>(d)]["damping"] =
          round6(rng.log_uniform(0.01, 1.0) * inertia[static_cast<std::size_t>(d)] * 100.0);
    } else {
      add_spring(fmt::format("d{}", d), "ground", rng.log_uniform(1e4, 1e8), false);
    }
  }

  Json scenario{{"torsim", 1}, {"name", fmt::format("random {} #{}", seed, index)}};
  scenario["discs"] = discs;
  scenario["shafts"] = shafts;
  if (!gears.empty()) scenario["gears"] = gears;
  if (options.modal) {
    scenario["modal_damping_ratio"] = round6(rng.uniform(0.01, 0.1));
    if (options.modal_lists) {
      Random lists(seed ^ 0x3c6ef372fe94f82bULL, index);
      Json z = Json::array();
      const int count = lists.integer(1, 4);
      for (int i = 0; i < count; ++i) z.push_back(round6(lists.uniform(0.01, 0.1)));
      scenario["modal_damping_ratio"] = z;
    }
  }
  if (options.max_excitations > 0) {
    Json ex = Json::array();
    const int count = rng.integer(1, options.max_excitations);
    for (int e = 0; e < count; ++e) {
      const int d =
          massive[static_cast<std::size_t>(rng.integer(0, static_cast<int>(massive.size()) - 1))];
      ex.push_back(Json{{"disc", fmt::format("d{}", d)},
                        {"order", rng.integer(1, 8)},
                        {"amplitude", round6(rng.log_uniform(10, 1e4))},
                        {"phase_deg", round6(rng.uniform(-180, 180))}});
    }
    scenario["excitations"] = ex;
  }
  if (options.events) {
    Json ev = Json::array();
    const int count = rng.integer(1, 2);
    for (int e = 0; e < count; ++e) {
      const int d =
          massive[static_cast<std::size_t>(rng.integer(0, static_cast<int>(massive.size()) - 1))];
      const double t1 = round6(rng.uniform(0.002, 0.02));
      const double torque = round6(rng.uniform(-1, 1) * 1e3);
      ev.push_back(Json{{"disc", fmt::format("d{}", d)},
                        {"start_s", round6(rng.uniform(0, 0.1))},
                        {"time_s", Json::array({0.0, t1, round6(2 * t1)})},
                        {"torque_nm", Json::array({0.0, torque, 0.0})}});
    }
    scenario["events"] = ev;
  }
  if (options.operating) {
    const double lo = round6(rng.uniform(300, 700));
    const double hi = round6(rng.uniform(lo + 300, 1500));
    scenario["operating"] = Json{{"speed_min_rpm", lo},
                                 {"speed_max_rpm", hi},
                                 {"rated_speed_rpm", round6(rng.uniform(lo, hi))}};
  }
  out.scenario = scenario;
  return out;
}

}  // namespace torsim::testing
