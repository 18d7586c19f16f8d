/* The GPU kernel's device programs compiled as CUDA with NVRTC, on a machine without a GPU.
 *
 * OpenMM's CUDA platform compiles device code when a Context first evaluates a force, so a
 * CUDA-only error (an OpenCL built-in such as as_int, an operator OpenCL has and CUDA lacks,
 * an ambiguous overload) would surface only on a GPU machine.  This test makes the common
 * kernel write the exact sources it would compile (OPENMM_DENSITY_GPU_SOURCE_DIR; the
 * generator needs a ComputeContext, so the Contexts are OpenCL ones, on PoCL here: the
 * generated text is the same on both platforms, OpenMM's ExpressionUtilities being common
 * code), puts in front of each the prelude OpenMM's CUDA context would (CudaComputePrelude.h)
 * and compiles it with NVRTC for the H100's architecture, as the CUDA platform does
 * (--use_fast_math).  Every precision; models that reach every code path of the generator:
 * plain expressions of two types with global parameters, energy derivatives and self density
 * (periodic), no cutoff, a non-periodic cutoff with a built-in kernel, OpenMM's six
 * tabulated-function classes, and EAM tables (funcfl and two-element setfl, LAMMPS
 * interpolation); each program with both outputs (main, per-particle) in the warp tile walk
 * that GPUs run, and in single precision also in the serial walk.
 *
 * NVRTC is loaded at run time (libnvrtc.so): where it or OpenCL is missing the test says so and
 * exits 77, which ctest reports as skipped.  OPENMM_DENSITY_CUDA_ARCH (default compute_90)
 * picks the architecture; OPENMM_DENSITY_KEEP_CUDA_SOURCES=<folder> keeps the sources.
 */

#include "CudaComputePrelude.h"
#include "CustomDensityForce.h"
#include "CustomDensityKernels.h"
#include "DensityTestUtilities.h"
#include "EAMLammpsUtilities.h"
#include "EAMPotential.h"
#include "SixTablesModel.h"
#include "openmm/Context.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/VerletIntegrator.h"
#include <cstdio>
#include <cstdlib>
#include <dlfcn.h>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <cerrno>
#include <chrono>
#include <sys/stat.h>
#include <unistd.h>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const int SKIPPED = 77;  // SKIP_RETURN_CODE in tests/CMakeLists.txt

/** The few NVRTC entry points used, looked up in libnvrtc at run time (its C interface:
 * results are an int enum, a program an opaque pointer). */
struct Nvrtc {
    typedef int (*Create)(void** program, const char* source, const char* name, int numHeaders, const char* const* headers,
                          const char* const* includeNames);
    typedef int (*Compile)(void* program, int numOptions, const char* const* options);
    typedef int (*LogSize)(void* program, size_t* size);
    typedef int (*Log)(void* program, char* log);
    typedef int (*Destroy)(void** program);
    typedef int (*Version)(int* major, int* minor);
    Create create = NULL;
    Compile compile = NULL;
    LogSize logSize = NULL;
    Log log = NULL;
    Destroy destroy = NULL;
    Version version = NULL;

    /** Load the library; false (with the reason in why) if it is not there. */
    bool load(string& why) {
        void* library = NULL;
        for (const char* name : {"libnvrtc.so", "libnvrtc.so.13", "libnvrtc.so.12", "/usr/local/cuda/lib64/libnvrtc.so"})
            if ((library = dlopen(name, RTLD_NOW | RTLD_LOCAL)) != NULL)
                break;
        if (library == NULL) {
            why = "NVRTC (libnvrtc.so, the CUDA toolkit's run-time compiler) was not found";
            return false;
        }
        create = (Create) dlsym(library, "nvrtcCreateProgram");
        compile = (Compile) dlsym(library, "nvrtcCompileProgram");
        logSize = (LogSize) dlsym(library, "nvrtcGetProgramLogSize");
        log = (Log) dlsym(library, "nvrtcGetProgramLog");
        destroy = (Destroy) dlsym(library, "nvrtcDestroyProgram");
        version = (Version) dlsym(library, "nvrtcVersion");
        if (!create || !compile || !logSize || !log || !destroy || !version) {
            why = "libnvrtc.so lacks the NVRTC functions";
            return false;
        }
        return true;
    }

    /** Compile; returns the log, and whether it compiled. */
    bool run(const string& source, const string& name, const vector<string>& options, string& output) {
        void* program = NULL;
        if (create(&program, source.c_str(), name.c_str(), 0, NULL, NULL) != 0)
            throw OpenMMException("nvrtcCreateProgram failed for " + name);
        vector<const char*> arguments;
        for (const string& option : options)
            arguments.push_back(option.c_str());
        int result = compile(program, arguments.size(), arguments.data());
        size_t size = 0;
        logSize(program, &size);
        output.assign(size, '\0');
        if (size > 0)
            log(program, &output[0]);
        output.resize(output.find('\0') == string::npos ? output.size() : output.find('\0'));
        destroy(&program);
        return result == 0;
    }
};

/** One model: adds its CustomDensityForce for n particles to the System. */
struct Model {
    string name;
    function<CustomDensityForce*(int n)> make;
};

CustomDensityForce* plainTwoTypes(int n) {
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("a", 1.0);
    force->addGlobalParameter("b", 0.5);
    force->addEnergyParameterDerivative("a");
    force->addEnergyParameterDerivative("b");
    force->setEmbeddingFunction("-a*sqrt(rho+0.1)+b*rho^2", 0);
    force->setEmbeddingFunction("a*rho*log(rho+1)", 1);
    force->setDensityFunction("b*exp(-2*r)*(1-r/1.1)^2", -1, -1);
    force->setDensityFunction("(1-r/1.1)^3", 1, 0);
    force->setPairFunction("a*0.1*(1-r/1.1)^2/r", -1, -1);
    force->setPairFunction("select(step(r-0.5), 0.2, 0.1)*erfc(r)", 1, 1);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    force->setCutoffDistance(1.1);
    force->setIncludeSelfDensity(true);
    for (int i = 0; i < n; i++)
        force->addParticle(i % 3 == 0 ? 1 : 0, 0.5 + 0.01 * i);
    return force;
}

CustomDensityForce* noCutoff(int n) {
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("-sqrt(rho)", 0);
    force->setDensityFunction("exp(-3*r)", 0, 0);
    force->setPairFunction("0.1*exp(-2*r^2)", 0, 0);
    force->setNonbondedMethod(CustomDensityForce::NoCutoff);
    for (int i = 0; i < n; i++)
        force->addParticle(0, 1.0);
    return force;
}

CustomDensityForce* builtInKernel(int n) {
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("h", 1.0);
    force->addEnergyParameterDerivative("h");
    force->setEmbeddingFunction("0.5*(rho-1)^2", 0);
    force->setDensityFunction("lucy3d(r, h)", 0, 0);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.0);
    for (int i = 0; i < n; i++)
        force->addParticle(0, 1.0);
    return force;
}

CustomDensityForce* sixTables(int n) {
    CustomDensityForce* force = DensityTest::makeSixTablesForce();
    for (int i = 0; i < n; i++)
        force->addParticle(i % 2, 1.0);
    return force;
}

CustomDensityForce* eam(const string& file, const vector<string>& elements, int n) {
    EAMPotential potential(EAMTest::potentialPath(file));
    vector<string> elementOfEachAtom;
    for (int i = 0; i < n; i++)
        elementOfEachAtom.push_back(elements[i % elements.size()]);
    return potential.createForce(elementOfEachAtom);
}

/** Compile every source the kernel wrote into folder; prints each result, returns the failures. */
int compileFolder(Nvrtc& nvrtc, const string& folder, const string& what, const string& precision, const vector<string>& options) {
    int failures = 0;
    for (string program : {"main-warp", "analysis-warp", "main-serial", "analysis-serial"}) {
        // CUDA runs the warp tile walk; the serial one (CPU devices, or OPENMM_DENSITY_GPU_TILES
        // =serial) in one precision suffices to check its file's syntax (CI time).
        if (program.find("serial") != string::npos && precision != "single")
            continue;
        string path = folder + "/" + program + ".src";
        ifstream file(path.c_str());
        if (!file)
            throw OpenMMException("the kernel did not write " + path);
        stringstream text;
        text << file.rdbuf();
        string source = DensityTest::cudaComputePrelude(precision) + text.str();
        string log;
        auto start = chrono::steady_clock::now();
        bool ok = nvrtc.run(source, program + ".cu", options, log);
        double seconds = chrono::duration<double>(chrono::steady_clock::now() - start).count();
        cout << "  " << what << " (" << precision << "), " << program << ": " << (ok ? "compiled" : "FAILED") << " ("
             << seconds << " s)" << endl;
        if (!ok) {
            cout << log << endl;
            failures++;
        }
    }
    return failures;
}

int run() {
    string why;
    Nvrtc nvrtc;
    if (!nvrtc.load(why)) {
        cout << "TestCudaSource: skipped: " << why << "; it compiles the GPU kernel's CUDA device code offline" << endl;
        return SKIPPED;
    }
    bool haveOpenCL = false;
    for (int i = 0; i < Platform::getNumPlatforms(); i++)
        if (Platform::getPlatform(i).getName() == "OpenCL")
            haveOpenCL = Platform::getPlatform(i).supportsKernels({CalcCustomDensityForceKernel::Name()});
    if (!haveOpenCL) {
        cout << "TestCudaSource: skipped: no OpenCL platform with this plugin's kernel (OpenMMDensityOpenCL), whose"
                " contexts generate the sources here" << endl;
        return SKIPPED;
    }
    int major = 0, minor = 0;
    nvrtc.version(&major, &minor);
    const char* arch = getenv("OPENMM_DENSITY_CUDA_ARCH");
    vector<string> options = {string("--gpu-architecture=") + (arch ? arch : "compute_90"), "--use_fast_math"};
    cout << "NVRTC " << major << "." << minor << ", " << options[0] << endl;
    // Controls: the prelude and options accept CUDA's own spelling and reject OpenCL's, so a
    // "compiled" below means something.
    string log;
    string control = DensityTest::cudaComputePrelude("single") + "KERNEL void control(GLOBAL float* RESTRICT x) {\n";
    if (!nvrtc.run(control + "    x[0] = __int_as_float(__float_as_int(x[1]));\n}\n", "control.cu", options, log))
        throw OpenMMException("the CUDA control program did not compile:\n" + log);
    if (nvrtc.run(control + "    x[0] = as_float(as_int(x[1]));\n}\n", "control.cu", options, log))
        throw OpenMMException("an OpenCL-only program (as_int) compiled as CUDA: the check below would prove nothing");

    vector<Model> models = {
        {"plain expressions, two types, periodic", plainTwoTypes},
        {"no cutoff", noCutoff},
        {"non-periodic cutoff, built-in kernel", builtInKernel},
        {"six tabulated-function classes", sixTables},
        {"EAM funcfl (Cu_u3)", [](int n) { return eam("Cu_u3.eam", {"Cu"}, n); }},
        {"EAM setfl, two elements (CuNi)", [](int n) { return eam("CuNi.eam.alloy", {"Cu", "Ni"}, n); }}};
    // One System holds every model, each force in its own group: one Context per precision.
    const int n = 40;
    System system;
    system.setDefaultPeriodicBoxVectors(Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 3));
    vector<Vec3> positions;
    mt19937 random(3);
    uniform_real_distribution<double> uniform(0.0, 3.0);
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        positions.push_back(Vec3(uniform(random), uniform(random), uniform(random)));
    }
    for (int k = 0; k < (int) models.size(); k++) {
        CustomDensityForce* force = models[k].make(n);
        force->setForceGroup(k);
        system.addForce(force);
    }
    const char* keep = getenv("OPENMM_DENSITY_KEEP_CUDA_SOURCES");
    char scratch[] = "/tmp/densityCudaSourceXXXXXX";
    string root;
    if (keep != NULL) {
        root = keep;
        mkdir(root.c_str(), 0755);
    }
    else if (mkdtemp(scratch) != NULL)
        root = scratch;
    else
        throw OpenMMException("cannot create a scratch folder in /tmp");
    int failures = 0;
    for (string precision : {"single", "mixed", "double"}) {
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName("OpenCL"), {{"Precision", precision}});
        context.setPositions(positions);
        for (int k = 0; k < (int) models.size(); k++) {
            string folder = root + "/" + precision + "-" + to_string(k);
            if (mkdir(folder.c_str(), 0755) != 0 && errno != EEXIST)
                throw OpenMMException("cannot create " + folder);
            setenv("OPENMM_DENSITY_GPU_SOURCE_DIR", folder.c_str(), 1);
            // The kernel writes its sources and stops: the evaluation throws, by design.
            DensityTest::assertThrowsWith([&]() { context.getState(State::Energy, false, 1 << k); },
                                          "device sources written", "the source hook of " + models[k].name);
            failures += compileFolder(nvrtc, folder, models[k].name, precision, options);
        }
    }
    unsetenv("OPENMM_DENSITY_GPU_SOURCE_DIR");
    if (keep == NULL) {
        for (string precision : {"single", "mixed", "double"})
            for (int k = 0; k < (int) models.size(); k++) {
                string folder = root + "/" + precision + "-" + to_string(k);
                for (const char* program : {"main-warp", "main-serial", "analysis-warp", "analysis-serial"})
                    unlink((folder + "/" + program + ".src").c_str());
                rmdir(folder.c_str());
            }
        rmdir(root.c_str());
    }
    return failures;
}

} // namespace

int main() {
    try {
        DensityTest::loadDensityPlugins();
        int result = run();
        if (result == SKIPPED)
            return SKIPPED;
        if (result != 0) {
            cout << result << " program(s) failed to compile as CUDA" << endl;
            return 1;
        }
    }
    catch (const exception& e) {
        cout << "exception: " << e.what() << endl;
        return 1;
    }
    cout << "Done" << endl;
    return 0;
}
