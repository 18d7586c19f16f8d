/* Fuzz target: an EAM potential file through the readers (funcfl, setfl, Finnis-Sinclair: the
 * input's first byte picks the format) and, if it loads, createForce() and one evaluation of a
 * small crystal of its first element on the Reference and CPU platforms.
 *
 * The CPU kernel builds its tables (DensityTables: the grid search and the error bounds) for
 * one input in 64, chosen by a hash of the input (not by its size, which most mutations keep,
 * and the choice with it), and evaluates every pair exactly for the others: on the rough
 * tables that mutation makes, the grid search can try every grid up to its largest
 * before giving up (tens of milliseconds to seconds under the sanitizers, against about a
 * millisecond for the rest of an input), and this target's job is the files through the
 * readers and createForce (issue 12), 10^6 inputs and more; the tables' own adversarial
 * inputs are tests/TestCpuAdversarial.cpp and tests/TestCpuTables.cpp. */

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
    // The readers take a path: the input goes to a file, in memory (/dev/shm) where there is
    // one (rewriting a file on a disk each input took a sixth of the run's time).
    static std::string path = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + "/openmmdensity-fuzz-eam-" +
                              std::to_string(getpid());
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
    unsigned hash = 2166136261u;  // FNV-1a
    for (size_t i = 0; i < size; i++)
        hash = (hash ^ data[i]) * 16777619u;
    DensityFuzz::evaluateEverywhere(system, positions, hash % 64 == 0);  // tables for one input in 64 (see above)
    return 0;
}
