# The Python module `torsim` (docs/python.md): the commands' analyses on a scenario file or
# dict, their results as the CLI's JSON as Python objects. Built as python/torsim*.so in the
# build tree: PYTHONPATH=build/release/python python3 -c 'import torsim'.
pybind11_add_module(torsim_python MODULE torsim_module.cpp)
set_target_properties(torsim_python PROPERTIES OUTPUT_NAME torsim
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
# pybind11's headers as system headers: the project's warnings are for the project's code.
target_include_directories(torsim_python SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS}
                           ${Python_INCLUDE_DIRS})
target_include_directories(torsim_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(torsim_python PRIVATE torsim::app torsim_warnings)

if(BUILD_TESTING)
  set(torsim_python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
                        "TORSIM_EXE=$<TARGET_FILE:torsim>" "TORSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES LABELS regression
                       ENVIRONMENT "${torsim_python_env}")
  add_test(NAME python_example_coupling_stiffness
           COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/examples/coupling_stiffness.py
                   --no-plot
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_example_coupling_stiffness PROPERTIES LABELS regression
                       ENVIRONMENT "${torsim_python_env}")
endif()
