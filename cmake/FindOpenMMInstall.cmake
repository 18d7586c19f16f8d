# Locate OpenMM and define the imported target OpenMM::OpenMM.
#
# Debian 12 ships no OpenMMConfig.cmake, so OpenMM.h and libOpenMM are found by hand
# (or under OPENMM_DIR, e.g. conda's OpenMM 8).  The Lepton / SFMT / asmjit headers that
# Debian's libopenmm-dev leaves out are fetched at configure time from Debian's own
# `openmm` source package of the installed version, unless the install already has them.

set(_hints)
if(OPENMM_DIR)
    set(_hints HINTS "${OPENMM_DIR}" NO_DEFAULT_PATH)
endif()
find_path(OPENMM_INCLUDE_DIR OpenMM.h ${_hints} PATH_SUFFIXES include)
find_library(OPENMM_LIBRARY OpenMM ${_hints} PATH_SUFFIXES lib lib64)
if(NOT OPENMM_INCLUDE_DIR OR NOT OPENMM_LIBRARY)
    message(FATAL_ERROR "OpenMM not found. On Debian: apt-get install libopenmm-dev; "
                        "otherwise pass -DOPENMM_DIR=<OpenMM install prefix>.")
endif()
get_filename_component(OPENMM_LIBRARY_DIR "${OPENMM_LIBRARY}" DIRECTORY)
message(STATUS "OpenMM: ${OPENMM_LIBRARY} (headers ${OPENMM_INCLUDE_DIR})")

set(OPENMM_EXTRA_INCLUDE_DIRS)
set(OPENMM_SWIG_LIB_DIR "" CACHE INTERNAL "")
if(EXISTS "${OPENMM_INCLUDE_DIR}/lepton/Parser.h")
    message(STATUS "Lepton headers found in the OpenMM install; no download needed")
    set(OPENMM_LEPTON_JIT_DEFAULT OFF)
    if(EXISTS "${OPENMM_INCLUDE_DIR}/asmjit.h" OR EXISTS "${OPENMM_INCLUDE_DIR}/asmjit/asmjit.h")
        set(OPENMM_LEPTON_JIT_DEFAULT ON)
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
if(OPENMM_LEPTON_USE_JIT)
    set_property(TARGET OpenMM::OpenMM PROPERTY INTERFACE_COMPILE_DEFINITIONS LEPTON_USE_JIT)
endif()
