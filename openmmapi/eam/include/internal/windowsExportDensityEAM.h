#ifndef OPENMM_WINDOWS_EXPORT_DENSITY_EAM_H_
#define OPENMM_WINDOWS_EXPORT_DENSITY_EAM_H_

/* Symbol visibility for the OpenMMDensityEAM library (only matters on Windows). */
#if defined(_MSC_VER)
#if defined(OPENMM_DENSITY_EAM_BUILDING_SHARED_LIBRARY)
#define OPENMM_EXPORT_DENSITY_EAM __declspec(dllexport)
#else
#define OPENMM_EXPORT_DENSITY_EAM __declspec(dllimport)
#endif
#else
#define OPENMM_EXPORT_DENSITY_EAM __attribute__((visibility("default")))
#endif

#endif
