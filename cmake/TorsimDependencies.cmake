# Every dependency comes from a Debian 12 package. A missing one stops the configure
# step with the name of the package that provides it (cmake/setup.sh installs them all).

function(torsim_require package debian_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "torsim needs ${package}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}), or run 'bash cmake/setup.sh'.")
  endif()
  # The version found (the installed package's config asks for it: cmake/torsimConfig.cmake.in).
  set(${package}_VERSION "${${package}_VERSION}" PARENT_SCOPE)
endfunction()

torsim_require(Eigen3 libeigen3-dev 3.4 NO_MODULE)
torsim_require(fmt libfmt-dev)
torsim_require(nlohmann_json nlohmann-json3-dev)
torsim_require(CLI11 libcli11-dev)
torsim_require(SUNDIALS libsundials-dev)
include(${CMAKE_CURRENT_LIST_DIR}/TorsimSundialsStatic.cmake)  # its static archives' targets
if(BUILD_TESTING)
  torsim_require(GTest libgtest-dev)
endif()

# MPI backend of `torsim sweep` (engine/jobs/sweep_mpi.cpp): AUTO uses Debian's OpenMPI
# (libopenmpi-dev, openmpi-bin) when it is installed, ON requires it, OFF builds without.
set(TORSIM_MPI AUTO CACHE STRING "MPI backend for torsim sweep: AUTO, ON or OFF")
set_property(CACHE TORSIM_MPI PROPERTY STRINGS AUTO ON OFF)
set(TORSIM_HAVE_MPI OFF)
if(NOT TORSIM_MPI STREQUAL "OFF")
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only (the C++ bindings are deprecated)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
    set(TORSIM_HAVE_MPI ON)
  elseif(TORSIM_MPI STREQUAL "ON")
    message(FATAL_ERROR "TORSIM_MPI=ON needs MPI: install the Debian packages 'libopenmpi-dev' "
                        "and 'openmpi-bin', or run 'bash cmake/setup.sh test'.")
  endif()
endif()
message(STATUS "torsim: MPI backend for sweep: ${TORSIM_HAVE_MPI} (TORSIM_MPI=${TORSIM_MPI})")
