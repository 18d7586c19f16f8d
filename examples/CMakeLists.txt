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
    set_tests_properties(example_drop2d PROPERTIES LABELS examples)
endif()

# Smoke runs of the Python examples (short modes), against the build tree's package.
if(OPENMM_DENSITY_BUILD_TESTS AND OPENMM_DENSITY_BUILD_PYTHON)
    set(EXAMPLE_PYTHON "${Python3_EXECUTABLE}")
    if(NOT EXAMPLE_PYTHON)
        set(EXAMPLE_PYTHON /usr/bin/python3)
    endif()
    set(EXAMPLE_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
    add_test(NAME example_isomorphism
             COMMAND ${EXAMPLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/isomorphism.py --N 61 --steps 100
                     --output ${CMAKE_CURRENT_BINARY_DIR}/output)
    # The paper's experiments in their --quick modes, two realisations each (the mean and
    # standard error over realisations, the JSON and the figure are made as in a real run).
    add_test(NAME example_surface_tension_quick
             COMMAND ${EXAMPLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/surface_tension.py --quick --realisations 2
                     --output ${CMAKE_CURRENT_BINARY_DIR}/output)
    add_test(NAME example_rayleigh_quick
             COMMAND ${EXAMPLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rayleigh_drop.py --quick --realisations 2
                     --output ${CMAKE_CURRENT_BINARY_DIR}/output)
    add_test(NAME example_rayleigh3d_quick
             COMMAND ${EXAMPLE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rayleigh_drop3d.py --quick --realisations 2
                     --output ${CMAKE_CURRENT_BINARY_DIR}/output)
    set_tests_properties(example_isomorphism example_surface_tension_quick example_rayleigh_quick
                         example_rayleigh3d_quick PROPERTIES ENVIRONMENT "${EXAMPLE_ENV}" LABELS examples)
    # rayleigh_drop.py --quick takes sigma from surface_tension.py --quick's JSON when it exists
    set_tests_properties(example_rayleigh_quick PROPERTIES DEPENDS example_surface_tension_quick)
endif()
