# The CVODE layer (issue 4): a small RAII wrapper over SUNDIALS CVODE (BDF + Newton), with
# dense, band and structured (system-provided) linear solvers. Depends on models (errors).
add_library(torsim_integrators cvode_integrator.cpp fast_vector_ops.cpp)
add_library(torsim::integrators ALIAS torsim_integrators)
target_include_directories(torsim_integrators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(torsim_integrators
  PUBLIC torsim::models torsim::excitation SUNDIALS::nvecserial_shared
  PRIVATE torsim_warnings fmt::fmt SUNDIALS::cvode_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsoldense_shared SUNDIALS::sunlinsolband_shared)
