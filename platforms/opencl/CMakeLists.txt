# OpenMMDensityOpenCL: the common-compute kernel for OpenMM's OpenCL platform (on this
# machine PoCL, OpenCL's CPU code path; on a workstation any OpenCL GPU).  Built when the
# OpenCL headers and library and OpenMM's OpenCL platform (libOpenMMOpenCL) are found.

find_path(DENSITY_OPENCL_INCLUDE_DIR CL/cl.h)
find_library(DENSITY_OPENCL_LIBRARY NAMES OpenCL)
find_library(OPENMM_OPENCL_LIBRARY NAMES OpenMMOpenCL
    HINTS "${OPENMM_LIBRARY_DIR}/openmm/plugins" "${OPENMM_LIBRARY_DIR}/plugins" "${OPENMM_DIR}/lib/plugins"
    NO_DEFAULT_PATH)
find_path(OPENMM_OPENCL_INCLUDE_DIR OpenCLContext.h
    HINTS "${OPENMM_INCLUDE_DIR}/openmm/opencl" NO_DEFAULT_PATH)
set(_missing)
if(NOT DENSITY_OPENCL_INCLUDE_DIR)
    list(APPEND _missing "OpenCL headers (CL/cl.h; Debian: opencl-c-headers)")
endif()
if(NOT DENSITY_OPENCL_LIBRARY)
    list(APPEND _missing "the OpenCL library (libOpenCL; Debian: ocl-icd-opencl-dev)")
endif()
if(NOT OPENMM_OPENCL_LIBRARY OR NOT OPENMM_OPENCL_INCLUDE_DIR)
    list(APPEND _missing "OpenMM's OpenCL platform (libOpenMMOpenCL and openmm/opencl/OpenCLContext.h)")
endif()
if(_missing)
    string(REPLACE ";" ", " _missing "${_missing}")
    message(WARNING "OpenCL kernel of openmm-density not built: missing ${_missing}")
    return()
endif()
get_filename_component(OPENMM_OPENCL_LIBRARY_DIR "${OPENMM_OPENCL_LIBRARY}" DIRECTORY)
message(STATUS "OpenMM OpenCL platform: ${OPENMM_OPENCL_LIBRARY}")

include(${CMAKE_SOURCE_DIR}/platforms/common/CommonDensity.cmake)
file(GLOB OPENCL_SOURCES src/*.cpp)
add_library(OpenMMDensityOpenCL SHARED ${OPENCL_SOURCES})
density_add_common_kernel(OpenMMDensityOpenCL)
target_include_directories(OpenMMDensityOpenCL PRIVATE src "${OPENMM_OPENCL_INCLUDE_DIR}" "${DENSITY_OPENCL_INCLUDE_DIR}")
target_link_libraries(OpenMMDensityOpenCL PRIVATE OpenMMDensity "${OPENMM_OPENCL_LIBRARY}" "${DENSITY_OPENCL_LIBRARY}")
set_target_properties(OpenMMDensityOpenCL PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
    BUILD_RPATH "${OPENMM_OPENCL_LIBRARY_DIR}"
    INSTALL_RPATH "$ORIGIN/../..;${CMAKE_INSTALL_FULL_LIBDIR};${OPENMM_OPENCL_LIBRARY_DIR}")
install(TARGETS OpenMMDensityOpenCL LIBRARY DESTINATION ${OPENMM_DENSITY_PLUGIN_INSTALL_DIR})
