# Locate OpenMM and define the imported target OpenMM::OpenMM.
#
# Which OpenMM, in this order:
#   1. -DOPENMM_DIR=<prefix>: an install with include/OpenMM.h and lib/libOpenMM.so (conda's
#      OpenMM 8: $CONDA_PREFIX; a PyPI wheel: site-packages/OpenMM.libs).
#   2. the `openmm` Python package of Python3_EXECUTABLE, if it is a PyPI wheel: its
#      openmm.version.openmm_library_path (OpenMM.libs/lib) and that folder's ../include.
#   3. the system's (Debian 12: libopenmm-dev, OpenMM 7.7).
#
# Debian ships no OpenMMConfig.cmake and leaves out the Lepton / SFMT / asmjit headers: those are
# fetched at configure time from Debian's own `openmm` source package of the installed version.
# PyPI wheels and conda ship Lepton themselves (no download).
#
# Results: target OpenMM::OpenMM, OPENMM_INCLUDE_DIR, OPENMM_LIBRARY, OPENMM_LIBRARY_DIR,
# OPENMM_PLUGIN_DIR (OpenMM's own platform plugins), OPENMM_VERSION (from the library itself,
# Platform::getOpenMMVersion()), OPENMM_VERSION_MAJOR / _MINOR, OPENMM_SOURCE (debian|wheel|prefix).
# The target carries OPENMM_DENSITY_OPENMM_VERSION_MAJOR / _MINOR / OPENMM_DENSITY_OPENMM_VERSION,
# on which openmmapi/include/internal/OpenMMVersionCompat.h switches.

# ---- 1./2. where to look ----
set(OPENMM_SOURCE prefix)
if(NOT OPENMM_DIR AND Python3_EXECUTABLE)
    execute_process(
        COMMAND "${Python3_EXECUTABLE}" -c
"import os, openmm.version as v
lib = getattr(v, 'openmm_library_path', '') or ''
print(os.path.dirname(lib) if lib and os.path.isfile(os.path.join(os.path.dirname(lib), 'include', 'OpenMM.h')) else '')"
        RESULT_VARIABLE _py_result OUTPUT_VARIABLE _py_openmm_dir ERROR_QUIET
        OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_py_result EQUAL 0 AND _py_openmm_dir)
        message(STATUS "OpenMM: using the PyPI package of ${Python3_EXECUTABLE} (${_py_openmm_dir})")
        set(OPENMM_DIR "${_py_openmm_dir}")
        set(OPENMM_SOURCE wheel)
    endif()
endif()
if(OPENMM_DIR AND EXISTS "${OPENMM_DIR}/../openmm/version.py")
    set(OPENMM_SOURCE wheel)
endif()

set(_hints)
if(OPENMM_DIR)
    set(_hints HINTS "${OPENMM_DIR}" NO_DEFAULT_PATH)
endif()
# A changed OPENMM_DIR must not keep the previous OpenMM's paths from the cache.
if(NOT "${OPENMM_DIR}" STREQUAL "${_OPENMM_DIR_USED}")
    foreach(_cached OPENMM_INCLUDE_DIR OPENMM_LIBRARY OPENMM_CPU_LIBRARY OPENMM_CPU_INCLUDE_DIR)
        unset(${_cached} CACHE)
    endforeach()
    set(_OPENMM_DIR_USED "${OPENMM_DIR}" CACHE INTERNAL "")
endif()
find_path(OPENMM_INCLUDE_DIR OpenMM.h ${_hints} PATH_SUFFIXES include)
find_library(OPENMM_LIBRARY OpenMM ${_hints} PATH_SUFFIXES lib lib64)
if(NOT OPENMM_INCLUDE_DIR OR NOT OPENMM_LIBRARY)
    message(FATAL_ERROR "OpenMM not found. On Debian: apt-get install libopenmm-dev; with pip: "
                        "pip install openmm and -DPython3_EXECUTABLE=<that python>; otherwise pass "
                        "-DOPENMM_DIR=<OpenMM install prefix> (conda: $CONDA_PREFIX).")
endif()
get_filename_component(OPENMM_LIBRARY_DIR "${OPENMM_LIBRARY}" DIRECTORY)
if(NOT OPENMM_DIR AND OPENMM_INCLUDE_DIR STREQUAL "/usr/include")
    set(OPENMM_SOURCE debian)
endif()

# OpenMM's own plugin folder (libOpenMMCPU.so, ...): Debian's lib/<arch>/openmm/plugins,
# a wheel's or conda's lib/plugins.
set(OPENMM_PLUGIN_DIR "")
foreach(_dir "${OPENMM_LIBRARY_DIR}/plugins" "${OPENMM_LIBRARY_DIR}/openmm/plugins")
    if(NOT OPENMM_PLUGIN_DIR AND IS_DIRECTORY "${_dir}")
        set(OPENMM_PLUGIN_DIR "${_dir}")
    endif()
endforeach()

# ---- the version, from the library itself ----
# Neither Debian's nor PyPI's headers define a version macro: ask libOpenMM.
file(TIMESTAMP "${OPENMM_LIBRARY}" _lib_time "%s")
if(NOT "${OPENMM_LIBRARY};${_lib_time}" STREQUAL "${_OPENMM_VERSION_FOR}")
    set(_probe_dir "${CMAKE_BINARY_DIR}/CMakeFiles/OpenMMVersionProbe")
    file(WRITE "${_probe_dir}/probe.cpp"
"#include \"openmm/Platform.h\"
#include <iostream>
int main() { std::cout << OpenMM::Platform::getOpenMMVersion(); return 0; }
")
    try_run(_run_result _compile_result "${_probe_dir}/build" "${_probe_dir}/probe.cpp"
            CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${OPENMM_INCLUDE_DIR}"
                        "-DCMAKE_BUILD_RPATH=${OPENMM_LIBRARY_DIR}"
            LINK_LIBRARIES "${OPENMM_LIBRARY}"
            COMPILE_OUTPUT_VARIABLE _compile_output
            RUN_OUTPUT_VARIABLE _version_output)
    if(NOT _compile_result OR NOT _run_result EQUAL 0 OR NOT _version_output MATCHES "^[0-9]+\\.[0-9]+")
        message(FATAL_ERROR "Could not get OpenMM's version from ${OPENMM_LIBRARY} "
                            "(Platform::getOpenMMVersion()): ${_version_output}\n${_compile_output}")
    endif()
    string(STRIP "${_version_output}" _version_output)
    set(OPENMM_VERSION "${_version_output}" CACHE INTERNAL "OpenMM's version (Platform::getOpenMMVersion())")
    set(_OPENMM_VERSION_FOR "${OPENMM_LIBRARY};${_lib_time}" CACHE INTERNAL "")
endif()
string(REGEX MATCH "^([0-9]+)\\.([0-9]+)" _ "${OPENMM_VERSION}")
set(OPENMM_VERSION_MAJOR "${CMAKE_MATCH_1}")
set(OPENMM_VERSION_MINOR "${CMAKE_MATCH_2}")
if(OPENMM_VERSION VERSION_LESS 7.7)
    message(FATAL_ERROR "OpenMM ${OPENMM_VERSION} at ${OPENMM_LIBRARY} is too old: 7.7 or newer is needed")
endif()
message(STATUS "OpenMM ${OPENMM_VERSION} (${OPENMM_SOURCE}): ${OPENMM_LIBRARY} (headers ${OPENMM_INCLUDE_DIR})")

# ---- Lepton (and, for the JIT's class layout, asmjit) headers ----
set(OPENMM_EXTRA_INCLUDE_DIRS)
set(OPENMM_SWIG_LIB_DIR "" CACHE INTERNAL "")
if(EXISTS "${OPENMM_INCLUDE_DIR}/lepton/Parser.h")
    message(STATUS "Lepton headers found in the OpenMM install; no download needed")
    # Was libOpenMM built with Lepton's JIT?  Then Lepton::CompiledExpression holds an
    # asmjit::JitRuntime, and our view of the class must be at least as large as the library's.
    set(OPENMM_LEPTON_JIT_DEFAULT OFF)
    if(EXISTS "${OPENMM_INCLUDE_DIR}/asmjit.h" OR EXISTS "${OPENMM_INCLUDE_DIR}/asmjit/asmjit.h")
        set(OPENMM_LEPTON_JIT_DEFAULT ON)
    elseif(CMAKE_NM)
        execute_process(COMMAND "${CMAKE_NM}" -D --defined-only "${OPENMM_LIBRARY}"
                        OUTPUT_VARIABLE _symbols ERROR_QUIET)
        if(_symbols MATCHES "CompiledExpression15generateJitCode")
            # PyPI's wheels: JIT inside, no asmjit headers shipped.  cmake/lepton-jit-layout
            # stands in for them (layout only; see the comment in its asmjit/x86.h).
            set(OPENMM_LEPTON_JIT_DEFAULT ON)
            list(APPEND OPENMM_EXTRA_INCLUDE_DIRS "${CMAKE_CURRENT_LIST_DIR}/lepton-jit-layout")
            message(STATUS "libOpenMM was built with Lepton's JIT but ships no asmjit headers: "
                           "using the layout stand-in cmake/lepton-jit-layout")
        endif()
        unset(_symbols)
    endif()
else()
    set(OPENMM_SOURCE_HEADERS "${CMAKE_BINARY_DIR}/openmm-source")
    execute_process(
        COMMAND bash "${CMAKE_CURRENT_LIST_DIR}/fetch-openmm-source-headers.sh" "${OPENMM_SOURCE_HEADERS}"
        RESULT_VARIABLE _fetch_result)
    if(NOT _fetch_result EQUAL 0 OR NOT EXISTS "${OPENMM_SOURCE_HEADERS}/include/lepton/Parser.h")
        message(FATAL_ERROR "Could not obtain the Lepton headers from Debian's openmm source package "
                            "(see the messages above).")
    endif()
    list(APPEND OPENMM_EXTRA_INCLUDE_DIRS "${OPENMM_SOURCE_HEADERS}/include" "${OPENMM_SOURCE_HEADERS}/include/asmjit")
    set(OPENMM_SWIG_LIB_DIR "${OPENMM_SOURCE_HEADERS}/swig" CACHE INTERNAL "")
    # Debian built libOpenMM with the Lepton JIT: CompiledExpression's layout must match.
    set(OPENMM_LEPTON_JIT_DEFAULT ON)
endif()
option(OPENMM_LEPTON_USE_JIT "libOpenMM was built with Lepton's JIT (LEPTON_USE_JIT)" ${OPENMM_LEPTON_JIT_DEFAULT})

add_library(OpenMM::OpenMM SHARED IMPORTED)
set_target_properties(OpenMM::OpenMM PROPERTIES
    IMPORTED_LOCATION "${OPENMM_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OPENMM_INCLUDE_DIR};${OPENMM_INCLUDE_DIR}/openmm;${OPENMM_INCLUDE_DIR}/openmm/reference;${OPENMM_EXTRA_INCLUDE_DIRS}")
set_property(TARGET OpenMM::OpenMM PROPERTY INTERFACE_COMPILE_DEFINITIONS
    OPENMM_DENSITY_OPENMM_VERSION_MAJOR=${OPENMM_VERSION_MAJOR}
    OPENMM_DENSITY_OPENMM_VERSION_MINOR=${OPENMM_VERSION_MINOR}
    OPENMM_DENSITY_OPENMM_VERSION="${OPENMM_VERSION}")
if(OPENMM_LEPTON_USE_JIT)
    set_property(TARGET OpenMM::OpenMM APPEND PROPERTY INTERFACE_COMPILE_DEFINITIONS LEPTON_USE_JIT)
endif()
