/* Plugin entry points of OpenMMDensityCPU: registers the CPU kernel, and a diagnostic query. */

#include "CpuDensityKernelFactory.h"
#include "CpuCalcCustomDensityForceKernel.h"
#include "CpuPlatform.h"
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

} // namespace

extern "C" OPENMM_EXPORT void registerPlatforms() {
    // A program that loads only our plugin folder (our tests, or C++ code that never loads
    // OpenMM's own plugins) still gets the CPU platform: this library links libOpenMMCPU, so
    // register its platform if nobody has.  (Load OpenMM's plugins first, as usual, to avoid a
    // second "CPU" entry; Platform::getPlatformByName returns the first, which has our kernel.)
    if (!platformRegistered("CPU") && CpuPlatform::isProcessorSupported())
        Platform::registerPlatform(new CpuPlatform());
}

extern "C" OPENMM_EXPORT void registerKernelFactories() {
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        if (platform.getName() == "CPU")
            platform.registerKernelFactory(CalcCustomDensityForceKernel::Name(), new CpuDensityKernelFactory());
    }
}

KernelImpl* CpuDensityKernelFactory::createKernelImpl(std::string name, const Platform& platform, ContextImpl& context) const {
    if (name == CalcCustomDensityForceKernel::Name())
        return new CpuCalcCustomDensityForceKernel(name, platform, context);
    throw OpenMMException("CpuDensityKernelFactory: no kernel called '" + name + "'");
}

/**
 * Diagnostics for tests and benchmarks (find it with dlsym; plugins are loaded RTLD_GLOBAL):
 * "key=value" lines about the CPU kernel that executed last in this process - isa, threads,
 * particles, tabulated (1/0), listBuilds, tableBuilds, memoryBytes, tables (a description),
 * listEntries, listPadding, listSegments and, when tabulated, intervals, rlo, errorRatio,
 * exactIntervals.  The text stays valid until the same thread calls again (one buffer per
 * thread: two threads asking at once each get their own text).
 */
extern "C" OPENMM_EXPORT const char* openmmDensityCpuLastKernelInfo() {
    static thread_local std::string text;
    text = CpuCalcCustomDensityForceKernel::describeLastKernel();
    return text.c_str();
}
