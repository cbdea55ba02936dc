# Included after find_package(SUNDIALS), by cmake/TorsimDependencies.cmake for the build and by
# the installed torsimConfig.cmake for a program that links the package (cmake/torsimConfig.cmake.in):
# the same SUNDIALS targets both ways.
#
# torsim links SUNDIALS' static archives (cmake/TorsimStartup.cmake). Debian 12's exported
# targets (libsundials-dev 6.4) make the static dense and band linear solvers depend on the
# *shared* matrix libraries, which a static executable cannot link (and a dynamic one would get
# the matrices twice): point them at the static matrices.
foreach(kind dense band)
  if(TARGET SUNDIALS::sunlinsol${kind}_static AND TARGET SUNDIALS::sunmatrix${kind}_static)
    set_target_properties(SUNDIALS::sunlinsol${kind}_static PROPERTIES
      INTERFACE_LINK_LIBRARIES "SUNDIALS::sunmatrix${kind}_static;$<LINK_ONLY:-lm>")
  endif()
endforeach()
