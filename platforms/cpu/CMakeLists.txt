# OpenMMDensityCPU: the multithreaded, vectorised kernel for OpenMM's CPU platform.
#
# The pair loops (src/CpuDensityPassesImpl.h, written for the compiler to vectorise) are
# compiled three times, for plain x86-64, AVX2+FMA and AVX-512; the AVX-512 file adds loops
# written with intrinsics for the one-type case.  The best variant the processor supports is
# chosen when a Context is created (OPENMM_DENSITY_CPU_ISA=generic|avx2|avx512|avx512-auto
# overrides the choice; -DOPENMM_DENSITY_CPU_VECTOR_REPORT=ON prints GCC's vectorisation report).

find_library(OPENMM_CPU_LIBRARY NAMES OpenMMCPU
    HINTS "${OPENMM_LIBRARY_DIR}/openmm/plugins" "${OPENMM_LIBRARY_DIR}/plugins" "${OPENMM_DIR}/lib/plugins"
    NO_DEFAULT_PATH)
find_path(OPENMM_CPU_INCLUDE_DIR CpuPlatform.h
    HINTS "${OPENMM_INCLUDE_DIR}/openmm/cpu" "${OPENMM_INCLUDE_DIR}/cpu" NO_DEFAULT_PATH)
if(NOT OPENMM_CPU_LIBRARY OR NOT OPENMM_CPU_INCLUDE_DIR)
    message(WARNING "OpenMM's CPU platform (libOpenMMCPU, cpu/CpuPlatform.h) not found: "
                    "the CPU kernel of openmm-density is not built")
    return()
endif()
get_filename_component(OPENMM_CPU_LIBRARY_DIR "${OPENMM_CPU_LIBRARY}" DIRECTORY)
message(STATUS "OpenMM CPU platform: ${OPENMM_CPU_LIBRARY}")

set(CPU_PASS_SOURCES src/CpuDensityPassesGeneric.cpp src/CpuDensityPassesAvx2.cpp src/CpuDensityPassesAvx512.cpp
    src/CpuClusterPassesGeneric.cpp src/CpuClusterPassesAvx2.cpp src/CpuClusterPassesAvx512.cpp)
file(GLOB CPU_SOURCES src/*.cpp)
add_library(OpenMMDensityCPU SHARED ${CPU_SOURCES})
target_include_directories(OpenMMDensityCPU PRIVATE include src ${CMAKE_SOURCE_DIR}/openmmapi/src "${OPENMM_CPU_INCLUDE_DIR}")
target_link_libraries(OpenMMDensityCPU PRIVATE OpenMMDensity "${OPENMM_CPU_LIBRARY}")

# Double precision throughout: no -ffast-math (which would allow reassociation and
# flush denormals).  -fno-math-errno lets sqrt vectorise; -fno-trapping-math lets GCC turn
# the masks (r < rc and r >= rlo) into blends instead of branches (it only gives up the
# floating-point exception flags, not any result); -fopenmp-simd honours the `#pragma omp
# simd` on the pair loops without the OpenMP runtime.  GCC's generic tuning refuses to emit
# gather instructions, which the loops need: -mtune-ctrl allows them where GCC knows it.
include(CheckCXXCompilerFlag)
set(CPU_VECTOR_FLAGS -O3 -fno-math-errno -fno-trapping-math -fopenmp-simd)
set(CPU_GATHER_FLAGS)
check_cxx_compiler_flag("-mavx2 -mtune-ctrl=use_gather_2parts,use_gather_4parts,use_gather" DENSITY_CPU_HAS_GATHER_TUNING)
if(DENSITY_CPU_HAS_GATHER_TUNING)
    set(CPU_GATHER_FLAGS -mtune-ctrl=use_gather_2parts,use_gather_4parts,use_gather)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(OpenMMDensityCPU PRIVATE -fno-math-errno -fopenmp-simd)
    if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
        set_source_files_properties(src/CpuDensityPassesGeneric.cpp src/CpuClusterPassesGeneric.cpp PROPERTIES
            COMPILE_OPTIONS "${CPU_VECTOR_FLAGS}")
        set_source_files_properties(src/CpuDensityPassesAvx2.cpp src/CpuClusterPassesAvx2.cpp PROPERTIES
            COMPILE_OPTIONS "${CPU_VECTOR_FLAGS};-mavx2;-mfma;${CPU_GATHER_FLAGS}")
        set_source_files_properties(src/CpuDensityPassesAvx512.cpp src/CpuClusterPassesAvx512.cpp PROPERTIES
            COMPILE_OPTIONS "${CPU_VECTOR_FLAGS};-mavx512f;-mavx512vl;-mavx512dq;-mfma;-mprefer-vector-width=512;${CPU_GATHER_FLAGS}")
        target_compile_definitions(OpenMMDensityCPU PRIVATE OPENMM_DENSITY_CPU_X86_VARIANTS)
    else()
        set_source_files_properties(${CPU_PASS_SOURCES} PROPERTIES COMPILE_OPTIONS "${CPU_VECTOR_FLAGS}")
    endif()
    option(OPENMM_DENSITY_CPU_VECTOR_REPORT "Print the compiler's vectorisation report for the CPU pair loops" OFF)
    if(OPENMM_DENSITY_CPU_VECTOR_REPORT AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
        set_property(SOURCE ${CPU_PASS_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -fopt-info-vec-optimized)
    endif()
endif()

set_target_properties(OpenMMDensityCPU PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
    BUILD_RPATH "${OPENMM_CPU_LIBRARY_DIR}"
    INSTALL_RPATH "$ORIGIN/../..;${CMAKE_INSTALL_FULL_LIBDIR};${OPENMM_CPU_LIBRARY_DIR}")
install(TARGETS OpenMMDensityCPU LIBRARY DESTINATION ${OPENMM_DENSITY_PLUGIN_INSTALL_DIR})
