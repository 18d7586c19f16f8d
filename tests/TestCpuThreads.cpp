/* The CPU kernel with 1, 2 and 7 threads (the CPU platform's Threads property) against the
 * Reference kernel: energy, forces, densities, per-particle virials and energies, and energy
 * derivatives with respect to global parameters (in F, f and phi), for a two-type model with
 * weights in a triclinic box and a one-type model with parameters in a non-periodic cluster.
 * Also: results do not depend on the thread count beyond rounding, and the thread pool really
 * has the requested size.  These run with OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD=0 (every
 * thread of the pool, however small the system); a last test checks that by default a small
 * system runs on one thread and a larger one on the pool, with the same results, and that the
 * kernel switches when the list grows. */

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
        map<string, string> info = kernelInfo(*cpu);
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

// A small system runs on the calling thread alone, a larger one on the whole pool.  With the
// canonical list (the default) the choice is made from the number of particles (20 listed pairs
// each), so that it cannot depend on where the list was built (the number of threads changes
// the sums); with OPENMM_DENSITY_CPU_DETERMINISTIC=0 from the listed pairs, and a system that
// grows (compressed: more pairs) moves to the pool at its next list build.
void testAutomaticTeam(bool canonical) {
    ScopedEnvironment mode("OPENMM_DENSITY_CPU_DETERMINISTIC", canonical ? "1" : "0");
    const string what = (canonical ? "canonical list" : "fast list");
    Random random(23);
    auto make = [](int n) {
        return [n]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("(rho-1)^2/2");
            force->setDensityFunction("lucy3d(r,1.2)");
            force->setPairFunction("0.2*wendland3d(r,0.6)");
            force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
            force->setCutoffDistance(1.2);
            for (int i = 0; i < n; i++)
                force->addParticle(0, 1.0);
            return force;
        };
    };
    ScopedEnvironment threshold("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD", "300");
    for (int n : {canonical ? 20 : 40, 1500}) {
        vector<Vec3> positions = randomPoints(random, n, NULL, n < 100 ? 2.0 : 3.5, 0.2);
        unique_ptr<Run> reference = makeRun(make(n), positions, NULL, "Reference");
        unique_ptr<Run> cpu = makeRun(make(n), positions, NULL, "CPU", {{"Threads", "2"}});
        Results got = results(*cpu);
        map<string, string> info = kernelInfo(*cpu);
        double pairs = infoNumber(info, "listEntries");
        int expected = ((canonical ? 20.0 * n : pairs) < 2 * 300 ? 1 : 2);
        if ((int) infoNumber(info, "threads") != expected)
            fail(what + ", N = " + to_string(n) + ", " + to_string((long) pairs) + " listed pairs, Threads = 2: the kernel uses " +
                 info["threads"] + " threads, expected " + to_string(expected));
        Tolerances tol = tolerances("CPU");
        compareResults(got, results(*reference), tol.energy, tol.force, what + ", N = " + to_string(n) + ", automatic threads");
        cout << what << ", N = " << n << ": " << pairs << " listed pairs, " << info["threads"] << " thread(s)" << endl;
        if (expected == 1) {
            // Compress it: more pairs; on the fast list the next build moves it to the pool.
            vector<Vec3> squeezed(positions);
            for (Vec3& p : squeezed)
                p *= 0.2;
            cpu->context->setPositions(squeezed);
            unique_ptr<Run> reference2 = makeRun(make(n), squeezed, NULL, "Reference");
            Results after = results(*cpu);
            info = kernelInfo(*cpu);
            const int now = (canonical ? 1 : 2);
            if ((int) infoNumber(info, "threads") != now)
                fail(what + ": compressed to " + info["listEntries"] + " listed pairs, the kernel uses " + info["threads"] +
                     " thread(s), expected " + to_string(now));
            if (!canonical && infoNumber(info, "listEntries") <= 1.25 * 2 * 300)
                fail("the compressed system has only " + info["listEntries"] + " listed pairs (test set-up)");
            compareResults(after, results(*reference2), tol.energy, tol.force, what + ", N = " + to_string(n) + " compressed, automatic threads");
        }
    }
}

void runTests() {
    testAutomaticTeam(true);
    testAutomaticTeam(false);
    ScopedEnvironment everyThread("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD", "0");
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
