/// Every key documented in docs/scenario-format.md is accepted by the loader (
/// `analyses.max_barred_lambda` was documented in docs/assessment.md and rejected). The test
/// reads the key tables of the document (every table whose header starts with `| key |`, under
/// the heading or `` `name`: `` line that names its object), maps each section to its JSON
/// location (kSections below: the one table to extend when a section is added), and checks that
/// the sample scenarios (the shipped ones and kSamples below) use every documented key and are
/// accepted. A documented key that no sample uses fails the test too: add it to a sample.
/// Also the plausibility warnings (models/plausibility.hpp) of typical unit slips.

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/core/errors.hpp"
#include "models/core/units.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/plausibility.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

using Json = nlohmann::json;

/// Section title in docs/scenario-format.md (a heading, or a `` `name`: `` line before a
/// table) → JSON location of its keys ("*": every array element or map entry).
const std::map<std::string, std::string> kSections = {
    {"Top level", ""},
    {"`discs[]`", "/discs/*"},
    {"`propeller_damping`", "/discs/*/propeller_damping"},
    {"`shafts[]`", "/shafts/*"},
    {"Nonlinear shafts (time domain only): `backlash_deg`, `characteristic`", "/shafts/*"},
    {"Rubber couplings: `dynamic_stiffness_vs_frequency`, `relative_damping_vs_frequency`, "
     "`thermal`",
     "/shafts/*"},
    {"`sections[]`", "/shafts/*/sections/*"},
    {"`crank_throw`", "/shafts/*/crank_throw"},
    {"`gears[]`", "/gears/*"},
    {"`engine`", "/engine"},
    {"`banks[]`", "/engine/banks/*"},
    {"`load_line`", "/engine/load_line"},
    {"`gas_pressure`", "/engine/gas_pressure"},
    {"`peak_pressure_bar_vs_speed`", "/engine/gas_pressure/peak_pressure_bar_vs_speed"},
    {"`tangential_harmonics[]`", "/engine/tangential_harmonics/*"},
    {"`excitations[]`", "/excitations/*"},
    {"`events[]`", "/events/*"},
    {"Built-in short circuit: `\"type\": \"short_circuit\"`", "/events/*"},
    {"`generator`", "/generator"},
    {"`initial`", "/initial"},
    {"`governor`", "/governor"},
    {"`ice[]`", "/ice/*"},
    {"`excitation`", "/ice/*/excitation"},
    {"`clutches[]`", "/clutches/*"},
    {"`friction`", "/clutches/*/friction"},
    {"`engagement_profile`", "/clutches/*/engagement_profile"},
    {"`operating`", "/operating"},
    {"`constant_speed`", "/operating/constant_speed"},
    {"`limits.shafts.<shaft id>`", "/limits/shafts/*"},
    {"`limits.couplings.<shaft id>`", "/limits/couplings/*"},
    {"`limits.gears.<gear id>`", "/limits/gears/*"},
    {"`limits.discs.<disc id>`", "/limits/discs/*"},
    {"`limits.dampers.<shaft or disc id>`", "/limits/dampers/*"},
    {"`analyses`", "/analyses"},
    {"`transient_cases[]`", "/analyses/transient_cases/*"},
};

/// The documented keys as JSON locations ("/shafts/*/crank_throw/pin_bore_mm"), each with the
/// line of the document it comes from.
std::map<std::string, int> documented_keys() {
  std::ifstream in(testing::source_dir() + "/docs/scenario-format.md");
  EXPECT_TRUE(in.good());
  std::map<std::string, int> keys;
  const std::regex heading(R"(^#{2,4} (.*)$)"), object_line(R"(^(`[a-z_]+`):$)"),
      row(R"(^\| `([A-Za-z_.]+)` \|)");
  std::string section, line;
  bool in_key_table = false;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::smatch m;
    if (std::regex_match(line, m, heading) || std::regex_match(line, m, object_line)) {
      section = m[1];
      in_key_table = false;
    } else if (line.rfind("| key |", 0) == 0) {
      in_key_table = true;
      EXPECT_TRUE(kSections.count(section))
          << "docs/scenario-format.md:" << number << ": a key table under \"" << section
          << "\", which kSections does not map to a JSON location";
    } else if (line.empty() || line[0] != '|') {
      in_key_table = false;
    } else if (in_key_table && std::regex_search(line, m, row) && kSections.count(section)) {
      std::string key = m[1];
      for (char& c : key) c = c == '.' ? '/' : c;  // characteristic.twist_deg
      keys.emplace(kSections.at(section) + "/" + key, number);
    }
  }
  return keys;
}

/// Every key location a scenario uses, array indices and the ids under limits as "*".
void used_keys(const Json& j, const std::string& at, bool ids, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const std::string here = at + "/" + (ids ? std::string("*") : k);
      if (!ids) out.insert(here);
      used_keys(v, here, at == "/limits", out);
    }
  } else if (j.is_array()) {
    for (const Json& v : j) used_keys(v, at + "/*", false, out);
  }
}

/// Samples for the keys the shipped scenarios do not use: small complete scenarios, each
/// accepted by the loader (mutually exclusive keys need separate samples).
const std::vector<std::string> kSamples = {
    // A generator with its spring and damper in SI and a cleared line-to-line short circuit
    // (scenarios/genset_6l_short_circuit.json has the per-unit keys).
    R"({"torsim": 1, "name": "gen", "discs": [{"id": "e", "inertia": 20}, {"id": "g", "inertia": 10}],
        "shafts": [{"id": "s", "from": "e", "to": "g", "stiffness": 2e6}],
        "generator": {"disc": "g", "rated_power_kva": 1000, "power_factor": 0.8, "pole_pairs": 2,
          "frequency_hz": 50, "emf_pu": 1.05, "xd_pu": 1.8, "xd_transient_pu": 0.3,
          "xd_subtransient_pu": 0.2, "xq_subtransient_pu": 0.25, "td_transient_s": 1.5,
          "td_subtransient_s": 0.03, "ta_s": 0.3, "electromagnetic_stiffness": 2e4,
          "electromagnetic_damping": 50},
        "events": [{"type": "short_circuit", "kind": "line_to_line", "start_s": 0.1,
                    "duration_s": 0.2, "inception_angle_deg": -90}]})",
    // The crank-throw example of docs/scenario-format.md with bores, and every analyses key.
    R"({"torsim": 1, "name": "ct", "description": "sample", "modal_damping_ratio": 0.01,
        "discs": [{"id": "cyl1"}, {"id": "cyl2"}, {"id": "fw", "inertia": 5, "damping": 1}],
        "shafts": [
          {"id": "t1", "from": "cyl1", "to": "cyl2", "shear_modulus": 81e9,
           "crank_throw": {"formula": "wilson", "journal_diameter_mm": 150, "journal_bore_mm": 20,
             "journal_length_mm": 90, "pin_diameter_mm": 130, "pin_bore_mm": 10,
             "pin_length_mm": 80, "web_thickness_mm": 40, "web_width_mm": 220,
             "crank_radius_mm": 105}},
          {"id": "t2", "from": "cyl2", "to": "fw", "stiffness": 9.0e6, "loss_factor": 0.02,
           "backlash_deg": 0.1},
          {"id": "g", "from": "fw", "to": "ground", "stiffness": 1.0e6, "relative_damping": 0.8}],
        "engine": {"cycle": "two-stroke", "throws": ["cyl1", "cyl2"],
          "firing_angles_deg": [0, 180], "bore_mm": 170, "stroke_mm": 210,
          "conrod_length_mm": 420, "reciprocating_mass": 8.5, "crank_inertia": 0.6,
          "rotating_mass": 12, "crankcase_pressure_bar": 1.1,
          "tangential_harmonics": [{"order": 1, "amplitude_bar": 2, "phase_deg": 10}],
          "mean_indicated_pressure_bar": 15, "misfire": [2]},
        "operating": {"reference_disc": "cyl1", "speed_min_rpm": 500, "speed_max_rpm": 800,
          "rated_speed_rpm": 750, "load_disc": "fw"},
        "limits": {"shafts": {"t2": {"allowable_torque_nm": 5000, "diameter_mm": 150,
          "inner_diameter_mm": 20}}},
        "analyses": {"mode_count": 3, "speed_step_rpm": 5, "max_order": 6,
          "misfire_cases": true, "time_domain": false, "runup_rate_rpm_per_s": 10,
          "time_domain_max_steps": 100000, "barred_speed_margin": 0.02,
          "fe_reduction": false, "fe_cutoff_ratio": 5, "max_barred_lambda": 1.2,
          "misfire_limit_factor": 1.5, "runup_window_revolutions": 1}})",
    // Tangential harmonics on a p_mi grid with a table load line.
    R"({"torsim": 1, "name": "load line",
        "discs": [{"id": "t1", "inertia": 0.5}, {"id": "fw", "inertia": 20,
                   "propeller_damping": {"law": "load_line", "factor": 2}}],
        "shafts": [{"id": "s", "from": "t1", "to": "fw", "stiffness": 2e5}],
        "engine": {"throws": ["t1"], "firing_order": [1], "bore_mm": 100, "stroke_mm": 120,
          "conrod_length_mm": 240, "harmonics_mean_indicated_pressure_bar": [6, 12],
          "tangential_harmonics": [{"order": 1, "amplitude_bar": [1, 2], "phase_deg": [0, 5]}],
          "load_line": {"kind": "table", "speed_rpm": [1000, 1500],
                        "mean_indicated_pressure_bar": [6, 12]}},
        "operating": {"reference_disc": "t1", "speed_min_rpm": 1000, "speed_max_rpm": 1500,
          "rated_speed_rpm": 1500},
        "analyses": {"part_load_percent": [50, 100]}})",
    // FE shafts, a torque characteristic, events, generic excitations, M68, gear hammering,
    // a gear that keeps the sense, modal damping per mode.
    R"({"torsim": 1, "name": "fe", "modal_damping_ratio": [0.02, 0.03],
        "discs": [{"id": "a", "inertia": 2}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 3},
                  {"id": "d", "inertia": 0.5}],
        "shafts": [
          {"id": "s", "from": "a", "to": "b", "distributed_inertia": true, "density": 7800,
           "elements": 4, "shear_modulus": 79e9,
           "sections": [{"length_mm": 500, "outer_diameter_mm": 100, "inner_diameter_mm": 20},
                        {"length_mm": 300, "outer_diameter_mm": 120}]},
          {"id": "k", "from": "c", "to": "d", "stiffness": 1e5, "damping": 5,
           "characteristic": {"twist_deg": [-1, 0, 1], "torque_nm": [-2000, 0, 2000]}}],
        "gears": [{"id": "gr", "from": "b", "to": "c", "speed_ratio": 0.5, "reverses": false}],
        "excitations": [{"disc": "a", "order": 2, "amplitude": 100, "phase_deg": 5,
                         "scaling": "speed_squared", "reference_speed_rpm": 600}],
        "events": [{"disc": "d", "start_s": 0.1, "time_s": [0, 0.01], "torque_nm": [0, 50]}],
        "initial": {"angles_rad": {"a": 0.001}, "speeds_rad_s": {"d": 0.1}},
        "operating": {"speed_min_rpm": 300, "speed_max_rpm": 700, "rated_speed_rpm": 600},
        "limits": {"shafts": {"s": {"rule": "iacs-m68", "tensile_strength_mpa": 600,
                                    "ck": 0.8}},
                   "gears": {"gr": {"hammering": true}},
                   "discs": {"d": {"max_cyclic_irregularity": 0.01, "pole_pairs": 2,
                                   "max_electrical_deg": 3.5}},
                   "couplings": {"k": {"tkw_nm": 500, "pkw_w": 100, "tkmax_nm": 3000}},
                   "dampers": {"k": {"max_power_kw": 1}}}})",
    // An engine with a firing order and a pressure trace with its peak-pressure table.
    R"({"torsim": 1, "name": "trace",
        "discs": [{"id": "c1", "inertia": 1}, {"id": "c2", "inertia": 1}],
        "shafts": [{"id": "t", "from": "c1", "to": "c2", "stiffness": 1e7}],
        "engine": {"throws": ["c1", "c2"], "firing_order": [1, 2], "bore_mm": 100,
          "stroke_mm": 120, "conrod_length_mm": 240,
          "gas_pressure": {"crank_angle_deg": [0, 90, 180, 270, 360, 450, 540, 630, 720],
            "pressure_bar": [1, 1, 2, 10, 60, 10, 2, 1, 1], "firing_tdc_deg": 360,
            "peak_pressure_bar_vs_speed": {"speed_rpm": [1000, 1500],
                                           "peak_pressure_bar": [50, 60]}}}})",
    // A governor at a motor and ice sequences (both excitation forms), a peak torque limit.
    R"({"torsim": 1, "name": "ice",
        "discs": [{"id": "m", "inertia": 10}, {"id": "p", "inertia": 5}],
        "shafts": [{"id": "s", "from": "m", "to": "p", "stiffness": 1e6}],
        "governor": {"disc": "m", "sensor_disc": "p", "rated_torque_nm": 5000,
          "proportional_gain_nm_s_per_rad": 500, "integral_gain_nm_per_rad": 2000,
          "droop_percent": 2, "rack_min_percent": -10, "rack_max_percent": 110,
          "actuator_time_constant_s": 0.05, "charge_air_time_constant_s": 2,
          "charge_air_margin_percent": 30, "speed_filter_time_constant_s": 0.02},
        "ice": [{"disc": "p", "blades": 4, "q_max_nm": 1e4, "excitation": {"case": 4},
                 "start_s": 0.5, "revolutions": 2, "blade_phase_deg": 10},
                {"disc": "p", "blades": 4, "q_max_nm": 1e4,
                 "excitation": {"cq": 0.75, "alpha_deg": 90}}],
        "limits": {"shafts": {"s": {"allowable_peak_torque_nm": 2e4}}}})",
    // Clutches in all three forms of capacity and ramp.
    R"({"torsim": 1, "name": "clutches",
        "discs": [{"id": "m", "inertia": 10}, {"id": "h", "inertia": 1}, {"id": "p", "inertia": 5},
                  {"id": "q", "inertia": 5}],
        "shafts": [{"id": "c1", "from": "m", "to": "h", "stiffness": 1e7, "damping": 100},
                   {"id": "c2", "from": "h", "to": "p", "stiffness": 1e7},
                   {"id": "c3", "from": "p", "to": "q", "stiffness": 1e7}],
        "initial": {"speeds_rad_s": {"m": 100}},
        "clutches": [{"shaft": "c1", "torque_capacity_nm": 5000, "engagement_start_s": 0.1,
                      "engagement_time_s": 0.5},
                     {"shaft": "c2", "friction": {"coefficient": 0.3, "clamp_force_n": 2e4,
                      "inner_radius_mm": 100, "outer_radius_mm": 150, "surfaces": 4},
                      "engagement_profile": {"time_s": [0, 0.2, 0.4], "fraction": [0, 0.3, 1]}},
                     {"shaft": "c3", "torque_capacity_nm": 1e4, "initial": "engaged"}]})",
};

TEST(DocumentedKeys, EveryKeyOfTheScenarioFormatIsAcceptedByTheLoader) {
  const std::map<std::string, int> documented = documented_keys();
  ASSERT_GT(documented.size(), 80u);  // the tables were found (about 100 keys)
  std::vector<std::pair<std::string, std::string>> samples;  // name, text
  for (const char* f :
       {"genset_6l.json", "marine_propulsion.json", "genset_mwm6_trace.json", "genset_v12_gas.json",
        "genset_6l_short_circuit.json", "genset_6l_rubber.json", "marine_propulsion_ice.json"}) {
    samples.emplace_back(f, testing::read_file(testing::source_dir() + "/scenarios/" + f));
  }
  for (std::size_t i = 0; i < kSamples.size(); ++i) {
    samples.emplace_back("kSamples[" + std::to_string(i) + "]", kSamples[i]);
  }
  std::set<std::string> accepted;
  for (const auto& [name, text] : samples) {
    try {
      (void)models::parse_scenario(text, name);
      used_keys(Json::parse(text), "", false, accepted);
    } catch (const InputError& e) {
      ADD_FAILURE() << name << " rejected: " << e.what();
    }
  }
  for (const auto& [key, line] : documented) {
    EXPECT_TRUE(accepted.count(key))
        << "docs/scenario-format.md:" << line << " documents " << key
        << ", which no accepted sample uses (add it to kSamples; a sample the loader rejects "
           "is reported above)";
  }
}

TEST(DocumentedKeys, EveryAnalysesKeyTheOtherDocsNameIsInTheScenarioFormat) {
  // docs/assessment.md named analyses.max_barred_lambda, which scenario-format.md (and the
  // loader) did not have: every `analyses.<key>` of any docs/*.md is a documented key.
  const std::map<std::string, int> documented = documented_keys();
  const std::regex mention(R"(`analyses\.([a-z_]+)`)");
  for (const auto& entry : std::filesystem::directory_iterator(testing::source_dir() + "/docs")) {
    if (entry.path().extension() != ".md") continue;
    const std::string text = testing::read_file(entry.path().string());
    for (std::sregex_iterator it(text.begin(), text.end(), mention), end; it != end; ++it) {
      EXPECT_TRUE(documented.count("/analyses/" + (*it)[1].str()))
          << entry.path().filename().string() << " names analyses." << (*it)[1].str()
          << ", which docs/scenario-format.md does not document";
    }
  }
}

// ---- plausibility warnings --------------------------------------------------------------------

/// genset_6l.json with `edit` applied; its warnings.
std::vector<std::string> warnings_of(const std::function<void(Json&)>& edit) {
  Json j = Json::parse(testing::read_file(testing::source_dir() + "/scenarios/genset_6l.json"));
  edit(j);
  return models::plausibility_warnings(models::parse_scenario(j.dump(), "slip.json"));
}

int shaft_index(const Json& j, const std::string& id) {
  for (std::size_t i = 0; i < j["shafts"].size(); ++i) {
    if (j["shafts"][i]["id"] == id) return static_cast<int>(i);
  }
  return -1;
}

TEST(Plausibility, TheShippedScenariosGiveNoWarning) {
  for (const char* f :
       {"genset_6l.json", "marine_propulsion.json", "genset_mwm6_trace.json", "genset_v12_gas.json",
        "genset_6l_short_circuit.json", "genset_6l_rubber.json", "marine_propulsion_ice.json"}) {
    const auto w = models::plausibility_warnings(
        models::load_scenario(testing::source_dir() + "/scenarios/" + f));
    EXPECT_TRUE(w.empty()) << f << ": " << (w.empty() ? "" : w.front());
  }
}

TEST(Plausibility, TypicalUnitSlipsAreValidInputWithAWarning) {
  struct Slip {
    const char* what;
    std::function<void(Json&)> edit;
    const char* path;  // expected in the warning
  };
  const std::vector<Slip> slips = {
      {"bore 0.17 (metres typed as mm)", [](Json& j) { j["engine"]["bore_mm"] = 0.17; },
       "/engine/bore_mm"},
      {"coupling 800 N·m/rad (kN·m/rad typed)",
       [](Json& j) { j["shafts"][shaft_index(j, "elastic_coupling")]["stiffness"] = 800; },
       "/stiffness"},
      {"ψ = 90",
       [](Json& j) { j["shafts"][shaft_index(j, "elastic_coupling")]["relative_damping"] = 90; },
       "/relative_damping"},
      {"allowable stress 4e7 MPa",
       [](Json& j) { j["limits"]["shafts"]["throw12"]["allowable_stress_mpa"] = 4e7; },
       "/limits/shafts/throw12/allowable_stress_mpa"},
  };
  for (const Slip& s : slips) {
    std::vector<std::string> w;
    ASSERT_NO_THROW(w = warnings_of(s.edit)) << s.what;  // valid input, not an error
    ASSERT_EQ(w.size(), 1u) << s.what;
    EXPECT_NE(w[0].find("slip.json"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find(s.path), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("used as given"), std::string::npos) << w[0];
  }
}

TEST(Plausibility, ASpeedFarBeyondTheOperatingRangeIsWarnedAbout) {
  const models::Scenario sc =
      models::load_scenario(testing::source_dir() + "/scenarios/genset_6l.json");
  // genset_6l: 1000–1650 rpm. 15000 rpm (a zero too many) is beyond 1.5 × 1650 = 2475 rpm.
  const auto far = models::speed_warning(sc, "--speed-rpm", units::rpm_to_rad_per_s(15000));
  ASSERT_TRUE(far.has_value());
  EXPECT_NE(far->find("--speed-rpm"), std::string::npos) << *far;
  EXPECT_NE(far->find("15000"), std::string::npos) << *far;
  // Overspeed (115 % of the top) and idle (40 % of the bottom) are operating points.
  EXPECT_FALSE(models::speed_warning(sc, "--speed-rpm", units::rpm_to_rad_per_s(1900)));
  EXPECT_FALSE(models::speed_warning(sc, "--speed-rpm", units::rpm_to_rad_per_s(400)));
}

}  // namespace
}  // namespace torsim
