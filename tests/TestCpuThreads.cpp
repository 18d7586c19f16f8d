/* The CPU kernel with 1, 2 and 7 threads (the CPU platform's Threads property) against the
 * Reference kernel: energy, forces, densities, per-particle virials and energies, and energy
 * derivatives with respect to global parameters (in F, f and phi), for a two-type model with
 * weights in a triclinic box and a one-type model with parameters in a non-periodic cluster.
 * Also: results do not depend on the thread count beyond rounding, and the thread pool really
 * has the requested size. */

#include "TestCpuUtilities.h"
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

// A one-type model whose three functions use global parameters (derivatives requested).
CustomDensityForce* parameterForce(int n) {
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("a", 0.7);
    force->addGlobalParameter("hh", 1.3);
    force->addGlobalParameter("eps", 0.4);
    force->setEmbeddingFunction("a*(rho-1.5)^2 - 0.2*m*rho");
    force->setDensityFunction("lucy3d(r,hh)");
    force->setPairFunction("eps*wendland3d(r,1.1)");
    force->addEnergyParameterDerivative("a");
    force->addEnergyParameterDerivative("hh");
    force->addEnergyParameterDerivative("eps");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.35);
    Random random(3);
    for (int i = 0; i < n; i++)
        force->addParticle(0, random.uniform(0.8, 1.2));
    return force;
}

vector<double> particleEnergies(Run& run) {
    return run.force->getParticleEnergies(*run.context);
}

void compareThreads(const string& name, function<CustomDensityForce*()> make, const vector<Vec3>& positions, const Vec3* box) {
    unique_ptr<Run> reference = makeRun(make, positions, box, "Reference");
    Results expected = results(*reference);
    vector<double> expectedEnergies = particleEnergies(*reference);
    Tolerances tol = tolerances("CPU");
    vector<Results> byThreads;
    for (int threads : {1, 2, 7}) {
        string what = name + ", " + to_string(threads) + " thread(s)";
        unique_ptr<Run> cpu = makeRun(make, positions, box, "CPU", {{"Threads", to_string(threads)}});
        string reported = Platform::getPlatformByName("CPU").getPropertyValue(*cpu->context, "Threads");
        if (reported != to_string(threads))
            fail(what + ": the Context reports Threads = " + reported);
        Results got = results(*cpu);
        map<string, string> info = lastKernelInfo();
        if ((int) infoNumber(info, "threads") != threads)
            fail(what + ": the kernel uses " + info["threads"] + " threads");
        compareResults(got, expected, tol.energy, tol.force, what);
        vector<double> energies = particleEnergies(*cpu);
        double sum = 0;
        for (size_t i = 0; i < energies.size(); i++) {
            checkRelative(energies[i], expectedEnergies[i], tol.energy, what + ": energy of particle " + to_string(i),
                          fabs(expected.energy) / energies.size());
            sum += energies[i];
        }
        checkRelative(sum, got.energy, tol.energy, what + ": sum of the particle energies");
        cout << what << ": energy " << number(got.energy) << " (Reference " << number(expected.energy) << "), "
             << info["tables"] << endl;
        byThreads.push_back(got);
    }
    // The thread count changes only the order of sums.
    for (size_t t = 1; t < byThreads.size(); t++)
        compareResults(byThreads[t], byThreads[0], 1e-13, 1e-12, name + ": threads vs 1 thread");
}

} // namespace

void runTests() {
    {
        Random random(21);
        Vec3 box[3] = {Vec3(4.6, 0, 0), Vec3(1.3, 4.4, 0), Vec3(-1.1, 1.6, 4.2)};
        vector<Vec3> positions = randomPoints(random, 420, box, 0, 0.3);
        vector<int> type;
        vector<double> m;
        randomTypesAndWeights(random, positions.size(), type, m);
        auto make = [&]() {
            CustomDensityForce* force = new CustomDensityForce();
            TwoTypeModel().configure(*force, true);
            force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
            for (size_t i = 0; i < type.size(); i++)
                force->addParticle(type[i], m[i]);
            return force;
        };
        compareThreads("two types, weights, triclinic box", make, positions, box);
    }
    {
        Random random(22);
        vector<Vec3> positions = randomPoints(random, 350, NULL, 2.7, 0.28);
        compareThreads("one type, parameters in F, f and phi, non-periodic", [&]() { return parameterForce(positions.size()); },
                       positions, NULL);
    }
}

DENSITY_TEST_MAIN(runTests)
