#ifndef OPENMM_CUSTOM_DENSITY_KERNELS_H_
#define OPENMM_CUSTOM_DENSITY_KERNELS_H_

/* Abstract kernel through which CustomDensityForceImpl drives a platform. */

#include "CustomDensityForce.h"
#include "internal/TableRangeCounts.h"
#include "openmm/KernelImpl.h"
#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/System.h"
#include "openmm/internal/ContextImpl.h"
#include <map>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Computes the energy and forces of a CustomDensityForce.  Every implementation keeps
 * the two passes of the method: pass 1 sums rho_i over neighbour pairs and evaluates
 * F(rho_i) and F'(rho_i); pass 2 visits the same pairs for forces and the pair energy.
 */
class CalcCustomDensityForceKernel : public OpenMM::KernelImpl {
public:
    static std::string Name() {
        return "CalcCustomDensityForce";
    }
    CalcCustomDensityForceKernel(std::string name, const OpenMM::Platform& platform) : OpenMM::KernelImpl(name, platform) {
    }
    /** Prepare to compute the force (expressions, particle data, neighbour search). */
    virtual void initialize(const OpenMM::System& system, const CustomDensityForce& force) = 0;
    /** Add this force's forces to the context and return its energy. */
    virtual double execute(OpenMM::ContextImpl& context, bool includeForces, bool includeEnergy) = 0;
    /** Copy changed particle parameters from the force. */
    virtual void copyParametersToContext(OpenMM::ContextImpl& context, const CustomDensityForce& force) = 0;
    /** Compute rho_i of every particle for the current positions. */
    virtual void getDensities(OpenMM::ContextImpl& context, std::vector<double>& densities) = 0;
    /** Compute each particle's virial tensor (xx, yy, zz, xy, xz, yz) for the current positions. */
    virtual void getParticleVirials(OpenMM::ContextImpl& context, std::vector<std::vector<double> >& virials) = 0;
    /** Compute each particle's share F(rho_i) + 1/2 sum_j phi_ij of the energy. */
    virtual void getParticleEnergies(OpenMM::ContextImpl& context, std::vector<double>& energies) {
        throw OpenMM::OpenMMException("CustomDensityForce: per-particle energies are not available on platform " + getPlatform().getName());
    }
    /** Describe how this kernel evaluates the force ("key" -> "value"; see
     * CustomDensityForce::getKernelDiagnostics).  The caller adds "platform". */
    virtual void getDiagnostics(OpenMM::ContextImpl& context, std::map<std::string, std::string>& diagnostics) {
    }
    /** This kernel's (its Context's) count of table evaluations outside their range: every
     * kernel records into it the evaluations it makes (host kernels through
     * DensityExpressions, device kernels by handing over their device counts). */
    TableRangeCounts& getTableRangeCounts() {
        return tableRangeCounts;
    }

private:
    TableRangeCounts tableRangeCounts;
};

} // namespace DensityPlugin

#endif
