# openmm-density: one build for the API, serialization, platform kernels, Python and tests.
cmake_minimum_required(VERSION 3.16)
project(OpenMMDensity VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)

option(OPENMM_DENSITY_BUILD_TESTS "Build the C++ tests" ON)
option(OPENMM_DENSITY_BUILD_PYTHON "Build the Python wrapper (SWIG)" ON)
option(OPENMM_DENSITY_BUILD_CPU "Build the CPU platform kernel" ON)
option(OPENMM_DENSITY_BUILD_OPENCL "Build the OpenCL platform kernel (skipped with a warning where OpenCL or OpenMM's OpenCL platform is missing)" ON)
option(OPENMM_DENSITY_BUILD_CUDA "Build the CUDA platform kernel (skipped where the CUDA toolkit or OpenMM's CUDA platform is missing)" ON)
set(OPENMM_DIR "" CACHE PATH "An OpenMM install (e.g. conda's OpenMM 8); default: the system's")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FindOpenMMInstall)     # -> target OpenMM::OpenMM (with Lepton headers)

# Where built plugins go, in the build tree: tests load them from here.
set(OPENMM_DENSITY_PLUGIN_BUILD_DIR "${CMAKE_BINARY_DIR}/plugins")
# Where they are installed (C++ users: Platform::loadPluginsFromDirectory on it).
set(OPENMM_DENSITY_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/openmmdensity/plugins")

# ---- libOpenMMDensity: public API, shared maths, serialization proxy ----
file(GLOB API_SOURCES openmmapi/src/*.cpp serialization/src/*.cpp)
add_library(OpenMMDensity SHARED ${API_SOURCES})
target_include_directories(OpenMMDensity PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/openmmapi/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/serialization/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity>)
target_link_libraries(OpenMMDensity PUBLIC OpenMM::OpenMM)
target_compile_definitions(OpenMMDensity PRIVATE OPENMM_DENSITY_BUILDING_SHARED_LIBRARY)
set_target_properties(OpenMMDensity PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

# ---- libOpenMMDensityEAM: the EAM potential-file readers (kept out of the core library) ----
add_subdirectory(openmmapi/eam)

# ---- platforms ----
add_subdirectory(platforms/reference)
if(OPENMM_DENSITY_BUILD_CPU AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/platforms/cpu/CMakeLists.txt")
    add_subdirectory(platforms/cpu)
endif()
if(OPENMM_DENSITY_BUILD_OPENCL AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/platforms/opencl/CMakeLists.txt")
    add_subdirectory(platforms/opencl)
endif()
if(OPENMM_DENSITY_BUILD_CUDA AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/platforms/cuda/CMakeLists.txt")
    add_subdirectory(platforms/cuda)
endif()

# ---- examples, Python, tests ----
if(OPENMM_DENSITY_BUILD_TESTS)
    enable_testing()
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
    add_subdirectory(examples)
endif()
if(OPENMM_DENSITY_BUILD_PYTHON AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt")
    add_subdirectory(python)
endif()
if(OPENMM_DENSITY_BUILD_TESTS)
    add_subdirectory(tests)
endif()
# libFuzzer targets (clang; see scripts/fuzz, which also makes the sanitizer build).
option(OPENMM_DENSITY_BUILD_FUZZERS "Build the fuzz targets of tests/fuzz (clang, libFuzzer)" OFF)
if(OPENMM_DENSITY_BUILD_FUZZERS)
    add_subdirectory(tests/fuzz)
endif()

# ---- install ----
install(TARGETS OpenMMDensity LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES openmmapi/include/CustomDensityForce.h openmmapi/include/CustomDensityKernels.h
              openmmapi/include/LammpsSplineFunction.h
              serialization/include/CustomDensityForceProxy.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity)
install(FILES openmmapi/include/internal/windowsExportDensity.h openmmapi/include/internal/CustomDensityForceImpl.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity/internal)
