/* Plugin entry points: registers the reference kernel (and the serialization proxy). */

#include "ReferenceDensityKernelFactory.h"
#include "ReferenceCalcCustomDensityForceKernel.h"
#include "CustomDensityForceProxy.h"
#include "internal/DensityKernelRegistry.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/windowsExport.h"

using namespace DensityPlugin;
using namespace OpenMM;

extern "C" OPENMM_EXPORT void registerPlatforms() {
}

namespace {

KernelFactory* makeReferenceFactory() {
    return new ReferenceDensityKernelFactory();
}

} // namespace

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // Also registering the proxy here keeps libOpenMMDensity needed by this plugin, so a
    // process that only loads plugins can deserialize a System holding the force.
    registerCustomDensitySerializationProxies();
    registerDensityKernelFactory("Reference", DensityKernelNative, makeReferenceFactory);
    // The CPU platform keeps positions and forces in the reference platform's data, so it can
    // run this kernel too: it does where our CPU plugin is not loaded (the registry gives a
    // platform its best kernel, whatever order the plugins load in).
    registerDensityKernelFactory("CPU", DensityKernelFallback, makeReferenceFactory);
}

KernelImpl* ReferenceDensityKernelFactory::createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const {
    if (name == CalcCustomDensityForceKernel::Name())
        return new ReferenceCalcCustomDensityForceKernel(name, platform);
    throw OpenMMException("ReferenceDensityKernelFactory: no kernel called '" + name + "'");
}
