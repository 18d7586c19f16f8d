# openmm-density: one build for the API, serialization, platform kernels, Python and tests.
#
# Builds against Debian's OpenMM 7.7 (the default), PyPI's OpenMM 8 (-DPython3_EXECUTABLE=<a python
# with `pip install openmm`>: found from that package) or another install (-DOPENMM_DIR=<prefix>,
# e.g. conda's $CONDA_PREFIX): see cmake/FindOpenMMInstall.cmake.  `pip install .` drives this same
# build through scikit-build-core (pyproject.toml), which sets SKBUILD: then everything installs
# inside the Python package (the wheel layout below).
cmake_minimum_required(VERSION 3.16)
# The package's version: this is the one place it is set (pyproject.toml and _version.py read it).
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
include(FindOpenMMInstall)     # -> target OpenMM::OpenMM (with Lepton headers), OPENMM_VERSION

# The wheel layout (pip install . / pip wheel .): libraries, plugins and headers inside the
# package folder openmmdensity/, found through RPATHs relative to it.
if(SKBUILD)
    set(OPENMM_DENSITY_WHEEL ON)
else()
    set(OPENMM_DENSITY_WHEEL OFF)
endif()

# Where built plugins go, in the build tree: tests load them from here.
set(OPENMM_DENSITY_PLUGIN_BUILD_DIR "${CMAKE_BINARY_DIR}/plugins")
# Where they are installed (C++ users: Platform::loadPluginsFromDirectory on it).
if(OPENMM_DENSITY_WHEEL)
    # Every install rule below (and in the subdirectories) then lands in the package folder:
    # libraries in openmmdensity/, headers in openmmdensity/include/openmmdensity/.
    set(CMAKE_INSTALL_LIBDIR openmmdensity)
    set(CMAKE_INSTALL_INCLUDEDIR openmmdensity/include)
    set(OPENMM_DENSITY_PLUGIN_INSTALL_DIR openmmdensity/plugins)
else()
    set(OPENMM_DENSITY_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/openmmdensity/plugins")
endif()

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
if(NOT OPENMM_DENSITY_WHEEL AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
    add_subdirectory(examples)
endif()
if(OPENMM_DENSITY_BUILD_PYTHON AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt")
    add_subdirectory(python)
endif()
if(OPENMM_DENSITY_BUILD_TESTS)
    add_subdirectory(tests)
    # Every test of this tree runs against the OpenMM found above (its plugin folder, its version).
    configure_file(cmake/TestEnvironment.cmake.in "${CMAKE_BINARY_DIR}/TestEnvironment.cmake" @ONLY)
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_BINARY_DIR}/TestEnvironment.cmake")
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

# In the wheel layout every library finds the others relative to itself: libOpenMMDensity and
# the SWIG extension in openmmdensity/, the kernel plugins in openmmdensity/plugins/, and OpenMM's
# libraries where the openmm package keeps them in the same site-packages (a PyPI wheel:
# OpenMM.libs/lib; conda: ../..).  (`import openmm`, which openmmdensity does first, has loaded
# libOpenMM already; the loader reuses it by its soname.  The RPATHs cover programs that do not.)
if(OPENMM_DENSITY_WHEEL)
    execute_process(COMMAND "${Python3_EXECUTABLE}" -c
                    "import os, openmm; print(os.path.dirname(os.path.dirname(os.path.realpath(openmm.__file__))))"
                    OUTPUT_VARIABLE _openmm_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _site_result)
    if(NOT _site_result EQUAL 0)
        message(FATAL_ERROR "${Python3_EXECUTABLE} cannot import openmm: the wheel is built against its OpenMM")
    endif()
    get_filename_component(_openmm_lib_real "${OPENMM_LIBRARY_DIR}" REALPATH)
    file(RELATIVE_PATH _openmm_lib_from_site "${_openmm_site}" "${_openmm_lib_real}")
    set(_package_rpath "$ORIGIN/../${_openmm_lib_from_site}")
    set(_plugin_rpath "$ORIGIN/..;$ORIGIN/../../${_openmm_lib_from_site}")
    if(OPENMM_PLUGIN_DIR)
        get_filename_component(_openmm_plugins_real "${OPENMM_PLUGIN_DIR}" REALPATH)
        file(RELATIVE_PATH _openmm_plugins_from_site "${_openmm_site}" "${_openmm_plugins_real}")
        list(APPEND _plugin_rpath "$ORIGIN/../../${_openmm_plugins_from_site}")
    endif()
    message(STATUS "Wheel layout: OpenMM's libraries at <site-packages>/${_openmm_lib_from_site}")
    foreach(library OpenMMDensity OpenMMDensityEAM)
        if(TARGET ${library})
            set_target_properties(${library} PROPERTIES INSTALL_RPATH "$ORIGIN;${_package_rpath}")
            # A wheel (a zip) holds no symbolic links: one libX.so, not three copies.
            set_property(TARGET ${library} PROPERTY VERSION)
            set_property(TARGET ${library} PROPERTY SOVERSION)
        endif()
    endforeach()
    if(TARGET _openmmdensity)
        set_target_properties(_openmmdensity PROPERTIES INSTALL_RPATH "$ORIGIN;${_package_rpath}")
    endif()
    foreach(plugin OpenMMDensityReference OpenMMDensityCPU OpenMMDensityOpenCL OpenMMDensityCUDA)
        if(TARGET ${plugin})
            set_target_properties(${plugin} PROPERTIES INSTALL_RPATH "${_plugin_rpath}")
        endif()
    endforeach()
endif()
