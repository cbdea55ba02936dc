# Assessment of the computed series against the limits, and the verdict over the cases.
torsim_engine_library(assessment
  assessment.cpp
  passage.cpp
  rules/coupling.cpp
  rules/damper.cpp
  rules/gear_hammering.cpp
  rules/generator.cpp
  rules/iacs_m68.cpp
  rules/ratio_series.cpp
  verdict.cpp)
target_link_libraries(torsim_assessment PUBLIC torsim::analysis_frequency)
