add_library(torsim_models
  errors.cpp
  json_reader.cpp
  scenario_loader.cpp
  shaft_geometry.cpp
  assembly.cpp
  tree_solver.cpp)
add_library(torsim::models ALIAS torsim_models)
target_include_directories(torsim_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(torsim_models
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE torsim_warnings)
