# The installed package (docs/architecture.md, "The installed package"):
#
#   cmake --install build/release --prefix PREFIX
#
# installs
#   PREFIX/bin/                   torsim (and torsim-mpi, which `torsim sweep` under mpirun
#                                 runs from next to it)
#   PREFIX/lib/                   the static libraries, one per folder (libtorsim_core.a, ...)
#   PREFIX/include/torsim/        the headers, as the source tree has them (models/model.hpp,
#                                 ...; the generated models/core/version.hpp), and the entry
#                                 torsim/torsim.hpp: this folder is the include directory, so that
#                                 <torsim/torsim.hpp> and the headers' own "models/..." includes
#                                 resolve
#   PREFIX/lib/cmake/torsim/      torsimConfig.cmake, torsimConfigVersion.cmake, the exported
#                                 targets torsim::torsim (everything), torsim::core, ...
# so that a CMake project uses it by find_package(torsim CONFIG REQUIRED) and
# target_link_libraries(app PRIVATE torsim::torsim) (examples/cpp-consumer/, test
# package.cpp_consumer). Nothing installed names the source or the build tree.
include(CMakePackageConfigHelpers)

set(torsim_install_libraries
  core numerics models input excitation integrators analysis_modes analysis_frequency
  analysis_time assessment jobs output app sweep_local api)
set(torsim_install_targets torsim_package)
foreach(name IN LISTS torsim_install_libraries)
  set_target_properties(torsim_${name} PROPERTIES EXPORT_NAME ${name})
  list(APPEND torsim_install_targets torsim_${name})
endforeach()
install(TARGETS ${torsim_install_targets} EXPORT torsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS torsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET torsim-mpi)
  install(TARGETS torsim-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

foreach(folder IN ITEMS models excitation integrators engine torsim)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder} DESTINATION ${TORSIM_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/models/core/version.hpp
        DESTINATION ${TORSIM_INSTALL_INCLUDEDIR}/models/core)

set(torsim_config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/torsim)
install(EXPORT torsimTargets NAMESPACE torsim:: DESTINATION ${torsim_config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/torsimConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/package/torsimConfig.cmake
                              INSTALL_DESTINATION ${torsim_config_dir})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/torsimConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/torsimConfig.cmake
              ${PROJECT_BINARY_DIR}/package/torsimConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/TorsimSundialsStatic.cmake
        DESTINATION ${torsim_config_dir})
