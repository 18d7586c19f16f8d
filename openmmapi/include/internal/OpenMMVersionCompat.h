#ifndef OPENMM_DENSITY_OPENMM_VERSION_COMPAT_H_
#define OPENMM_DENSITY_OPENMM_VERSION_COMPAT_H_

/* The one place where openmm-density's code switches between the OpenMM versions it builds
 * against: Debian 12's OpenMM 7.7 and OpenMM 8.x (PyPI's wheels, conda).
 *
 * It switches on OpenMM's own version information: neither OpenMM installs a version macro, so
 * cmake/FindOpenMMInstall.cmake asks the library itself (Platform::getOpenMMVersion()) when it
 * configures a build and puts the answer on the OpenMM::OpenMM target as
 *     OPENMM_DENSITY_OPENMM_VERSION_MAJOR, OPENMM_DENSITY_OPENMM_VERSION_MINOR (integers),
 *     OPENMM_DENSITY_OPENMM_VERSION (the full string, e.g. "8.6.1").
 * tests/TestOpenMMVersion.cpp checks at run time that the library loaded is that version.
 *
 * Everything that differs between the versions is switched here, with OPENMM_DENSITY_OPENMM_AT_LEAST,
 * and nowhere else.  Differences met so far (see also /README.md, "OpenMM 7.7 and 8"):
 *   - Lepton::CompiledExpression's layout under Lepton's JIT: both libraries are built with the
 *     JIT; Debian's headers come from its source package with asmjit, PyPI's wheel ships none:
 *     handled by the build (cmake/lepton-jit-layout), not in code.
 *   - Python: SWIG runtime 4 (Debian's openmm, SWIG 4.1) against 5 (PyPI's, SWIG 4.5): handled by
 *     the build (python/CMakeLists.txt picks a matching swig).
 * Source-level differences in the C++ API we use are collected below as they are met.
 */

#if !defined(OPENMM_DENSITY_OPENMM_VERSION_MAJOR) || !defined(OPENMM_DENSITY_OPENMM_VERSION_MINOR) || \
    !defined(OPENMM_DENSITY_OPENMM_VERSION)
#error "OpenMM's version is not defined: build through CMake's OpenMM::OpenMM target (cmake/FindOpenMMInstall.cmake)"
#endif

/** True when the OpenMM this is compiled against is at least major.minor. */
#define OPENMM_DENSITY_OPENMM_AT_LEAST(major, minor)                                   \
    (OPENMM_DENSITY_OPENMM_VERSION_MAJOR > (major) ||                                  \
     (OPENMM_DENSITY_OPENMM_VERSION_MAJOR == (major) && OPENMM_DENSITY_OPENMM_VERSION_MINOR >= (minor)))

#if !OPENMM_DENSITY_OPENMM_AT_LEAST(7, 7)
#error "openmm-density needs OpenMM 7.7 or newer"
#endif

#endif /*OPENMM_DENSITY_OPENMM_VERSION_COMPAT_H_*/
