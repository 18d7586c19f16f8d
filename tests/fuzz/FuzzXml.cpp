/* Fuzz target: the XML of a System holding a CustomDensityForce, deserialized by OpenMM's
 * XmlSerializer (our proxy reads the force) and, if it loads, evaluated on the Reference and
 * CPU platforms at fixed positions (Systems of at most 64 particles). */

#include "FuzzCommon.h"
#include "openmm/serialization/XmlSerializer.h"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>

using namespace OpenMM;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 20000)
        return 0;
    DensityFuzz::loadPlugins();
    std::unique_ptr<System> system;
    try {
        std::stringstream in(std::string(reinterpret_cast<const char*>(data), size));
        system.reset(XmlSerializer::deserialize<System>(in));
    }
    catch (const OpenMMException&) {
        return 0;
    }
    if (system == nullptr || system->getNumParticles() == 0 || system->getNumParticles() > 64)
        return 0;
    std::vector<Vec3> positions;
    for (int i = 0; i < system->getNumParticles(); i++)
        positions.push_back(Vec3(0.23 * (i % 4), 0.27 * ((i / 4) % 4), 0.29 * (i / 16)));
    DensityFuzz::evaluateEverywhere(*system, positions);
    return 0;
}
