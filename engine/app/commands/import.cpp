/// \file
/// `torsim import`: a mass-elastic table (CSV) into a chain scenario file (docs/import.md).

#include <filesystem>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "engine/app/commands/command.hpp"
#include "models/core/atomic_file.hpp"
#include "models/core/errors.hpp"
#include "models/input/input_file.hpp"
#include "models/input/mass_elastic_table.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"

namespace torsim::engine {

void ImportCommand::add_options(CLI::App& sub) {
  sub.add_option("table", table_path_, "mass-elastic table (CSV, docs/import.md)")->required();
  sub.add_option("--out", out_path_, "scenario file to write (JSON)")->required();
  sub.add_option("--name", name_, "the scenario's name (default: the table's file name)");
  sub.add_flag("--force", force_, "replace --out when it exists");
  sub.add_flag("--json", json_, "machine-readable result on stdout, nothing else");
}

int ImportCommand::run() const {
  namespace fs = std::filesystem;
  const std::string text = models::read_input_file(table_path_, "mass-elastic table", "row 1");
  const models::MassElasticTable table = models::parse_mass_elastic_table(text, table_path_);
  const std::string name = name_.empty() ? fs::path(table_path_).stem().string() : name_;
  const std::string scenario_text =
      models::scenario_of_table(
          table, name,
          fmt::format("Imported from {} by torsim import ({} stations in row order). Add the "
                      "engine, the operating range and the limits (docs/scenario-format.md).",
                      fs::path(table_path_).filename().string(), table.stations.size()))
          .dump(2) +
      "\n";
  // The scenario written is one the loader accepts and the model builds from (topology checks
  // such as a zero-inertia station at a free end), before anything is written.
  const models::Model model = models::build_model(models::parse_scenario(scenario_text, out_path_));
  if (!force_ && fs::exists(out_path_)) {
    throw InputError(out_path_, "", "a scenario file that does not exist yet", "an existing file",
                     "give --force to replace it");
  }
  write_file_atomically(out_path_, scenario_text);
  if (json_) {
    const nlohmann::json result = {{"scenario", out_path_},
                                   {"name", name},
                                   {"discs", model.discs.size()},
                                   {"shafts", model.shafts.size()}};
    std::cout << result.dump(2) << '\n';
  } else {
    fmt::print("import: {} stations of {} written to {} ({} discs, {} shafts)\n",
               table.stations.size(), table_path_, out_path_, model.discs.size(),
               model.shafts.size());
  }
  return kExitOk;
}

}  // namespace torsim::engine
