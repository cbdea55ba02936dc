cmake_minimum_required(VERSION 3.25)
project(torsim VERSION 0.1.0 LANGUAGES CXX)

# Dependency direction (STYLE.md 3): each top-level folder is one library, and
# dependencies point one way only:
#
#   models  <-  excitation  <-  integrators  <-  engine  <-  torsim (executable)
#
# models:      scenario description, loader (the JSON boundary), shaft-line model, assembly
# excitation:  torque sources (gas, inertia, generic harmonics)      [depends on models]
# integrators: the CVODE layer                                        [depends on models, excitation]
# engine:      analyses, assessment, report, the torsim command      [depends on all of the above]
# scenarios/ is data only.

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

add_subdirectory(models)
add_subdirectory(excitation)
add_subdirectory(integrators)
add_subdirectory(engine)

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TORSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TORSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
