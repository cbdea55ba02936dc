/// Mass-elastic tables (models/input/mass_elastic_table.hpp, docs/import.md): reading the CSV
/// layout with its unit variants, its errors (row and column), the chain scenario it makes, and
/// a model written back as a table (check --csv), referred through gears.

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/analysis/modes/modes.hpp"
#include "models/core/errors.hpp"
#include "models/input/mass_elastic_table.hpp"
#include "models/input/scenario_loader.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

using models::MassElasticTable;

constexpr const char* kHeader =
    "name,inertia_kgm2,damping_nms_per_rad,stiffness_to_next_nm_per_rad,"
    "damping_to_next_nms_per_rad\n";

MassElasticTable parse(const std::string& text) {
  return models::parse_mass_elastic_table(text, "t.csv");
}

/// The InputError message of parsing `text` ("" when it parses).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

models::Model model_of(const MassElasticTable& t) {
  return models::build_model(
      models::parse_scenario(models::scenario_of_table(t, "imported", "").dump(), "s.json"));
}

TEST(MassElasticTable, ContractHeaderReadsEveryCellInSi) {
  const MassElasticTable t = parse(std::string(kHeader) +
                                   "engine,2.5,10,1.2e6,30\n"
                                   "flywheel,40,0,8e5,0\n"
                                   "generator,55,5,,\n");
  ASSERT_EQ(t.stations.size(), 3u);
  EXPECT_EQ(t.stations[0].name, "engine");
  EXPECT_EQ(t.stations[0].inertia, 2.5);
  EXPECT_EQ(t.stations[0].damping, 10);
  EXPECT_EQ(*t.stations[0].stiffness, 1.2e6);
  EXPECT_EQ(t.stations[0].damping_to_next, 30);
  EXPECT_EQ(t.stations[0].shaft_name, "engine-flywheel");  // the default name, docs/import.md
  EXPECT_EQ(t.stations[1].shaft_name, "flywheel-generator");
  EXPECT_FALSE(t.stations[2].stiffness.has_value());
  EXPECT_EQ(t.stations[2].damping, 5);
}

TEST(MassElasticTable, UnitVariantsCommentsQuotesSemicolonsAndLineEnds) {
  // t·m² = 1000 kg·m², MN·m/rad = 1e6 N·m/rad, kN·m/rad = 1e3 (docs/import.md); ψ = 2π·η.
  const MassElasticTable t = parse(
      "\xEF\xBB\xBF# exported from a spreadsheet\r\n"
      "\r\n"
      "name;inertia_tm2;stiffness_to_next_mnm_per_rad;shaft_name;relative_damping_to_next\r\n"
      "\"hub; front\";0.0025;1.5;\"the \"\"nose\"\"\";0.8\r\n"
      "# a remark between rows\r\n"
      "rotor;0.04;;;\r\n");
  ASSERT_EQ(t.stations.size(), 2u);
  EXPECT_EQ(t.comments.front(), "exported from a spreadsheet");
  EXPECT_EQ(t.stations[0].name, "hub; front");
  EXPECT_DOUBLE_EQ(t.stations[0].inertia, 2.5);
  EXPECT_DOUBLE_EQ(*t.stations[0].stiffness, 1.5e6);
  EXPECT_EQ(t.stations[0].shaft_name, "the \"nose\"");
  EXPECT_DOUBLE_EQ(t.stations[0].loss_factor_to_next, 0.8 / (2 * M_PI));
  EXPECT_DOUBLE_EQ(t.stations[1].inertia, 40);
  const MassElasticTable k = parse(
      "name,inertia_kgm2,stiffness_to_next_knm_per_rad\n"
      "a,1,250\nb,1,\n");
  EXPECT_DOUBLE_EQ(*k.stations[0].stiffness, 2.5e5);
}

TEST(MassElasticTable, ShaftGeometryColumnsMakeASection) {
  // k = G·π·d⁴/(32·L) with G = 80 GPa (the scenario's default shear modulus), d = 100 mm,
  // L = 500 mm: 80e9·π·1e-4/(32·0.5) = 1.5708e6 N·m/rad.
  const MassElasticTable t = parse(
      "name,inertia_kgm2,length_to_next_mm,outer_diameter_to_next_mm,inner_diameter_to_next_mm\n"
      "a,1,500,100,\nb,2,,,\n");
  ASSERT_TRUE(t.stations[0].section.has_value());
  EXPECT_DOUBLE_EQ(t.stations[0].section->length, 0.5);
  EXPECT_DOUBLE_EQ(t.stations[0].section->outer_diameter, 0.1);
  const models::Model m = model_of(t);
  EXPECT_NEAR(m.shafts[0].stiffness, 80e9 * M_PI * 1e-4 / (32 * 0.5), 1e-6);
}

TEST(MassElasticTable, TwoStationChainHasTheClosedFormFrequency) {
  // Two discs on a spring, free-free: ω = sqrt(k (J1 + J2)/(J1 J2)) (tests/support two_disc).
  const double j1 = 3, j2 = 7, k = 2.1e6;
  const MassElasticTable t = parse(std::string(kHeader) + "a,3,0,2.1e6,0\nb,7,0,,\n");
  const models::Model m = model_of(t);
  ASSERT_EQ(m.discs.size(), 2u);
  ASSERT_EQ(m.shafts.size(), 1u);
  EXPECT_EQ(m.discs[m.shafts[0].from].id, "a");
  EXPECT_EQ(m.discs[m.shafts[0].to].id, "b");
  const engine::ModesResult r = engine::compute_modes(m, {});
  ASSERT_EQ(r.modes.size(), 2u);
  EXPECT_NEAR(r.modes[1].omega, std::sqrt(k * (j1 + j2) / (j1 * j2)), 1e-9 * r.modes[1].omega);
}

struct BadTable {
  std::string text;
  const char* message;  ///< a part of the InputError's text
};

TEST(MassElasticTable, BadTablesNameRowAndColumn) {
  const std::string h = kHeader;  // line 1
  const BadTable cases[] = {
      {"", "t.csv: row 1: expected a header line"},
      {"# only a comment\n", "found comments only"},
      {"name,inertia_kgm2\n", "row 2: expected at least one station row"},
      {"name,inertia_kgm2,stiffnes_to_next_nm_per_rad\na,1,\n",
       "row 1, column 3: expected a column of docs/import.md: name, inertia_kgm2"},
      {"name,inertia_kgm2,inertia_tm2\na,1,1\n",
       "row 1, column 3: expected one column for what \"inertia_kgm2\" holds, found "
       "\"inertia_tm2\" as well"},
      {"inertia_kgm2\n1\n", "row 1: expected a column \"name\""},
      {"name,damping_nms_per_rad\na,1\n", "expected a column \"inertia_kgm2\""},
      {h + "a,1,0,1e6,0\nb,1,0\n", "row 3: expected 5 fields, as the header has, found 3"},
      {"name;inertia_kgm2\na;1,5\n",
       "row 2, column inertia_kgm2: expected a number (decimal "
       "point '.', e.g. 1.25e6), found \"1,5\""},
      {h + "a,-1,0,1e6,0\nb,1,0,,\n",
       "row 2, column inertia_kgm2: expected a value >= 0, found -1"},
      {h + "a,,0,1e6,0\nb,1,0,,\n",
       "row 2, column inertia_kgm2: expected the station's inertia (a number >= 0), found an "
       "empty cell"},
      {h + "a,1,0,1e6,0\na,1,0,,\n",
       "row 3, column name: expected a name no other station has, found \"a\", the name of row 2"},
      {h + "ground,1,0,1e6,0\nb,1,0,,\n", "row 2, column name: expected a station name"},
      {h + "a,1,0,1e6,0\nb,1,0,5e5,0\n",
       "row 3, column stiffness_to_next_nm_per_rad: expected an empty cell or 0: the last "
       "station has no next station, found 500000"},
      {h + "a,1,0,,0\nb,1,0,,\n",
       "row 2, column stiffness_to_next_nm_per_rad: expected the stiffness to the next station"},
      {h + "a,1,0,0,0\nb,1,0,,\n", "found 0 with no damping: it would connect nothing"},
      {"name,inertia_kgm2,stiffness_to_next_nm_per_rad,length_to_next_mm,"
       "outer_diameter_to_next_mm\na,1,1e6,500,100\nb,1,,,\n",
       "row 2, column stiffness_to_next_nm_per_rad: expected either the stiffness or the shaft's "
       "geometry"},
      {"name,inertia_kgm2,length_to_next_mm\na,1,500\nb,1,\n",
       "row 2: expected a length and an outer diameter > 0"},
      {"name,inertia_kgm2,length_to_next_mm,outer_diameter_to_next_mm,inner_diameter_to_next_mm"
       "\na,1,500,100,100\nb,1,,,\n",
       "row 2, column inner_diameter_to_next_mm: expected a bore < the outer diameter 100 mm"},
      {"name,inertia_kgm2,stiffness_to_next_nm_per_rad,loss_factor_to_next,"
       "relative_damping_to_next\na,1,1e6,0.02,0.5\nb,1,,,\n",
       "row 2, column relative_damping_to_next: expected either a loss factor or a relative "
       "damping"},
      {h + "a,0,0,1e6,0\nb,0,0,,\n",
       "row 2, column inertia_kgm2: expected at least one station with inertia > 0"},
      {"name,inertia_kgm2,stiffness_to_next_nm_per_rad,shaft_name\na,1,1e6,s\nb,1,1e6,s\nc,1,,\n",
       "row 3, column shaft_name: expected a shaft name no other shaft has"},
      {"name,inertia_kgm2\n\"a,1\n", "row 2: expected a closing double quote"},
      {h + "a,1,0,inf,0\nb,1,0,,\n", "found \"inf\""},
  };
  for (const BadTable& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.message), std::string::npos) << "table:\n" << c.text << "\nerror: " << e;
  }
}

TEST(MassElasticTable, WrittenTableReadsBackExactly) {
  // A chain with every kind of value; numbers are written in their shortest exact form, so
  // the table read back equals the model bit for bit (docs/import.md).
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "chain",
    "discs": [{"id": "a", "inertia": 0.1234567890123, "damping": 3.3},
              {"id": "b", "inertia": 2.0},
              {"id": "c", "inertia": 1e-3}],
    "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1.0e6, "damping": 12.5,
                "loss_factor": 0.03},
               {"id": "cb", "from": "c", "to": "b", "sections": [{"length_mm": 310,
                "outer_diameter_mm": 95, "inner_diameter_mm": 30}]}]})");
  const MassElasticTable t = models::mass_elastic_table_of(m);
  const MassElasticTable back = parse(models::write_mass_elastic_table(t));
  ASSERT_EQ(back.stations.size(), 3u);
  const char* names[] = {"a", "b", "c"};  // chain order from the first disc of the file
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.stations[i].name, names[i]);
    EXPECT_EQ(back.stations[i].inertia, m.discs[i].inertia);
    EXPECT_EQ(back.stations[i].damping, m.discs[i].damping);
  }
  EXPECT_EQ(back.stations[0].shaft_name, "ab");
  EXPECT_EQ(*back.stations[0].stiffness, m.shafts[0].stiffness);
  EXPECT_EQ(back.stations[0].damping_to_next, 12.5);
  EXPECT_EQ(back.stations[0].loss_factor_to_next, 0.03);
  EXPECT_EQ(back.stations[1].shaft_name, "cb");  // walked from b to c against its direction
  EXPECT_EQ(*back.stations[1].stiffness, m.shafts[1].stiffness);
  EXPECT_EQ(back.comments.size(), 2u);
}

TEST(MassElasticTable, GearedLineIsReferredAndKeepsItsFrequencies) {
  // Engine 0 – shaft k1 – pinion, mesh 1:3 (wheel turns 3× slower, s = −1/3), wheel – shaft k2 –
  // propeller. Referred to the engine (Tiwari, "Geared Systems": J·s², k·s²) the table is the
  // chain engine | pinion+wheel (J_p + J_w/9) | propeller (J/9) with k1 and k2/9.
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "geared",
    "discs": [{"id": "engine", "inertia": 10}, {"id": "pinion", "inertia": 0.5},
              {"id": "wheel", "inertia": 4.5}, {"id": "propeller", "inertia": 90}],
    "shafts": [{"id": "k1", "from": "engine", "to": "pinion", "stiffness": 2e6},
               {"id": "k2", "from": "wheel", "to": "propeller", "stiffness": 9e6,
                "damping": 90}],
    "gears": [{"id": "g", "from": "pinion", "to": "wheel", "speed_ratio": 0.3333333333333333}],
    "operating": {"reference_disc": "engine", "speed_min_rpm": 100, "speed_max_rpm": 600,
                  "rated_speed_rpm": 600}})");
  const MassElasticTable t = models::mass_elastic_table_of(m);
  ASSERT_EQ(t.stations.size(), 3u);
  const double s2 = 0.3333333333333333 * 0.3333333333333333;
  EXPECT_EQ(t.stations[1].name, "pinion+wheel");
  EXPECT_NEAR(t.stations[1].inertia, 0.5 + 4.5 * s2, 1e-12);
  EXPECT_NEAR(t.stations[2].inertia, 90 * s2, 1e-12);
  EXPECT_NEAR(*t.stations[1].stiffness, 9e6 * s2, 1e-6);
  EXPECT_NEAR(t.stations[1].damping_to_next, 90 * s2, 1e-12);
  // The referred chain has the geared model's natural frequencies.
  const engine::ModesResult geared = engine::compute_modes(m, {});
  const engine::ModesResult chain =
      engine::compute_modes(model_of(parse(models::write_mass_elastic_table(t))), {});
  ASSERT_EQ(chain.modes.size(), geared.modes.size());
  for (std::size_t i = 1; i < chain.modes.size(); ++i)
    EXPECT_NEAR(chain.modes[i].omega, geared.modes[i].omega, 1e-9 * geared.modes[i].omega);
}

TEST(MassElasticTable, ModelsATableCannotHoldAreRejectedNamingTheShaft) {
  const struct {
    const char* scenario;
    const char* message;
  } cases[] = {
      {R"({"torsim": 1, "name": "x", "discs": [{"id": "a", "inertia": 1}],
          "shafts": [{"id": "s", "from": "a", "to": "ground", "stiffness": 1e6}]})",
       "/shafts/0: expected a chain of stations joined by plain shafts (a mass-elastic table), "
       "found a shaft to ground ('s')"},
      {R"({"torsim": 1, "name": "x", "discs": [{"id": "a", "inertia": 1}, {"id": "b",
          "inertia": 1}, {"id": "c", "inertia": 1}, {"id": "d", "inertia": 1}],
          "shafts": [{"id": "ab", "from": "a", "to": "b", "stiffness": 1e6},
                     {"id": "ac", "from": "a", "to": "c", "stiffness": 1e6},
                     {"id": "ad", "from": "a", "to": "d", "stiffness": 1e6}]})",
       "/shafts/2: expected a chain of stations joined by plain shafts (a mass-elastic table), "
       "found a branch: 'ad' is the third shaft at 'a'"},
      {R"({"torsim": 1, "name": "x", "discs": [{"id": "a", "inertia": 1}, {"id": "b",
          "inertia": 1}],
          "shafts": [{"id": "s1", "from": "a", "to": "b", "stiffness": 1e6},
                     {"id": "s2", "from": "b", "to": "a", "damping": 10, "stiffness": 0}]})",
       "/shafts/1: expected a chain of stations joined by plain shafts (a mass-elastic table), "
       "found shafts 's1' and 's2' in parallel"},
      {R"({"torsim": 1, "name": "x", "discs": [{"id": "a", "inertia": 1}, {"id": "b",
          "inertia": 1}],
          "shafts": [{"id": "s", "from": "a", "to": "b", "distributed_inertia": true,
                      "sections": [{"length_mm": 1000, "outer_diameter_mm": 100}]}]})",
       "found a shaft with distributed inertia (FE elements) ('s')"},
      {R"({"torsim": 1, "name": "x", "discs": [{"id": "a", "inertia": 1}, {"id": "b",
          "inertia": 1}],
          "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e6,
                      "backlash_deg": 1}]})",
       "found a shaft with backlash ('s')"},
  };
  for (const auto& c : cases) {
    const models::Model m = testing::model_from_json(c.scenario);
    try {
      models::mass_elastic_table_of(m);
      ADD_FAILURE() << "accepted: " << c.scenario;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace torsim
