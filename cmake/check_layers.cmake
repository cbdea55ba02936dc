# The dependency direction of the source folders, checked on every build (target
# torsim_layers in the top-level CMakeLists.txt) and by ctest (test layers):
#   cmake -DSOURCE_DIR=<repo> [-DSTAMP=<file>] -P cmake/check_layers.cmake
# Fails, naming file, line and include, when a file includes a header of a folder that its own
# folder may not see. Each folder may include itself and the folders listed after its "|".

cmake_minimum_required(VERSION 3.25)

set(layers
  "models/core"
  "models/numerics|models/core"
  "models|models/core,models/numerics"
  "models/input|models/core,models/numerics,models"
  "excitation|models/core,models/numerics,models"
  "integrators|models/core"
  "engine/analysis/modes|models/core,models/numerics,models"
  "engine/analysis/frequency|models/core,models/numerics,models,excitation,engine/analysis/modes"
  "engine/analysis/time|models/core,models/numerics,models,excitation,integrators,engine/analysis/modes,engine/analysis/frequency"
  "engine/assessment|models/core,models/numerics,models,excitation,engine/analysis/modes,engine/analysis/frequency,engine/assessment/rules"
  "engine/assessment/rules|models/core,models/numerics,models,excitation,engine/analysis/modes,engine/analysis/frequency,engine/assessment"
  "engine/jobs|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment"
  "engine/output|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output/report"
  "engine/output/report|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output"
  "engine/app/commands|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output,engine/output/report"
  "engine/app|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output,engine/output/report,engine/app/commands"
  "torsim|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output,engine/output/report,engine/app/commands,engine/app"
  "python|models/core,models/numerics,models,models/input,excitation,integrators,engine/analysis/modes,engine/analysis/frequency,engine/analysis/time,engine/assessment,engine/jobs,engine/output,engine/output/report,engine/app/commands,engine/app")

set(failures "")
foreach(layer IN LISTS layers)
  string(REPLACE "|" ";" parts "${layer}")
  list(GET parts 0 folder)
  set(allowed "${folder}")
  list(LENGTH parts n)
  if(n GREATER 1)
    list(GET parts 1 more)
    string(REPLACE "," ";" more "${more}")
    list(APPEND allowed ${more})
  endif()
  file(GLOB sources "${SOURCE_DIR}/${folder}/*.cpp" "${SOURCE_DIR}/${folder}/*.hpp"
       "${SOURCE_DIR}/${folder}/*.hpp.in")
  foreach(source IN LISTS sources)
    file(STRINGS "${source}" includes REGEX "^#include \"")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include \"([^\"]*)\".*" "\\1" header "${line}")
      get_filename_component(header_folder "${header}" DIRECTORY)
      if(NOT header_folder IN_LIST allowed)
        file(RELATIVE_PATH rel "${SOURCE_DIR}" "${source}")
        string(APPEND failures "  ${rel}: #include \"${header}\" (${folder}/ may include: ${allowed})\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(failures)
  message(FATAL_ERROR "include against the dependency direction (cmake/check_layers.cmake):\n${failures}")
endif()
if(STAMP)
  file(TOUCH "${STAMP}")
endif()
