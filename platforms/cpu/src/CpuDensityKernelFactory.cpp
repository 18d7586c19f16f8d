/* Plugin entry points of OpenMMDensityCPU: registers the CPU kernel. */

#include "CpuDensityKernelFactory.h"
#include "CpuCalcCustomDensityForceKernel.h"
#include "CpuPlatform.h"
#include "internal/DensityKernelRegistry.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/windowsExport.h"
#include <string>

using namespace DensityPlugin;
using namespace OpenMM;

namespace {

bool platformRegistered(const std::string& name) {
    for (int i = 0; i < Platform::getNumPlatforms(); i++)
        if (Platform::getPlatform(i).getName() == name)
            return true;
    return false;
}

KernelFactory* makeCpuFactory() {
    return new CpuDensityKernelFactory();
}

} // namespace

extern "C" OPENMM_EXPORT void registerPlatforms() {
    // A program that loads only our plugin folder (our tests, or C++ code that never loads
    // OpenMM's own plugins) still gets the CPU platform: this library links libOpenMMCPU, so
    // register its platform if nobody has.  Should OpenMM's plugins be loaded after ours, a
    // second "CPU" platform appears; it gets our kernel too (internal/DensityKernelRegistry.h),
    // and Platform::getPlatformByName returns the first.
    if (!platformRegistered("CPU") && CpuPlatform::isProcessorSupported())
        Platform::registerPlatform(new CpuPlatform());
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    // Every "CPU" platform, present now or registered later, runs this kernel rather than
    // the Reference plugin's fallback, whichever of the two plugins loads first.
    registerDensityKernelFactory("CPU", DensityKernelNative, makeCpuFactory);
}

KernelImpl* CpuDensityKernelFactory::createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const {
    if (name == CalcCustomDensityForceKernel::Name())
        return new CpuCalcCustomDensityForceKernel(name, platform, context);
    throw OpenMMException("CpuDensityKernelFactory: no kernel called '" + name + "'");
}
