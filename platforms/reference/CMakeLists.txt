# OpenMMDensityReference: the double-precision reference kernel, loaded as an OpenMM plugin.
file(GLOB REFERENCE_SOURCES src/*.cpp)
add_library(OpenMMDensityReference SHARED ${REFERENCE_SOURCES})
target_include_directories(OpenMMDensityReference PRIVATE include ${CMAKE_SOURCE_DIR}/openmmapi/src)
target_link_libraries(OpenMMDensityReference PRIVATE OpenMMDensity)
set_target_properties(OpenMMDensityReference PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
    INSTALL_RPATH "$ORIGIN/../..;${CMAKE_INSTALL_FULL_LIBDIR}")
install(TARGETS OpenMMDensityReference LIBRARY DESTINATION ${OPENMM_DENSITY_PLUGIN_INSTALL_DIR})
