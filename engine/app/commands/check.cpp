/// \file
/// `torsim check`: validate and summarise the model (docs/cli.md).

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "engine/app/commands/command.hpp"
#include "engine/output/results_json.hpp"
#include "models/core/atomic_file.hpp"
#include "models/core/units.hpp"
#include "models/input/mass_elastic_table.hpp"
#include "models/model.hpp"
#include "models/referred.hpp"

namespace torsim::engine {

namespace {

using namespace torsim;

/// A number of the referred table, or "-" when the element has none.
std::string cell(std::optional<double> v) {
  return v ? fmt::format("{:.6g}", *v) : std::string("-");
}

/// A length [m] of the referred table in mm, or "-".
std::string mm_cell(std::optional<double> v) {
  return cell(v ? std::optional(*v / units::kMmToM) : std::nullopt);
}

/// The mass-elastic table referred to the reference disc's speed (models/referred.hpp): each disc
/// followed by the shafts from it.
void print_referred(const models::Model& m) {
  const models::ReferredSystem r = models::referred_system(m);
  fmt::print("\n  mass-elastic system referred to the speed of '{}' (J·s², k·s²; l_e at d_ref)\n",
             m.discs[static_cast<std::size_t>(r.reference_disc)].id);
  fmt::print("  {:<28} {:<5} {:>10} {:>14} {:>14} {:>9} {:>10}\n", "element", "kind", "s",
             "J·s² kg·m²", "k·s² MN·m/rad", "d_ref mm", "l_e mm");
  for (const models::MassElasticRow& row : r.rows) {
    const auto i = static_cast<std::size_t>(row.index);
    if (row.is_disc) {
      fmt::print("  {:<28} {:<5} {:>10.6g} {:>14.6g} {:>14} {:>9} {:>10}\n", m.discs[i].id, "disc",
                 r.discs[i].speed_ratio, r.discs[i].inertia_referred, "-", "-", "-");
    } else {
      const models::ReferredShaft& s = r.shafts[i];
      fmt::print("  {:<28} {:<5} {:>10.6g} {:>14} {:>14.6g} {:>9} {:>10}\n", m.shafts[i].id,
                 "shaft", s.speed_ratio,
                 cell(m.shafts[i].inertia > 0 ? std::optional(s.inertia_referred) : std::nullopt),
                 s.stiffness_referred / 1e6, mm_cell(s.reference_diameter),
                 mm_cell(s.equivalent_length));
    }
  }
  fmt::print("  {:<28} {:<5} {:>10} {:>14.6g}\n", "total", "", "", r.total_inertia);
}

void print_check(const models::Model& m) {
  fmt::print("model: {}\n", m.name);
  fmt::print(
      "  {} discs, {} shafts, {} gears; {} dynamic coordinates ({} zero-inertia condensed), "
      "{} rigid-body mode(s)\n",
      m.discs.size(), m.shafts.size(), m.gears.size(), m.dynamic_dofs.size(),
      m.massless_dofs.size(), m.rigid_body_modes);
  fmt::print("  total inertia referred to '{}': {:.6g} kg·m²\n",
             m.discs[static_cast<std::size_t>(m.reference_disc)].id, m.total_inertia());
  fmt::print("\n  {:<28} {:>14} {:>12}\n", "disc", "inertia kg·m²", "speed ×ref");
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    fmt::print("  {:<28} {:>14.6g} {:>12.6g}\n", m.discs[i].id, m.discs[i].inertia,
               m.stations[i].speed_factor);
  }
  fmt::print("\n  {:<28} {:>16} {:>10}\n", "shaft", "stiffness N·m/rad", "elements");
  for (const models::ShaftData& s : m.shafts) {
    fmt::print("  {:<28} {:>16.6g} {:>10}\n", s.id, s.stiffness, s.element_count);
  }
  print_referred(m);
}

struct CheckCommand final : ScenarioCommand {
  const char* name() const override { return "check"; }
  const char* description() const override { return "validate and summarise the model"; }
  void add_options(CLI::App& sub) override {
    sub.add_option("--csv", csv_path_,
                   "also write the mass-elastic table (CSV, docs/import.md) to this file");
  }
  int run(const CommandInput& in) const override {
    // The table first: a model that no table can hold is an input error before any output.
    if (!csv_path_.empty()) {
      write_file_atomically(
          csv_path_, models::write_mass_elastic_table(models::mass_elastic_table_of(in.model)));
    }
    if (in.json) {
      std::cout << engine::check_to_json(in.model).dump(2) << '\n';
    } else {
      print_check(in.model);
    }
    return kExitOk;
  }

 private:
  std::string csv_path_;
};

}  // namespace

std::unique_ptr<ScenarioCommand> make_check_command() {
  return std::make_unique<CheckCommand>();
}

}  // namespace torsim::engine
