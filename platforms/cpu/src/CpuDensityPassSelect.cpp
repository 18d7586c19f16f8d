/* Choosing the instruction set of the CPU kernel's pair loops at run time. */

#include "CpuDensityPasses.h"
#include <cstdlib>
#include <string>

namespace DensityPlugin {
namespace CpuDensity {

PassFunctions selectPassFunctions() {
#ifdef OPENMM_DENSITY_CPU_X86_VARIANTS
    __builtin_cpu_init();
    bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    bool avx512 = avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                  __builtin_cpu_supports("avx512dq");
    const char* requested = std::getenv("OPENMM_DENSITY_CPU_ISA");
    std::string choice = (requested != NULL ? requested : "");
    if (choice == "generic")
        return passFunctionsGeneric();
    if (choice == "avx2" && avx2)
        return passFunctionsAvx2();
    if (choice == "avx512" && avx512)
        return passFunctionsAvx512();
    if (choice == "avx512-auto" && avx512)
        return passFunctionsAvx512Auto();
    if (avx512)
        return passFunctionsAvx512();
    if (avx2)
        return passFunctionsAvx2();
#endif
    return passFunctionsGeneric();
}

} // namespace CpuDensity
} // namespace DensityPlugin
