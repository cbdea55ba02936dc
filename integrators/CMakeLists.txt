# The CVODE layer: issue 4. Depends on models and excitation.
add_library(torsim_integrators INTERFACE)
add_library(torsim::integrators ALIAS torsim_integrators)
target_link_libraries(torsim_integrators INTERFACE torsim::models torsim::excitation SUNDIALS::cvode_shared)
