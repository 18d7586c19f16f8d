/* Global parameters, energy parameter derivatives, the self-density switch, changing
 * particle parameters in a Context, and force groups, each against a hand computation. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/HarmonicBondForce.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static const double PI = 3.14159265358979323846;

static void checkRelative(double expected, double found, double tol, const string& what) {
    double scale = max(fabs(expected), 1e-300);
    if (!(fabs(expected - found) <= tol * scale)) {
        stringstream message;
        message.precision(17);
        message << what << ": expected " << expected << ", found " << found << " (relative difference "
                << fabs(expected - found) / scale << ", tolerance " << tol << ")";
        throw OpenMMException(message.str());
    }
}

static double uniform(mt19937& generator) {
    return (generator() + 0.5) / 4294967296.0;
}

/** Lucy's 3D kernel, written out here: 105/(16 pi h^3) (1 + 3q)(1 - q)^3. */
static double lucy3d(double r, double h) {
    double q = r / h;
    return q >= 1 ? 0 : 105 / (16 * PI * h * h * h) * (1 + 3 * q) * pow(1 - q, 3);
}

static double wendland3d(double r, double h) {
    double q = r / h;
    return q >= 1 ? 0 : 21 / (2 * PI * h * h * h) * pow(1 - q, 4) * (1 + 4 * q);
}

typedef function<double(int, int, double)> PairFunction;     // (type i, type j, r)
typedef function<double(int, double, double)> EmbedFunction;  // (type, rho, m)

/** E = sum_i F(rho_i) + sum_{i<j} phi(r_ij), with every pair interacting (NoCutoff). */
static double handEnergy(const vector<Vec3>& pos, const vector<int>& types, const vector<double>& weights, bool self,
                         PairFunction f, EmbedFunction embed, PairFunction phi) {
    int n = pos.size();
    double energy = 0;
    for (int i = 0; i < n; i++) {
        double rho = self ? weights[i] * f(types[i], types[i], 0.0) : 0.0;
        for (int j = 0; j < n; j++) {
            if (j == i)
                continue;
            Vec3 d = pos[i] - pos[j];
            rho += weights[j] * f(types[i], types[j], sqrt(d.dot(d)));
        }
        energy += embed(types[i], rho, weights[i]);
        for (int j = i + 1; j < n; j++) {
            Vec3 d = pos[i] - pos[j];
            energy += phi(types[i], types[j], sqrt(d.dot(d)));
        }
    }
    return energy;
}

static void randomSystem(int n, double side, unsigned seed, vector<Vec3>& pos, vector<double>& weights) {
    mt19937 generator(seed);
    pos.resize(n);
    weights.resize(n);
    for (int i = 0; i < n; i++) {
        pos[i] = Vec3(side * uniform(generator), side * uniform(generator), side * uniform(generator));
        weights[i] = 0.5 + uniform(generator);
    }
}

static double energyOf(Context& context, int groups = -1) {
    return context.getState(State::Energy, false, groups).getPotentialEnergy();
}

/** Central finite difference of the energy with respect to a global parameter. */
static double finiteDifference(Context& context, const string& name, double value) {
    double d = 1e-4 * fabs(value);
    context.setParameter(name, value + d);
    double plus = energyOf(context);
    context.setParameter(name, value - d);
    double minus = energyOf(context);
    context.setParameter(name, value);
    return (plus - minus) / (2 * d);
}

static void testGlobalParameters(const string& platformName) {
    const int n = 24;
    vector<Vec3> pos;
    vector<double> weights;
    randomSystem(n, 2.2, 11, pos, weights);
    vector<int> types(n, 0);
    double A = 0.7, rho0 = 0.3, h = 1.4, B = 0.2, s = 0.5;

    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("A", A);
    force->addGlobalParameter("rho0", rho0);
    force->addGlobalParameter("h", h);
    force->addGlobalParameter("B", B);
    force->addGlobalParameter("s", s);
    force->setEmbeddingFunction("A*(rho-rho0)^2");
    force->setDensityFunction("lucy3d(r,h)");
    force->setPairFunction("B*exp(-r/s)");
    force->addEnergyParameterDerivative("A");
    force->addEnergyParameterDerivative("h");
    force->addEnergyParameterDerivative("s");
    force->addEnergyParameterDerivative("B");
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        force->addParticle(0, weights[i]);
    }
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(pos);

    auto hand = [&](double A, double rho0, double h, double B, double s) {
        return handEnergy(pos, types, weights, true,
                          [h](int, int, double r) { return lucy3d(r, h); },
                          [A, rho0](int, double rho, double) { return A * (rho - rho0) * (rho - rho0); },
                          [B, s](int, int, double r) { return B * exp(-r / s); });
    };
    string where = " (" + platformName + ")";
    double e0 = energyOf(context);
    checkRelative(hand(A, rho0, h, B, s), e0, DensityTest::tolerances(platformName).handEnergy, "energy at the default parameters" + where);

    // The energy is linear in A, and each change of A gives the recomputed energy.
    context.setParameter("A", 2.5 * A);
    double e1 = energyOf(context);
    checkRelative(hand(2.5 * A, rho0, h, B, s), e1, DensityTest::tolerances(platformName).handEnergy, "energy after A -> 2.5 A" + where);
    context.setParameter("A", 4.0 * A);
    double e2 = energyOf(context);
    checkRelative((e1 - e0) * (4.0 - 1.0) / (2.5 - 1.0), e2 - e0, DensityTest::tolerances(platformName).energyDifference, "linearity in A" + where);
    ASSERT_EQUAL_TOL(4.0 * A, context.getParameter("A"), 0);
    context.setParameter("A", A);
    checkRelative(e0, energyOf(context), DensityTest::tolerances(platformName).sameEnergy, "energy after restoring A" + where);

    // Changing h (inside the kernel) and rho0.
    context.setParameter("h", 1.9);
    checkRelative(hand(A, rho0, 1.9, B, s), energyOf(context), DensityTest::tolerances(platformName).handEnergy, "energy after h -> 1.9" + where);
    context.setParameter("rho0", 0.45);
    checkRelative(hand(A, 0.45, 1.9, B, s), energyOf(context), DensityTest::tolerances(platformName).handEnergy, "energy after rho0 -> 0.45" + where);
    context.setParameter("h", h);
    context.setParameter("rho0", rho0);

    // Energy parameter derivatives: analytic where it is simple, finite differences otherwise.
    State state = context.getState(State::ParameterDerivatives | State::Energy);
    checkRelative(e0, state.getPotentialEnergy(), DensityTest::tolerances(platformName).sameEnergy, "energy with the derivatives" + where);
    map<string, double> derivs = state.getEnergyParameterDerivatives();
    ASSERT(derivs.count("A") == 1 && derivs.count("h") == 1 && derivs.count("B") == 1 && derivs.count("s") == 1);
    double embeddingOverA = hand(1.0, rho0, h, 0.0, s);  // sum (rho - rho0)^2
    double pairOverB = hand(0.0, rho0, h, 1.0, s);       // sum exp(-r/s)
    checkRelative(embeddingOverA, derivs["A"], DensityTest::tolerances(platformName).handEnergy, "dE/dA" + where);
    checkRelative(pairOverB, derivs["B"], DensityTest::tolerances(platformName).handEnergy, "dE/dB" + where);
    double fdH = finiteDifference(context, "h", h);
    double fdS = finiteDifference(context, "s", s);
    checkRelative(fdH, derivs["h"], DensityTest::tolerances(platformName).finiteDifference, "dE/dh (h inside lucy3d)" + where);
    checkRelative(fdS, derivs["s"], DensityTest::tolerances(platformName).finiteDifference, "dE/ds (s in the pair function)" + where);
    // The finite differences themselves agree with the hand energy's.
    double d = 1e-4 * h;
    checkRelative((hand(A, rho0, h + d, B, s) - hand(A, rho0, h - d, B, s)) / (2 * d), fdH, DensityTest::tolerances(platformName).finiteDifference, "hand dE/dh" + where);
    ASSERT(fabs(derivs["h"]) > 1e-3 && fabs(derivs["s"]) > 1e-3);
    // A parameter with no requested derivative: the requested ones are unchanged by it.
    context.setParameter("rho0", 0.5);
    map<string, double> derivs2 = context.getState(State::ParameterDerivatives).getEnergyParameterDerivatives();
    checkRelative(hand(1.0, 0.5, h, 0.0, s), derivs2["A"], DensityTest::tolerances(platformName).handEnergy, "dE/dA at rho0 = 0.5" + where);
    context.setParameter("rho0", rho0);
}

static void testSelfDensity(const string& platformName) {
    const int n = 20;
    vector<Vec3> pos;
    vector<double> weights;
    randomSystem(n, 2.0, 23, pos, weights);
    vector<int> types(n, 0);
    const double h = 1.3;
    double energies[2];
    for (int self = 0; self < 2; self++) {
        System system;
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("m*(rho-1)^2");
        force->setDensityFunction("wendland3d(r,1.3)");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(h);
        force->setIncludeSelfDensity(self == 1);
        ASSERT_EQUAL(self == 1, force->getIncludeSelfDensity());
        for (int i = 0; i < n; i++) {
            system.addParticle(1.0);
            force->addParticle(0, weights[i]);
        }
        system.addForce(force);
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(platformName));
        context.setPositions(pos);
        energies[self] = energyOf(context);
        // Independent sum: rho_i = [m_i w(0)] + sum_j m_j w(r_ij); E = sum_i m_i (rho_i - 1)^2.
        double expected = 0;
        for (int i = 0; i < n; i++) {
            double rho = self ? weights[i] * 21 / (2 * PI * h * h * h) : 0.0;
            for (int j = 0; j < n; j++)
                if (j != i)
                    rho += weights[j] * wendland3d(sqrt((pos[i] - pos[j]).dot(pos[i] - pos[j])), h);
            expected += weights[i] * (rho - 1) * (rho - 1);
        }
        checkRelative(expected, energies[self], DensityTest::tolerances(platformName).handEnergy, string(self ? "with" : "without") + " the self density (" + platformName + ")");
    }
    ASSERT(fabs(energies[0] - energies[1]) > 0.01 * fabs(energies[1]));
}

static void testUpdateParameters(const string& platformName) {
    const int n = 22;
    vector<Vec3> pos;
    vector<double> weights;
    randomSystem(n, 2.4, 37, pos, weights);
    vector<int> types(n);
    for (int i = 0; i < n; i++)
        types[i] = i % 2;

    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.8*(rho-0.4)^2", 0);
    force->setEmbeddingFunction("-m*sqrt(rho)", 1);
    force->setDensityFunction("lucy3d(r,1.5)", 0, 0);
    force->setDensityFunction("0.5*lucy3d(r,1.5)", 0, 1);
    force->setDensityFunction("2*lucy3d(r,1.5)", 1, 0);
    force->setDensityFunction("wendland3d(r,1.7)", 1, 1);
    force->setPairFunction("0.1*exp(-2*r)", 0, 1);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.7);
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        force->addParticle(types[i], weights[i]);
    }
    system.addForce(force);

    auto hand = [&]() {
        return handEnergy(pos, types, weights, true,
                          [](int ti, int tj, double r) {
                              if (ti == 0 && tj == 0) return lucy3d(r, 1.5);
                              if (ti == 0 && tj == 1) return 0.5 * lucy3d(r, 1.5);
                              if (ti == 1 && tj == 0) return 2 * lucy3d(r, 1.5);
                              return wendland3d(r, 1.7);
                          },
                          [](int t, double rho, double m) { return t == 0 ? 0.8 * (rho - 0.4) * (rho - 0.4) : -m * sqrt(rho); },
                          [](int ti, int tj, double r) { return (ti != tj && r < 1.7) ? 0.1 * exp(-2 * r) : 0.0; });
    };

    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(pos);
    string where = " (" + platformName + ")";
    double before = energyOf(context);
    checkRelative(hand(), before, DensityTest::tolerances(platformName).handEnergy, "energy with two types" + where);

    // Change some types and weights, copy them to the Context.
    for (int i = 0; i < n; i += 3) {
        types[i] = 1 - types[i];
        weights[i] *= 1.7;
        force->setParticleParameters(i, types[i], weights[i]);
    }
    int t;
    double m;
    force->getParticleParameters(3, t, m);
    ASSERT_EQUAL(types[3], t);
    ASSERT_EQUAL_TOL(weights[3], m, 0);
    // Not yet copied: the Context still has the old parameters.
    checkRelative(before, energyOf(context), DensityTest::tolerances(platformName).sameEnergy, "energy before updateParametersInContext" + where);
    force->updateParametersInContext(context);
    double after = energyOf(context);
    ASSERT(fabs(after - before) > 1e-3 * fabs(before));
    checkRelative(hand(), after, DensityTest::tolerances(platformName).handEnergy, "energy after updateParametersInContext" + where);
    VerletIntegrator integrator2(0.001);
    Context fresh(system, integrator2, Platform::getPlatformByName(platformName));
    fresh.setPositions(pos);
    State freshState = fresh.getState(State::Energy | State::Forces);
    State updatedState = context.getState(State::Energy | State::Forces);
    checkRelative(freshState.getPotentialEnergy(), updatedState.getPotentialEnergy(), DensityTest::tolerances(platformName).sameEnergy, "updated vs fresh Context" + where);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            ASSERT_EQUAL_TOL(freshState.getForces()[i][k], updatedState.getForces()[i][k], DensityTest::tolerances(platformName).sameForce);
    vector<double> rhoUpdated = force->getDensities(context), rhoFresh = force->getDensities(fresh);
    for (int i = 0; i < n; i++)
        ASSERT_EQUAL_TOL(rhoFresh[i], rhoUpdated[i], DensityTest::tolerances(platformName).sameEnergy);
}

static void testForceGroups(const string& platformName) {
    const int n = 12;
    vector<Vec3> pos;
    vector<double> weights;
    randomSystem(n, 1.8, 41, pos, weights);
    vector<int> types(n, 0);
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("(rho-2)^2");
    force->setDensityFunction("lucy3d(r,1.2)");
    for (int i = 0; i < n; i++) {
        system.addParticle(1.0);
        force->addParticle(0, weights[i]);
    }
    force->setForceGroup(2);
    system.addForce(force);
    HarmonicBondForce* bond = new HarmonicBondForce();
    // r0 and k exact in float: OpenMM's GPU platforms keep a HarmonicBondForce's parameters
    // in float even in double precision (r0 = 0.1 would move the bond energy by 2.7e-9).
    bond->addBond(0, 1, 0.125, 50.0);
    system.addForce(bond);  // group 0
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(pos);

    double expectedDensity = handEnergy(pos, types, weights, true, [](int, int, double r) { return lucy3d(r, 1.2); },
                                        [](int, double rho, double) { return (rho - 2) * (rho - 2); },
                                        [](int, int, double) { return 0.0; });
    double r01 = sqrt((pos[0] - pos[1]).dot(pos[0] - pos[1]));
    double expectedBond = 0.5 * 50.0 * (r01 - 0.125) * (r01 - 0.125);
    string where = " (" + platformName + ")";
    checkRelative(expectedDensity, energyOf(context, 1 << 2), DensityTest::tolerances(platformName).handEnergy, "group 2 energy" + where);
    checkRelative(expectedBond, energyOf(context, 1 << 0), DensityTest::tolerances(platformName).handEnergy, "group 0 energy" + where);
    checkRelative(expectedDensity + expectedBond, energyOf(context), DensityTest::tolerances(platformName).handEnergy, "all groups" + where);
    ASSERT_EQUAL_TOL(0.0, energyOf(context, 1 << 1), 0);
    // Forces of group 0 only: nothing on the particles outside the bond.
    State bondOnly = context.getState(State::Forces, false, 1 << 0);
    for (int i = 2; i < n; i++)
        ASSERT_EQUAL_VEC(Vec3(0, 0, 0), bondOnly.getForces()[i], 0);
    State densityOnly = context.getState(State::Forces, false, 1 << 2);
    State all = context.getState(State::Forces);
    double largest = 0;
    for (int i = 0; i < n; i++) {
        ASSERT_EQUAL_VEC(all.getForces()[i], densityOnly.getForces()[i] + bondOnly.getForces()[i], DensityTest::tolerances(platformName).sameForce);
        largest = max(largest, sqrt(densityOnly.getForces()[i].dot(densityOnly.getForces()[i])));
    }
    ASSERT(largest > 1e-3);
}

static void runTests(const string& platform) {
    testGlobalParameters(platform);
    testSelfDensity(platform);
    testUpdateParameters(platform);
    testForceGroups(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
