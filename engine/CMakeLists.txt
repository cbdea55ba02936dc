# Every engine/*.cpp except main.cpp (globbed: no per-file edits here, one writer per file).
file(GLOB torsim_engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM torsim_engine_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(torsim_engine ${torsim_engine_sources})
add_library(torsim::engine ALIAS torsim_engine)
target_link_libraries(torsim_engine
  PUBLIC torsim::models torsim::excitation torsim::integrators
  PRIVATE torsim_warnings CLI11::CLI11)

add_executable(torsim main.cpp)
target_link_libraries(torsim PRIVATE torsim::engine torsim_warnings)
set_target_properties(torsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The MPI backend of `torsim sweep` (cmake/TorsimDependencies.cmake, option TORSIM_MPI).
if(TORSIM_HAVE_MPI)
  target_link_libraries(torsim_engine PRIVATE MPI::MPI_CXX)
  target_compile_definitions(torsim_engine PRIVATE TORSIM_HAVE_MPI=1)
endif()
