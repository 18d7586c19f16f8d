#ifndef OPENMM_DENSITY_TEST_TOLERANCES_H_
#define OPENMM_DENSITY_TEST_TOLERANCES_H_

/* The tolerances of the platform tests, per platform and precision, in this one place, each
 * with the reason for its size.  A platform test asks for tolerances(platformName): the
 * platform's Precision (the default property value its ctest entry set, see
 * DensityTestUtilities.h) picks the row.  Bounds that are physics, not round-off (Verlet's
 * energy error, an interpolation error of a table) stay with their test. */

#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include <algorithm>
#include <string>
#include <vector>

namespace DensityTest {

struct Tolerances {
    /** Energies and densities against an independent computation (hand sums, OpenMM's
     * CustomGBForce on Reference), relative. */
    double energy;
    /** Forces against an independent computation, relative to the largest component. */
    double force;
    /** Forces against central finite differences of the platform's own energy, relative to the
     * largest component (the stencils' error is ~1e-12 of max |F| in double precision). */
    double finiteDifference;
    /** |sum_i F_i| relative to max |F| (Newton's third law in every pair term). */
    double netForce;
    /** The same platform after a translation, rotation or permutation of the particles:
     * energies and densities relative, forces and virials of the largest component. */
    double invarianceEnergy, invarianceForce;
    /** Total momentum change over a run (the summed forces' round-off, times steps). */
    double momentum;
    /** Against LAMMPS (Debian's lmp) on the same configuration: total energy relative,
     * force components (eV/Angstrom) and per-atom energies (eV) absolute. */
    double lammpsEnergy, lammpsForce;
};

/** The Precision a platform's Contexts get by default ("double" where it has no such property). */
inline std::string precisionOf(const std::string& platformName) {
    OpenMM::Platform& platform = OpenMM::Platform::getPlatformByName(platformName);
    const std::vector<std::string>& names = platform.getPropertyNames();
    if (std::find(names.begin(), names.end(), "Precision") == names.end())
        return "double";
    return platform.getPropertyDefaultValue("Precision");
}

inline Tolerances tolerances(const std::string& platformName) {
    // Reference evaluates every function exactly in double precision: round-off only.
    //   energy 1e-12, force 1e-10 of max |F|: sums of 1e2..1e4 terms of similar size.
    //   finiteDifference 1e-6: the C1 kernels (quartic*) need the second-order stencil with a
    //   1e-6 nm step, whose round-off (1e-16 E / 1e-6) is ~1e-9 of max |F|; 1e-6 leaves room
    //   for curvature of the C1 pieces within the stencil.
    //   invariance 1e-11 / 1e-9: a rotation or translation changes every pair's rounding.
    //   LAMMPS 1e-10 relative energy, 1e-8 eV/Angstrom: LAMMPS' own double round-off in its
    //   spline coefficients (we evaluate the same splines).
    if (platformName == "Reference")
        return Tolerances{1e-12, 1e-10, 1e-6, 1e-10, 1e-11, 1e-9, 1e-10, 1e-10, 1e-8};
    std::string precision = precisionOf(platformName);
    // The CPU kernel (double) may read f and phi from interpolation tables built to 1e-10 of
    // the functions' local magnitude (measured: energies within 1e-12, forces within 1.3e-10
    // of max |F| of Reference): 1e-11 / 1e-9, still orders of magnitude below what a wrong
    // term, image or weight gives (1e-7 and more).  The rest as Reference: the tables keep
    // the kernel's forces the exact gradient of its energy to round-off.
    // GPU platforms in double precision: as the CPU kernel.
    if (precision == "double")
        return Tolerances{1e-11, 1e-9, 1e-6, 1e-10, 1e-11, 1e-9, 1e-10, 1e-10, 1e-8};
    // Single and mixed precision (GPU): forces in float, energies accumulated in double (mixed)
    // or float (single).  Starting values as OpenMM's own single-precision tests use them
    // (1e-5 energy, 1e-4..1e-3 forces); the GPU kernel's tests state what they measure.
    if (precision == "mixed")
        return Tolerances{1e-5, 1e-4, 1e-3, 1e-5, 1e-5, 1e-4, 1e-5, 1e-5, 1e-4};
    if (precision == "single")
        return Tolerances{1e-5, 1e-3, 1e-3, 1e-5, 1e-5, 1e-3, 1e-5, 1e-5, 1e-3};
    throw OpenMM::OpenMMException("tolerances: unknown precision '" + precision + "' of platform " + platformName);
}

} // namespace DensityTest

#endif
