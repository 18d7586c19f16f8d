#ifndef OPENMM_CUSTOM_DENSITY_FORCE_IMPL_H_
#define OPENMM_CUSTOM_DENSITY_FORCE_IMPL_H_

/* Context-side logic of CustomDensityForce: validation and kernel dispatch. */

#include "CustomDensityForce.h"
#include "openmm/Kernel.h"
#include "openmm/internal/ForceImpl.h"
#include <map>
#include <string>
#include <vector>

namespace DensityPlugin {

class OPENMM_EXPORT_DENSITY CustomDensityForceImpl : public OpenMM::ForceImpl {
public:
    explicit CustomDensityForceImpl(const CustomDensityForce& owner);
    ~CustomDensityForceImpl();
    void initialize(OpenMM::ContextImpl& context) override;
    const CustomDensityForce& getOwner() const override {
        return owner;
    }
    void updateContextState(OpenMM::ContextImpl& context, bool& forcesInvalid) override {
    }
    double calcForcesAndEnergy(OpenMM::ContextImpl& context, bool includeForces, bool includeEnergy, int groups) override;
    std::map<std::string, double> getDefaultParameters() override;
    std::vector<std::string> getKernelNames() override;
    std::vector<double> getDensities(OpenMM::ContextImpl& context);
    std::vector<std::vector<double> > getParticleVirials(OpenMM::ContextImpl& context);
    std::vector<double> getParticleEnergies(OpenMM::ContextImpl& context);
    std::map<std::string, std::string> getKernelDiagnostics(OpenMM::ContextImpl& context);
    long long getNumTableEvaluationsOutOfRange();
    void resetTableEvaluationsOutOfRange();
    void updateParametersInContext(OpenMM::ContextImpl& context);
private:
    const CustomDensityForce& owner;
    OpenMM::Kernel kernel;
};

} // namespace DensityPlugin

#endif
