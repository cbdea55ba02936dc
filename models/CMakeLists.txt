# models/: what a shaft line is. Four libraries, each one folder (the layers of the top-level
# CMakeLists.txt):
#   torsim::core      models/core/      errors, units, JSON-pointer text, atomic files, version
#   torsim::numerics  models/numerics/  tree LDLᵀ solver, SIMD dispatch         [core]
#   torsim::models    models/           scenario, model, assembly, shaft geometry [core, numerics]
#   torsim::input     models/input/     the only code that reads JSON: scenario loader, sweep
#                                       plan, JSON reader and pointers          [models]
#
# fmt header-only everywhere: Debian's libfmt-dev has no static archive, and a shared libfmt
# would bring libstdc++.so back into the static torsim (cmake/TorsimStartup.cmake).

configure_file(core/version.hpp.in ${PROJECT_BINARY_DIR}/generated/models/core/version.hpp @ONLY)
add_library(torsim_core STATIC
  core/atomic_file.cpp
  core/errors.cpp
  core/json_path.cpp)
add_library(torsim::core ALIAS torsim_core)
# The source root and the generated headers here; the installed tree include/torsim/ (the
# top-level CMakeLists.txt, "The installed package").
target_include_directories(torsim_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
                           $<INSTALL_INTERFACE:${TORSIM_INSTALL_INCLUDEDIR}>)
target_link_libraries(torsim_core PUBLIC fmt::fmt-header-only PRIVATE $<BUILD_INTERFACE:torsim_warnings>)

add_library(torsim_numerics STATIC numerics/tree_solver.cpp)
add_library(torsim::numerics ALIAS torsim_numerics)
target_link_libraries(torsim_numerics PUBLIC torsim::core Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:torsim_warnings>)

add_library(torsim_models STATIC
  assembly.cpp
  clutch.cpp
  coupling_tables.cpp
  engine_cylinders.cpp
  interpolation.cpp
  load_line.cpp
  model_tree.cpp
  plausibility.cpp
  referred.cpp
  section_stress.cpp
  shaft_geometry.cpp
  speed_grid.cpp
  study.cpp)
add_library(torsim::models ALIAS torsim_models)
target_link_libraries(torsim_models PUBLIC torsim::core torsim::numerics Eigen3::Eigen
                                    PRIVATE $<BUILD_INTERFACE:torsim_warnings>)

add_library(torsim_input STATIC
  input/json_pointer.cpp
  input/input_file.cpp
  input/json_reader.cpp
  input/mass_elastic_table.cpp
  input/clutch_loader.cpp
  input/generator_loader.cpp
  input/scenario_loader.cpp
  input/transient_cases_loader.cpp
  input/sweep_plan.cpp)
add_library(torsim::input ALIAS torsim_input)
target_link_libraries(torsim_input PUBLIC torsim::models nlohmann_json::nlohmann_json
                                   PRIVATE $<BUILD_INTERFACE:torsim_warnings>)
