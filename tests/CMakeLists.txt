# One executable per test file (tests/Test*.cpp); each is a ctest.  Tests load our
# plugins from the build tree's plugin folder, as a user's program would.
file(GLOB TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/Test*.cpp)
# TestSerializationPluginOnly is built separately below: it must not link OpenMMDensity.
list(FILTER TEST_SOURCES EXCLUDE REGEX "/TestSerializationPluginOnly\\.cpp$")
foreach(source ${TEST_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/openmmapi/src)
    target_link_libraries(${name} PRIVATE OpenMMDensity)
    target_compile_definitions(${name} PRIVATE
        OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
        OPENMM_DENSITY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    add_test(NAME ${name} COMMAND ${name})
    # The LAMMPS parity tests and the copper properties run on the Reference platform; run them
    # on the CPU platform's kernel too (its tables, threads and AVX loops against LAMMPS).
    if(name MATCHES "^TestEAM(Lammps|CopperProperties)" AND TARGET OpenMMDensityCPU)
        add_test(NAME ${name}_CPU COMMAND ${name})
        set_tests_properties(${name}_CPU PROPERTIES ENVIRONMENT "OPENMM_DENSITY_TEST_PLATFORM=CPU")
    endif()
endforeach()

# Deserialization from a process that only loads our plugins: linked to OpenMM alone, with no
# include path to our headers, so the proxy can come only from the plugins' dependency on
# libOpenMMDensity (see OPENMM-ON-DEBIAN.md, "The serialization-proxy trap").
add_executable(TestSerializationPluginOnly ${CMAKE_CURRENT_SOURCE_DIR}/TestSerializationPluginOnly.cpp)
target_include_directories(TestSerializationPluginOnly PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(TestSerializationPluginOnly PRIVATE OpenMM::OpenMM)
target_compile_definitions(TestSerializationPluginOnly PRIVATE
    OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}")
add_dependencies(TestSerializationPluginOnly OpenMMDensityReference)
add_test(NAME TestSerializationPluginOnly COMMAND TestSerializationPluginOnly)
# Python tests are added by python/CMakeLists.txt when the wrapper is built.

# Labels of the reliability tests (issue 12): the long NVE runs are "slow" (not in the fast
# set that the sanitizer build runs), the others "fast".
foreach(name TestHardInputs TestStrictXml TestCpuAdversarial TestContinuity)
    if(TEST ${name})
        set_property(TEST ${name} APPEND PROPERTY LABELS fast)
    endif()
endforeach()
if(TEST TestSoak)
    set_tests_properties(TestSoak PROPERTIES LABELS slow TIMEOUT 3600)
endif()
