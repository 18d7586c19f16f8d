/* Periodic boundary conditions of CustomDensityForce against an independent direct sum
 * (GBTestHelpers.h: every pair, every periodic image within +-2 box vectors, no minimum-image
 * shortcut), for rectangular and triclinic boxes in OpenMM's reduced form (a = (ax,0,0),
 * b = (bx,by,0), c = (cx,cy,cz), |bx|, |cx| <= ax/2, |cy| <= by/2), including the most
 * tilted ones, boxes barely larger than twice the cutoff (down to OpenMM's limit rc <= half of
 * ax, by, cz, where the cutoff sphere no longer fits between opposite faces), particles clustered around a box
 * corner (so that pairs straddle several faces at once) and particles exactly on the faces.
 * Also:
 *  - wrapping invariance: shifting particles by integer combinations of box vectors leaves
 *    energy, forces and densities unchanged;
 *  - a perfect triangular lattice filling a hexagonal 2D box: every density equal to the lattice
 *    sum computed here, every force zero; then the same lattice disordered, against the direct sum. */

#include "GBTestHelpers.h"
#include <iostream>

using namespace DensityPlugin;
using namespace GBTest;
using namespace OpenMM;
using namespace std;

struct Configuration {
    vector<Vec3> positions;
    vector<int> type;
    vector<double> m;
};

static EnergyForces runOurs(const TwoTypeModel& model, bool includeSelf, const Configuration& c, const Vec3* box,
                            const string& platform, vector<double>* densities = NULL) {
    CustomDensityForce* force = new CustomDensityForce();
    model.configure(*force, includeSelf);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    for (size_t i = 0; i < c.positions.size(); i++)
        force->addParticle(c.type[i], c.m[i]);
    if (!force->usesPeriodicBoundaryConditions())
        fail("usesPeriodicBoundaryConditions() is false for CutoffPeriodic");
    unique_ptr<Simulation> sim = makeSimulation(force, c.positions, platform, box);
    EnergyForces ef = evaluate(*sim->context);
    if (densities != NULL)
        *densities = force->getDensities(*sim->context);
    return ef;
}

static string boxName(const Vec3* box) {
    string s = "box a=(" + number(box[0][0]) + ") b=(" + number(box[1][0]) + "," + number(box[1][1]) + ") c=(" +
               number(box[2][0]) + "," + number(box[2][1]) + "," + number(box[2][2]) + ")";
    return s;
}

/** Compare against the direct all-images sum; return the number of pairs that cross a face. */
static int compareToDirect(const TwoTypeModel& model, bool includeSelf, const Configuration& c, const Vec3* box,
                           const string& platform, const string& what) {
    if (!(TWO_TYPE_CUTOFF < 0.5 * shortestLatticeVector(box)))
        fail(what + ": test set-up: the cutoff must be below half the shortest lattice vector");
    vector<double> densities;
    EnergyForces ours = runOurs(model, includeSelf, c, box, platform, &densities);
    DirectResult expected = directCompute(model.direct(includeSelf), c.positions, c.type, c.m, box);
    if (c.positions.size() < 200) {
        // self-check of the direct sum: searching more images changes nothing
        DirectResult wider = directCompute(model.direct(includeSelf), c.positions, c.type, c.m, box, 3);
        if (wider.numImagePairs != expected.numImagePairs || fabs(wider.energy - expected.energy) > 1e-13 * fabs(expected.energy))
            fail(what + ": test set-up: the direct sum depends on the number of images searched");
    }
    double minRho = *min_element(expected.rho.begin(), expected.rho.end());
    if (!(minRho > 1e-3))
        fail(what + ": test set-up: a particle is isolated (rho = " + number(minRho) + ")");
    Tolerances tol = tolerances(platform);
    checkRelative(ours.energy, expected.energy, tol.energy, what + ": energy");
    checkForces(ours.forces, expected.forces, tol.force, what + ": forces");
    checkVector(densities, expected.rho, tol.energy, what + ": densities");
    checkNetForceZero(ours.forces, DensityTest::tolerances(platform).netForce, what);
    // how many interacting pairs go through the boundary (the test must exercise it)
    DirectResult plain = directCompute(model.direct(includeSelf), c.positions, c.type, c.m, NULL);
    return (expected.numImagePairs - plain.numImagePairs) / 2;
}

static Configuration randomConfiguration(uint64_t seed, int n, const Vec3* box) {
    Random random(seed);
    Configuration c;
    c.positions = randomPoints(random, n, box, 0, 0.3);
    randomTypesAndWeights(random, n, c.type, c.m);
    return c;
}

/** Positions within 0.6 nm of the box origin, wrapped into the first cell, plus some on faces. */
static Configuration cornerConfiguration(uint64_t seed, const Vec3* box) {
    Random random(seed);
    Configuration c;
    vector<Vec3> local = randomPoints(random, 28, NULL, 0.75, 0.25);
    for (Vec3 p : local) {
        // wrap into the cell spanned by the box vectors (fractional coordinates in [0,1))
        for (int k = 2; k >= 0; k--) {
            double s = floor(p[k] / box[k][k]);
            p -= box[k] * s;
        }
        c.positions.push_back(p);
    }
    // particles exactly on faces and an edge of the cell
    c.positions.push_back(box[0] * 0.0 + box[1] * 0.5 + box[2] * 0.5);
    c.positions.push_back(box[0] * 0.999999 + box[1] * 0.5 + box[2] * 0.4);
    c.positions.push_back(box[0] * 0.5 + box[1] * 0.0 + box[2] * 0.0);
    c.positions.push_back(box[0] * 0.5 + box[1] * 0.1 + box[2] * 1.0);
    randomTypesAndWeights(random, c.positions.size(), c.type, c.m);
    return c;
}

static void testBoxes(const string& platform) {
    vector<vector<Vec3> > boxes = {
        {Vec3(3.6, 0, 0), Vec3(0, 3.9, 0), Vec3(0, 0, 4.1)},          // rectangular
        {Vec3(2.5, 0, 0), Vec3(0, 2.6, 0), Vec3(0, 0, 2.45)},         // rectangular, just above 2 rc
        {Vec3(3.6, 0, 0), Vec3(1.1, 3.4, 0), Vec3(-0.9, 1.2, 3.3)},   // triclinic
        {Vec3(3.2, 0, 0), Vec3(1.6, 3.0, 0), Vec3(1.6, 1.5, 2.8)},    // largest positive tilts
        {Vec3(3.0, 0, 0), Vec3(-1.5, 2.9, 0), Vec3(1.5, -1.45, 2.7)}, // largest tilts, mixed signs
        // cutoff just below half of ax, by, cz (OpenMM's limit) but above half the distance
        // between opposite faces: a sphere of radius rc does not fit in the cell, yet every
        // particle still sees at most one image of another (shortest lattice vector 2.45 > 2 rc)
        {Vec3(2.45, 0, 0), Vec3(1.225, 2.42, 0), Vec3(1.225, 1.21, 2.405)},
        {Vec3(2.45, 0, 0), Vec3(-1.225, 2.42, 0), Vec3(1.225, -1.21, 2.405)}
    };
    TwoTypeModel smooth(false), hard(true);
    for (size_t b = 0; b < boxes.size(); b++) {
        const Vec3* box = boxes[b].data();
        double volume = box[0][0] * box[1][1] * box[2][2];
        int n = (int) (3.0 * volume);
        for (int variant = 0; variant < 3; variant++) {
            bool includeSelf = variant == 1;
            const TwoTypeModel& model = (variant == 2 ? hard : smooth);
            string what = boxName(box) + ", " + to_string(n) + " random particles, self density " + (includeSelf ? "on" : "off") +
                          (variant == 2 ? ", f11 nonzero at the cutoff" : "") + ", platform " + platform;
            Configuration c = randomConfiguration(100 + 10 * b + variant, n, box);
            int crossing = compareToDirect(model, includeSelf, c, box, platform, what);
            if (crossing < n / 2)
                fail(what + ": test set-up: only " + to_string(crossing) + " pairs cross the boundary");
        }
        string what = boxName(box) + ", particles around a corner and on faces, platform " + platform;
        Configuration c = cornerConfiguration(200 + b, box);
        int crossing = compareToDirect(smooth, true, c, box, platform, what);
        if (crossing < 20)
            fail(what + ": test set-up: only " + to_string(crossing) + " pairs cross the boundary");
    }
    // A large, strongly tilted box: five or more neighbour-list cells along each axis, and some
    // particles given far outside the first cell.
    Vec3 box[3] = {Vec3(8.0, 0, 0), Vec3(2.6, 7.6, 0), Vec3(-2.4, 3.0, 7.2)};
    int n = (int) (3.0 * box[0][0] * box[1][1] * box[2][2]);
    Configuration c = randomConfiguration(250, n, box);
    Random random(251);
    for (int i = 0; i < n; i += 7)
        c.positions[i] += box[0] * (random.integer(5) - 2) + box[1] * (random.integer(5) - 2) + box[2] * (random.integer(5) - 2);
    for (int variant = 0; variant < 2; variant++) {
        string what = boxName(box) + ", " + to_string(n) + " random particles, self density " + (variant ? "on, f11 nonzero at the cutoff" : "off") +
                      ", platform " + platform;
        compareToDirect(variant ? hard : smooth, variant == 1, c, box, platform, what);
    }
}

/* ---------------------------------------------------------------- wrapping invariance */
static void testWrapping(const string& platform) {
    vector<vector<Vec3> > boxes = {
        {Vec3(3.6, 0, 0), Vec3(0, 3.9, 0), Vec3(0, 0, 4.1)},
        {Vec3(3.0, 0, 0), Vec3(-1.5, 2.9, 0), Vec3(1.5, -1.45, 2.7)}
    };
    TwoTypeModel model;
    for (size_t b = 0; b < boxes.size(); b++) {
        const Vec3* box = boxes[b].data();
        string what = "wrapping, " + boxName(box) + ", platform " + platform;
        Configuration c = randomConfiguration(300 + b, 90, box);
        vector<double> baseDensities, densities;
        EnergyForces base = runOurs(model, true, c, box, platform, &baseDensities);
        Random random(400 + b);
        Configuration shifted = c;
        int moved = 0;
        for (Vec3& p : shifted.positions) {
            if (random.uniform() < 0.5) {
                p += box[0] * (random.integer(7) - 3) + box[1] * (random.integer(7) - 3) + box[2] * (random.integer(7) - 3);
                moved++;
            }
        }
        if (moved < 20)
            fail(what + ": test set-up: too few particles moved");
        EnergyForces o = runOurs(model, true, shifted, box, platform, &densities);
        checkRelative(o.energy, base.energy, DensityTest::tolerances(platform).sameEnergy, what + ": energy");
        checkForces(o.forces, base.forces, DensityTest::tolerances(platform).sameForce, what + ": forces");
        checkVector(densities, baseDensities, DensityTest::tolerances(platform).sameEnergy, what + ": densities");
    }
}

/* ---------------------------------------------------------------- 2D lattice in a hexagonal box */
static void testHexagonalLattice(const string& platform) {
    // triangular lattice of spacing a, k x k cells, in the box a1 = (k a, 0), a2 = (k a/2, k a sqrt(3)/2)
    int k = 12;
    double a = sqrt(2.0 / sqrt(3.0)), h = 2.6, hp = 1.2;
    Vec3 box[3] = {Vec3(k * a, 0, 0), Vec3(0.5 * k * a, 0.5 * sqrt(3.0) * k * a, 0), Vec3(0, 0, 10.0)};
    if (!(h < 0.5 * minimumBoxWidth(box)))
        fail("hexagonal lattice: test set-up: the cutoff must be below half the box width");
    vector<Vec3> lattice;
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++)
            lattice.push_back(Vec3(a * (i + 0.5 * j), a * 0.5 * sqrt(3.0) * j, 0));
    int n = lattice.size();

    // the lattice sum of lucy2d(r, h), self term included, written here directly
    double latticeSum = 0, latticePhi = 0;
    for (int i = -10; i <= 10; i++)
        for (int j = -10; j <= 10; j++) {
            double x = a * (i + 0.5 * j), y = a * 0.5 * sqrt(3.0) * j, r = sqrt(x * x + y * y);
            latticeSum += kernelValue("lucy2d", r, h);
            if (r > 0)
                latticePhi += 0.5 * 0.3 * kernelValue("lucy2d", r, hp);   // half of each pair per particle
        }

    for (int disorder = 0; disorder < 2; disorder++) {
        string what = string("2D triangular lattice in a hexagonal box") + (disorder ? ", disordered" : "") + ", platform " + platform;
        vector<Vec3> positions = lattice;
        Random random(500);
        if (disorder)
            for (Vec3& p : positions)
                p += Vec3(0.25 * a * random.uniform(-1, 1), 0.25 * a * random.uniform(-1, 1), 0);
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("2*(rho-1.1)^2 + 0.5*rho^3");
        force->setDensityFunction("lucy2d(r," + number(h) + ")");
        force->setPairFunction("0.3*lucy2d(r," + number(hp) + ")");
        force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        force->setCutoffDistance(h);
        for (int i = 0; i < n; i++)
            force->addParticle();
        unique_ptr<Simulation> sim = makeSimulation(force, positions, platform, box);
        EnergyForces ours = evaluate(*sim->context);
        vector<double> densities = force->getDensities(*sim->context);

        DirectModel direct;
        direct.numTypes = 1;
        direct.includeSelf = true;
        direct.cutoff = h;
        direct.f = {{[=](double r) { return kernelValue("lucy2d", r, h); }}};
        direct.df = {{[=](double r) { return kernelDerivative("lucy2d", r, h); }}};
        direct.phi = {{[=](double r) { return 0.3 * kernelValue("lucy2d", r, hp); }}};
        direct.dphi = {{[=](double r) { return 0.3 * kernelDerivative("lucy2d", r, hp); }}};
        direct.F = {[](double rho, double) { return 2 * (rho - 1.1) * (rho - 1.1) + 0.5 * rho * rho * rho; }};
        direct.dF = {[](double rho, double) { return 4 * (rho - 1.1) + 1.5 * rho * rho; }};
        DirectResult expected = directCompute(direct, positions, vector<int>(n, 0), vector<double>(n, 1.0), box);
        Tolerances tol = tolerances(platform);
        checkRelative(ours.energy, expected.energy, tol.energy, what + ": energy vs direct sum");
        checkVector(densities, expected.rho, tol.energy, what + ": densities vs direct sum");
        if (disorder)
            checkForces(ours.forces, expected.forces, tol.force, what + ": forces vs direct sum");
        else {
            for (int i = 0; i < n; i++)
                checkRelative(densities[i], latticeSum, tol.energy, what + ": density of particle " + to_string(i) + " vs lattice sum");
            double perParticle = 2 * (latticeSum - 1.1) * (latticeSum - 1.1) + 0.5 * pow(latticeSum, 3) + latticePhi;
            checkRelative(ours.energy, n * perParticle, tol.energy, what + ": energy vs lattice sum");
            double scale = 1.0;   // typical force scale of the disordered lattice is O(1)
            for (int i = 0; i < n; i++)
                for (int d = 0; d < 3; d++)
                    if (!(fabs(ours.forces[i][d]) < DensityTest::tolerances(platform).sameForce * scale))
                        fail(what + ": nonzero force " + number(ours.forces[i][d]) + " on particle " + to_string(i) + " of a perfect lattice");
        }
    }
}

static void runTests(const string& platform) {
    testBoxes(platform);
    testWrapping(platform);
    testHexagonalLattice(platform);
    cout << "platform " << platform << ": ok" << endl;
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
