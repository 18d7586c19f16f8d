/* Fuzz target: an EAM potential file through the readers (funcfl, setfl, Finnis-Sinclair: the
 * input's first byte picks the format) and, if it loads, createForce() and one evaluation of a
 * small crystal of its first element on the Reference and CPU platforms. */

#include "FuzzCommon.h"
#include "EAMPotential.h"
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <unistd.h>

using namespace DensityPlugin;
using namespace OpenMM;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1 || size > 200000)
        return 0;
    DensityFuzz::loadPlugins();
    const EAMPotential::Format formats[3] = {EAMPotential::Funcfl, EAMPotential::Setfl, EAMPotential::FinnisSinclair};
    EAMPotential::Format format = formats[data[0] % 3];
    static std::string path = "/tmp/openmmdensity-fuzz-eam-" + std::to_string(getpid());
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), size - 1);
    }
    std::unique_ptr<CustomDensityForce> force;
    double cutoff = 0;
    std::vector<std::string> elements;
    try {
        EAMPotential potential;
        potential.load(path, format);
        if (potential.getNumElements() < 1)
            return 0;
        cutoff = potential.getCutoff();
        elements.assign(8, potential.getElements()[0]);
        force.reset(potential.createForce(elements, data[0] % 2 == 0, CustomDensityForce::CutoffNonPeriodic));
    }
    catch (const OpenMMException&) {
        return 0;
    }
    if (!(cutoff > 0 && cutoff < 10))
        return 0;
    System system;
    std::vector<Vec3> positions;
    for (int i = 0; i < 8; i++) {
        system.addParticle(63.5);
        positions.push_back(Vec3(0.18 * (i % 2), 0.18 * ((i / 2) % 2), 0.18 * (i / 4)) + Vec3(0.01 * i, 0, 0));
    }
    system.addForce(force.release());
    DensityFuzz::evaluateEverywhere(system, positions, size % 8 == 0);  // tables for one input in 8
    return 0;
}
