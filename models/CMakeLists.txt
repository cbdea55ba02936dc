add_library(torsim_models
  errors.cpp
  json_reader.cpp
  plausibility.cpp
  scenario_loader.cpp
  shaft_geometry.cpp
  assembly.cpp
  tree_solver.cpp)
add_library(torsim::models ALIAS torsim_models)
# fmt header-only (FMT_HEADER_ONLY for everything that uses models): Debian's libfmt-dev has no
# static archive, and a shared libfmt would bring libstdc++.so back into the static torsim
# (cmake/TorsimStartup.cmake).
target_include_directories(torsim_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(torsim_models
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt-header-only
  PRIVATE torsim_warnings)
