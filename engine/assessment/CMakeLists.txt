# Assessment of the computed series against the limits, and the verdict over the cases.
torsim_engine_library(assessment
  assessment.cpp
  verdict.cpp)
target_link_libraries(torsim_assessment PUBLIC torsim::analysis_frequency)
