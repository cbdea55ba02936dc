add_library(torsim_engine
  modes.cpp
  holzer.cpp
  synthesis.cpp
  forced.cpp
  campbell.cpp
  analyses.cpp
  cli.cpp
  results_json.cpp)
add_library(torsim::engine ALIAS torsim_engine)
target_link_libraries(torsim_engine
  PUBLIC torsim::models torsim::excitation torsim::integrators
  PRIVATE torsim_warnings CLI11::CLI11)

add_executable(torsim main.cpp)
target_link_libraries(torsim PRIVATE torsim::engine torsim_warnings)
set_target_properties(torsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
