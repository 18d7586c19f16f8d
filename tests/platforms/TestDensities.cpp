/* CustomDensityForce::getDensities against a direct O(N^2) sum, for 3D systems with two
 * types and varied weights: no cutoff, a non-periodic cutoff and a periodic box, with and
 * without the self term, with type-specific and general density functions. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static const double PI = 3.14159265358979323846;

static double uniform(mt19937& generator) {
    return (generator() + 0.5) / 4294967296.0;
}

static double lucy3d(double r, double h) {
    double q = r / h;
    return q >= 1 ? 0 : 105 / (16 * PI * h * h * h) * (1 + 3 * q) * pow(1 - q, 3);
}

static double wendland3d(double r, double h) {
    double q = r / h;
    return q >= 1 ? 0 : 21 / (2 * PI * h * h * h) * pow(1 - q, 4) * (1 + 4 * q);
}

static double quartic3d(double r, double h) {
    double q = r / h;
    return q >= 1 ? 0 : 105 / (32 * PI * h * h * h) * pow(1 - q * q, 2);
}

/** Which density functions a case uses: four type-specific ones, or a general one and one override. */
enum FunctionSet { Specific, GeneralWithOverride };

static double handF(FunctionSet set, int ti, int tj, double r) {
    if (set == Specific) {
        if (ti == 0 && tj == 0) return lucy3d(r, 2.0);
        if (ti == 0 && tj == 1) return 0.5 * exp(-r);  // nonzero at the cutoff: the cutoff must be honoured
        if (ti == 1 && tj == 0) return 3 * wendland3d(r, 1.8);
        return 1.5 - 0.2 * r * r;
    }
    if (ti == 1 && tj == 0) return 0.5 * exp(-r);
    return quartic3d(r, 2.1);
}

static void setFunctions(CustomDensityForce& force, FunctionSet set) {
    force.setEmbeddingFunction("rho^2", 0);
    force.setEmbeddingFunction("0.5*m*rho", 1);
    if (set == Specific) {
        force.setDensityFunction("lucy3d(r,2.0)", 0, 0);
        force.setDensityFunction("0.5*exp(-r)", 0, 1);
        force.setDensityFunction("3*wendland3d(r,1.8)", 1, 0);
        force.setDensityFunction("1.5-0.2*r^2", 1, 1);
    }
    else {
        force.setDensityFunction("quartic3d(r,2.1)");
        force.setDensityFunction("0.5*exp(-r)", 1, 0);
    }
}

struct Case {
    CustomDensityForce::NonbondedMethod method;
    bool self;
    FunctionSet set;
};

static void checkCase(const string& platformName, const Case& c) {
    const int n = 60;
    const double cutoff = 2.2;
    const Vec3 box(5.0, 5.5, 6.0);
    bool periodic = (c.method == CustomDensityForce::CutoffPeriodic);
    mt19937 generator(1234 + 7 * (int) c.method + (c.self ? 1 : 0) + 100 * (int) c.set);
    vector<Vec3> pos(n);
    vector<int> types(n);
    vector<double> weights(n);
    for (int i = 0; i < n; i++) {
        if (periodic)  // some particles lie outside the reference box, to be wrapped
            pos[i] = Vec3(box[0] * (2 * uniform(generator) - 0.5), box[1] * (2 * uniform(generator) - 0.5),
                          box[2] * (2 * uniform(generator) - 0.5));
        else
            pos[i] = Vec3(4.0 * uniform(generator), 4.0 * uniform(generator), 4.0 * uniform(generator));
        types[i] = uniform(generator) < 0.4 ? 1 : 0;
        weights[i] = 0.5 + 1.5 * uniform(generator);
    }
    types[0] = 0;
    types[1] = 1;

    System system;
    if (periodic)
        system.setDefaultPeriodicBoxVectors(Vec3(box[0], 0, 0), Vec3(0, box[1], 0), Vec3(0, 0, box[2]));
    CustomDensityForce* force = new CustomDensityForce();
    setFunctions(*force, c.set);
    force->setNonbondedMethod(c.method);
    force->setCutoffDistance(cutoff);
    force->setIncludeSelfDensity(c.self);
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        force->addParticle(types[i], weights[i]);
    }
    system.addForce(force);
    ASSERT_EQUAL(periodic, force->usesPeriodicBoundaryConditions());
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(pos);
    vector<double> densities = force->getDensities(context);
    ASSERT_EQUAL(n, (int) densities.size());

    // The direct sum.
    bool useCutoff = (c.method != CustomDensityForce::NoCutoff);
    vector<double> expected(n);
    int pairsCut = 0;
    double expectedEnergy = 0;
    for (int i = 0; i < n; i++) {
        double rho = c.self ? weights[i] * handF(c.set, types[i], types[i], 0.0) : 0.0;
        for (int j = 0; j < n; j++) {
            if (j == i)
                continue;
            Vec3 d = pos[i] - pos[j];
            if (periodic)
                for (int k = 0; k < 3; k++)
                    d[k] -= box[k] * floor(d[k] / box[k] + 0.5);
            double r = sqrt(d.dot(d));
            if (useCutoff && r >= cutoff) {
                pairsCut++;
                continue;
            }
            rho += weights[j] * handF(c.set, types[i], types[j], r);
        }
        expected[i] = rho;
        expectedEnergy += (types[i] == 0 ? rho * rho : 0.5 * weights[i] * rho);
    }
    if (useCutoff)
        ASSERT(pairsCut > 0);
    stringstream where;
    where << platformName << ", method " << c.method << ", self " << c.self << ", functions " << c.set;
    for (int i = 0; i < n; i++) {
        if (!(fabs(expected[i] - densities[i]) <= DensityTest::tolerances(platformName).handEnergy * max(1.0, fabs(expected[i])))) {
            stringstream message;
            message.precision(15);
            message << "density of particle " << i << " (type " << types[i] << ") for " << where.str() << ": expected "
                    << expected[i] << ", found " << densities[i];
            throw OpenMMException(message.str());
        }
    }
    // The energy is the embedding function of those densities.
    double energy = context.getState(State::Energy).getPotentialEnergy();
    if (!(fabs(expectedEnergy - energy) <= DensityTest::tolerances(platformName).handEnergy * max(1.0, fabs(expectedEnergy)))) {
        stringstream message;
        message.precision(15);
        message << "energy for " << where.str() << ": expected " << expectedEnergy << ", found " << energy;
        throw OpenMMException(message.str());
    }
}

static void testDensities(const string& platformName) {
    const CustomDensityForce::NonbondedMethod methods[] = {CustomDensityForce::NoCutoff, CustomDensityForce::CutoffNonPeriodic,
                                                           CustomDensityForce::CutoffPeriodic};
    for (CustomDensityForce::NonbondedMethod method : methods)
        for (int self = 0; self < 2; self++)
            for (int set = 0; set < 2; set++) {
                Case c = {method, self == 1, (FunctionSet) set};
                checkCase(platformName, c);
            }
}

/** Moving particles changes the densities returned (the values follow the current state). */
static void testDensitiesFollowPositions(const string& platformName) {
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("rho");
    force->setDensityFunction("lucy3d(r,2.0)");
    force->setIncludeSelfDensity(false);
    for (int i = 0; i < 2; i++) {
        system.addParticle(1.0);
        force->addParticle(0, 1.0 + i);
    }
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    const double distances[] = {0.3, 1.2, 2.5};
    for (double r : distances) {
        context.setPositions({Vec3(0, 0, 0), Vec3(0, r, 0)});
        vector<double> rho = force->getDensities(context);
        ASSERT_EQUAL_TOL(2.0 * lucy3d(r, 2.0), rho[0], DensityTest::tolerances(platformName).sameEnergy);  // weight of particle 1 is 2
        ASSERT_EQUAL_TOL(1.0 * lucy3d(r, 2.0), rho[1], DensityTest::tolerances(platformName).sameEnergy);
    }
}

static void runTests(const string& platform) {
    testDensities(platform);
    testDensitiesFollowPositions(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
