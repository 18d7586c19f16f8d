#ifndef OPENMM_COMMON_DENSITY_KERNEL_SOURCES_H_
#define OPENMM_COMMON_DENSITY_KERNEL_SOURCES_H_

/* The device sources of the CustomDensityForce common kernel (src/kernels/*.cc), encoded
 * into the library at build time by EncodeKernelSources.cmake. */

#include <string>

namespace DensityPlugin {

class CommonDensityKernelSources {
public:
    static const std::string densityCommon;
    static const std::string densityBlocks;
    static const std::string densityPairs;
    static const std::string densityPass;
    static const std::string densityEmbedding;
    static const std::string densityTilesSerial;
};

} // namespace DensityPlugin

#endif
