#pragma once
/// \file
/// The files of `torsim run --out DIR`: a CSV per curve and report.html (engine/output/report/),
/// then results.json (docs/run.md). Every file is written under a temporary name and renamed
/// when complete, results.json last, so a results.json in DIR always belongs to a finished
/// stage of this run.

#include <string>

#include <nlohmann/json.hpp>

#include "engine/jobs/run_job.hpp"

namespace torsim::engine {

/// The contract keys of what `r` holds (docs/run.md "results.json").
nlohmann::ordered_json run_results_json(const models::Model& model, const RunJobResults& r,
                                        bool complete);

/// The sink of `torsim run`: files in `out_dir`.
class RunFiles final : public RunSink {
 public:
  RunFiles(std::string out_dir, bool plots) : out_dir_(std::move(out_dir)), plots_(plots) {}
  /// Creates the directory and removes the results.json of an earlier run.
  void prepare() override;
  WrittenFiles write_report(const models::Model& model, const models::Study& study,
                            const RunJobResults& r) override;
  void write_results(const models::Model& model, const models::Study& study, const RunJobResults& r,
                     bool complete) override;

 private:
  std::string out_dir_;
  bool plots_ = true;
};

/// run_job writing into options.out_dir (with options.plots).
RunJobResults run_job_to_files(const models::Model& model, const models::Study& study,
                               const RunJobOptions& options);

}  // namespace torsim::engine
