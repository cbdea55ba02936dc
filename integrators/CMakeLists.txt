# The CVODE layer: a small RAII wrapper over SUNDIALS CVODE (BDF + Newton), with
# dense, band and structured (system-provided) linear solvers. Depends on core (errors).
# SUNDIALS' static archives (libsundials-dev ships both): six shared libraries fewer to load
# and relocate at every start of torsim (cmake/TorsimStartup.cmake).
add_library(torsim_integrators cvode_integrator.cpp fast_vector_ops.cpp)
add_library(torsim::integrators ALIAS torsim_integrators)
target_include_directories(torsim_integrators PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${TORSIM_INSTALL_INCLUDEDIR}>)
target_link_libraries(torsim_integrators
  PUBLIC torsim::core SUNDIALS::nvecserial_static
  PRIVATE $<BUILD_INTERFACE:torsim_warnings> SUNDIALS::cvode_static SUNDIALS::sunmatrixdense_static
          SUNDIALS::sunmatrixband_static SUNDIALS::sunlinsoldense_static SUNDIALS::sunlinsolband_static)
