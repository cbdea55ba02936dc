# Test layers (STYLE.md 14), each a CTest label:
#   unit          one element or function
#   verification  closed forms (two-disc frequency, uniform chains, FE convergence, ...)
#   validation    published cases (Tiwari's worked examples), source cited in each test
#   regression    end-to-end command outputs
include(GoogleTest)

add_library(torsim_test_support STATIC support/sample_models.cpp support/random_models.cpp)
target_include_directories(torsim_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(torsim_test_support PUBLIC torsim::engine GTest::gtest PRIVATE torsim_warnings)
target_compile_definitions(torsim_test_support PRIVATE TORSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       TORSIM_EXE="$<TARGET_FILE:torsim>")
add_dependencies(torsim_test_support torsim)

function(torsim_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE torsim_test_support GTest::gtest_main torsim_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

# Every tests/test_*.cpp is a suite; its layer is the label named on a line of the form
# "// ctest-label: verification" in the file (unit when absent). Globbing keeps this file free
# of per-suite edits (one writer per file).
file(GLOB torsim_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source IN LISTS torsim_test_sources)
  get_filename_component(name ${source} NAME_WE)
  file(STRINGS ${source} label_line REGEX "^// ctest-label: [a-z]+$" LIMIT_COUNT 1)
  if(label_line)
    string(REGEX REPLACE "^// ctest-label: " "" label "${label_line}")
  else()
    set(label unit)
  endif()
  torsim_test(${name} ${label})
endforeach()

# The sweep's mpirun test (tests/test_sweep.cpp) needs the launcher of the MPI it was built with.
if(TORSIM_HAVE_MPI AND TARGET test_sweep)
  target_compile_definitions(test_sweep PRIVATE TORSIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
