# Compiled examples.  (The Python examples in this folder run as they are.)
#
# drop2d: Hoover's 2D SPH drop.  It loads our plugins from $OPENMM_DENSITY_PLUGIN_DIR if set,
# else from the build tree, else from the install folder.
add_executable(drop2d drop2d.cpp)
target_link_libraries(drop2d PRIVATE OpenMMDensity)
target_compile_definitions(drop2d PRIVATE
    OPENMM_DENSITY_PLUGIN_DIR="${OPENMM_DENSITY_PLUGIN_BUILD_DIR}"
    OPENMM_DENSITY_INSTALLED_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/openmmdensity/plugins")

# A short run as a test: the example checks its own energy split and energy decrease.
# (enable_testing() here too: the top level may add this folder before it enables testing.)
if(OPENMM_DENSITY_BUILD_TESTS)
    enable_testing()
    add_test(NAME example_drop2d COMMAND drop2d --time 20 --quiet)
endif()
