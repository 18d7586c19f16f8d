# The tests, as ctest entries (see tests/README.md):
#
#   tests/platforms/TestX.cpp  a behaviour checked on every platform: one executable TestX, one
#                              ctest per platform, Test<Platform>X, e.g. TestReferenceFiniteDifferences,
#                              TestCpuFiniteDifferences, TestOpenCLFiniteDifferencesSingle.  ctest
#                              runs "TestX PLATFORM [PRECISION]" (DensityTestUtilities.h).
#   tests/TestX.cpp            a test of one thing (the CPU kernel against Reference, the file
#                              readers, serialization): one ctest, its own name.
#   tests/python/test_x.py     one ctest per pytest module: python_test_x.
#   tests/include/             the helpers; DensityTestTolerances.h holds every platform's tolerances.
#
# Labels: fast (the quick C++ tests; `scripts/test -L fast` runs them in under a minute), lammps
# (compared with Debian's lmp), python (pytest modules), examples (examples/CMakeLists.txt).

# Every platform the platform tests run on: "ctest name part|platform name|precision" (the
# precision empty where the platform has none).  A GPU platform adds one entry per precision.
set(DENSITY_TEST_PLATFORMS "Reference|Reference|")
if(TARGET OpenMMDensityCPU)
    list(APPEND DENSITY_TEST_PLATFORMS "Cpu|CPU|")
endif()
# The GPU kernel's own test (TestOpenCLDensity: every feature against Reference, three
# precisions, tolerances per precision) runs wherever OpenCL is built, and so do the shared
# bodies, as TestOpenCL<X>{Single,Mixed,Double} (their tolerances per platform and precision in
# DensityTestTolerances.h).  PoCL compiles every Context's programs with LLVM (a few seconds
# each, cached in ~/.cache/pocl only afterwards): from a cold cache every body in three
# precisions takes over an hour of CPU, so each row is labelled opencl-body, and those outside
# the selection below also opencl-extra, which scripts/test leaves out unless
# OPENMM_DENSITY_TEST_OPENCL=all (and it runs the bodies in the Debian tree only).
option(OPENMM_DENSITY_TEST_OPENCL_PLATFORM_BODIES "Run the platform test bodies on OpenCL too" ON)
if(TARGET OpenMMDensityOpenCL AND OPENMM_DENSITY_TEST_OPENCL_PLATFORM_BODIES)
    list(APPEND DENSITY_TEST_PLATFORMS "OpenCL|OpenCL|single" "OpenCL|OpenCL|mixed" "OpenCL|OpenCL|double")
endif()
# The OpenCL rows CI runs (scripts/test): every precision, bodies whose Contexts are few.
set(DENSITY_OPENCL_CI_TESTS
    TestOpenCLParametersSingle TestOpenCLParametersMixed TestOpenCLParametersDouble
    TestOpenCLParticleEnergiesMixed TestOpenCLFiniteDifferencesDouble TestOpenCLEnergyConservationMixed
    TestOpenCLHardInputsDouble TestOpenCLTableRangeCountsMixed)
# CUDA needs a GPU, which build machines lack: its entries are opt-in (scripts/gpu-check).
option(OPENMM_DENSITY_TEST_CUDA "Run the platform test bodies on CUDA (needs an NVIDIA GPU)" OFF)
if(TARGET OpenMMDensityCUDA AND OPENMM_DENSITY_TEST_CUDA)
    list(APPEND DENSITY_TEST_PLATFORMS "Cuda|CUDA|single" "Cuda|CUDA|mixed" "Cuda|CUDA|double")
endif()

# Tests too slow for the fast label, by ctest name (each over ~7 s on two busy cores; the fast
# rest, some 25 tests, take about 45 s there, one at a time).  A new test is fast unless listed.
set(DENSITY_SLOW_TESTS
    TestReferenceCompareCustomGB TestCpuCompareCustomGB
    TestCpuEAMCopperProperties
    TestCpuEAMLammpsBeyondTable
    TestReferenceEAMLammpsFinnisSinclair TestCpuEAMLammpsFinnisSinclair
    TestCpuEAMLammpsFuncfl TestCpuEAMLammpsSetfl
    TestReferenceEnergyConservation
    TestReferenceFiniteDifferences TestCpuFiniteDifferences
    TestCpuInvariances
    TestReferencePeriodic TestCpuPeriodic
    TestCpuLargeSystem TestCpuNeighborList TestCpuTables TestCpuThreads
    TestOpenCLDensity
    TestContinuity TestCpuSoak TestCpuClusterPairs)

function(density_test_executable name source)
    add_executable(${name} ${source})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/openmmapi/src)
    target_link_libraries(${name} PRIVATE OpenMMDensity OpenMMDensityEAM)
    target_compile_definitions(${name} PRIVATE
        OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
        OPENMM_DENSITY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
endfunction()

# The labels of a C++ test: fast unless listed slow (every OpenCL body: PoCL compiles for
# seconds); lammps for the LAMMPS comparisons; opencl-body / opencl-extra (above).
function(density_test_labels test behaviour)
    set(labels)
    if(test MATCHES "^TestOpenCL.+(Single|Mixed|Double)$")
        list(APPEND labels opencl-body)
        if(NOT test IN_LIST DENSITY_OPENCL_CI_TESTS)
            list(APPEND labels opencl-extra)
        endif()
    elseif(NOT test IN_LIST DENSITY_SLOW_TESTS)
        list(APPEND labels fast)
    endif()
    if(behaviour MATCHES "^(Test)?EAM(Lammps|CopperProperties)")
        list(APPEND labels lammps)
    endif()
    if(labels)
        set_tests_properties(${test} PROPERTIES LABELS "${labels}")
    endif()
endfunction()

# ---- platform tests: one executable per behaviour, one ctest per platform (and precision) ----
file(GLOB PLATFORM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/platforms/Test*.cpp)
foreach(source ${PLATFORM_TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    string(REGEX REPLACE "^Test" "" behaviour ${name})
    density_test_executable(${name} ${source})
    foreach(entry ${DENSITY_TEST_PLATFORMS})
        string(REPLACE "|" ";" fields "${entry}")
        list(GET fields 0 prefix)
        list(GET fields 1 platform)
        list(LENGTH fields count)
        set(precision "")
        if(count GREATER 2)
            list(GET fields 2 precision)
        endif()
        if(precision)
            string(SUBSTRING ${precision} 0 1 first)
            string(TOUPPER ${first} first)
            string(SUBSTRING ${precision} 1 -1 rest)
            set(test Test${prefix}${behaviour}${first}${rest})
            add_test(NAME ${test} COMMAND ${name} ${platform} ${precision})
        else()
            set(test Test${prefix}${behaviour})
            add_test(NAME ${test} COMMAND ${name} ${platform})
        endif()
        density_test_labels(${test} ${behaviour})
    endforeach()
endforeach()

# ---- tests of one thing, each its own ctest ----
file(GLOB SINGLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Test*.cpp)
# TestSerializationPluginOnly is built separately below: it must not link OpenMMDensity.
list(FILTER SINGLE_TEST_SOURCES EXCLUDE REGEX "/TestSerializationPluginOnly\\.cpp$")
foreach(source ${SINGLE_TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    density_test_executable(${name} ${source})
    add_test(NAME ${name} COMMAND ${name})
    density_test_labels(${name} ${name})
endforeach()

# The CPU kernel's cluster pairs (issue 13): every CPU test body again with both passes forced
# onto them (OPENMM_DENSITY_CPU_CLUSTERS=1), as TestCpuClusterX (X the behaviour, or the rest of
# a TestCpuX name); bodies that loop over the instruction sets (TestCpuAdversarial, ...) run them
# on each.  Labelled as the half-list row it repeats, plus "cluster".
if(TARGET OpenMMDensityCPU)
    set(CLUSTER_TEST_ROWS)
    foreach(source ${PLATFORM_TEST_SOURCES})
        get_filename_component(name ${source} NAME_WE)
        string(REGEX REPLACE "^Test" "" behaviour ${name})
        list(APPEND CLUSTER_TEST_ROWS "${name}|${behaviour}|CPU|TestCpu${behaviour}")
    endforeach()
    foreach(source ${SINGLE_TEST_SOURCES})
        get_filename_component(name ${source} NAME_WE)
        string(REGEX REPLACE "^TestCpu" "" rest ${name})
        if(NOT rest STREQUAL name AND NOT rest MATCHES "^(ClusterPairs|Soak)$")
            list(APPEND CLUSTER_TEST_ROWS "${name}|${rest}||${name}")
        endif()
    endforeach()
    foreach(row ${CLUSTER_TEST_ROWS})
        string(REPLACE "|" ";" fields "${row}")
        list(GET fields 0 executable)
        list(GET fields 1 behaviour)
        list(GET fields 2 platform)
        list(GET fields 3 original)
        set(test TestCpuCluster${behaviour})
        if(platform)
            add_test(NAME ${test} COMMAND ${executable} ${platform})
        else()
            add_test(NAME ${test} COMMAND ${executable})
        endif()
        set(labels cluster)
        if(NOT original IN_LIST DENSITY_SLOW_TESTS)
            list(APPEND labels fast)
        else()
            list(APPEND labels cluster-slow)  # CI skips these (scripts/test): the fast rows cover the structure
        endif()
        if(behaviour MATCHES "^EAM(Lammps|CopperProperties)")
            list(APPEND labels lammps)
        endif()
        set_tests_properties(${test} PROPERTIES LABELS "${labels}" ENVIRONMENT "OPENMM_DENSITY_CPU_CLUSTERS=1")
    endforeach()
endif()

# TestCudaSource: the GPU kernel's programs compiled as CUDA by NVRTC, no GPU needed (~10 s).
# It loads NVRTC at run time and exits 77 (skipped) where NVRTC or the OpenCL kernel (which
# generates the sources) is missing.  Its own label, cuda-source: scripts/test runs it in the
# OpenMM 8 tree only, whose ExpressionUtilities write the code CUDA users get.
if(TARGET TestCudaSource)
    target_link_libraries(TestCudaSource PRIVATE ${CMAKE_DL_LIBS})
    set_tests_properties(TestCudaSource PROPERTIES SKIP_RETURN_CODE 77 LABELS cuda-source)
endif()

# Deserialization from a process that only loads our plugins: linked to OpenMM alone, with no
# include path to our headers, so the proxy can come only from the plugins' dependency on
# libOpenMMDensity (see OPENMM-ON-DEBIAN.md, "The serialization-proxy trap").
add_executable(TestSerializationPluginOnly ${CMAKE_CURRENT_SOURCE_DIR}/TestSerializationPluginOnly.cpp)
target_include_directories(TestSerializationPluginOnly PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(TestSerializationPluginOnly PRIVATE OpenMM::OpenMM)
target_compile_definitions(TestSerializationPluginOnly PRIVATE
    OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}")
add_dependencies(TestSerializationPluginOnly OpenMMDensityReference)
add_test(NAME TestSerializationPluginOnly COMMAND TestSerializationPluginOnly)
density_test_labels(TestSerializationPluginOnly TestSerializationPluginOnly)

# ---- Python: one ctest per pytest module (a new tests/python/test_*.py joins by itself) ----
if(TARGET _openmmdensity)
    set(PYTHON_TEST_DIR "${CMAKE_CURRENT_SOURCE_DIR}/python")
    file(GLOB PYTHON_TEST_MODULES CONFIGURE_DEPENDS "${PYTHON_TEST_DIR}/test_*.py")
    if(NOT PYTHON_TEST_MODULES)
        message(FATAL_ERROR "No Python tests (test_*.py) in ${PYTHON_TEST_DIR}")
    endif()
    set(PYTHON_PACKAGE_BUILD_DIR "${CMAKE_BINARY_DIR}/python")
    foreach(module ${PYTHON_TEST_MODULES})
        get_filename_component(name ${module} NAME_WE)
        # pytest exits with 5 when it collects no tests; ctest counts every non-zero exit as a
        # failure, so an empty module fails too.  -p no:cacheprovider: write nothing into the
        # source tree.
        add_test(NAME python_${name}
                 COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${module}"
                 WORKING_DIRECTORY "${PYTHON_PACKAGE_BUILD_DIR}")
        set(labels python)
        # These compare with LAMMPS (Debian's lmp).
        if(name MATCHES "^test_(eam|lammps_export)$")
            list(APPEND labels lammps)
        endif()
        set_tests_properties(python_${name} PROPERTIES
            LABELS "${labels}"
            ENVIRONMENT "PYTHONPATH=${PYTHON_PACKAGE_BUILD_DIR};OPENMMDENSITY_EXPECTED_PACKAGE=${PYTHON_PACKAGE_BUILD_DIR}/openmmdensity;PYTHONDONTWRITEBYTECODE=1"
            TIMEOUT 900)
    endforeach()
endif()

# The NVE soaks (issue 12) run for many minutes.
if(TEST TestCpuSoak)
    set_tests_properties(TestCpuSoak PROPERTIES TIMEOUT 3600)
endif()
