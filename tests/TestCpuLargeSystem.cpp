/* Large-N spot checks of the CPU kernel against the Reference kernel: 20000 particles of the
 * two-type model (weights, asymmetric densities) in a periodic box, with 2 threads; and 20000
 * particles of a 2D SPH layer.  Energy, forces, densities and virials; plus a few steps of
 * dynamics on the CPU, then the same comparison at the final state. */

#include "TestCpuUtilities.h"
#include <chrono>
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

double seconds(chrono::steady_clock::time_point start) {
    return chrono::duration<double>(chrono::steady_clock::now() - start).count();
}

// n points on a jittered simple cubic / square lattice filling the box (fast to make).
vector<Vec3> latticePoints(int perSide, double spacing, int dims, Random& random) {
    vector<Vec3> points;
    for (int i = 0; i < perSide; i++)
        for (int j = 0; j < perSide; j++)
            for (int k = 0; k < (dims == 3 ? perSide : 1); k++)
                points.push_back(Vec3((i + 0.3 * random.uniform(-1, 1)) * spacing, (j + 0.3 * random.uniform(-1, 1)) * spacing,
                                      dims == 3 ? (k + 0.3 * random.uniform(-1, 1)) * spacing : 0.0));
    return points;
}

void check(const string& what, function<CustomDensityForce*()> make, const vector<Vec3>& positions, const Vec3* box,
           bool expectRebuild) {
    auto start = chrono::steady_clock::now();
    unique_ptr<Run> cpu = makeRun(make, positions, box, "CPU", {{"Threads", "2"}}, 1.0, 0.002);
    Results got = results(*cpu);
    double cpuTime = seconds(start);
    start = chrono::steady_clock::now();
    unique_ptr<Run> reference = makeRun(make, positions, box, "Reference");
    Results expected = results(*reference);
    double referenceTime = seconds(start);
    Tolerances tol = tolerances("CPU");
    compareResults(got, expected, tol.energy, tol.force, what);
    map<string, string> info = kernelInfo(*cpu);
    cout << what << ": " << positions.size() << " particles, energy " << number(got.energy) << " (Reference "
         << number(expected.energy) << "); " << info["tables"] << "; CPU " << cpuTime << " s, Reference " << referenceTime
         << " s" << endl;

    // A few steps on the CPU with random velocities, then both at the final state.
    Random random(positions.size());
    vector<Vec3> velocities;
    for (size_t i = 0; i < positions.size(); i++)
        velocities.push_back(Vec3(random.gaussian(), random.gaussian(), box == NULL || box[2][2] < 2 ? 0.0 : random.gaussian()));
    cpu->context->setVelocities(velocities);
    cpu->integrator->step(10);
    vector<Vec3> final = cpu->context->getState(State::Positions).getPositions();
    reference->context->setPositions(final);
    Results moved = results(*cpu);
    // On both threads; in the 3D case the steps move particles far enough to rebuild the list
    // (the rebuild interrupts the single visit of the thread pool that a reusable list gets).
    info = kernelInfo(*cpu);
    if ((expectRebuild && infoNumber(info, "listBuilds") < 2) || infoNumber(info, "threads") != 2)
        fail(what + ": after 10 steps " + info["listBuilds"] + " list builds on " + info["threads"] + " threads (expected > 1 on 2)");
    compareResults(moved, results(*reference), tol.energy, tol.force, what + " after 10 steps");
}

} // namespace

void runTests() {
    Random random(30);
    {
        int perSide = 27;  // 19683 particles
        double spacing = 0.45;
        vector<Vec3> positions = latticePoints(perSide, spacing, 3, random);
        double L = perSide * spacing;
        Vec3 box[3] = {Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L)};
        vector<int> type;
        vector<double> m;
        randomTypesAndWeights(random, positions.size(), type, m);
        auto make = [&]() {
            CustomDensityForce* force = new CustomDensityForce();
            TwoTypeModel().configure(*force, false);
            force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
            for (size_t i = 0; i < type.size(); i++)
                force->addParticle(type[i], m[i]);
            return force;
        };
        check("two-type model, periodic box", make, positions, box, true);
    }
    {
        int perSide = 141;  // 19881 particles
        vector<Vec3> positions = latticePoints(perSide, 1.0, 2, random);
        double L = perSide * 1.0;
        Vec3 box[3] = {Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, 10.0)};
        auto make = [&]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("(rho-1)^2/2");
            force->setDensityFunction("lucy2d(r,3)");
            force->setPairFunction("lucy2d(r,1)");
            force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
            force->setCutoffDistance(3.0);
            for (size_t i = 0; i < positions.size(); i++)
                force->addParticle(0, 1.0);
            return force;
        };
        check("2D SPH layer (Lucy, h = 3), periodic", make, positions, box, false);
    }
}

DENSITY_TEST_MAIN(runTests)
