# Test package.cpp_consumer (tests/CMakeLists.txt): the installed package works for a program
# that knows only the installed tree.
#
#  1. `cmake --install BUILD_DIR --prefix WORK_DIR/prefix`;
#  2. nothing installed as text (package config, headers) names the source or the build tree;
#  3. examples/cpp-consumer configured by a fresh cmake with only -DCMAKE_PREFIX_PATH=prefix
#     (same generator, compiler and flags as this build), built and run on SCENARIO;
#  4. its output against the torsim command's on the same scenario: every natural frequency
#     equal to `torsim modes --json`'s frequency_hz, and its peak vibratory torque equal to the
#     largest value of `torsim forced --json` over all shafts and speeds, at the same shaft and
#     speed. Equal means the same double: both run the same library code (the commands'
#     analyses, engine/app/commands/command_analyses.hpp) on the same input, and the example
#     prints 17 significant digits (every double's exact round trip).
#
#   cmake -DSOURCE_DIR= -DBUILD_DIR= -DWORK_DIR= -DTORSIM_EXE= -DSCENARIO= -DGENERATOR=
#         -DMAKE_PROGRAM= -DCXX_COMPILER= [-DCXX_LAUNCHER=] -DBUILD_TYPE= [-DCXX_FLAGS=]
#         [-DLINKER_FLAGS=] -P tests/package/cpp_consumer.cmake
cmake_minimum_required(VERSION 3.25)

foreach(var SOURCE_DIR BUILD_DIR WORK_DIR TORSIM_EXE SCENARIO GENERATOR CXX_COMPILER BUILD_TYPE)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "cpp_consumer.cmake: -D${var}= missing")
  endif()
endforeach()

# Runs a command; fails the test with its output unless it exits with 0.
function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# `equal` ON when the numbers `a` and `b` (JSON text) are the same double: compared as JSON
# numbers (CMake's JSON EQUAL), not as text, for the two print the same double with different
# digits (%.17g, shortest round trip); as reals, for JSON EQUAL tells 0 from 0.0.
function(same_double equal a b)
  foreach(x a b)
    if(${x} MATCHES "^-?[0-9]+$")
      string(APPEND ${x} ".0")
    endif()
  endforeach()
  string(JSON same EQUAL "[${a}]" "[${b}]")
  set(${equal} ${same} PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(consumer "${WORK_DIR}/consumer")
file(REMOVE_RECURSE "${WORK_DIR}")

# 1. Install.
run_checked("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f include/torsim/torsim/torsim.hpp include/torsim/models/core/version.hpp
          include/torsim/engine/app/build_info.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
file(GLOB_RECURSE configs "${prefix}/lib*/cmake/torsim/*.cmake")
list(LENGTH configs n_configs)
if(n_configs LESS 5)  # Config, ConfigVersion, Targets, Targets-<config>, TorsimSundialsStatic
  message(FATAL_ERROR "package config missing in ${prefix}: ${configs}")
endif()

# 2. Relocatable: no absolute path of the source or build tree in what is installed as text.
file(GLOB_RECURSE texts "${prefix}/lib*/cmake/*" "${prefix}/include/*")
foreach(f IN LISTS texts)
  file(READ "${f}" content)
  foreach(tree "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${content}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names ${tree}: the installed package must not")
    endif()
  endforeach()
endforeach()

# 3. Configure, build and run the example with a fresh cmake that sees only the prefix.
set(configure_args -S "${SOURCE_DIR}/examples/cpp-consumer" -B "${consumer}" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    # The example's own code warning-free (the package's headers are system headers there).
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS} -Wall -Wextra -Wpedantic -Werror"
    "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
run_checked("configuring examples/cpp-consumer" ${CMAKE_COMMAND} ${configure_args})
file(STRINGS "${consumer}/CMakeCache.txt" found REGEX "^torsim_DIR:")
if(NOT found MATCHES "^torsim_DIR:PATH=${prefix}/")
  message(FATAL_ERROR "the example found a torsim package outside ${prefix}: ${found}")
endif()
run_checked("building examples/cpp-consumer" ${CMAKE_COMMAND} --build "${consumer}")
run_checked("examples/cpp-consumer" "${consumer}/cpp_consumer" "${SCENARIO}")
set(example "${run_output}")
message(STATUS "examples/cpp-consumer on ${SCENARIO}:\n${example}")

# 4a. The natural frequencies against `torsim modes --json`.
run_checked("torsim modes" "${TORSIM_EXE}" modes "${SCENARIO}" --json)
set(modes_json "${run_output}")
string(JSON n_modes LENGTH "${modes_json}" modes)
string(REGEX MATCHALL "mode [0-9]+: [^ ]+ Hz" lines "${example}")
list(LENGTH lines n_lines)
if(NOT n_lines EQUAL n_modes OR n_modes EQUAL 0)
  message(FATAL_ERROR "the example printed ${n_lines} modes, torsim modes ${n_modes}")
endif()
set(i 0)
foreach(line IN LISTS lines)
  string(REGEX REPLACE "mode [0-9]+: ([^ ]+) Hz" "\\1" hz "${line}")
  string(JSON cli GET "${modes_json}" modes ${i} frequency_hz)
  same_double(same "${hz}" "${cli}")
  if(NOT same)
    message(FATAL_ERROR "mode ${i}: the example says ${hz} Hz, torsim modes ${cli} Hz")
  endif()
  math(EXPR i "${i} + 1")
endforeach()

# 4b. The peak vibratory torque against the largest of `torsim forced --json`.
if(NOT example MATCHES "peak vibratory torque: ([^ ]+) N·m in shaft ([^ ]+) at ([^ ]+) rpm")
  message(FATAL_ERROR "no peak vibratory torque in the example's output")
endif()
set(peak "${CMAKE_MATCH_1}")
set(peak_shaft "${CMAKE_MATCH_2}")
set(peak_rpm "${CMAKE_MATCH_3}")
run_checked("torsim forced" "${TORSIM_EXE}" forced "${SCENARIO}" --json)
set(forced_json "${run_output}")
string(JSON speeds GET "${forced_json}" speeds_rpm)
string(JSON n_shafts LENGTH "${forced_json}" shafts)
set(cli_peak -1)
math(EXPR last_shaft "${n_shafts} - 1")
foreach(j RANGE ${last_shaft})
  string(JSON shaft MEMBER "${forced_json}" shafts ${j})
  string(JSON torques GET "${forced_json}" shafts ${shaft} vibratory_torque_nm)
  string(JSON n LENGTH "${torques}")
  math(EXPR last "${n} - 1")
  foreach(k RANGE ${last})
    string(JSON t GET "${torques}" ${k})
    if(t GREATER cli_peak)  # CMake compares numbers here as doubles
      set(cli_peak "${t}")
      set(cli_shaft "${shaft}")
      string(JSON cli_rpm GET "${speeds}" ${k})
    endif()
  endforeach()
endforeach()
same_double(same_peak "${peak}" "${cli_peak}")
same_double(same_rpm "${peak_rpm}" "${cli_rpm}")
if(NOT same_peak OR NOT same_rpm OR NOT peak_shaft STREQUAL cli_shaft)
  message(FATAL_ERROR "peak vibratory torque: the example says ${peak} N·m in ${peak_shaft} at "
                      "${peak_rpm} rpm, torsim forced ${cli_peak} N·m in ${cli_shaft} at ${cli_rpm} rpm")
endif()
message(STATUS "package.cpp_consumer: ${n_modes} frequencies and the peak ${peak} N·m "
               "(${peak_shaft}, ${peak_rpm} rpm) as the torsim command's")
