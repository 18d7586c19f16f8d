/* Forces of CustomDensityForce against central finite differences of its own energy, and
 * the total force against zero (Newton's third law), for
 *  - the 2D Lucy model on a disordered hexagonal patch (forces in the plane, none along z),
 *  - the two-type 3D model of GBTestHelpers.h in a cubic periodic box, self density off and on,
 *  - the same model in a triclinic periodic box,
 *  - a density and a pair function that call a Continuous1DFunction (cubic spline),
 *  - every built-in kernel as density function and as pair function,
 * and dE/d(global parameter) from State::getEnergyParameterDerivatives() against finite
 * differences of the energy in the parameter.
 *
 * Where every function is C2 the fourth-order stencil is used (step fdStep: 1e-4 nm in double,
 * error ~1e-12 of max |F|); where some function is only C1 (quartic kernels, (1-r)^2 step(1-r))
 * a pair that happens to sit within the stencil of the kink would spoil a wide stencil, so the
 * second-order stencil with the smaller step fdStepC1 is used there (1e-6 nm in double).  A
 * float energy needs wider steps: the steps and the reasons per precision are in
 * DensityTestTolerances.h. */

#include "GBTestHelpers.h"
#include "openmm/TabulatedFunction.h"
#include <iostream>

using namespace DensityPlugin;
using namespace GBTest;
using namespace OpenMM;
using namespace std;

/** Compare forces to finite differences for the listed particles (tolerance: tol times the
 * platform's finiteDifference); return the worst relative error. */
static double checkAgainstFiniteDifferences(const string& platform, Context& context, const vector<Vec3>& positions,
                                            const vector<int>& particles, double step, int order, int dims, double tol,
                                            const string& what) {
    tol *= tolerances(platform).finiteDifference;
    context.setPositions(positions);
    EnergyForces analytic = evaluate(context);
    checkFinite(analytic.energy, what + ": energy");
    vector<Vec3> fd = finiteDifferenceForces(context, positions, particles, step, order, dims);
    vector<Vec3> selectedAnalytic(particles.size()), selectedFD(particles.size());
    for (size_t k = 0; k < particles.size(); k++) {
        selectedAnalytic[k] = analytic.forces[particles[k]];
        selectedFD[k] = fd[particles[k]];
        for (int d = dims; d < 3; d++)
            selectedFD[k][d] = selectedAnalytic[k][d];   // not differentiated
    }
    double scale = maxNorm(analytic.forces), worst = 0;
    for (size_t k = 0; k < particles.size(); k++)
        for (int d = 0; d < 3; d++)
            worst = max(worst, fabs(selectedAnalytic[k][d] - selectedFD[k][d]) / scale);
    // checkForces scales by max |F| of the finite differences, nearly the same number
    checkForces(selectedAnalytic, selectedFD, tol, what + " (forces vs finite differences)");
    checkNetForceZero(analytic.forces, tolerances(platform).netForce, what);
    if (!(scale > 1e-3))
        fail(what + ": forces are tiny (max |F| = " + number(scale) + "), the comparison would be weak");
    return worst;
}

static vector<int> allParticles(int n) {
    vector<int> p(n);
    for (int i = 0; i < n; i++)
        p[i] = i;
    return p;
}

/* ---------------------------------------------------------------- 2D Lucy model */
static void test2DModel(const string& platform) {
    string what = "2D Lucy model, platform " + platform;
    Random random(4242);
    vector<Vec3> positions = hexagonalPatch(8, random, 0.2);
    int n = positions.size();
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.5*(rho-1)^2");
    force->setDensityFunction("lucy2d(r,5)");
    force->setPairFunction("lucy2d(r,1)");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(5.0);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    vector<int> subset;
    for (int i = 0; i < n; i += 3)
        subset.push_back(i);
    subset.push_back(n - 1);   // the outermost corner
    double step = tolerances(platform).fdStep;
    double worst = checkAgainstFiniteDifferences(platform, *sim->context, positions, subset, step, 4, 2, 1, what);
    EnergyForces ef = evaluate(*sim->context);
    for (int i = 0; i < n; i++)
        if (ef.forces[i][2] != 0.0)
            fail(what + ": nonzero z force on particle " + to_string(i));
    cout << what << ": worst FD error " << worst << endl;
}

/* ---------------------------------------------------------------- two-type model, periodic */
static void testTwoType(const string& platform, bool includeSelf, bool triclinic) {
    string what = string("two-type model, ") + (triclinic ? "triclinic" : "cubic") + " box, self density " +
                  (includeSelf ? "on" : "off") + ", platform " + platform;
    TwoTypeModel model;
    Random random(31 + includeSelf + 2 * triclinic);
    Vec3 box[3];
    if (triclinic) {
        box[0] = Vec3(3.6, 0, 0);
        box[1] = Vec3(1.1, 3.4, 0);
        box[2] = Vec3(-0.9, 1.2, 3.3);
    }
    else {
        double L = 3 * TWO_TYPE_CUTOFF;
        box[0] = Vec3(L, 0, 0);
        box[1] = Vec3(0, L, 0);
        box[2] = Vec3(0, 0, L);
    }
    int n = 130;
    vector<Vec3> positions = randomPoints(random, n, box, 0, 0.3);
    vector<int> type;
    vector<double> m;
    unique_ptr<Simulation> sim =
        makeTwoTypeSimulation(model, includeSelf, CustomDensityForce::CutoffPeriodic, random, positions, type, m, platform, box);
    // quartic3d and (1-r)^2 step(1-r) are only C1: second-order stencil, small step
    double step = tolerances(platform).fdStepC1;
    double worst = checkAgainstFiniteDifferences(platform, *sim->context, positions, allParticles(n), step, 2, 3, 1, what);
    cout << what << ": worst FD error " << worst << endl;
}

/* ---------------------------------------------------------------- tabulated function */
static void testTabulated(const string& platform) {
    string what = "Continuous1DFunction in density and pair functions, platform " + platform;
    double rc = 1.0;
    int points = 41;
    vector<double> values(points);
    for (int k = 0; k < points; k++) {
        double r = rc * k / (points - 1);
        values[k] = pow(1 - r / rc, 3) * (1 + 2 * r);   // vanishes at rc
    }
    Random random(5);
    int n = 80;
    vector<Vec3> positions = randomPoints(random, n, NULL, 1.6, 0.2);
    CustomDensityForce* force = new CustomDensityForce();
    force->addTabulatedFunction("g", new Continuous1DFunction(values, 0.0, rc));
    force->setEmbeddingFunction("0.5*(rho-2)^2 + 0.1*rho^3");
    force->setDensityFunction("0.8*g(r)");
    force->setPairFunction("0.3*g(r)^2");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(rc);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    double step = tolerances(platform).fdStep;
    double worst = checkAgainstFiniteDifferences(platform, *sim->context, positions, allParticles(n), step, 4, 3, 2, what);
    cout << what << ": worst FD error " << worst << endl;
}

/* ---------------------------------------------------------------- every built-in kernel */
static void testKernel(const string& platform, const string& kernel) {
    string what = "kernel " + kernel + ", platform " + platform;
    bool twoD = kernel.substr(kernel.size() - 2) == "2d";
    bool c1 = kernel.substr(0, 7) == "quartic";
    Random random(kernel.size() * 7 + kernel[0]);
    int n = 50;
    double h = 0.8, hp = 0.5;
    vector<Vec3> positions = randomPoints(random, n, NULL, twoD ? 1.8 : 1.2, 0.15, twoD ? 2 : 3);
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.4*(rho-1.5)^2 + 0.02*rho^3");
    force->setDensityFunction("0.5*" + kernel + "(r," + number(h) + ")");
    force->setPairFunction("0.1*" + kernel + "(r," + number(hp) + ")");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(h);
    for (int i = 0; i < n; i++)
        force->addParticle();
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    double step = c1 ? tolerances(platform).fdStepC1 : tolerances(platform).fdStep;
    double worst = checkAgainstFiniteDifferences(platform, *sim->context, positions, allParticles(n), step, c1 ? 2 : 4,
                                                 twoD ? 2 : 3, 1, what);
    cout << what << ": worst FD error " << worst << endl;
}

/* ---------------------------------------------------------------- parameter derivatives */
static void testParameterDerivatives(const string& platform) {
    string what = "energy parameter derivatives, platform " + platform;
    Random random(8);
    int n = 60;
    vector<Vec3> positions = randomPoints(random, n, NULL, 1.3, 0.15);
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("h", 0.7);
    force->addGlobalParameter("a", 0.4);
    force->addGlobalParameter("eps", 0.2);
    force->setEmbeddingFunction("a*(rho-1)^2 - 0.1*m*rho");
    force->setDensityFunction("lucy3d(r,h)");
    force->setPairFunction("eps*wendland3d(r,0.6)");
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(0.9);   // above every h used
    force->addEnergyParameterDerivative("h");
    force->addEnergyParameterDerivative("a");
    force->addEnergyParameterDerivative("eps");
    for (int i = 0; i < n; i++)
        force->addParticle(0, random.uniform(0.5, 1.5));
    unique_ptr<Simulation> sim = makeSimulation(force, positions, platform);
    Context& context = *sim->context;
    map<string, double> derivatives = context.getState(State::ParameterDerivatives).getEnergyParameterDerivatives();
    const char* names[] = {"h", "a", "eps"};
    for (const char* name : names) {
        if (derivatives.find(name) == derivatives.end())
            fail(what + ": no derivative reported for " + name);
        double p0 = context.getParameter(name), step = tolerances(platform).fdParameterStep;
        auto energy = [&](double p) {
            context.setParameter(name, p);
            return context.getState(State::Energy).getPotentialEnergy();
        };
        double fd = (8 * (energy(p0 + step) - energy(p0 - step)) - (energy(p0 + 2 * step) - energy(p0 - 2 * step))) / (12 * step);
        context.setParameter(name, p0);
        checkRelative(derivatives[name], fd, tolerances(platform).finiteDifference, what + ": dE/d" + name);
        cout << what << ": dE/d" << name << " against finite differences " << DensityTest::relativeDifference(derivatives[name], fd)
             << endl;
        if (!(fabs(fd) > 1e-3))
            fail(what + ": dE/d" + string(name) + " is tiny (" + number(fd) + "), the check would be weak");
    }
}

static void runTests(const string& platform) {
    test2DModel(platform);
    testTwoType(platform, false, false);
    testTwoType(platform, true, false);
    testTwoType(platform, false, true);
    testTwoType(platform, true, true);
    testTabulated(platform);
    for (const string& kernel : kernelNames())
        testKernel(platform, kernel);
    testParameterDerivatives(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
