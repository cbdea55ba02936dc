cmake_minimum_required(VERSION 3.25)
project(torsim VERSION 0.1.0 LANGUAGES CXX)

# Dependency direction (STYLE.md 3): one library per folder, and dependencies point one way
# only, from the top of this list down (docs/architecture.md draws it):
#
#   python                torsim (Python module)     pybind11 bindings of the commands
#   torsim                torsim::api, torsim::torsim  the C++ entry of the installed package
#   engine/app            torsim::app                the torsim command (main, options, text)
#   engine/output         torsim::output             results JSON, run and sweep files, report/
#   engine/jobs           torsim::jobs               run job, sweep, load cases, interrupts
#   engine/assessment     torsim::assessment         rules against limits, verdict
#   engine/analysis/time  torsim::analysis_time      CVODE time domain (simulate, run-up)
#   engine/analysis/frequency  torsim::analysis_frequency  forced scan, synthesis, Campbell
#   engine/analysis/modes torsim::analysis_modes     eigen and Holzer modes, damping representation
#   integrators           torsim::integrators        the CVODE layer                [core only]
#   excitation            torsim::excitation         torque sources
#   models/input          torsim::input              the only code that reads JSON
#   models                torsim::models             scenario, model, assembly, geometry
#   models/numerics       torsim::numerics           tree LDLᵀ, SIMD dispatch
#   models/core           torsim::core               errors, units, version
#
# cmake/check_layers.cmake holds the same table as what each folder may include and fails the
# build (target torsim_layers) on an include against it. scenarios/ is data only.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_TESTING "Build the GoogleTest suite (CTest's own switch)" ON)
option(TORSIM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(TORSIM_FUZZ "Build the libFuzzer targets (clang; see cmake/fuzz.sh)" OFF)
option(TORSIM_BUILD_BENCH "Build the benchmark programs in bench/" ON)
option(TORSIM_BUILD_PYTHON "Build the Python module python/ when pybind11 is found" ON)

# The Python module (python/, docs/python.md): Debian's pybind11-dev for Debian's python3 (the
# interpreter python3-numpy and python3-pytest are installed for, whatever python3 is first on
# PATH). Its libraries are linked into a shared object: everything is compiled
# position-independent then (cmake/TorsimStartup.cmake).
if(TORSIM_BUILD_PYTHON AND NOT TORSIM_FUZZ)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
  message(STATUS "torsim: Python module: ${pybind11_FOUND} (${Python_EXECUTABLE})")
endif()

include(GNUInstallDirs)
# The headers' include directory in the installed package (cmake/TorsimInstall.cmake).
set(TORSIM_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/torsim)

include(cmake/TorsimDependencies.cmake)
include(cmake/TorsimStartup.cmake)

add_library(torsim_warnings INTERFACE)
target_compile_options(torsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
if(TORSIM_WARNINGS_AS_ERRORS)
  target_compile_options(torsim_warnings INTERFACE -Werror)
endif()

if(TORSIM_FUZZ)
  # Everything instrumented for the fuzzer's coverage and the sanitizers (cmake/fuzz.sh).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The include direction, checked on every build when a source changes.
file(GLOB_RECURSE torsim_layer_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/models/*.?pp ${PROJECT_SOURCE_DIR}/models/*.hpp.in
     ${PROJECT_SOURCE_DIR}/excitation/*.?pp ${PROJECT_SOURCE_DIR}/integrators/*.?pp
     ${PROJECT_SOURCE_DIR}/engine/*.?pp ${PROJECT_SOURCE_DIR}/python/*.?pp
     ${PROJECT_SOURCE_DIR}/torsim/*.?pp)
add_custom_command(
  OUTPUT ${PROJECT_BINARY_DIR}/torsim_layers.stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DSTAMP=${PROJECT_BINARY_DIR}/torsim_layers.stamp -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${torsim_layer_sources} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking the include direction of the source folders (cmake/check_layers.cmake)")
add_custom_target(torsim_layers ALL DEPENDS ${PROJECT_BINARY_DIR}/torsim_layers.stamp)

add_subdirectory(models)
add_subdirectory(excitation)
add_subdirectory(integrators)
add_subdirectory(engine)
# Built in torsim_api/: build/<preset>/torsim is the executable.
add_subdirectory(torsim ${PROJECT_BINARY_DIR}/torsim_api)
include(cmake/TorsimInstall.cmake)  # cmake --install: libraries, headers, package config

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(pybind11_FOUND)
  add_subdirectory(python)  # after enable_testing(): its tests
endif()
if(TORSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TORSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
