#ifndef OPENMM_DENSITY_TEST_CPU_UTILITIES_H_
#define OPENMM_DENSITY_TEST_CPU_UTILITIES_H_

/* Helpers of the CPU-kernel tests (TestCpu*.cpp): the kernel's diagnostics, environment
 * settings that select its code paths, and comparisons of a CPU Context with a Reference one. */

#include "GBTestHelpers.h"
#include "openmm/Platform.h"
#include <cstdlib>
#include <dlfcn.h>
#include <map>
#include <sstream>
#include <string>

namespace CpuTest {

using namespace GBTest;
using OpenMM::Vec3;

/**
 * What the CPU kernel that executed last reports about itself (openmmDensityCpuLastKernelInfo
 * in libOpenMMDensityCPU): isa, threads, tabulated, listBuilds, intervals, rlo, ...
 */
inline std::map<std::string, std::string> lastKernelInfo() {
    // OpenMM loads plugins RTLD_LOCAL: look the function up in the library it loaded.
    std::string path = std::string(OPENMM_DENSITY_PLUGIN_DIR) + "/libOpenMMDensityCPU.so";
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
    if (handle == NULL)
        fail("the CPU plugin " + path + " is not loaded");
    typedef const char* (*InfoFunction)();
    InfoFunction info = (InfoFunction) dlsym(handle, "openmmDensityCpuLastKernelInfo");
    if (info == NULL)
        fail("openmmDensityCpuLastKernelInfo not found in " + path);
    std::map<std::string, std::string> values;
    std::istringstream lines(info());
    std::string line;
    while (std::getline(lines, line)) {
        size_t equals = line.find('=');
        if (equals != std::string::npos)
            values[line.substr(0, equals)] = line.substr(equals + 1);
    }
    dlclose(handle);
    return values;
}

inline double infoNumber(const std::map<std::string, std::string>& info, const std::string& key) {
    auto found = info.find(key);
    if (found == info.end())
        fail("the CPU kernel's diagnostics have no '" + key + "'");
    return std::atof(found->second.c_str());
}

/** Set an environment variable for the kernels created while this object lives. */
class ScopedEnvironment {
public:
    ScopedEnvironment(const std::string& name, const std::string& value) : name(name) {
        const char* old = std::getenv(name.c_str());
        hadValue = (old != NULL);
        if (hadValue)
            oldValue = old;
        setenv(name.c_str(), value.c_str(), 1);
    }
    ~ScopedEnvironment() {
        if (hadValue)
            setenv(name.c_str(), oldValue.c_str(), 1);
        else
            unsetenv(name.c_str());
    }
private:
    std::string name, oldValue;
    bool hadValue;
};

/** The instruction sets of the CPU kernel's pair loops that this processor runs. */
inline std::vector<std::string> supportedInstructionSets() {
    std::vector<std::string> sets = {"generic"};
#if defined(__x86_64__) || defined(_M_X64)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
        sets.push_back("avx2");
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq")) {
        sets.push_back("avx512");       // explicit AVX-512 loops (one type), else the compiler's
        sets.push_back("avx512-auto");  // the compiler's AVX-512 loops only
    }
#endif
    return sets;
}

/** A Context of a System holding a copy of force (from XML-free copying: the caller builds it). */
struct Run {
    OpenMM::System system;
    std::unique_ptr<OpenMM::VerletIntegrator> integrator;
    std::unique_ptr<OpenMM::Context> context;
    DensityPlugin::CustomDensityForce* force;
};

/**
 * A Context on platform for n particles of the given masses with a force made by make()
 * (called once per Context, so that the Reference and CPU Contexts get identical forces).
 */
template <class Make>
std::unique_ptr<Run> makeRun(Make make, const std::vector<Vec3>& positions, const Vec3* box, const std::string& platform,
                             const std::map<std::string, std::string>& properties = {}, double mass = 1.0,
                             double step = 0.001) {
    std::unique_ptr<Run> run(new Run());
    for (size_t i = 0; i < positions.size(); i++)
        run->system.addParticle(mass);
    if (box != NULL)
        run->system.setDefaultPeriodicBoxVectors(box[0], box[1], box[2]);
    run->force = make();
    run->system.addForce(run->force);
    run->integrator.reset(new OpenMM::VerletIntegrator(step));
    run->context.reset(new OpenMM::Context(run->system, *run->integrator, OpenMM::Platform::getPlatformByName(platform), properties));
    run->context->setPositions(positions);
    return run;
}

/** Everything the kernels compute for the current state of a Context. */
struct Results {
    double energy;
    std::vector<Vec3> forces;
    std::vector<double> densities;
    std::vector<std::vector<double> > virials;
    std::map<std::string, double> derivatives;
};

inline Results results(Run& run, bool virials = true) {
    Results r;
    OpenMM::State state = run.context->getState(OpenMM::State::Energy | OpenMM::State::Forces | OpenMM::State::ParameterDerivatives);
    r.energy = state.getPotentialEnergy();
    r.forces = state.getForces();
    r.derivatives = state.getEnergyParameterDerivatives();
    r.densities = run.force->getDensities(*run.context);
    if (virials)
        r.virials = run.force->getParticleVirials(*run.context);
    return r;
}

/** Compare CPU results with Reference ones: energy and densities to energyTol (relative),
 * forces and virials to forceTol of their largest component, derivatives to energyTol. */
inline void compareResults(const Results& cpu, const Results& reference, double energyTol, double forceTol, const std::string& what) {
    checkRelative(cpu.energy, reference.energy, energyTol, what + ": energy");
    checkForces(cpu.forces, reference.forces, forceTol, what + ": forces");
    double rhoScale = 0;
    for (double rho : reference.densities)
        rhoScale = std::max(rhoScale, std::fabs(rho));
    for (size_t i = 0; i < reference.densities.size(); i++)
        checkRelative(cpu.densities[i], reference.densities[i], energyTol, what + ": density " + std::to_string(i), rhoScale);
    if (!reference.virials.empty()) {
        double scale = 0;
        for (const auto& w : reference.virials)
            for (double x : w)
                scale = std::max(scale, std::fabs(x));
        for (size_t i = 0; i < reference.virials.size(); i++)
            for (int k = 0; k < 6; k++)
                checkRelative(cpu.virials[i][k], reference.virials[i][k], forceTol, what + ": virial " + std::to_string(i), scale);
    }
    for (const auto& entry : reference.derivatives) {
        auto found = cpu.derivatives.find(entry.first);
        if (found == cpu.derivatives.end())
            fail(what + ": no energy derivative for " + entry.first);
        checkRelative(found->second, entry.second, energyTol, what + ": dE/d" + entry.first, 1e-300);
    }
}

} // namespace CpuTest

#endif
