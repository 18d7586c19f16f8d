/* The kernel a platform runs does not depend on the order in which plugins are loaded.
 *
 * Run without arguments, this test runs itself once per load order below, each in a fresh
 * process (plugins cannot be unloaded).  Each run loads OpenMM's plugins and ours in its
 * order, then creates a Context holding a CustomDensityForce on every Reference and CPU
 * platform that is registered (ours-first gives two "CPU" platforms: ours and then OpenMM's
 * own), and checks through CustomDensityForce::getKernelDiagnostics which kernel runs there:
 * "reference" on Reference, "cpu" on every CPU platform where our CPU plugin is loaded,
 * "reference" (the fallback) on CPU where only the Reference plugin is.  The energies must
 * agree across platforms, and every OpenCL or CUDA platform must offer our kernel where our
 * plugin for it was built, even when OpenMM registered the platform after our plugin loaded. */

#include "CustomDensityForce.h"
#include "CustomDensityKernels.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {

const string PluginDir = OPENMM_DENSITY_PLUGIN_DIR;

bool fileExists(const string& path) {
    return std::ifstream(path).good();
}

string pluginFile(const string& platform) {
    return PluginDir + "/libOpenMMDensity" + platform + ".so";
}

/** Load the plugins as one order names them; false for an unknown order. */
bool loadInOrder(const string& order) {
    const string openmm = Platform::getDefaultPluginsDirectory();
    if (order == "openmm-then-ours") {
        Platform::loadPluginsFromDirectory(openmm);
        Platform::loadPluginsFromDirectory(PluginDir);
    }
    else if (order == "ours-then-openmm") {
        Platform::loadPluginsFromDirectory(PluginDir);
        Platform::loadPluginsFromDirectory(openmm);
    }
    else if (order == "cpu-plugin-then-reference-plugin") {
        Platform::loadPluginsFromDirectory(openmm);
        Platform::loadPluginLibrary(pluginFile("CPU"));
        Platform::loadPluginLibrary(pluginFile("Reference"));
    }
    else if (order == "reference-plugin-then-cpu-plugin") {
        Platform::loadPluginsFromDirectory(openmm);
        Platform::loadPluginLibrary(pluginFile("Reference"));
        Platform::loadPluginLibrary(pluginFile("CPU"));
    }
    else if (order == "reference-plugin-only") {
        Platform::loadPluginsFromDirectory(openmm);
        Platform::loadPluginLibrary(pluginFile("Reference"));
    }
    else
        return false;
    for (const string& failure : Platform::getPluginLoadFailures())
        std::cout << "  plugin load failure: " << failure << std::endl;
    return true;
}

/** Three particles of one type with a cutoff: small, but every pass has pairs. */
System* makeSystem(CustomDensityForce*& force) {
    System* system = new System();
    force = new CustomDensityForce();
    force->setEmbeddingFunction("-sqrt(rho)");
    force->setDensityFunction("exp(-2*r)");
    force->setPairFunction("0.1*(r-1.2)^2");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(2.0);
    for (int i = 0; i < 3; i++) {
        system->addParticle(1.0);
        force->addParticle(0, 1.0 + 0.5 * i);
    }
    system->addForce(force);
    return system;
}

/** Run one load order in this process; returns the number of failed checks. */
int runOrder(const string& order) {
    std::cout << "load order " << order << ":" << std::endl;
    if (!loadInOrder(order)) {
        std::cout << "  unknown load order" << std::endl;
        return 1;
    }
    bool haveCpuPlugin = order != "reference-plugin-only" && fileExists(pluginFile("CPU"));
    std::map<string, string> expectedKernel = {{"Reference", "reference"}, {"CPU", haveCpuPlugin ? "cpu" : "reference"}};
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(1.1, 0, 0), Vec3(0.3, 0.9, 0.2)};
    int failures = 0;
    int contexts = 0;
    double referenceEnergy = 0;
    bool haveReferenceEnergy = false;
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        auto expected = expectedKernel.find(platform.getName());
        if (expected == expectedKernel.end())
            continue;
        CustomDensityForce* force;
        System* system = makeSystem(force);
        VerletIntegrator integrator(0.001);
        Context context(*system, integrator, platform);
        context.setPositions(positions);
        double energy = context.getState(State::Energy).getPotentialEnergy();
        std::map<string, string> diagnostics = force->getKernelDiagnostics(context);
        string kernel = diagnostics["kernel"];
        std::cout << "  platform " << i << " (" << platform.getName() << "): kernel " << kernel << ", energy " << energy
                  << std::endl;
        if (kernel != expected->second) {
            std::cout << "  FAILED: expected kernel " << expected->second << std::endl;
            failures++;
        }
        if (diagnostics["platform"] != platform.getName()) {
            std::cout << "  FAILED: diagnostics name platform " << diagnostics["platform"] << std::endl;
            failures++;
        }
        if (!haveReferenceEnergy) {
            referenceEnergy = energy;
            haveReferenceEnergy = true;
        }
        else if (DensityTest::relativeDifference(energy, referenceEnergy) > 1e-10) {
            std::cout << "  FAILED: energy differs from the first platform's " << referenceEnergy << std::endl;
            failures++;
        }
        contexts++;
        delete system;
    }
    if (contexts < 2) {
        std::cout << "  FAILED: expected Reference and CPU platforms, found " << contexts << std::endl;
        failures++;
    }
    // GPU platforms: their kernel is offered wherever our plugin for them was built (no
    // Context here: a GPU Context is slow to create and tested in the GPU tests).
    std::map<string, string> gpuPlugins = {{"OpenCL", "OpenCL"}, {"CUDA", "CUDA"}};
    for (int i = 0; i < Platform::getNumPlatforms(); i++) {
        Platform& platform = Platform::getPlatform(i);
        auto plugin = gpuPlugins.find(platform.getName());
        if (plugin == gpuPlugins.end() || order.find("ours") == string::npos || !fileExists(pluginFile(plugin->second)))
            continue;
        bool offered = platform.supportsKernels(vector<string>(1, CalcCustomDensityForceKernel::Name()));
        std::cout << "  platform " << i << " (" << platform.getName() << "): kernel " << (offered ? "offered" : "missing")
                  << std::endl;
        if (!offered) {
            std::cout << "  FAILED: our " << platform.getName() << " plugin is loaded but the platform lacks its kernel"
                      << std::endl;
            failures++;
        }
    }
    return failures;
}

} // namespace

int main(int argc, char* argv[]) {
    try {
        if (argc > 1)
            return runOrder(argv[1]) == 0 ? 0 : 1;
        const char* orders[] = {"openmm-then-ours", "ours-then-openmm", "cpu-plugin-then-reference-plugin",
                                "reference-plugin-then-cpu-plugin", "reference-plugin-only"};
        int failed = 0;
        for (const char* order : orders) {
            string command = string("\"") + argv[0] + "\" " + order;
            std::cout.flush();
            if (std::system(command.c_str()) != 0) {
                std::cout << "load order " << order << " FAILED" << std::endl;
                failed++;
            }
        }
        if (failed != 0) {
            std::cout << failed << " load orders failed" << std::endl;
            return 1;
        }
    }
    catch (const std::exception& e) {
        std::cout << "exception: " << e.what() << std::endl;
        return 1;
    }
    std::cout << "Done" << std::endl;
    return 0;
}
