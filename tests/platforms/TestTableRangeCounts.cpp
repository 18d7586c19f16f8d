/* The count of EAM embedding-table evaluations outside the table (densities above rho_max)
 * belongs to a Context: two Contexts on one force count apart, also from two threads at once;
 * each evaluation of the force counts exactly the particles whose density a hand sum puts
 * above rho_max; reset sets one Context's count to 0; getKernelDiagnostics reports it. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "LammpsSplineFunction.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include "openmm/internal/AssertionUtilities.h"
#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const double Cutoff = 1.0;
const char* const Description = "test: embedding F(rho)";

/** f(r) of the force, as the hand sum evaluates it. */
double density(double r) {
    return r < Cutoff ? (1 - r / Cutoff) * (1 - r / Cutoff) : 0.0;
}

/** Particles in a box, denser at one end, so that densities spread widely. */
vector<Vec3> positions(int n) {
    mt19937 generator(21);
    uniform_real_distribution<double> uniform(0.0, 1.0);
    vector<Vec3> x;
    for (int i = 0; i < n; i++)
        x.push_back(Vec3(4.0 * pow(uniform(generator), 2.0), 3.0 * uniform(generator), 3.0 * uniform(generator)));
    return x;
}

/** rho_i by an O(N^2) sum (no self term). */
vector<double> handDensities(const vector<Vec3>& x) {
    vector<double> rho(x.size(), 0.0);
    for (int i = 0; i < (int) x.size(); i++)
        for (int j = 0; j < (int) x.size(); j++)
            if (j != i) {
                Vec3 d = x[i] - x[j];
                rho[i] += density(sqrt(d.dot(d)));
            }
    return rho;
}

/** F = -sqrt(rho) tabulated on [0, rhoMax] as an EAM embedding table (LAMMPS' extrapolation above). */
CustomDensityForce* makeForce(int n, double rhoMax) {
    CustomDensityForce* force = new CustomDensityForce();
    const int points = 200;
    vector<double> values;
    for (int k = 0; k < points; k++)
        values.push_back(-sqrt(k * rhoMax / (points - 1)));
    force->addTabulatedFunction("F", new LammpsSplineFunction(values, rhoMax / (points - 1), LammpsSplineFunction::Embedding,
                                                              rhoMax, Description));
    force->setEmbeddingFunction("F(rho)");
    force->setDensityFunction("(1-r)^2");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(Cutoff);
    force->setIncludeSelfDensity(false);
    for (int i = 0; i < n; i++)
        force->addParticle(0, 1.0);
    return force;
}

struct Setup {
    System system;
    CustomDensityForce* force;
    vector<Vec3> x;
    long long above;  // the hand count: densities above rho_max
    double rhoMax;
};

/** rho_max between two densities of the hand sum, some 40% of them above it. */
void prepare(Setup& s, int n) {
    s.x = positions(n);
    vector<double> rho = handDensities(s.x);
    vector<double> sorted(rho);
    std::sort(sorted.begin(), sorted.end());
    int k = (int) (0.6 * n);
    s.rhoMax = 0.5 * (sorted[k - 1] + sorted[k]);
    ASSERT(sorted[k] - sorted[k - 1] > 1e-6 * s.rhoMax);  // no density within round-off of rho_max
    s.above = 0;
    for (double r : rho)
        s.above += (r > s.rhoMax);
    ASSERT(s.above > n / 4 && s.above < n / 2 && sorted[0] > 0);
    for (int i = 0; i < n; i++)
        s.system.addParticle(1.0);
    s.force = makeForce(n, s.rhoMax);
    s.system.addForce(s.force);
}

unique_ptr<Context> makeContext(Setup& s, VerletIntegrator& integrator, const string& platformName) {
    unique_ptr<Context> context(new Context(s.system, integrator, Platform::getPlatformByName(platformName)));
    context->setPositions(s.x);
    return context;
}

void testTwoContexts(const string& platformName) {
    Setup s;
    prepare(s, 600);
    VerletIntegrator ia(1e-6), ib(1e-6);  // steps short enough to keep every density on its side of rho_max
    unique_ptr<Context> a = makeContext(s, ia, platformName), b = makeContext(s, ib, platformName);
    const CustomDensityForce& force = *s.force;
    ASSERT_EQUAL(0, (int) force.getNumTableEvaluationsOutOfRange(*a));

    // One evaluation counts each density above rho_max once, in its own Context only.
    a->getState(State::Energy | State::Forces);
    ASSERT_EQUAL(s.above, force.getNumTableEvaluationsOutOfRange(*a));
    ASSERT_EQUAL(0, (int) force.getNumTableEvaluationsOutOfRange(*b));
    b->getState(State::Forces);
    b->getState(State::Energy);
    ASSERT_EQUAL(2 * s.above, force.getNumTableEvaluationsOutOfRange(*b));
    ASSERT_EQUAL(s.above, force.getNumTableEvaluationsOutOfRange(*a));

    // Each getter that evaluates the densities counts them once too.
    force.resetTableEvaluationsOutOfRange(*a);
    ASSERT_EQUAL(0, (int) force.getNumTableEvaluationsOutOfRange(*a));
    ASSERT_EQUAL(2 * s.above, force.getNumTableEvaluationsOutOfRange(*b));  // b's count untouched
    vector<double> rho = force.getDensities(*a);
    long long aboveInContext = 0;
    for (double r : rho)
        aboveInContext += (r > s.rhoMax);
    ASSERT_EQUAL(s.above, aboveInContext);  // the Context's densities agree with the hand sum's count
    ASSERT_EQUAL(s.above, force.getNumTableEvaluationsOutOfRange(*a));
    force.getParticleVirials(*a);
    ASSERT_EQUAL(2 * s.above, force.getNumTableEvaluationsOutOfRange(*a));
    force.getParticleEnergies(*a);
    ASSERT_EQUAL(3 * s.above, force.getNumTableEvaluationsOutOfRange(*a));
    ia.step(2);  // each step evaluates the forces once
    ASSERT_EQUAL(5 * s.above, force.getNumTableEvaluationsOutOfRange(*a));

    // The diagnostics report the count, the first argument and its table.
    map<string, string> info = force.getKernelDiagnostics(*a);
    ASSERT_EQUAL(std::to_string(5 * s.above), info["tableEvaluationsOutOfRange"]);
    ASSERT_EQUAL(string(Description), info["firstOutOfRangeTable"]);
    ASSERT(std::stod(info["firstOutOfRangeArgument"]) > s.rhoMax);
    force.resetTableEvaluationsOutOfRange(*a);
    info = force.getKernelDiagnostics(*a);
    ASSERT_EQUAL(string("0"), info["tableEvaluationsOutOfRange"]);
    ASSERT(info.count("firstOutOfRangeArgument") == 0 && info.count("firstOutOfRangeTable") == 0);
    std::cout << platformName << ": " << s.above << " of " << s.x.size() << " densities above rho_max, counted per "
              << "evaluation in each Context; kernel threads: " << (info.count("threads") ? info["threads"] : "-") << std::endl;
}

void testConcurrentContexts(const string& platformName) {
    // Two Contexts on one force, stepped at once from two threads: each count is its own.
    Setup s;
    prepare(s, 400);
    VerletIntegrator ia(1e-6), ib(1e-6);  // steps short enough that every step counts the same
    unique_ptr<Context> a = makeContext(s, ia, platformName), b = makeContext(s, ib, platformName);
    const int stepsA = 7, stepsB = 11;
    std::thread first([&]() { ia.step(stepsA); });
    std::thread second([&]() { ib.step(stepsB); });
    first.join();
    second.join();
    ASSERT_EQUAL(stepsA * s.above, s.force->getNumTableEvaluationsOutOfRange(*a));
    ASSERT_EQUAL(stepsB * s.above, s.force->getNumTableEvaluationsOutOfRange(*b));
}

void testThreadsOfOneContext() {
    // The CPU kernel's threads record into one Context's count at once: four of them, even on
    // a small system (the debugging switch that keeps small systems on one thread set to 0).
    setenv("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD", "0", 1);
    Setup s;
    prepare(s, 600);
    VerletIntegrator integrator(1e-6);
    Context context(s.system, integrator, Platform::getPlatformByName("CPU"), {{"Threads", "4"}});
    context.setPositions(s.x);
    integrator.step(5);
    unsetenv("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD");
    ASSERT_EQUAL(string("4"), s.force->getKernelDiagnostics(context)["threads"]);
    ASSERT_EQUAL(5 * s.above, s.force->getNumTableEvaluationsOutOfRange(context));
}

void runTests(const string& platformName) {
    testTwoContexts(platformName);
    testConcurrentContexts(platformName);
    if (platformName == "CPU")
        testThreadsOfOneContext();
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
