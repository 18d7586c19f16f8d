/* Plugin entry points of OpenMMDensityOpenCL: the common kernel on OpenMM's OpenCL platform. */

#include "CommonCalcCustomDensityForceKernel.h"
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

} // namespace

extern "C" OPENMM_EXPORT void registerPlatforms() {
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // The OpenCL platform is registered by OpenMM's own plugin (loaded first); where it is
    // absent (no OpenCL runtime) there is nothing to register with.
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        if (platform.getName() == "OpenCL")
            platform.registerKernelFactory(CalcCustomDensityForceKernel::Name(), new OpenCLDensityKernelFactory());
    }
}

/**
 * Diagnostics for tests and benchmarks (find it with dlsym): "key=value" lines about the
 * evaluation that ran last in this process, see CommonCalcCustomDensityForceKernel::describeLastKernel.
 */
extern "C" OPENMM_EXPORT const char* openmmDensityOpenCLLastKernelInfo() {
    static std::string text;
    text = CommonCalcCustomDensityForceKernel::describeLastKernel();
    return text.c_str();
}
