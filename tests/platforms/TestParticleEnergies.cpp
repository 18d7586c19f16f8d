/* Per-particle energies E_i = F(rho_i) + 1/2 sum_j phi_ij: against a direct double loop, and
 * their sum against the total energy (two types, weights, non-periodic and periodic). */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <random>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static double densityOf(int a, int b, double r) {  // contribution of b at a
    double rc = 1.2, amp = (a == 0 ? 1.0 : 0.7) * (b == 0 ? 1.0 : 1.3);
    return r < rc ? amp * pow(1 - r / rc, 3) : 0.0;
}

static double pairOf(int a, int b, double r) {
    double rc = 1.2, eps = (a == b ? 0.4 : 0.25);
    return r < rc ? eps * pow(1 - r / rc, 2) * (1 / r - 0.5) : 0.0;
}

static double embeddingOf(int a, double rho, double m) {
    return a == 0 ? -sqrt(rho) : m * (0.3 * rho * rho - rho);
}

static void testEnergies(const string& platform, bool periodic, bool self) {
    mt19937 random(periodic ? 5 : 6);
    uniform_real_distribution<double> uniform(0.0, 1.0);
    int n = 90;
    double L = 3.0;
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("-sqrt(rho)", 0);
    force->setEmbeddingFunction("m*(0.3*rho^2-rho)", 1);
    force->setDensityFunction("step(1.2-r)*1.0*(1-r/1.2)^3", 0, 0);
    force->setDensityFunction("step(1.2-r)*1.3*(1-r/1.2)^3", 0, 1);
    force->setDensityFunction("step(1.2-r)*0.7*(1-r/1.2)^3", 1, 0);
    force->setDensityFunction("step(1.2-r)*0.91*(1-r/1.2)^3", 1, 1);
    force->setPairFunction("step(1.2-r)*0.4*(1-r/1.2)^2*(1/r-0.5)", 0, 0);
    force->setPairFunction("step(1.2-r)*0.4*(1-r/1.2)^2*(1/r-0.5)", 1, 1);
    force->setPairFunction("step(1.2-r)*0.25*(1-r/1.2)^2*(1/r-0.5)", 0, 1);
    force->setIncludeSelfDensity(self);
    force->setNonbondedMethod(periodic ? CustomDensityForce::CutoffPeriodic : CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.2);
    vector<Vec3> positions;
    vector<int> types;
    vector<double> weights;
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        types.push_back(i % 3 == 0 ? 1 : 0);
        weights.push_back(0.5 + uniform(random));
        force->addParticle(types[i], weights[i]);
        positions.push_back(Vec3(L * uniform(random), L * uniform(random), L * uniform(random)));
    }
    system.setDefaultPeriodicBoxVectors(Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L));
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platform));
    context.setPositions(positions);
    vector<double> energies = force->getParticleEnergies(context);
    double total = context.getState(State::Energy).getPotentialEnergy();

    // Direct double loop.
    vector<double> rho(n, 0.0), expected(n, 0.0);
    auto distance = [&](int i, int j) {
        Vec3 d = positions[i] - positions[j];
        if (periodic)
            for (int k = 0; k < 3; k++)
                d[k] -= L * round(d[k] / L);
        return sqrt(d.dot(d));
    };
    for (int i = 0; i < n; i++) {
        rho[i] = self ? weights[i] * densityOf(types[i], types[i], 0.0) : 0.0;
        for (int j = 0; j < n; j++)
            if (j != i)
                rho[i] += weights[j] * densityOf(types[i], types[j], distance(i, j));
    }
    double sum = 0;
    for (int i = 0; i < n; i++) {
        expected[i] = embeddingOf(types[i], rho[i], weights[i]);
        for (int j = 0; j < n; j++)
            if (j != i)
                expected[i] += 0.5 * pairOf(types[i], types[j], distance(i, j));
        ASSERT_EQUAL_TOL(expected[i], energies[i], DensityTest::tolerances(platform).handParticleEnergy);
        sum += energies[i];
    }
    ASSERT_EQUAL_TOL(total, sum, DensityTest::tolerances(platform).sameEnergy);
    // The test is only meaningful if both terms matter.
    ASSERT(fabs(sum) > 1.0);
}

static void runTests(const string& platform) {
    for (bool periodic : {false, true})
        for (bool self : {false, true})
            testEnergies(platform, periodic, self);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
