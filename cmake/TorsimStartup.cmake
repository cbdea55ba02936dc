# Start-up cost of the torsim executable (whole-process goals of a few ms).
#
# torsim is linked as a static position-independent executable (-static-pie: glibc's libc.a,
# libstdc++.a, libgcc.a, SUNDIALS' static archives and fmt header-only): no shared library to
# map, no symbol relocation by the dynamic loader, only the executable's own relative
# relocations. Measured with callgrind on `torsim check genset6.json` (docs/architecture.md,
# "Executables and start-up"): 8.35 M instructions (16 shared libraries) -> 3.39 M.
# Plain -static is not used: GCC does not pass --eh-frame-hdr for it, so libgcc's unwinder
# sorts every FDE of the executable at the first exception (CLI11 throws on --help and
# --version: 24 M instructions instead of 1.2 M).
#
# Off (dynamic, as before) for the sanitizer builds (ASan and UBSan need their shared
# runtimes), for the fuzz build, with TORSIM_STATIC_EXE=OFF, or when the toolchain cannot link
# a static PIE. torsim-mpi stays dynamic (libmpi is shared only).
option(TORSIM_STATIC_EXE "Link the torsim executable as a static PIE (fast start-up)" ON)

set(TORSIM_STATIC_PIE OFF)
if(TORSIM_STATIC_EXE)
  string(FIND "${CMAKE_CXX_FLAGS} ${CMAKE_EXE_LINKER_FLAGS}" "-fsanitize" sanitized)
  if(TORSIM_FUZZ OR NOT sanitized EQUAL -1)
    message(STATUS "torsim: executable linked dynamically (sanitizers)")
  else()
    include(CheckCXXSourceCompiles)
    set(CMAKE_REQUIRED_FLAGS "-fPIE")
    set(CMAKE_REQUIRED_LINK_OPTIONS "-static-pie")
    check_cxx_source_compiles("#include <string>\nint main(int c, char**) { return static_cast<int>(std::to_string(c).size()); }"
                              TORSIM_CAN_LINK_STATIC_PIE)
    unset(CMAKE_REQUIRED_FLAGS)
    unset(CMAKE_REQUIRED_LINK_OPTIONS)
    if(TORSIM_CAN_LINK_STATIC_PIE)
      set(TORSIM_STATIC_PIE ON)
      # Every object of the executable must be position-independent. GCC on Debian compiles
      # -fPIE by default already, so this changes no code there (and is not -fPIC, which would
      # allow symbol interposition and cost inlining).
      # With the Python module (CMAKE_POSITION_INDEPENDENT_CODE): -fPIC for the libraries and
      # -fPIE for the executables from CMake, and no interposition so that -fPIC inlines as
      # -fPIE does.
      if(CMAKE_POSITION_INDEPENDENT_CODE)
        add_compile_options(-fno-semantic-interposition)
      else()
        add_compile_options(-fPIE)
      endif()
    else()
      message(STATUS "torsim: the toolchain cannot link -static-pie; executable linked dynamically")
    endif()
  endif()
endif()
message(STATUS "torsim: static PIE executable: ${TORSIM_STATIC_PIE} (TORSIM_STATIC_EXE=${TORSIM_STATIC_EXE})")

# Applies the start-up link options to an executable target.
function(torsim_startup_link target)
  if(TORSIM_STATIC_PIE)
    target_link_options(${target} PRIVATE -static-pie)
  endif()
endfunction()
