# Every dependency comes from a Debian 12 package. A missing one stops the configure
# step with the name of the package that provides it (cmake/setup.sh installs them all).

function(torsim_require package debian_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "torsim needs ${package}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}), or run 'bash cmake/setup.sh'.")
  endif()
endfunction()

torsim_require(Eigen3 libeigen3-dev 3.4 NO_MODULE)
torsim_require(fmt libfmt-dev)
torsim_require(nlohmann_json nlohmann-json3-dev)
torsim_require(CLI11 libcli11-dev)
torsim_require(SUNDIALS libsundials-dev)
if(TORSIM_BUILD_TESTS)
  torsim_require(GTest libgtest-dev)
endif()
