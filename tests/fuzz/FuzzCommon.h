#ifndef OPENMM_DENSITY_FUZZ_COMMON_H_
#define OPENMM_DENSITY_FUZZ_COMMON_H_

/* Shared by the fuzz targets: plugin loading, and one energy evaluation of a System on the
 * Reference and CPU platforms.  An OpenMMException is the expected answer to bad input;
 * anything else (a crash, a sanitizer report, a hang, another exception) is a finding. */

#include "openmm/Context.h"
#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace DensityFuzz {

inline void loadPlugins() {
    static bool loaded = false;
    if (loaded)
        return;
    OpenMM::Platform::loadPluginsFromDirectory(OpenMM::Platform::getDefaultPluginsDirectory());
    OpenMM::Platform::loadPluginsFromDirectory(OPENMM_DENSITY_PLUGIN_DIR);
    loaded = true;
}

/** Evaluate the energy and forces of system at positions on Reference and CPU (one thread);
 * OpenMMExceptions are swallowed (the answer to bad input), everything else propagates. */
inline void evaluateEverywhere(const OpenMM::System& system, const std::vector<OpenMM::Vec3>& positions, bool tables = true) {
    // Building the CPU kernel's tables costs far more than an evaluation: an input may skip them
    // (every pair exact), so that the run tries many more inputs.
    setenv("OPENMM_DENSITY_CPU_TABLES", tables ? "1" : "0", 1);
    for (const char* name : {"Reference", "CPU"}) {
        try {
            OpenMM::Platform& platform = OpenMM::Platform::getPlatformByName(name);
            std::map<std::string, std::string> properties;
            if (std::string(name) == "CPU")
                properties["Threads"] = "1";
            OpenMM::VerletIntegrator integrator(0.001);
            OpenMM::Context context(system, integrator, platform, properties);
            context.setPositions(positions);
            context.getState(OpenMM::State::Energy | OpenMM::State::Forces);
        }
        catch (const OpenMM::OpenMMException&) {
        }
    }
}

} // namespace DensityFuzz

#endif
