# The Python package `openmmdensity`: SWIG wrapper of CustomDensityForce + pure-Python helpers.
#
# Build tree:  <build>/python/openmmdensity/  is a complete, importable package
#              (__init__.py, helpers, the SWIG proxy, _openmmdensity*.so and plugins/ with
#              copies of the kernel plugins), so tests run before anything is installed:
#              PYTHONPATH=<build>/python /usr/bin/python3 -c "import openmmdensity"
# Install:     the same package into the interpreter's site folder for CMAKE_INSTALL_PREFIX
#              (/usr/local/lib/python3.X/dist-packages for Debian's /usr/bin/python3), with
#              the plugins inside it; the extension and plugins find libOpenMMDensity
#              through their RPATH.

# Debian's /usr/bin/python3 is the interpreter that has openmm: pin it unless told otherwise.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter (one with openmm)")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)

execute_process(COMMAND "${Python3_EXECUTABLE}" -c
"import glob, os, openmm
print(openmm.__file__)
print(openmm.__version__)
print(';'.join(glob.glob(os.path.join(os.path.dirname(openmm.__file__), '_openmm*'))))"
                RESULT_VARIABLE _openmm_import OUTPUT_VARIABLE _openmm_output
                ERROR_VARIABLE _openmm_error OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _openmm_import EQUAL 0)
    message(FATAL_ERROR "${Python3_EXECUTABLE} cannot import openmm (${_openmm_error}). On Debian: "
                        "apt-get install python3-openmm, and use -DPython3_EXECUTABLE=/usr/bin/python3; "
                        "with pip: pip install openmm in that interpreter's environment.")
endif()
string(REPLACE "\n" ";" _openmm_output "${_openmm_output}")
list(GET _openmm_output 0 _openmm_file)
list(GET _openmm_output 1 PYTHON_OPENMM_VERSION)
list(SUBLIST _openmm_output 2 -1 _openmm_extension)
# The Python module must wrap the very OpenMM we compile against.
if(NOT PYTHON_OPENMM_VERSION STREQUAL OPENMM_VERSION)
    message(FATAL_ERROR "${Python3_EXECUTABLE}'s openmm is ${PYTHON_OPENMM_VERSION} (${_openmm_file}), but "
                        "the C++ library found is OpenMM ${OPENMM_VERSION} (${OPENMM_LIBRARY}): pick one "
                        "OpenMM for both (-DPython3_EXECUTABLE, -DOPENMM_DIR).")
endif()

# SWIG: our wrapper shares types with openmm's own module only if both use the same SWIG runtime
# version (swig_runtime_dataN): Debian's openmm 7.7 was made with SWIG 4.1 (runtime 4), PyPI's
# openmm 8.6 with SWIG 4.5 (runtime 5; `pip install swig` gives it).  Prefer a swig installed
# beside the interpreter (a venv's pip-installed swig), then the system's.
if(NOT SWIG_EXECUTABLE)
    get_filename_component(_python_bin "${Python3_EXECUTABLE}" DIRECTORY)
    find_program(SWIG_EXECUTABLE NAMES swig swig4.0 HINTS "${_python_bin}" NO_DEFAULT_PATH)
endif()
find_package(SWIG 4 REQUIRED)
execute_process(COMMAND "${SWIG_EXECUTABLE}" -swiglib OUTPUT_VARIABLE _swig_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
file(STRINGS "${_swig_lib}/swigrun.swg" _swig_runtime REGEX "define SWIG_RUNTIME_VERSION")
string(REGEX MATCH "\"([0-9]+)\"" _ "${_swig_runtime}")
set(SWIG_RUNTIME_VERSION "${CMAKE_MATCH_1}")
file(STRINGS "${_openmm_extension}" _openmm_runtime REGEX "swig_runtime_data[0-9]+" LIMIT_COUNT 1)
string(REGEX MATCH "swig_runtime_data([0-9]+)" _ "${_openmm_runtime}")
set(OPENMM_SWIG_RUNTIME_VERSION "${CMAKE_MATCH_1}")
if(NOT SWIG_RUNTIME_VERSION STREQUAL OPENMM_SWIG_RUNTIME_VERSION)
    message(FATAL_ERROR "SWIG ${SWIG_VERSION} (${SWIG_EXECUTABLE}) writes SWIG runtime ${SWIG_RUNTIME_VERSION}, but "
                        "openmm's module (${_openmm_extension}) uses runtime ${OPENMM_SWIG_RUNTIME_VERSION}: "
                        "CustomDensityForce would not be an openmm.Force.  Use a matching SWIG "
                        "(PyPI's openmm 8: pip install swig in that environment; Debian's: apt-get install swig), "
                        "or pass -DSWIG_EXECUTABLE.")
endif()
message(STATUS "Python: ${Python3_EXECUTABLE} (openmm ${PYTHON_OPENMM_VERSION}: ${_openmm_file}), "
               "SWIG ${SWIG_VERSION} (runtime ${SWIG_RUNTIME_VERSION}, as openmm's)")

set(PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/openmmdensity")
set(PACKAGE_PLUGIN_DIR "${PACKAGE_DIR}/plugins")
file(MAKE_DIRECTORY "${PACKAGE_PLUGIN_DIR}")

# ---- SWIG: python/openmmdensity.i -> proxy openmmdensity.py + C++ wrapper ----
set(SWIG_WRAPPER "${CMAKE_CURRENT_BINARY_DIR}/openmmdensityPYTHON_wrap.cxx")
set(SWIG_PROXY "${PACKAGE_DIR}/openmmdensity.py")
set(SWIG_SOURCES
    "${CMAKE_CURRENT_SOURCE_DIR}/openmmdensity.i"
    "${CMAKE_CURRENT_SOURCE_DIR}/openmm_base.i"
    "${CMAKE_CURRENT_SOURCE_DIR}/openmmdensity_docstrings.i"
    "${CMAKE_SOURCE_DIR}/openmmapi/include/CustomDensityForce.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/eam.i"
    "${CMAKE_SOURCE_DIR}/openmmapi/eam/include/EAMPotential.h"
    "${CMAKE_SOURCE_DIR}/openmmapi/include/LammpsSplineFunction.h")
add_custom_command(
    OUTPUT "${SWIG_WRAPPER}" "${SWIG_PROXY}"
    COMMAND "${SWIG_EXECUTABLE}" -c++ -python -doxygen -Wall -w302,325,401,451,503
            -I${CMAKE_CURRENT_SOURCE_DIR} -I${CMAKE_SOURCE_DIR}/openmmapi/include
            -outdir "${PACKAGE_DIR}" -o "${SWIG_WRAPPER}" "${CMAKE_CURRENT_SOURCE_DIR}/openmmdensity.i"
    DEPENDS ${SWIG_SOURCES}
    COMMENT "SWIG: generating the Python wrapper of CustomDensityForce"
    VERBATIM)

Python3_add_library(_openmmdensity MODULE WITH_SOABI "${SWIG_WRAPPER}")
target_link_libraries(_openmmdensity PRIVATE OpenMMDensity OpenMMDensityEAM Python3::NumPy)
# SWIG's generated code trips a few warnings that are not ours to fix.
target_compile_options(_openmmdensity PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wno-unused-parameter -Wno-missing-field-initializers>)
set_target_properties(_openmmdensity PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${PACKAGE_DIR}"
    INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")

# ---- the pure-Python files ----
file(GLOB PACKAGE_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/openmmdensity/*.py")
set(PACKAGE_PYTHON_OUTPUTS)
foreach(source ${PACKAGE_PYTHON_SOURCES})
    get_filename_component(name "${source}" NAME)
    add_custom_command(OUTPUT "${PACKAGE_DIR}/${name}"
                       COMMAND "${CMAKE_COMMAND}" -E copy "${source}" "${PACKAGE_DIR}/${name}"
                       DEPENDS "${source}" VERBATIM)
    list(APPEND PACKAGE_PYTHON_OUTPUTS "${PACKAGE_DIR}/${name}")
endforeach()
configure_file(openmmdensity/_version.py.in "${PACKAGE_DIR}/_version.py" @ONLY)

# ---- the kernel plugins, copied into the package's plugins/ folder ----
set(PACKAGE_PLUGIN_TARGETS)
foreach(plugin OpenMMDensityReference OpenMMDensityCPU OpenMMDensityOpenCL OpenMMDensityCUDA)
    if(TARGET ${plugin})
        list(APPEND PACKAGE_PLUGIN_TARGETS ${plugin})
    endif()
endforeach()
set(PLUGIN_COPY_COMMANDS)
foreach(plugin ${PACKAGE_PLUGIN_TARGETS})
    list(APPEND PLUGIN_COPY_COMMANDS COMMAND "${CMAKE_COMMAND}" -E copy_if_different
         "$<TARGET_FILE:${plugin}>" "${PACKAGE_PLUGIN_DIR}/")
endforeach()
add_custom_target(openmmdensity_python ALL
    ${PLUGIN_COPY_COMMANDS}
    DEPENDS ${PACKAGE_PYTHON_OUTPUTS} "${SWIG_PROXY}" _openmmdensity ${PACKAGE_PLUGIN_TARGETS}
    COMMENT "Assembling the openmmdensity package in ${PACKAGE_DIR}"
    VERBATIM)

# ---- install ----
set(OPENMM_DENSITY_PYTHON_INSTALL_DIR "" CACHE PATH
    "Where to install the openmmdensity package (empty: the interpreter's site folder for CMAKE_INSTALL_PREFIX)")
if(OPENMM_DENSITY_WHEEL)
    # pip install . / pip wheel .: scikit-build-core's install prefix is the wheel's site-packages.
    set(PYTHON_SITE_DIR ".")
elseif(OPENMM_DENSITY_PYTHON_INSTALL_DIR)
    set(PYTHON_SITE_DIR "${OPENMM_DENSITY_PYTHON_INSTALL_DIR}")
else()
    # Debian's python3 searches /usr/local/lib/python3.X/dist-packages (scheme posix_local)
    # for the /usr/local prefix; other prefixes get the standard lib/python3.X/site-packages.
    execute_process(
        COMMAND "${Python3_EXECUTABLE}" -c
"import sys, sysconfig
prefix = sys.argv[1].rstrip('/')
if prefix == '/usr/local' and 'posix_local' in sysconfig.get_scheme_names():
    print(sysconfig.get_path('platlib', 'posix_local'))
else:
    print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': prefix, 'platbase': prefix}))"
            "${CMAKE_INSTALL_PREFIX}"
        OUTPUT_VARIABLE PYTHON_SITE_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _site_result)
    if(NOT _site_result EQUAL 0 OR NOT PYTHON_SITE_DIR)
        message(FATAL_ERROR "Could not work out the Python site folder; set OPENMM_DENSITY_PYTHON_INSTALL_DIR")
    endif()
endif()
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import sys; print(sys.argv[1] in sys.path)" "${PYTHON_SITE_DIR}"
                OUTPUT_VARIABLE _site_on_path OUTPUT_STRIP_TRAILING_WHITESPACE)
if(OPENMM_DENSITY_WHEEL)
    message(STATUS "openmmdensity will be installed into the wheel")
elseif(_site_on_path STREQUAL "True")
    message(STATUS "openmmdensity will be installed into ${PYTHON_SITE_DIR}")
else()
    message(STATUS "openmmdensity will be installed into ${PYTHON_SITE_DIR} "
                   "(not on ${Python3_EXECUTABLE}'s sys.path: set PYTHONPATH to use it)")
endif()
if(OPENMM_DENSITY_WHEEL)
    set(PYTHON_PACKAGE_INSTALL_DIR openmmdensity)
else()
    set(PYTHON_PACKAGE_INSTALL_DIR "${PYTHON_SITE_DIR}/openmmdensity")
endif()

install(FILES ${PACKAGE_PYTHON_SOURCES} "${PACKAGE_DIR}/_version.py" "${SWIG_PROXY}"
        DESTINATION "${PYTHON_PACKAGE_INSTALL_DIR}")
install(TARGETS _openmmdensity LIBRARY DESTINATION "${PYTHON_PACKAGE_INSTALL_DIR}")
foreach(plugin ${PACKAGE_PLUGIN_TARGETS})
    # The installed plugin must find libOpenMMDensity from the package folder too.
    get_target_property(_rpath ${plugin} INSTALL_RPATH)
    if(NOT _rpath)
        set(_rpath "")
    endif()
    if(NOT "${CMAKE_INSTALL_FULL_LIBDIR}" IN_LIST _rpath)
        set_property(TARGET ${plugin} APPEND PROPERTY INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
    endif()
endforeach()
if(PACKAGE_PLUGIN_TARGETS AND NOT OPENMM_DENSITY_WHEEL)   # (the wheel's plugin folder is this one already)
    install(TARGETS ${PACKAGE_PLUGIN_TARGETS} LIBRARY DESTINATION "${PYTHON_PACKAGE_INSTALL_DIR}/plugins")
endif()
