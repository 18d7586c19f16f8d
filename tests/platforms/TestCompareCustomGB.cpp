/* Energies, forces and densities of CustomDensityForce against OpenMM's own CustomGBForce
 * (Reference platform) implementing the same model with explicit expressions, and against
 * the direct O(N^2) sum of GBTestHelpers.h.
 *
 *  (a) 2D SPH-like model on a disordered hexagonal patch of 217 particles:
 *      rho = sum_j lucy2d(r,5) (self term included), F = (rho-1)^2/2, phi = lucy2d(r,1);
 *      CutoffNonPeriodic (rc = 5) and NoCutoff.
 *  (b) the two-type 3D EAM-like model of GBTestHelpers.h (asymmetric f_01 != f_10, weights
 *      m != 1, F depending on m) in a periodic cube, self density off and on, with the
 *      density functions vanishing at the cutoff and with one that does not.
 *  (c) every built-in kernel, as density and as pair function, against its explicit formula;
 *  (d) systems large enough for many neighbour-list cells along each axis: the 2D model on
 *      1261 particles with h = 2, the two-type model in a periodic box of ~6 cutoffs
 *      (1350 particles) and in a non-periodic cluster of 900 particles away from the origin;
 *  (e) pairs exactly at the cutoff distance do not interact (r < rc).
 * Tolerances: GBTestHelpers.h tolerances() (Reference: 1e-12 energy, 1e-10 of max |F|).
 */

#include "GBTestHelpers.h"
#include "openmm/CustomGBForce.h"
#include <iostream>

using namespace DensityPlugin;
using namespace GBTest;
using namespace OpenMM;
using namespace std;

/** Energy and forces of a CustomGBForce on the Reference platform. */
static EnergyForces runCustomGB(CustomGBForce* gb, const vector<Vec3>& positions, const Vec3* box) {
    System system;
    for (size_t i = 0; i < positions.size(); i++)
        system.addParticle(1.0);
    if (box != NULL)
        system.setDefaultPeriodicBoxVectors(box[0], box[1], box[2]);
    system.addForce(gb);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName("Reference"));
    context.setPositions(positions);
    return evaluate(context);
}

static void compare(const EnergyForces& got, const EnergyForces& expected, const string& platform, const string& what) {
    Tolerances tol = tolerances(platform);
    checkRelative(got.energy, expected.energy, tol.energy, what + ": energy");
    checkForces(got.forces, expected.forces, tol.force, what + ": forces");
}

/* ---------------------------------------------------------------- (a) the 2D model */
static void test2DModel(const string& platform, CustomDensityForce::NonbondedMethod method, int rings = 8, double h = 5.0) {
    string what = string("2D Lucy model, ") + to_string(1 + 3 * rings * (rings + 1)) + " particles, h = " + number(h) + ", " +
                  (method == CustomDensityForce::NoCutoff ? "NoCutoff" : "CutoffNonPeriodic") + ", platform " + platform;
    Random random(20240611);
    vector<Vec3> positions = hexagonalPatch(rings, random, 0.2);
    int n = positions.size();
    ASSERT_EQUAL(1 + 3 * rings * (rings + 1), n);

    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.5*(rho-1)^2");
    force->setDensityFunction("lucy2d(r," + number(h) + ")");
    force->setPairFunction("lucy2d(r,1)");
    force->setNonbondedMethod(method);
    force->setCutoffDistance(h);
    force->setIncludeSelfDensity(true);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    EnergyForces ours = evaluate(*sim->context);

    CustomGBForce* gb = new CustomGBForce();
    string selfTerm = number(5.0 / (PI * h * h));   // lucy2d(0, h)
    gb->addComputedValue("rho", explicitKernel("lucy2d", h), CustomGBForce::ParticlePairNoExclusions);
    gb->addEnergyTerm("0.5*(rho+" + selfTerm + "-1)^2", CustomGBForce::SingleParticle);
    gb->addEnergyTerm(explicitKernel("lucy2d", 1.0), CustomGBForce::ParticlePairNoExclusions);
    gb->setNonbondedMethod(method == CustomDensityForce::NoCutoff ? CustomGBForce::NoCutoff : CustomGBForce::CutoffNonPeriodic);
    gb->setCutoffDistance(h);
    for (int i = 0; i < n; i++)
        gb->addParticle(vector<double>());
    EnergyForces reference = runCustomGB(gb, positions, NULL);
    compare(ours, reference, platform, what + " vs CustomGBForce");

    // The model is not trivial: the patch edge is far from rho = 1, pairs closer than 1 exist.
    if (!(reference.energy > 1.0))
        fail(what + ": energy unexpectedly small (" + number(reference.energy) + "), the test would be weak");

    // Densities against the direct sum; the 2D forces have no z component.
    DirectModel direct;
    direct.numTypes = 1;
    direct.includeSelf = true;
    direct.cutoff = (method == CustomDensityForce::NoCutoff ? numeric_limits<double>::infinity() : h);
    direct.f = {{[=](double r) { return kernelValue("lucy2d", r, h); }}};
    direct.df = {{[=](double r) { return kernelDerivative("lucy2d", r, h); }}};
    direct.phi = {{[](double r) { return kernelValue("lucy2d", r, 1.0); }}};
    direct.dphi = {{[](double r) { return kernelDerivative("lucy2d", r, 1.0); }}};
    direct.F = {[](double rho, double) { return 0.5 * (rho - 1) * (rho - 1); }};
    direct.dF = {[](double rho, double) { return rho - 1; }};
    vector<int> types(n, 0);
    vector<double> weights(n, 1.0);
    DirectResult expected = directCompute(direct, positions, types, weights, NULL);
    Tolerances tol = tolerances(platform);
    checkRelative(ours.energy, expected.energy, tol.energy, what + ": energy vs direct sum");
    checkForces(ours.forces, expected.forces, tol.force, what + ": forces vs direct sum");
    checkVector(sim->force->getDensities(*sim->context), expected.rho, tol.energy, what + ": densities");
    for (int i = 0; i < n; i++)
        if (ours.forces[i][2] != 0.0)
            fail(what + ": nonzero z force " + number(ours.forces[i][2]) + " on particle " + to_string(i) + " of a planar system");
}

/* ---------------------------------------------------------------- (b) the two-type 3D model */
static CustomGBForce* twoTypeCustomGB(const TwoTypeModel& model, bool includeSelf, const vector<int>& type, const vector<double>& m,
                                      bool periodic = true) {
    CustomGBForce* gb = new CustomGBForce();
    gb->addPerParticleParameter("t");
    gb->addPerParticleParameter("m");
    string f00 = model.explicitDensity(0, 0), f01 = model.explicitDensity(0, 1);
    string f10 = model.explicitDensity(1, 0), f11 = model.explicitDensity(1, 1);
    // value at particle 1 (type t1) from particle 2 (type t2, weight m2)
    gb->addComputedValue("rho", "m2*select(t1, select(t2, " + f11 + ", " + f10 + "), select(t2, " + f01 + ", " + f00 + "))",
                         CustomGBForce::ParticlePairNoExclusions);
    double self0 = includeSelf ? model.f(0, 0, 0.0) : 0.0, self1 = includeSelf ? model.f(1, 1, 0.0) : 0.0;
    gb->addEnergyTerm("select(t, m*(0.6*R^2-1.1*R), -sqrt(R)); R = rho + m*select(t, " + number(self1) + ", " + number(self0) + ")",
                      CustomGBForce::SingleParticle);
    gb->addEnergyTerm("select(t1, select(t2, " + model.explicitPair(1, 1) + ", " + model.explicitPair(0, 1) + "), select(t2, " +
                      model.explicitPair(0, 1) + ", " + model.explicitPair(0, 0) + "))",
                      CustomGBForce::ParticlePairNoExclusions);
    gb->setNonbondedMethod(periodic ? CustomGBForce::CutoffPeriodic : CustomGBForce::CutoffNonPeriodic);
    gb->setCutoffDistance(TWO_TYPE_CUTOFF);
    for (size_t i = 0; i < type.size(); i++)
        gb->addParticle({(double) type[i], m[i]});
    return gb;
}

static void testTwoTypePeriodic(const string& platform, bool includeSelf, bool hardCutoff, bool large = false) {
    string what = string("two-type periodic model, ") + (large ? "large box, " : "") + "self density " + (includeSelf ? "on" : "off") +
                  (hardCutoff ? ", f11 nonzero at the cutoff" : "") + ", platform " + platform;
    TwoTypeModel model(hardCutoff);
    Random random(777 + 2 * includeSelf + hardCutoff + 10 * large);
    Vec3 box[3] = {Vec3(3.6, 0, 0), Vec3(0, 3.6, 0), Vec3(0, 0, 3.6)};
    if (large) {   // many cells of a neighbour list along every axis
        box[0] = Vec3(8.1, 0, 0);
        box[1] = Vec3(0, 7.3, 0);
        box[2] = Vec3(0, 0, 7.7);
    }
    int n = large ? 1350 : 160;
    vector<Vec3> positions = randomPoints(random, n, box, 0, 0.3);
    vector<int> type;
    vector<double> m;
    unique_ptr<Simulation> sim =
        makeTwoTypeSimulation(model, includeSelf, CustomDensityForce::CutoffPeriodic, random, positions, type, m, platform, box);
    EnergyForces ours = evaluate(*sim->context);

    EnergyForces reference = runCustomGB(twoTypeCustomGB(model, includeSelf, type, m), positions, box);
    compare(ours, reference, platform, what + " vs CustomGBForce");

    DirectResult expected = directCompute(model.direct(includeSelf), positions, type, m, box);
    double minRho = *min_element(expected.rho.begin(), expected.rho.end());
    if (!(minRho > 0.05))
        fail(what + ": a particle has almost no neighbours (rho = " + number(minRho) + "); choose another configuration");
    Tolerances tol = tolerances(platform);
    checkRelative(ours.energy, expected.energy, tol.energy, what + ": energy vs direct sum");
    checkForces(ours.forces, expected.forces, tol.force, what + ": forces vs direct sum");
    checkVector(sim->force->getDensities(*sim->context), expected.rho, tol.energy, what + ": densities");
}

/* A large non-periodic 3D cluster (many neighbour-list cells) of the two-type model. */
static void testTwoTypeLargeCluster(const string& platform) {
    string what = "two-type model, large non-periodic cluster, platform " + platform;
    TwoTypeModel model;
    Random random(4321);
    int n = 900;
    vector<Vec3> positions = randomPoints(random, n, NULL, 4.2, 0.3);
    for (Vec3& p : positions)
        p += Vec3(-3.3, 17.2, 2.9);   // off the origin
    vector<int> type;
    vector<double> m;
    unique_ptr<Simulation> sim =
        makeTwoTypeSimulation(model, true, CustomDensityForce::CutoffNonPeriodic, random, positions, type, m, platform);
    EnergyForces ours = evaluate(*sim->context);
    EnergyForces reference = runCustomGB(twoTypeCustomGB(model, true, type, m, false), positions, NULL);
    compare(ours, reference, platform, what + " vs CustomGBForce");
}

/* ---------------------------------------------------------------- (c) every built-in kernel */
static void testKernel(const string& platform, const string& kernel) {
    string what = "kernel " + kernel + ", platform " + platform;
    Random random(99);
    int n = 60;
    vector<Vec3> positions = randomPoints(random, n, NULL, 1.4, 0.12);
    double h = 0.9, hp = 0.6;

    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.3*rho^2-rho+0.05*rho^3");
    force->setDensityFunction("0.2*" + kernel + "(r," + number(h) + ")");
    force->setPairFunction("0.2*" + kernel + "(r," + number(hp) + ")");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(h);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    EnergyForces ours = evaluate(*sim->context);

    CustomGBForce* gb = new CustomGBForce();
    gb->addComputedValue("rho", "0.2*" + explicitKernel(kernel, h), CustomGBForce::ParticlePairNoExclusions);
    gb->addEnergyTerm("0.3*R^2-R+0.05*R^3; R = rho + " + number(0.2 * kernelValue(kernel, 0.0, h)), CustomGBForce::SingleParticle);
    gb->addEnergyTerm("0.2*" + explicitKernel(kernel, hp), CustomGBForce::ParticlePairNoExclusions);
    gb->setNonbondedMethod(CustomGBForce::CutoffNonPeriodic);
    gb->setCutoffDistance(h);
    for (int i = 0; i < n; i++)
        gb->addParticle(vector<double>());
    EnergyForces reference = runCustomGB(gb, positions, NULL);
    compare(ours, reference, platform, what + " vs CustomGBForce");
}

/* Pairs exactly at the cutoff do not interact (r < rc): particles on a line at spacing exactly
 * rc = 1.5 (exact in binary), functions nonzero there. */
static void testExactlyAtCutoff(const string& platform) {
    string what = "pairs exactly at the cutoff, platform " + platform;
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(1.5, 0, 0), Vec3(3.0, 0, 0), Vec3(3.0, 1.5, 0), Vec3(0.75, 0.5, 0.25)};
    int n = positions.size();
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("rho^2");
    force->setDensityFunction("exp(-r)");
    force->setPairFunction("0.5+r");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.5);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    EnergyForces ours = evaluate(*sim->context);
    CustomGBForce* gb = new CustomGBForce();
    gb->addComputedValue("rho", "exp(-r)", CustomGBForce::ParticlePairNoExclusions);
    gb->addEnergyTerm("(rho+1)^2", CustomGBForce::SingleParticle);
    gb->addEnergyTerm("0.5+r", CustomGBForce::ParticlePairNoExclusions);
    gb->setNonbondedMethod(CustomGBForce::CutoffNonPeriodic);
    gb->setCutoffDistance(1.5);
    for (int i = 0; i < n; i++)
        gb->addParticle(vector<double>());
    compare(ours, runCustomGB(gb, positions, NULL), platform, what + " vs CustomGBForce");
    // by hand: the only pairs within the cutoff are 4-0 and 4-1, at distance sqrt(0.75^2+0.5^2+0.25^2);
    // rho includes the self term exp(0) = 1
    double r = sqrt(0.75 * 0.75 + 0.5 * 0.5 + 0.25 * 0.25), e = exp(-r);
    double expected = 2 * 1.0 + 2 * (1 + e) * (1 + e) + (1 + 2 * e) * (1 + 2 * e) + 2 * (0.5 + r);
    checkRelative(ours.energy, expected, tolerances(platform).energy, what + ": energy by hand");
}

static void runTests(const string& platform) {
    test2DModel(platform, CustomDensityForce::CutoffNonPeriodic);
    test2DModel(platform, CustomDensityForce::NoCutoff);
    testTwoTypePeriodic(platform, false, false);
    testTwoTypePeriodic(platform, true, false);
    testTwoTypePeriodic(platform, false, true);
    testTwoTypePeriodic(platform, true, true, true);
    test2DModel(platform, CustomDensityForce::CutoffNonPeriodic, 20, 2.0);
    testTwoTypeLargeCluster(platform);
    for (const string& kernel : kernelNames())
        testKernel(platform, kernel);
    testExactlyAtCutoff(platform);
    cout << "platform " << platform << ": ok" << endl;
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
