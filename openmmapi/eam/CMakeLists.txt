# libOpenMMDensityEAM: embedded-atom-method potential files (LAMMPS funcfl, setfl and
# Finnis-Sinclair) read into a CustomDensityForce.  A library of its own, as OpenMM keeps file
# readers out of its core library: libOpenMMDensity (the force, its kernels' interface and the
# serialization proxy) does not depend on it.
file(GLOB EAM_SOURCES src/*.cpp)
add_library(OpenMMDensityEAM SHARED ${EAM_SOURCES})
target_include_directories(OpenMMDensityEAM PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity>)
target_link_libraries(OpenMMDensityEAM PUBLIC OpenMMDensity)
target_compile_definitions(OpenMMDensityEAM PRIVATE OPENMM_DENSITY_EAM_BUILDING_SHARED_LIBRARY)
set_target_properties(OpenMMDensityEAM PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

install(TARGETS OpenMMDensityEAM LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/EAMPotential.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity)
install(FILES include/internal/windowsExportDensityEAM.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/openmmdensity/internal)
