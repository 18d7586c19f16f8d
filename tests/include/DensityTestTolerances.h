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
    /** Energies and densities against an independent computation of many terms (OpenMM's
     * CustomGBForce on Reference, a numpy sum), relative. */
    double energy;
    /** Forces against such a computation, relative to the largest component. */
    double force;
    /** Energies, densities and parameter derivatives against a sum written out in the test
     * (few terms), relative; handForce: forces the same way, of the largest component. */
    double handEnergy, handForce;
    /** One particle's energy against a sum written out in the test, absolute (kJ/mol). */
    double handParticleEnergy;
    /** The difference of two energies against its expected value, relative to it. */
    double energyDifference;
    /** The same platform computing the same numbers in another order or a second way (a
     * parameter restored, an updated against a fresh Context, permuted or wrapped particles,
     * per-particle energies summed): energies and densities relative, forces and virials of
     * the largest component. */
    double sameEnergy, sameForce;
    /** The same platform after a translation or rotation of the particles: energies and
     * densities relative, forces and virials of the largest component. */
    double invarianceEnergy, invarianceForce;
    /** Forces against central finite differences of the platform's own energy, relative to the
     * largest component; virialFiniteDifference: the virial against the energy's derivative
     * in a strain (fourth-order stencil). */
    double finiteDifference, virialFiniteDifference;
    /** The steps of those differences: fdStep (nm) for the fourth-order stencil (functions C2),
     * fdStepC1 (nm) for the second-order one (some function only C1: a small step keeps the
     * kink out of most stencils), fdParameterStep for a global parameter of size ~1. */
    double fdStep, fdStepC1, fdParameterStep;
    /** |sum_i F_i| relative to max |F| (Newton's third law in every pair term). */
    double netForce;
    /** Total momentum change over a run (the summed forces' round-off, times steps). */
    double momentum;
    /** Against LAMMPS (Debian's lmp) on the same configuration: total energy relative,
     * force components (eV/Angstrom) and per-atom energies (eV) absolute. */
    double lammpsEnergy, lammpsForce;
    /** A formation energy against LAMMPS' (a difference of two totals of ~1e3 eV that cancel
     * to ~1 eV: TestEAMCopperProperties' vacancy), relative to the sum of the two totals. */
    double formationEnergy;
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
    Tolerances t;
    // Reference evaluates every function exactly in double precision: round-off only.
    t.energy = 1e-12;              // sums of 1e2..1e4 terms of similar size
    t.force = 1e-10;               // each force a sum of pair terms that cancel to ~1e-2 of them
    t.handEnergy = 1e-10;          // the hand sums' own rounding and a few cancellations
    t.handForce = 1e-10;
    t.handParticleEnergy = 1e-11;
    t.energyDifference = 1e-9;     // a difference of energies loses a digit or two
    t.sameEnergy = 1e-12;          // only the order of a sum changes
    t.sameForce = 1e-10;
    t.invarianceEnergy = 1e-11;    // a rotation or translation changes every pair's rounding
    t.invarianceForce = 1e-9;
    // The C1 kernels (quartic*) need the second-order stencil with a 1e-6 nm step, whose
    // round-off (1e-16 E / 1e-6) is ~1e-9 of max |F|; 1e-6 leaves room for the curvature of
    // the C1 pieces within the stencil.
    t.finiteDifference = 1e-6;
    t.fdStep = 1e-4;             // fourth order: truncation ~1e-12 of max |F|
    t.fdStepC1 = 1e-6;
    t.fdParameterStep = 1e-5;
    t.virialFiniteDifference = 1e-7;  // fourth-order stencil, step 1e-4: ~1e-9 truncation
    t.netForce = 1e-10;
    t.momentum = 1e-10;
    // LAMMPS' own double round-off in its spline coefficients (we evaluate the same splines).
    t.lammpsEnergy = 1e-10;
    t.lammpsForce = 1e-8;
    // 1e-10 eV over the two 4x4x4-cell totals of Cu_u3 (1809 eV): the codes' round-off.
    t.formationEnergy = 5.5e-14;
    if (platformName == "Reference")
        return t;
    std::string precision = precisionOf(platformName);
    if (precision == "double") {
        // The CPU kernel may read f and phi from interpolation tables built to 1e-10 of the
        // functions' local magnitude (measured: energies within 1e-12, forces within 1.3e-10 of
        // max |F| of Reference): 1e-11 / 1e-9 against many-term computations, still orders of
        // magnitude below what a wrong term, image or weight gives (1e-7 and more).  The rest as
        // Reference: the tables keep its forces the exact gradient of its energy to round-off.
        t.energy = 1e-11;
        t.force = 1e-9;
        if (platformName == "OpenCL" || platformName == "CUDA") {
            // The GPU kernel evaluates every function exactly, but sums in 64-bit fixed point
            // (order-independent): rho_i in units of 2^-40, forces, virials and per-particle
            // pair energies in OpenMM's 2^-32, each rounded once per atom and tile (32x32
            // pairs).  Measured on PoCL:
            //  - net force: the roundings do not cancel: ~1e-9 absolute (1.6e-9 at max |F| 1.6,
            //    2.3e-9 at 23) instead of Reference's ~1e-15: 1e-8 of max |F|;
            //  - momentum: that net force, every step: 2.7e-9 over 5000 steps: 1e-8;
            //  - energies: rho's rounding moves E by ~N |F'| 1e-12 (the SPH release system,
            //    E = 1.1e6 kJ/mol: 1.0e-11 relative): 1e-10;
            //  - one particle's energy: its pair energies in 2^-32 units, one rounding per
            //    tile: ~1e-9 absolute: 1e-8 kJ/mol; and their sum against the total energy
            //    (sameEnergy): ~N 1e-10 kJ/mol off (measured 4e-10 relative at E = -25.7): 1e-9.
            //  - forces against a hand sum: their 2^-32 rounding is absolute, ~1e-10 per atom and
            //    tile, against pair forces down to 0.036 in TestSmoothingKernels (measured 9.8e-11
            //    there, 2.7e-9 of it): 1e-8.
            t.energy = t.handEnergy = 1e-10;
            //  - a rotated or moved system is sorted into other blocks (a new neighbour list),
            //    so rho's roundings differ as between any two systems: as energies, 1e-10
            //    (measured 1.4e-11 relative on TestInvariances' rotation).
            t.invarianceEnergy = 1e-10;
            t.sameEnergy = 1e-9;
            t.handForce = 1e-8;
            //  - forces that must cancel (a perfect lattice) or agree between two evaluations:
            //    one unit of the sum is 2.3e-10, and per-tile roundings add a few: 1e-9.
            t.sameForce = 1e-9;
            t.netForce = 1e-8;
            t.momentum = 1e-8;
            t.handParticleEnergy = 1e-8;
            //  - a vacancy formation energy against LAMMPS': the two totals' fixed-point rho
            //    (measured 3.8e-9 eV unrelaxed, 1.5e-8 eV relaxed, of 1809 eV: 2.1e-12 and
            //    8.3e-12): 1e-11.
            t.formationEnergy = 1e-11;
        }
        return t;
    }
    // Single and mixed precision (GPU): positions and forces in float, energies accumulated in
    // double (mixed) or float (single).  Starting values as OpenMM's own single-precision tests
    // use them (1e-5 relative energies, 1e-4..1e-3 forces); the GPU kernel's tests state what
    // they measure.  Finite differences of a float energy need steps of ~1e-3 nm.
    if (precision != "mixed" && precision != "single")
        throw OpenMM::OpenMMException("tolerances: unknown precision '" + precision + "' of platform " + platformName);
    double forceTol = precision == "mixed" ? 1e-4 : 1e-3;
    t.energy = t.handEnergy = t.sameEnergy = t.invarianceEnergy = t.lammpsEnergy = 1e-5;
    // Energies against an independent sum: each float pair term carries ~1e-7, and F(rho) of
    // mixed sign cancels in the total (measured on PoCL: 3.2e-5 on TestPeriodic's 172
    // particles, E = -2.18 of terms ~1): 1e-4.
    t.energy = t.handEnergy = 1e-4;
    t.handParticleEnergy = 1e-4;
    t.energyDifference = 1e-4;
    t.force = t.handForce = t.sameForce = t.invarianceForce = t.netForce = forceTol;
    t.finiteDifference = t.virialFiniteDifference = 1e-3;
    // Single precision sums the energy in float as well: a central difference of it with step
    // d carries ~1e-7 E / d (TestParameters' dE/ds, E ~ 10, d = 5e-5: 1.9e-3 measured).
    if (precision == "single")
        t.finiteDifference = 1e-2;
    // Their steps: a float energy's round-off (~1e-7 of the terms that move, over the step)
    // shrinks as 1/h, the truncation grows as h^4 (fourth order) or h^2 (second order, and a
    // kink of a C1 function inside the stencil).  Measured on PoCL, TestFiniteDifferences'
    // worst error of max |F|, mixed / single:
    //   fourth order:  h = 2.5e-4 nm: 5.7e-4 / 2.5e-3;  1e-3: 8.7e-5 / 6.8e-4;  4e-3: 3.7e-5 / 2.4e-4
    //   second order:  h = 2.5e-4 nm: 3.5e-4 / 2.1e-3;  1e-3: 1.7e-4 / 5.0e-4;  4e-3: 7.2e-4 / 7.4e-4
    // so 4e-3 nm (round-off still the larger part) and 1e-3 nm (the two balance).  A global
    // parameter (~0.2..0.7) with step 1e-3: dE/dp within 3.8e-5 / 1.1e-4 relative.
    t.fdStep = 4e-3;
    t.fdStepC1 = 1e-3;
    t.fdParameterStep = 1e-3;
    // Positions in float: a translation by ~100 nm moves every coordinate's rounding to
    // ~1e-5 nm (measured 1.4e-5 relative on TestInvariances' energy).
    t.invarianceEnergy = 1e-4;
    t.momentum = 1e-4;
    // Float pair terms give ~4e-6 of the largest force: 1.0e-4 eV/Angstrom in
    // TestEAMLammpsBeyondTable's compressed crystal (|F| up to 25): 1e-3.
    t.lammpsForce = 1e-3;
    // A vacancy formation energy: float pair terms (and, single, a float sum of the ~900 eV
    // totals) and the minimizer stopping elsewhere on float forces.  Measured against LAMMPS,
    // unrelaxed / relaxed, of the 1809 eV of the two totals: mixed 6.8e-6 / 2.9e-5 eV (3.8e-9 /
    // 1.6e-8), single 9.8e-5 / 1.4e-3 eV (5.4e-8 / 7.6e-7): 5e-8 and 3e-6.
    t.formationEnergy = precision == "mixed" ? 5e-8 : 3e-6;
    return t;
}

} // namespace DensityTest

#endif
