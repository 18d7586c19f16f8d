# Fuzz targets (libFuzzer; clang only): built when OPENMM_DENSITY_BUILD_FUZZERS=ON, in a build
# whose library and plugins are compiled with -fsanitize=fuzzer-no-link,address,undefined
# (scripts/fuzz sets this up).  Each target loads the plugins of this build tree.
foreach(target FuzzExpressions FuzzXml FuzzEAMFiles)
    add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
    target_link_libraries(${target} PRIVATE OpenMMDensity OpenMMDensityEAM)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${target} PRIVATE OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}")
    add_dependencies(${target} OpenMMDensityReference)
    if(TARGET OpenMMDensityCPU)
        add_dependencies(${target} OpenMMDensityCPU)
    endif()
endforeach()
