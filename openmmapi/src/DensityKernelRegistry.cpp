/* Which of our kernels serves which platform (see internal/DensityKernelRegistry.h). */

#include "internal/DensityKernelRegistry.h"
#include "CustomDensityKernels.h"
#include "openmm/KernelFactory.h"
#include "openmm/Platform.h"
#include <map>
#include <mutex>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;

namespace {

struct RecordedKernel {
    DensityKernelRank rank;
    DensityKernelFactoryMaker makeFactory;
};

/** The registry's state: what each platform name gets, and what each platform has from us. */
struct Registry {
    std::mutex lock;
    std::map<string, RecordedKernel> best;           // by platform name
    std::map<const Platform*, DensityKernelRank> given;  // what attach gave each platform
};

Registry& registry() {
    static Registry instance;  // lives as long as the Platforms it points at (never destroyed before exit)
    return instance;
}

void attachLocked(Registry& state) {
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        auto recorded = state.best.find(platform.getName());
        if (recorded == state.best.end())
            continue;
        auto given = state.given.find(&platform);
        if (given != state.given.end() && given->second >= recorded->second.rank)
            continue;
        platform.registerKernelFactory(CalcCustomDensityForceKernel::Name(), recorded->second.makeFactory());
        state.given[&platform] = recorded->second.rank;
    }
}

} // namespace

void DensityPlugin::registerDensityKernelFactory(const string& platformName, DensityKernelRank rank,
                                                 DensityKernelFactoryMaker makeFactory) {
    Registry& state = registry();
    std::lock_guard<std::mutex> guard(state.lock);
    auto recorded = state.best.find(platformName);
    // Equal ranks: the first recorded stays, so the result does not depend on which came last.
    if (recorded == state.best.end() || recorded->second.rank < rank)
        state.best[platformName] = RecordedKernel{rank, makeFactory};
    attachLocked(state);
}

void DensityPlugin::attachDensityKernelFactories() {
    Registry& state = registry();
    std::lock_guard<std::mutex> guard(state.lock);
    attachLocked(state);
}
