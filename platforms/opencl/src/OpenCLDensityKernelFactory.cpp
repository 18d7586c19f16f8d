/* Plugin entry points of OpenMMDensityOpenCL: the common kernel on OpenMM's OpenCL platform. */

#include "CommonCalcCustomDensityForceKernel.h"
#include "internal/DensityKernelRegistry.h"
#include "OpenCLContext.h"
#include "OpenCLPlatform.h"
#include "openmm/KernelFactory.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/ContextImpl.h"
#include "openmm/internal/windowsExport.h"

using namespace DensityPlugin;
using namespace OpenMM;

namespace {

/** Creates the common kernel on the Context's OpenCL context. */
class OpenCLDensityKernelFactory : public KernelFactory {
public:
    KernelImpl* createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const override {
        OpenCLPlatform::PlatformData& data = *static_cast<OpenCLPlatform::PlatformData*>(context.getPlatformData());
        if (name == CalcCustomDensityForceKernel::Name())
            return new CommonCalcCustomDensityForceKernel(name, platform, *data.contexts[0], context.getSystem());
        throw OpenMMException("OpenCLDensityKernelFactory: no kernel called '" + name + "'");
    }
};

KernelFactory* makeOpenCLFactory() {
    return new OpenCLDensityKernelFactory();
}

} // namespace

extern "C" OPENMM_EXPORT void registerPlatforms() {
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // OpenMM's OpenCL plugin registers the platform (where a runtime is present), before or
    // after ours loads: the registry gives the platform this kernel either way.
    registerDensityKernelFactory("OpenCL", DensityKernelNative, makeOpenCLFactory);
}
