/* Plugin entry points: registers the reference kernel (and the serialization proxy). */

#include "ReferenceDensityKernelFactory.h"
#include "ReferenceCalcCustomDensityForceKernel.h"
#include "CustomDensityForceProxy.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/windowsExport.h"

using namespace DensityPlugin;
using namespace OpenMM;

extern "C" OPENMM_EXPORT void registerPlatforms() {
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // Also registering the proxy here keeps libOpenMMDensity needed by this plugin, so a
    // process that only loads plugins can deserialize a System holding the force.
    registerCustomDensitySerializationProxies();
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        bool reference = (platform.getName() == "Reference");
        // The CPU platform keeps positions and forces in the reference platform's data, so it
        // can run this kernel too; it does unless our CPU plugin registers its own kernel
        // (which it does whether it is loaded before or after this one).
        bool cpuFallback = (platform.getName() == "CPU" &&
                            !platform.supportsKernels(std::vector<std::string>(1, CalcCustomDensityForceKernel::Name())));
        if (reference || cpuFallback)
            platform.registerKernelFactory(CalcCustomDensityForceKernel::Name(), new ReferenceDensityKernelFactory());
    }
}

KernelImpl* ReferenceDensityKernelFactory::createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const {
    if (name == CalcCustomDensityForceKernel::Name())
        return new ReferenceCalcCustomDensityForceKernel(name, platform);
    throw OpenMMException("ReferenceDensityKernelFactory: no kernel called '" + name + "'");
}
