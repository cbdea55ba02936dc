# Output: results JSON, the files of `torsim run` and `torsim sweep`, the report.
torsim_engine_library(output
  assessment_json.cpp
  json_writer.cpp
  report/coupling_section.cpp
  report/csv_tables.cpp
  report/html.cpp
  report/passage_section.cpp
  report/plots.cpp
  report/report.cpp
  report/report_files.cpp
  report/transient_section.cpp
  results_json.cpp
  run_files.cpp
  sweep_report.cpp)
target_link_libraries(torsim_output PUBLIC torsim::jobs)
