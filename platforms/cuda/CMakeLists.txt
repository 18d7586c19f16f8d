# OpenMMDensityCUDA: the common-compute kernel for OpenMM's CUDA platform.  OpenMM compiles
# the device code at run time (NVRTC or nvcc); this library needs at build time the CUDA
# toolkit's headers and driver library (cuda.h, libcuda) and an OpenMM with the CUDA platform
# (OpenMM 8: the PyPI wheels openmm + openmm-cuda-13, or conda).  Debian's OpenMM 7.7 has no
# CUDA platform: then this says so and skips the library.

find_library(OPENMM_CUDA_LIBRARY NAMES OpenMMCUDA
    HINTS "${OPENMM_LIBRARY_DIR}/openmm/plugins" "${OPENMM_LIBRARY_DIR}/plugins" "${OPENMM_DIR}/lib/plugins"
    NO_DEFAULT_PATH)
find_path(OPENMM_CUDA_INCLUDE_DIR CudaContext.h
    HINTS "${OPENMM_INCLUDE_DIR}/openmm/cuda" NO_DEFAULT_PATH)
find_package(CUDAToolkit QUIET)
set(_missing)
if(NOT OPENMM_CUDA_LIBRARY OR NOT OPENMM_CUDA_INCLUDE_DIR)
    list(APPEND _missing "OpenMM's CUDA platform (libOpenMMCUDA and openmm/cuda/CudaContext.h; OpenMM 8 with openmm-cuda-13)")
endif()
if(NOT CUDAToolkit_FOUND)
    list(APPEND _missing "the CUDA toolkit (nvcc, cuda.h)")
endif()
if(_missing)
    string(REPLACE ";" ", " _missing "${_missing}")
    message(STATUS "CUDA kernel of openmm-density not built: missing ${_missing}")
    return()
endif()
get_filename_component(OPENMM_CUDA_LIBRARY_DIR "${OPENMM_CUDA_LIBRARY}" DIRECTORY)
message(STATUS "OpenMM CUDA platform: ${OPENMM_CUDA_LIBRARY} (CUDA toolkit ${CUDAToolkit_VERSION})")

include(${CMAKE_SOURCE_DIR}/platforms/common/CommonDensity.cmake)
file(GLOB CUDA_SOURCES src/*.cpp)
add_library(OpenMMDensityCUDA SHARED ${CUDA_SOURCES})
density_add_common_kernel(OpenMMDensityCUDA)
target_include_directories(OpenMMDensityCUDA PRIVATE src "${OPENMM_CUDA_INCLUDE_DIR}")
# Only the driver API's headers and library: libOpenMMCUDA brings the rest at run time.
target_link_libraries(OpenMMDensityCUDA PRIVATE OpenMMDensity "${OPENMM_CUDA_LIBRARY}" CUDA::toolkit)
if(TARGET CUDA::cuda_driver)
    target_link_libraries(OpenMMDensityCUDA PRIVATE CUDA::cuda_driver)
endif()
set_target_properties(OpenMMDensityCUDA PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
    BUILD_RPATH "${OPENMM_CUDA_LIBRARY_DIR}"
    INSTALL_RPATH "$ORIGIN/../..;${CMAKE_INSTALL_FULL_LIBDIR};${OPENMM_CUDA_LIBRARY_DIR}")
install(TARGETS OpenMMDensityCUDA LIBRARY DESTINATION ${OPENMM_DENSITY_PLUGIN_INSTALL_DIR})
