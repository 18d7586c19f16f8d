#ifndef OPENMM_DENSITY_EAM_FORCE_BUILDER_H_
#define OPENMM_DENSITY_EAM_FORCE_BUILDER_H_

/* openmm-density: a CustomDensityForce from EAM tables in LAMMPS' form.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMPotential.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/** What buildEAMForce needs besides the tables. */
struct EAMForceRequest {
    std::vector<std::string> elementNames;   // every element of the potential (for descriptions)
    std::vector<int> elementsInUse;          // sorted, distinct: the types that get functions
    std::vector<int> elementOfEachAtom;      // one particle each, of that type
    bool perPairDensity;                     // Finnis-Sinclair: a density table per ordered pair
    bool lammpsInterpolation;                // LammpsSplineFunction, else Continuous1DFunction
    CustomDensityForce::NonbondedMethod method;
};

/**
 * The force (the caller owns it): types are element indices; F_a(rho) = KJPerEV F_a(rho),
 * f_ab(r) = rho_ab(10 r), phi_ab(r) = KJPerEV [r phi]_ab(10 r) / (10 r); no self density;
 * the tables' cutoff.  With OpenMM's splines F is continued linearly past its table (OpenMM's
 * spline is zero there), as LAMMPS continues it.
 */
CustomDensityForce* buildEAMForce(const EAMPotential::Tables& tables, const EAMForceRequest& request);

} // namespace DensityPlugin

#endif
