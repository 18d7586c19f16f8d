/* The CPU kernel's Verlet list under motion: dynamics long enough that particles move several
 * skins (so the list is rebuilt many times, particles cross periodic faces and leave their
 * cells), then energy, forces, densities and virials at the final state against the Reference
 * kernel; in rectangular, triclinic, non-periodic and 2D systems.  Also: positions wrapped
 * into the box, a changed box, and positions set far away, each between two evaluations. */

#include "TestCpuUtilities.h"
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

// The kernel's skin is cutoff / 10 (CpuCalcCustomDensityForceKernel.h).
const double SKIN = 0.1 * TWO_TYPE_CUTOFF;

struct Case {
    string name;
    CustomDensityForce::NonbondedMethod method;
    vector<Vec3> box;  // empty: non-periodic
    int dims;
};

CustomDensityForce* twoTypeForce(CustomDensityForce::NonbondedMethod method, const vector<int>& type, const vector<double>& m) {
    CustomDensityForce* force = new CustomDensityForce();
    TwoTypeModel().configure(*force, true);
    force->setNonbondedMethod(method);
    for (size_t i = 0; i < type.size(); i++)
        force->addParticle(type[i], m[i]);
    return force;
}

double largestDisplacement(const vector<Vec3>& a, const vector<Vec3>& b) {
    double most = 0;
    for (size_t i = 0; i < a.size(); i++) {
        Vec3 d = a[i] - b[i];
        most = max(most, sqrt(d.dot(d)));
    }
    return most;
}

void compareAt(const vector<Vec3>& positions, const Vec3* box, CustomDensityForce::NonbondedMethod method, const vector<int>& type,
               const vector<double>& m, Run& cpu, const string& what) {
    auto make = [&]() { return twoTypeForce(method, type, m); };
    unique_ptr<Run> reference = makeRun(make, positions, box, "Reference");
    if (box != NULL)
        reference->context->setPeriodicBoxVectors(box[0], box[1], box[2]);
    Results expected = results(*reference);
    Results got = results(cpu);
    Tolerances tol = tolerances("CPU");
    compareResults(got, expected, tol.energy, tol.force, what);
    cout << what << ": energy " << number(got.energy) << " (Reference " << number(expected.energy) << ")" << endl;
}

void testMotion(const Case& c) {
    Random random(11 + c.dims + (int) c.method + 7 * c.box.size());
    const Vec3* box = (c.box.empty() ? NULL : c.box.data());
    int n = (c.dims == 2 ? 220 : 300);
    if (box != NULL)  // at most 10 per nm^3 (3D) or 4 per nm^2 (2D)
        n = min(n, (int) (c.dims == 3 ? 10 * box[0][0] * box[1][1] * box[2][2] : 4 * box[0][0] * box[1][1]));
    vector<Vec3> positions = randomPoints(random, n, box, c.dims == 2 ? 4.5 : 2.6, 0.35, c.dims);
    vector<int> type;
    vector<double> m;
    randomTypesAndWeights(random, n, type, m);
    auto make = [&]() { return twoTypeForce(c.method, type, m); };
    unique_ptr<Run> cpu = makeRun(make, positions, box, "CPU", {}, 1.0, 0.002);
    // Fast particles: 2 nm/ps in random directions (in the plane for 2D).
    vector<Vec3> velocities;
    for (int i = 0; i < n; i++) {
        Vec3 v(random.gaussian(), random.gaussian(), c.dims == 3 ? random.gaussian() : 0.0);
        velocities.push_back(v * (2.0 / sqrt(v.dot(v))));
    }
    cpu->context->setVelocities(velocities);
    cpu->context->getState(State::Energy);
    int before = (int) infoNumber(kernelInfo(*cpu), "listBuilds");
    cpu->integrator->step(250);
    vector<Vec3> final = cpu->context->getState(State::Positions).getPositions();
    cpu->context->getState(State::Energy);
    map<string, string> info = kernelInfo(*cpu);
    int builds = (int) infoNumber(info, "listBuilds") - before;
    double moved = largestDisplacement(final, positions);
    cout << c.name << ": 250 steps, largest displacement " << number(moved) << " nm = " << number(moved / SKIN)
         << " skins, " << builds << " list rebuilds, tables: " << info["tables"] << endl;
    if (moved < 4 * SKIN)
        fail(c.name + ": the particles moved only " + number(moved / SKIN) + " skins (test set-up)");
    if (builds < 5)
        fail(c.name + ": only " + to_string(builds) + " neighbour-list rebuilds in 250 steps of fast motion");
    compareAt(final, box, c.method, type, m, *cpu, c.name + " after 250 steps");

    if (box != NULL) {
        // The same state with every particle wrapped into the box: a rebuild, same physics.
        vector<Vec3> wrapped;
        for (const Vec3& p : final)
            wrapped.push_back(wrapIntoCell(p, box));
        cpu->context->setPositions(wrapped);
        compareAt(wrapped, box, c.method, type, m, *cpu, c.name + ", positions wrapped into the box");
        // A slightly larger box (as a barostat would make it): the list must notice.
        Vec3 bigger[3] = {box[0] * 1.02, box[1] * 1.02, box[2] * 1.02};
        cpu->context->setPeriodicBoxVectors(bigger[0], bigger[1], bigger[2]);
        cpu->context->setPositions(wrapped);
        compareAt(wrapped, bigger, c.method, type, m, *cpu, c.name + ", box scaled by 1.02");
    }
    else {
        // One particle moved far away from the rest (the grid's bounding box grows a lot).
        vector<Vec3> far = final;
        far[0] += Vec3(40.0, -25.0, c.dims == 3 ? 30.0 : 0.0);
        cpu->context->setPositions(far);
        compareAt(far, NULL, c.method, type, m, *cpu, c.name + ", one particle moved 55 nm away");
    }
}

} // namespace

void runTests() {
    vector<Case> cases;
    cases.push_back(Case{"rectangular periodic box", CustomDensityForce::CutoffPeriodic,
                         {Vec3(5.2, 0, 0), Vec3(0, 4.8, 0), Vec3(0, 0, 5.0)}, 3});
    cases.push_back(Case{"triclinic periodic box", CustomDensityForce::CutoffPeriodic,
                         {Vec3(5.2, 0, 0), Vec3(-2.1, 4.8, 0), Vec3(1.9, 2.3, 4.6)}, 3});
    cases.push_back(Case{"small triclinic box (one cell across)", CustomDensityForce::CutoffPeriodic,
                         {Vec3(2.8, 0, 0), Vec3(0.8, 2.5, 0), Vec3(-0.5, 0.6, 2.5)}, 3});
    cases.push_back(Case{"non-periodic cluster", CustomDensityForce::CutoffNonPeriodic, {}, 3});
    cases.push_back(Case{"non-periodic 2D drop", CustomDensityForce::CutoffNonPeriodic, {}, 2});
    cases.push_back(Case{"periodic 2D layer", CustomDensityForce::CutoffPeriodic,
                         {Vec3(6.0, 0, 0), Vec3(1.5, 5.5, 0), Vec3(0, 0, 3.0)}, 2});
    for (const Case& c : cases) {
        if (!c.box.empty() && !(TWO_TYPE_CUTOFF <= 0.5 * minimumBoxWidth(c.box.data())))
            fail(c.name + ": test set-up: box too small for the cutoff");
        testMotion(c);
    }
}

DENSITY_TEST_MAIN(runTests)
