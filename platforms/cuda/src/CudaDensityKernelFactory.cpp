/* Plugin entry points of OpenMMDensityCUDA: the common kernel on OpenMM's CUDA platform. */

#include "CommonCalcCustomDensityForceKernel.h"
#include "internal/DensityKernelRegistry.h"
#include "CudaContext.h"
#include "CudaPlatform.h"
#include "openmm/KernelFactory.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/ContextImpl.h"
#include "openmm/internal/windowsExport.h"

using namespace DensityPlugin;
using namespace OpenMM;

namespace {

/** Creates the common kernel on the Context's CUDA context. */
class CudaDensityKernelFactory : public KernelFactory {
public:
    KernelImpl* createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const override {
        CudaPlatform::PlatformData& data = *static_cast<CudaPlatform::PlatformData*>(context.getPlatformData());
        if (name == CalcCustomDensityForceKernel::Name())
            return new CommonCalcCustomDensityForceKernel(name, platform, *data.contexts[0], context.getSystem());
        throw OpenMMException("CudaDensityKernelFactory: no kernel called '" + name + "'");
    }
};

KernelFactory* makeCudaFactory() {
    return new CudaDensityKernelFactory();
}

} // namespace

extern "C" OPENMM_EXPORT void registerPlatforms() {
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // OpenMM's CUDA plugin registers the platform (where a runtime is present), before or
    // after ours loads: the registry gives the platform this kernel either way.
    registerDensityKernelFactory("CUDA", DensityKernelNative, makeCudaFactory);
}
