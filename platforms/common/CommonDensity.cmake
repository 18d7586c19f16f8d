# The common-compute kernel, compiled into each GPU platform's library (OpenCL, CUDA):
# include() this from a platform's CMakeLists.txt, then density_add_common_kernel(<target>).
# The device sources (src/kernels/*.cc) are encoded into a small static library, once.
# DENSITY_COMMON_DIR is set in every includer's scope (before the guard): the function below
# reads it from its caller's directory, and each GPU platform has its own directory scope.
set(DENSITY_COMMON_DIR "${CMAKE_CURRENT_LIST_DIR}")
include_guard(GLOBAL)
file(GLOB DENSITY_COMMON_KERNELS "${DENSITY_COMMON_DIR}/src/kernels/*.cc")
set(DENSITY_COMMON_GENERATED "${CMAKE_BINARY_DIR}/platforms/common/CommonDensityKernelSources.cpp")
add_custom_command(OUTPUT "${DENSITY_COMMON_GENERATED}"
    COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${DENSITY_COMMON_DIR}/src/kernels -DOUTPUT=${DENSITY_COMMON_GENERATED}
            -P "${DENSITY_COMMON_DIR}/EncodeKernelSources.cmake"
    DEPENDS ${DENSITY_COMMON_KERNELS} "${DENSITY_COMMON_DIR}/EncodeKernelSources.cmake"
    COMMENT "Encoding the CustomDensityForce device sources")
add_library(OpenMMDensityKernelSources STATIC "${DENSITY_COMMON_GENERATED}")
target_include_directories(OpenMMDensityKernelSources PUBLIC "${DENSITY_COMMON_DIR}/src")
set_target_properties(OpenMMDensityKernelSources PROPERTIES POSITION_INDEPENDENT_CODE ON)

function(density_add_common_kernel target)
    target_sources(${target} PRIVATE "${DENSITY_COMMON_DIR}/src/CommonCalcCustomDensityForceKernel.cpp"
                   "${DENSITY_COMMON_DIR}/src/DensityBlockCandidates.cpp")
    target_include_directories(${target} PRIVATE "${DENSITY_COMMON_DIR}/include" "${DENSITY_COMMON_DIR}/src"
                               "${CMAKE_SOURCE_DIR}/openmmapi/src")
    target_link_libraries(${target} PRIVATE OpenMMDensityKernelSources)
endfunction()
