# Torque sources (gas, inertia, generic harmonics): issue 3. Depends on models only.
add_library(torsim_excitation INTERFACE)
add_library(torsim::excitation ALIAS torsim_excitation)
target_link_libraries(torsim_excitation INTERFACE torsim::models)
