#ifndef OPENMM_REFERENCE_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_
#define OPENMM_REFERENCE_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_

/* The reference (double precision, single thread) CustomDensityForce kernel. */

#include "CustomDensityKernels.h"
#include "internal/DensityExpressions.h"
#include "internal/NeighborSearch.h"
#include <memory>
#include <vector>

namespace DensityPlugin {

/**
 * Straightforward two-pass evaluation: a cell list gives the pairs within the cutoff;
 * pass 1 sums rho_i over them and evaluates F(rho_i), F'(rho_i); pass 2 visits the same
 * pairs for forces, the pair energy and (optionally) per-particle virials.  The terms of a
 * pair and the parameter derivatives are the shared ones of internal/DensityPhysics.h.
 */
class ReferenceCalcCustomDensityForceKernel : public CalcCustomDensityForceKernel {
public:
    ReferenceCalcCustomDensityForceKernel(std::string name, const OpenMM::Platform& platform)
        : CalcCustomDensityForceKernel(name, platform) {
    }
    void initialize(const OpenMM::System& system, const CustomDensityForce& force) override;
    double execute(OpenMM::ContextImpl& context, bool includeForces, bool includeEnergy) override;
    void copyParametersToContext(OpenMM::ContextImpl& context, const CustomDensityForce& force) override;
    void getDensities(OpenMM::ContextImpl& context, std::vector<double>& densities) override;
    void getParticleVirials(OpenMM::ContextImpl& context, std::vector<std::vector<double> >& virials) override;
    void getParticleEnergies(OpenMM::ContextImpl& context, std::vector<double>& energies) override;
    void getDiagnostics(OpenMM::ContextImpl& context, std::map<std::string, std::string>& diagnostics) override;
private:
    /** Neighbour pairs, then pass 1: rho, F and F' of every particle; returns sum_i F. */
    double computeDensities(OpenMM::ContextImpl& context);
    /** Pass 2: forces, pair energy, virials; returns the pair energy. */
    double computePairTerms(std::vector<OpenMM::Vec3>* forces, std::vector<std::vector<double> >* virials);
    /** Energy derivatives with respect to the requested global parameters. */
    void computeParameterDerivatives(OpenMM::ContextImpl& context);
    std::unique_ptr<DensityExpressions> expressions;
    CustomDensityForce::NonbondedMethod method;
    double cutoff;
    bool includeSelf;
    std::vector<NeighborPair> pairs;
    std::vector<double> rho, dFdrho, embeddingEnergy;  // embeddingEnergy: F(rho_i) of the last pass 1
};

} // namespace DensityPlugin

#endif
