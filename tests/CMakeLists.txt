# Test layers (STYLE.md 14), each a CTest label:
#   unit          one element or function
#   verification  closed forms (two-disc frequency, uniform chains, FE convergence, ...)
#   validation    published cases (Tiwari's worked examples), source cited in each test
#   regression    end-to-end command outputs
include(GoogleTest)

add_library(torsim_test_support STATIC support/sample_models.cpp)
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

torsim_test(test_shaft_geometry unit)
torsim_test(test_scenario_loader unit)
torsim_test(test_scenario_errors unit)
torsim_test(test_excitation unit)
torsim_test(test_model_assembly unit)
torsim_test(test_modes_closed_form verification)
torsim_test(test_fe_convergence verification)
torsim_test(test_forced verification)
torsim_test(test_campbell verification)
torsim_test(test_tiwari_examples validation)
torsim_test(test_cli regression)
