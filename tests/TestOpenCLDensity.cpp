/* The common-compute (GPU) kernel on OpenMM's OpenCL platform against the Reference kernel,
 * in single, mixed and double precision (OPENMM_DENSITY_TEST_PRECISION=single|mixed|double
 * limits the run to one; OPENMM_DENSITY_GPU_PLATFORM=CUDA runs it on CUDA, as
 * scripts/gpu-check does; OPENMM_DENSITY_PLUGIN_PATH overrides the build tree's plugin
 * folder).  On this machine OpenCL is PoCL, OpenCL's CPU code path.
 *
 * Each case builds one System and compares, OpenCL against Reference: the energy, every
 * force, the densities, the per-particle virials and energies, and the energy-parameter
 * derivatives; then updates a global parameter and the particle parameters and compares
 * again.  Cases: a two-type 3D model (type-dependent F, f, phi, self density, global
 * parameters) in a rectangular periodic box, a triclinic box, without cutoff, with a
 * non-periodic cutoff, OpenMM's six tabulated-function classes inside the expressions, a
 * System in which other forces use another cutoff and periodicity (and a force group), and
 * atom reordering; the triclinic case also with the warp-style tile passes that GPUs run
 * (PoCL, a CPU device, gets the one-thread-per-tile passes by default).  Also: forces
 * against finite differences of the OpenCL energy (double), and the non-finite errors
 * naming the particle.
 *
 * Tolerances (relative energy; force error relative to the largest force), per precision:
 *  - double: 1e-9 / 1e-8.  Everything is double; the fixed-point sums (rho 2^-40, forces
 *    OpenMM's 2^-32 per unit) add about 1e-12 / 1e-10 absolute per atom.  Tabulated functions: 2e-6 / 2e-6, because OpenMM keeps
 *    table coefficients as float on every precision.
 *  - mixed: 2e-5 / 5e-5.  Positions and pair terms are float (about 1e-7 relative each; the
 *    energy is a sum of N terms of either sign); F(rho) and the energy sums are double.
 *  - single: 1e-4 / 2e-4.  As mixed, with F(rho) and the energy accumulated in float too.
 */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "GBTestHelpers.h"
#include "SixTablesModel.h"
#include "openmm/Context.h"
#include "openmm/NonbondedForce.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

/** The platform under test: OpenCL unless OPENMM_DENSITY_GPU_PLATFORM names another. */
string gpuPlatform() {
    const char* name = getenv("OPENMM_DENSITY_GPU_PLATFORM");
    return name == NULL ? "OpenCL" : name;
}

struct Tolerance {
    double energy, force;
};

Tolerance tolerance(const string& precision, bool tables) {
    if (precision == "double")
        return tables ? Tolerance{2e-6, 2e-6} : Tolerance{1e-9, 1e-8};
    if (precision == "mixed")
        return Tolerance{2e-5, 5e-5};
    return Tolerance{1e-4, 2e-4};
}

/** A System to compare: the force is at index forceIndex; other forces may follow. */
struct Case {
    string name;
    System system;
    vector<Vec3> positions;
    int forceIndex = 0;
    bool tables = false;
    string derivative;  // an energy-parameter derivative to compare, if any
    string parameter;   // a global parameter to change in the running Context, if any
    CustomDensityForce& force() {
        return dynamic_cast<CustomDensityForce&>(system.getForce(forceIndex));
    }
};

/** The two-type model of GBTestHelpers, with the built-in kernels written out. */
CustomDensityForce* twoTypeForce(bool includeSelf) {
    GBTest::TwoTypeModel model;
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("embedScale", 1.0);
    force->addGlobalParameter("pairScale", 1.0);
    force->addEnergyParameterDerivative("embedScale");
    force->addEnergyParameterDerivative("pairScale");
    for (int t = 0; t < 2; t++)
        force->setEmbeddingFunction("embedScale*(" + model.embedding(t) + ")", t);
    for (int ti = 0; ti < 2; ti++)
        for (int tj = 0; tj < 2; tj++)
            force->setDensityFunction("pairScale*(" + model.explicitDensity(ti, tj) + ")", ti, tj);
    force->setPairFunction("pairScale*(" + model.explicitPair(0, 0) + ")", 0, 0);
    force->setPairFunction(model.explicitPair(0, 1), 0, 1);
    force->setPairFunction("pairScale^2*(" + model.explicitPair(1, 1) + ")", 1, 1);
    force->setCutoffDistance(GBTest::TWO_TYPE_CUTOFF);
    force->setIncludeSelfDensity(includeSelf);
    return force;
}

/** n particles of two types with weights 0.5-1.5, uniform in the box [0,L)^3, no two closer than 0.3. */
void addParticles(Case& c, CustomDensityForce* force, int n, const Vec3& extent, unsigned seed) {
    mt19937 random(seed);
    uniform_real_distribution<double> uniform(0.0, 1.0);
    while ((int) c.positions.size() < n) {
        Vec3 p(extent[0] * uniform(random), extent[1] * uniform(random), extent[2] * uniform(random));
        bool clear = true;
        for (const Vec3& q : c.positions)
            clear = clear && sqrt((p - q).dot(p - q)) > 0.3;
        if (!clear)
            continue;
        c.positions.push_back(p);
        c.system.addParticle(1.0);
        force->addParticle(c.positions.size() % 3 == 0 ? 1 : 0, 0.5 + uniform(random));
    }
    c.forceIndex = c.system.addForce(force);
}

unique_ptr<Context> makeContext(Case& c, VerletIntegrator& integrator, const string& platform, const string& precision) {
    map<string, string> properties;
    if (platform != "Reference")
        properties["Precision"] = precision;
    unique_ptr<Context> context(new Context(c.system, integrator, Platform::getPlatformByName(platform), properties));
    context->setPositions(c.positions);
    return context;
}

double maxNorm(const vector<Vec3>& forces) {
    double largest = 0;
    for (const Vec3& f : forces)
        largest = max(largest, sqrt(f.dot(f)));
    return largest;
}

void check(bool ok, const string& what) {
    if (!ok)
        throw OpenMMException(what);
}

/** OpenCL against Reference for the current state of both contexts. */
void compareStates(Case& c, Context& reference, Context& opencl, const Tolerance& tol, const string& what) {
    CustomDensityForce& force = c.force();
    vector<double> rhoExpected = force.getDensities(reference), rhoActual = force.getDensities(opencl);
    double rhoScale = 0;
    for (double r : rhoExpected)
        rhoScale = max(rhoScale, fabs(r));
    for (int i = 0; i < (int) rhoExpected.size(); i++)
        check(fabs(rhoExpected[i] - rhoActual[i]) <= tol.force * rhoScale,
              what + ": density of particle " + to_string(i) + " " + to_string(rhoActual[i]) + ", Reference " + to_string(rhoExpected[i]));
    int groups = 1 << c.force().getForceGroup();
    int flags = State::Energy | State::Forces | (c.derivative.empty() ? 0 : State::ParameterDerivatives);
    State expected = reference.getState(flags, false, groups);
    State actual = opencl.getState(flags, false, groups);
    double energyError = DensityTest::relativeDifference(expected.getPotentialEnergy(), actual.getPotentialEnergy());
    char text[200];
    snprintf(text, sizeof(text), ": energy %.12g, Reference %.12g (relative error %.3g)", actual.getPotentialEnergy(),
             expected.getPotentialEnergy(), energyError);
    check(energyError <= tol.energy, what + text);
    double scale = max(1e-30, maxNorm(expected.getForces()));
    for (int i = 0; i < (int) c.positions.size(); i++) {
        Vec3 d = actual.getForces()[i] - expected.getForces()[i];
        double error = sqrt(d.dot(d)) / scale;
        check(error <= tol.force, what + ": force on particle " + to_string(i) + " differs by " + to_string(error) +
                                  " of the largest force");
    }
    if (!c.derivative.empty()) {
        double e = expected.getEnergyParameterDerivatives().at(c.derivative);
        double a = actual.getEnergyParameterDerivatives().at(c.derivative);
        check(DensityTest::relativeDifference(e, a) <= 10 * tol.energy,
              what + ": dE/d" + c.derivative + " " + to_string(a) + ", Reference " + to_string(e));
    }
    vector<vector<double> > virialExpected = force.getParticleVirials(reference), virialActual = force.getParticleVirials(opencl);
    double virialScale = 0;
    for (auto& v : virialExpected)
        for (double x : v)
            virialScale = max(virialScale, fabs(x));
    for (int i = 0; i < (int) virialExpected.size(); i++)
        for (int k = 0; k < 6; k++)
            check(fabs(virialExpected[i][k] - virialActual[i][k]) <= tol.force * virialScale,
                  what + ": virial component " + to_string(k) + " of particle " + to_string(i));
    vector<double> energyExpected = force.getParticleEnergies(reference), energyActual = force.getParticleEnergies(opencl);
    double sum = 0, energyScale = 0;
    for (int i = 0; i < (int) energyExpected.size(); i++) {
        sum += energyActual[i];
        energyScale = max(energyScale, fabs(energyExpected[i]));
    }
    for (int i = 0; i < (int) energyExpected.size(); i++)
        check(fabs(energyExpected[i] - energyActual[i]) <= tol.force * energyScale,
              what + ": energy of particle " + to_string(i));
    check(DensityTest::relativeDifference(sum, expected.getPotentialEnergy()) <= 10 * tol.energy,
          what + ": the particle energies do not add up to the energy");
}

/** Compare, change a global parameter and the particle parameters, compare again. */
void runCase(Case& c, const string& precision) {
    string what = c.name + " (" + precision + ")";
    Tolerance tol = tolerance(precision, c.tables);
    VerletIntegrator integrator1(0.001), integrator2(0.001);
    unique_ptr<Context> reference = makeContext(c, integrator1, "Reference", "");
    unique_ptr<Context> opencl = makeContext(c, integrator2, gpuPlatform(), precision);
    compareStates(c, *reference, *opencl, tol, what);
    if (!c.parameter.empty()) {
        reference->setParameter(c.parameter, 1.3);
        opencl->setParameter(c.parameter, 1.3);
        compareStates(c, *reference, *opencl, tol, what + " after setParameter");
    }
    CustomDensityForce& force = c.force();
    for (int i = 0; i < force.getNumParticles(); i += 2) {
        int type;
        double m;
        force.getParticleParameters(i, type, m);
        force.setParticleParameters(i, type, 2.0 - 0.5 * m);
    }
    force.updateParametersInContext(*reference);
    force.updateParametersInContext(*opencl);
    compareStates(c, *reference, *opencl, tol, what + " after updateParametersInContext");
    cout << "  " << what << ": OK" << endl;
}

void periodicCase(Case& c, bool triclinic) {
    c.name = triclinic ? "two types, triclinic box" : "two types, rectangular periodic box";
    Vec3 a(3.0, 0, 0), b(0, 2.8, 0), cc(0, 0, 2.6);
    if (triclinic) {
        b = Vec3(0.9, 2.8, 0);
        cc = Vec3(-1.2, 1.1, 2.6);
    }
    c.system.setDefaultPeriodicBoxVectors(a, b, cc);
    CustomDensityForce* force = twoTypeForce(true);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    // Positions anywhere (also outside the first cell): the kernel must take images itself.
    addParticles(c, force, 150, Vec3(3.0, 2.8, 2.6), triclinic ? 11 : 7);
    if (triclinic)
        for (int i = 0; i < (int) c.positions.size(); i += 5)
            c.positions[i] += a * (i % 3 - 1) + b * 2.0 - cc;
    c.derivative = "pairScale";
    c.parameter = "embedScale";
}

void openCase(Case& c, bool cutoff) {
    c.name = cutoff ? "two types, cutoff, not periodic" : "two types, no cutoff";
    CustomDensityForce* force = twoTypeForce(!cutoff);
    if (cutoff)
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    else {
        force->setNonbondedMethod(CustomDensityForce::NoCutoff);
        // Without a cutoff every pair interacts: the functions must fall off themselves.
        force->setDensityFunction("pairScale*exp(-3*r)", -1, -1);
        force->setPairFunction("0.1*exp(-2*r^2)", -1, -1);
    }
    addParticles(c, force, 100, Vec3(2.5, 2.5, 2.5), cutoff ? 3 : 5);
    c.derivative = "embedScale";
    c.parameter = "pairScale";
}

void tableCase(Case& c) {
    c.name = "tabulated functions (six classes)";
    CustomDensityForce* force = DensityTest::makeSixTablesForce();
    c.system.setDefaultPeriodicBoxVectors(Vec3(2.6, 0, 0), Vec3(0, 2.6, 0), Vec3(0, 0, 2.6));
    addParticles(c, force, 90, Vec3(2.6, 2.6, 2.6), 13);
    c.tables = true;
}

void mixedSystemCase(Case& c) {
    // Another force with a different cutoff and no periodicity, in its own force group; ours
    // in group 2.  The density force must not change with the company it keeps.
    c.name = "with a NonbondedForce of another cutoff";
    c.system.setDefaultPeriodicBoxVectors(Vec3(3.0, 0, 0), Vec3(0, 3.0, 0), Vec3(0, 0, 3.0));
    NonbondedForce* nonbonded = new NonbondedForce();
    nonbonded->setNonbondedMethod(NonbondedForce::CutoffNonPeriodic);
    nonbonded->setCutoffDistance(0.7);
    CustomDensityForce* force = twoTypeForce(true);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    force->setForceGroup(2);
    addParticles(c, force, 120, Vec3(3.0, 3.0, 3.0), 17);
    for (int i = 0; i < (int) c.positions.size(); i++)
        nonbonded->addParticle(0.0, 0.3, 0.5 + 0.1 * (i % 2));
    c.system.addForce(nonbonded);
    c.derivative = "embedScale";
}

/** OpenMM reorders atoms when a cutoff NonbondedForce is present: after some steps the
 * densities (returned in the user's order) must still match Reference at the same positions. */
void testReordering(const string& precision) {
    Case c;
    mixedSystemCase(c);
    dynamic_cast<NonbondedForce&>(c.system.getForce(1)).setNonbondedMethod(NonbondedForce::CutoffPeriodic);
    for (int i = 0; i < c.system.getNumParticles(); i++)
        c.system.setParticleMass(i, 50.0);
    VerletIntegrator integrator1(0.001), integrator2(0.0005);
    unique_ptr<Context> opencl = makeContext(c, integrator2, gpuPlatform(), precision);
    opencl->setVelocitiesToTemperature(100.0, 5);
    integrator2.step(300);
    State state = opencl->getState(State::Positions);
    c.positions = state.getPositions();
    unique_ptr<Context> reference = makeContext(c, integrator1, "Reference", "");
    compareStates(c, *reference, *opencl, tolerance(precision, false), "after 300 steps with atom reordering (" + precision + ")");
    cout << "  reordering (" << precision << "): OK" << endl;
}

/** Forces against central differences of the OpenCL energy (double precision). */
void testFiniteDifferences() {
    Case c;
    periodicCase(c, true);
    VerletIntegrator integrator(0.001);
    unique_ptr<Context> context = makeContext(c, integrator, gpuPlatform(), "double");
    vector<Vec3> forces = context->getState(State::Forces).getForces();
    const double delta = 1e-4;
    double worst = 0, scale = maxNorm(forces);
    for (int i = 0; i < (int) c.positions.size(); i += 7)
        for (int k = 0; k < 3; k++) {
            vector<Vec3> p = c.positions;
            p[i][k] += delta;
            context->setPositions(p);
            double plus = context->getState(State::Energy).getPotentialEnergy();
            p[i][k] -= 2 * delta;
            context->setPositions(p);
            double minus = context->getState(State::Energy).getPotentialEnergy();
            worst = max(worst, fabs(-(plus - minus) / (2 * delta) - forces[i][k]) / scale);
        }
    // Central differences: error ~ delta^2 f''' (1e-8) plus the energy's resolution over
    // delta: rho_i is summed in fixed point (2^-40 per unit in double precision, rounded per
    // tile), which moves E by ~N |F'| 1e-12 between the two evaluations.  Measured 2e-8.
    check(worst < 1e-6, "forces differ from finite differences of the energy by " + to_string(worst) + " of the largest force");
    cout << "  finite differences (double): largest error " << worst << " of the largest force" << endl;
}

/** A non-finite F (or density, or position) is an OpenMMException naming the particle. */
void testNonFinite(const string& precision) {
    Case c;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("log(rho - 1.5)");
    force->setDensityFunction("exp(-r)");
    force->setIncludeSelfDensity(true);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.0);
    for (int i = 0; i < 40; i++) {
        c.positions.push_back(Vec3(0.4 * (i % 4), 0.4 * ((i / 4) % 4), 0.4 * (i / 16)));
        c.system.addParticle(1.0);
        force->addParticle(0, 1.0);
    }
    // Particle 37 alone, far away: rho = 1 there, F = log(-0.5) is NaN.
    c.positions[37] = Vec3(20, 20, 20);
    c.forceIndex = c.system.addForce(force);
    VerletIntegrator integrator(0.001);
    unique_ptr<Context> context = makeContext(c, integrator, gpuPlatform(), precision);
    DensityTest::assertThrowsWith([&]() { context->getState(State::Energy); }, "particle 37", "NaN embedding energy");
    c.positions[37] = Vec3(0.2, 0.2, 0.2);
    c.positions[21][1] = numeric_limits<double>::quiet_NaN();
    context->setPositions(c.positions);
    DensityTest::assertThrowsWith([&]() { context->getState(State::Forces); }, "particle 21", "NaN coordinate");
    cout << "  non-finite values (" << precision << "): OK" << endl;
}

/** A Discrete1D/2D/3DFunction indexed outside its values is an OpenMMException naming the
 * table (the device records it in a status slot), in a pair function, a density function and
 * the embedding; the same Context evaluates again once the indices are back in range. */
void testDiscreteOutOfRange(const string& precision) {
    struct Variant {
        string table, where;
    };
    for (const Variant& v : {Variant{"line", "pair"}, Variant{"grid", "density"}, Variant{"cube", "embedding"}}) {
        Case c;
        CustomDensityForce* force = new CustomDensityForce();
        force->addTabulatedFunction("line", new Discrete1DFunction({1, 2, 3, 4, 5}));
        force->addTabulatedFunction("grid", new Discrete2DFunction(2, 3, {1, 1, 1, 1, 1, 1}));
        force->addTabulatedFunction("cube", new Discrete3DFunction(1, 2, 2, {1, 1, 1, 1}));
        // r < 1.25 (and rho < 1.2) keeps every index in range; r = 2 takes line(8) and
        // grid(1, 4); rho = 1.98 (three particles 0.01 apart) takes cube(0, 0, 2).
        force->setEmbeddingFunction(v.where == "embedding" ? "cube(0, 0, floor(1.5*rho))*rho^2" : "rho^2");
        force->setDensityFunction(v.where == "density" ? "grid(1, floor(2*r))*exp(-r)" : "exp(-r)");
        force->setPairFunction(v.where == "pair" ? "0.1*line(floor(4*r))" : "0");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(2.5);
        force->setIncludeSelfDensity(false);
        for (int i = 0; i < 3; i++) {
            c.system.addParticle(1.0);
            force->addParticle(0, 1.0);
        }
        c.forceIndex = c.system.addForce(force);
        c.positions = {Vec3(0, 0, 0), Vec3(1.1, 0, 0), Vec3(0.3, 0.2, 0)};
        VerletIntegrator integrator(0.001);
        unique_ptr<Context> context = makeContext(c, integrator, gpuPlatform(), precision);
        vector<Vec3> outside = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0.3, 0.2, 0)};
        if (v.where == "embedding")
            outside = {Vec3(0, 0, 0), Vec3(0.01, 0, 0), Vec3(0, 0.01, 0)};
        double inRange = context->getState(State::Energy).getPotentialEnergy();
        check(std::isfinite(inRange), "the energy in range is finite");
        context->setPositions(outside);
        DensityTest::assertThrowsWith([&]() { context->getState(State::Energy | State::Forces); }, "'" + v.table + "'",
                                      "a " + v.table + " table indexed past its end in the " + v.where + " function (" + precision + ")");
        context->setPositions(c.positions);
        check(DensityTest::relativeDifference(inRange, context->getState(State::Energy).getPotentialEnergy()) < 1e-6,
              "the same Context evaluates again in range");
    }
    cout << "  discrete tables indexed past their end (" << precision << "): OK" << endl;
}

/**
 * The candidate block pairs, and the serial walk's per-tile pair lists, hold the pairs within
 * cutoff + skin (skin = cutoff/4) until some atom has moved 0.95 of half the skin from where
 * they were built.  Every atom moved by 0.9 of that brings pairs from the skin into the
 * cutoff: the same lists must still give Reference's result (and be reused: the rebuild count
 * stays, or the test would not test them); a move of 1.5 times that more rebuilds them, and
 * agrees too.
 */
void testSkinMoves(const string& precision, bool periodic, bool warpTiles) {
    Case c;
    if (periodic)
        periodicCase(c, true);
    else
        openCase(c, true);
    string what = c.name + (warpTiles ? ", warp-style tiles" : "") + " (" + precision + ")";
    if (warpTiles)
        setenv("OPENMM_DENSITY_GPU_TILES", "warp", 1);
    Tolerance tol = tolerance(precision, false);
    VerletIntegrator integrator1(0.001), integrator2(0.001);
    unique_ptr<Context> reference = makeContext(c, integrator1, "Reference", "");
    unique_ptr<Context> gpu = makeContext(c, integrator2, gpuPlatform(), precision);
    compareStates(c, *reference, *gpu, tol, what + ", before moving");
    unsetenv("OPENMM_DENSITY_GPU_TILES");  // read when the first evaluation compiles the programs
    auto rebuilds = [&]() { return stoi(c.force().getKernelDiagnostics(*gpu).at("neighborRebuilds")); };
    const int built = rebuilds();
    const double cutoff = c.force().getCutoffDistance();
    const double maxMove = 0.95 * 0.5 * 0.25 * cutoff;  // SkinFraction in CommonCalcCustomDensityForceKernel.cpp
    mt19937 random(17);
    normal_distribution<double> normal(0.0, 1.0);
    auto moveAll = [&](double length) {
        for (Vec3& p : c.positions) {
            Vec3 u(normal(random), normal(random), normal(random));
            p += u * (length / sqrt(u.dot(u)));
        }
        reference->setPositions(c.positions);
        gpu->setPositions(c.positions);
    };
    vector<Vec3> start = c.positions;
    moveAll(0.9 * maxMove);
    if (!periodic) {
        // Pairs that came into the cutoff from the skin (plain distances: no periodic images here).
        int entered = 0;
        for (int i = 0; i < (int) start.size(); i++)
            for (int j = i + 1; j < (int) start.size(); j++) {
                Vec3 before = start[j] - start[i], after = c.positions[j] - c.positions[i];
                entered += (sqrt(before.dot(before)) >= cutoff && sqrt(after.dot(after)) < cutoff);
            }
        check(entered > 0, what + ": the move brought no pair into the cutoff");
    }
    compareStates(c, *reference, *gpu, tol, what + ", every atom moved by 0.9 of half the skin");
    check(rebuilds() == built, what + ": a move under half the skin rebuilt the lists");
    moveAll(1.5 * maxMove);
    compareStates(c, *reference, *gpu, tol, what + ", moved beyond half the skin");
    check(rebuilds() > built, what + ": a move beyond half the skin kept the lists");
    cout << "  " << what << ": moves within and beyond the skin OK" << endl;
}

void runAll() {
    bool found = false;
    for (int i = 0; i < Platform::getNumPlatforms(); i++)
        found = found || Platform::getPlatform(i).getName() == gpuPlatform();
    if (!found) {
        cout << gpuPlatform() << " platform not available: skipped" << endl;
        return;
    }
    vector<string> precisions = {"single", "mixed", "double"};
    const char* only = getenv("OPENMM_DENSITY_TEST_PRECISION");
    if (only != NULL)
        precisions = {only};
    for (const string& precision : precisions) {
        vector<function<void(Case&)> > cases = {[](Case& c) { periodicCase(c, false); }, [](Case& c) { periodicCase(c, true); },
                                                [](Case& c) { openCase(c, false); }, [](Case& c) { openCase(c, true); },
                                                tableCase, mixedSystemCase};
        for (auto& make : cases) {
            Case c;
            make(c);
            runCase(c, precision);
        }
        // A CPU device (PoCL) gets the one-thread-per-tile passes; the warp-style passes that
        // GPUs get run here too, on the triclinic case.
        setenv("OPENMM_DENSITY_GPU_TILES", "warp", 1);
        {
            Case c;
            periodicCase(c, true);
            c.name += ", warp-style tiles";
            runCase(c, precision);
        }
        unsetenv("OPENMM_DENSITY_GPU_TILES");
        testSkinMoves(precision, true, false);
        testSkinMoves(precision, false, false);
        testSkinMoves(precision, true, true);
        testReordering(precision);
        testNonFinite(precision);
        testDiscreteOutOfRange(precision);
    }
    if (only == NULL || string(only) == "double")
        testFiniteDifferences();
}

} // namespace

int main() {
    try {
        const char* plugins = getenv("OPENMM_DENSITY_PLUGIN_PATH");  // a carried build tree
        if (plugins != NULL) {
            Platform::loadPluginsFromDirectory(Platform::getDefaultPluginsDirectory());
            Platform::loadPluginsFromDirectory(plugins);
        }
        else
            DensityTest::loadDensityPlugins();
        runAll();
    }
    catch (const std::exception& e) {
        cout << "exception: " << e.what() << endl;
        return 1;
    }
    cout << "Done" << endl;
    return 0;
}
