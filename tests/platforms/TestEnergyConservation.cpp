/* NVE dynamics of a small 2D SPH-like drop with VerletIntegrator: total energy is
 * conserved with the error of a second-order integrator (it scales as dt^2) and total
 * momentum is conserved to rounding.  This checks that forces are the exact negative
 * gradient of the energy along a real trajectory, on every platform. */

#include "CustomDensityForce.h"
#include "DensityTestTolerances.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <cstdint>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

// Bound on max |E(t) - E(0)| / KE(0) at dt = 0.02 over t = 100 (N = 91).  Measured on the
// Reference platform: 1.9e-4 (and 1.8e-4 to 2.0e-4 for three other random seeds); the bound is
// 8x that.  At dt = 0.08 the error is 3.5e-3 (ratio 18.8; 13.6 to 15.1 for the other seeds).
static const double ENERGY_BOUND = 1.5e-3;

/** A uniform number in [0, 1) from the 32-bit Mersenne twister (portable across libraries). */
static double uniform(mt19937& generator) {
    return (generator() + 0.5) / 4294967296.0;
}

struct RunResult {
    double maxRelativeEnergyError;  // max |E(t) - E(0)| / KE(0) over the samples
    double maxMomentumChange;       // max |P(t) - P(0)| (any component)
    double kineticEnergy0;
    double energy0;
};

/**
 * A hexagonal patch of N = 1 + 3n(n+1) particles at unit number density, randomly
 * displaced, with random in-plane velocities (KE/N = 0.01), in the plane z = 0.
 */
static void buildDrop(int n, vector<Vec3>& positions, vector<Vec3>& velocities) {
    const double spacing = sqrt(2 / sqrt(3.0));
    mt19937 generator(20240617);
    positions.clear();
    for (int i = -n; i <= n; i++)
        for (int j = -n; j <= n; j++) {
            int k = -i - j;
            if (abs(k) > n)
                continue;
            double x = spacing * (i + 0.5 * j), y = spacing * (0.5 * sqrt(3.0) * j);
            x += 0.05 * spacing * (2 * uniform(generator) - 1);
            y += 0.05 * spacing * (2 * uniform(generator) - 1);
            positions.push_back(Vec3(x, y, 0));
        }
    int numParticles = positions.size();
    ASSERT_EQUAL(1 + 3 * n * (n + 1), numParticles);
    velocities.resize(numParticles);
    double ke = 0;
    for (int i = 0; i < numParticles; i++) {
        velocities[i] = Vec3(2 * uniform(generator) - 1, 2 * uniform(generator) - 1, 0);
        ke += 0.5 * velocities[i].dot(velocities[i]);
    }
    double scale = sqrt(0.01 * numParticles / ke);
    for (Vec3& v : velocities)
        v *= scale;
}

static RunResult runDrop(const string& platformName, double dt, int numSteps, int sampleEvery) {
    vector<Vec3> positions, velocities;
    buildDrop(5, positions, velocities);
    int numParticles = positions.size();
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("(rho-1)^2/2");
    force->setDensityFunction("lucy2d(r,3)");
    force->setPairFunction("lucy2d(r,1)");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(3.0);
    for (int i = 0; i < numParticles; i++) {
        system.addParticle(1.0);
        force->addParticle(0, 1.0);
    }
    system.addForce(force);
    VerletIntegrator integrator(dt);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(positions);
    context.setVelocities(velocities);

    RunResult result;
    result.maxRelativeEnergyError = 0;
    result.maxMomentumChange = 0;
    Vec3 momentum0;
    for (int step = 0; step <= numSteps; step += sampleEvery) {
        if (step > 0)
            integrator.step(sampleEvery);
        State state = context.getState(State::Energy | State::Velocities | State::Forces);
        const vector<Vec3>& v = state.getVelocities();
        const vector<Vec3>& f = state.getForces();
        // Leapfrog velocities lag half a step: the on-step velocity is v + (dt/2) F/m.
        double ke = 0;
        Vec3 momentum;
        for (int i = 0; i < numParticles; i++) {
            Vec3 onStep = v[i] + f[i] * (0.5 * dt);
            ke += 0.5 * onStep.dot(onStep);
            momentum += v[i];
            ASSERT(f[i][2] == 0 && v[i][2] == 0);  // the motion stays in the plane
        }
        // OpenMM's own (shifted) kinetic energy for Verlet is the same quantity (a GPU platform
        // sums it on the device, in float in single and mixed precision).
        ASSERT_EQUAL_TOL(ke, state.getKineticEnergy(), std::max(1e-10, DensityTest::tolerances(platformName).sameEnergy));
        double energy = ke + state.getPotentialEnergy();
        if (step == 0) {
            result.kineticEnergy0 = ke;
            result.energy0 = energy;
            momentum0 = momentum;
        }
        result.maxRelativeEnergyError = max(result.maxRelativeEnergyError, fabs(energy - result.energy0) / result.kineticEnergy0);
        for (int k = 0; k < 3; k++)
            result.maxMomentumChange = max(result.maxMomentumChange, fabs(momentum[k] - momentum0[k]));
    }
    return result;
}

static void testEnergyConservation(const string& platformName) {
    // The same trajectory time (t = 100) with dt and 4 dt, sampled at the same times.
    const double dt = 0.02;
    RunResult fine = runDrop(platformName, dt, 5000, 20);
    RunResult coarse = runDrop(platformName, 4 * dt, 1250, 5);
    double ratio = coarse.maxRelativeEnergyError / fine.maxRelativeEnergyError;
    cout << platformName << ": KE(0) = " << fine.kineticEnergy0 << ", E(0) = " << fine.energy0
         << ", max |dE|/KE(0): dt=" << dt << " " << fine.maxRelativeEnergyError << ", dt=" << 4 * dt << " "
         << coarse.maxRelativeEnergyError << ", ratio " << ratio << "; max |dP| " << fine.maxMomentumChange << ", "
         << coarse.maxMomentumChange << endl;
    ASSERT_EQUAL_TOL(0.01 * 91, fine.kineticEnergy0, 0.2);  // the set-up is what it claims to be
    ASSERT(fine.maxRelativeEnergyError < ENERGY_BOUND);
    ASSERT(fine.maxRelativeEnergyError > 0);
    ASSERT(ratio > 8 && ratio < 32);  // Verlet's energy error scales as dt^2
    ASSERT(fine.maxMomentumChange < DensityTest::tolerances(platformName).momentum);
    ASSERT(coarse.maxMomentumChange < DensityTest::tolerances(platformName).momentum);
}

static void runTests(const string& platform) {
    testEnergyConservation(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
