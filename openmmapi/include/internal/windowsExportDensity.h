#ifndef OPENMM_WINDOWS_EXPORT_DENSITY_H_
#define OPENMM_WINDOWS_EXPORT_DENSITY_H_

/* Symbol visibility for the OpenMMDensity library (only matters on Windows). */
#if defined(_MSC_VER)
#if defined(OPENMM_DENSITY_BUILDING_SHARED_LIBRARY)
#define OPENMM_EXPORT_DENSITY __declspec(dllexport)
#else
#define OPENMM_EXPORT_DENSITY __declspec(dllimport)
#endif
#else
#define OPENMM_EXPORT_DENSITY __attribute__((visibility("default")))
#endif

#endif
