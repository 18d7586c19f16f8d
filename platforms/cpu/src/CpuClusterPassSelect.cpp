/* The cluster-pair loops of the instruction set the half list's loops use. */

#include "CpuClusterPasses.h"
#include <string>

namespace DensityPlugin {
namespace CpuDensity {

ClusterFunctions selectClusterFunctions(const char* passesName) {
    // selectPassFunctions() has already checked what the processor supports (and honoured
    // OPENMM_DENSITY_CPU_ISA): follow its choice.
    const std::string name = (passesName != nullptr ? passesName : "");
#ifdef OPENMM_DENSITY_CPU_X86_VARIANTS
    if (name.compare(0, 6, "avx512") == 0)
        return clusterFunctionsAvx512();
    if (name == "avx2")
        return clusterFunctionsAvx2();
#endif
    return clusterFunctionsGeneric();
}

} // namespace CpuDensity
} // namespace DensityPlugin
