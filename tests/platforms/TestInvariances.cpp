/* Symmetries of CustomDensityForce, on the two-type model of GBTestHelpers.h:
 *  - rigid translation of a non-periodic cluster (large and small shifts, so the cells of a
 *    neighbour list move relative to the particles): energy, forces, densities unchanged;
 *  - rigid rotation (random rotation matrix, about the origin and about an off-centre point):
 *    energy and densities unchanged, forces rotate with the system (F -> R F), per-particle
 *    virials rotate as tensors (W -> R W R^T);
 *  - permutation of the particle order, types and weights permuted with it: energy unchanged,
 *    forces, densities and virials permuted;
 *  - rigid translation of a periodic (triclinic) system.
 * Each for CutoffNonPeriodic and NoCutoff where that applies.  Transformed configurations are
 * evaluated in the Context of the original one (so neighbour lists must follow large moves)
 * and, for one transformation of each test, in a new Context. */

#include "GBTestHelpers.h"
#include <iostream>

using namespace DensityPlugin;
using namespace GBTest;
using namespace OpenMM;
using namespace std;


struct Cluster {
    vector<Vec3> positions;
    vector<int> type;
    vector<double> m;
};

static Cluster makeCluster(uint64_t seed, int n, double radius = 1.9) {
    Random random(seed);
    Cluster c;
    c.positions = randomPoints(random, n, NULL, radius, 0.3);
    randomTypesAndWeights(random, n, c.type, c.m);
    return c;
}

static CustomDensityForce* makeForce(const Cluster& c, CustomDensityForce::NonbondedMethod method, bool includeSelf) {
    CustomDensityForce* force = new CustomDensityForce();
    TwoTypeModel().configure(*force, includeSelf);
    force->setNonbondedMethod(method);
    for (size_t i = 0; i < c.positions.size(); i++)
        force->addParticle(c.type[i], c.m[i]);
    return force;
}

struct Observation {
    double energy;
    vector<Vec3> forces;
    vector<double> densities;
    vector<vector<double> > virials;
};

/** A Context for one cluster (types, weights) whose positions can be changed: transformed
 * configurations are evaluated both in the same Context (neighbour lists must follow the
 * move) and, for the last one of each test, in a fresh Context. */
class Observer {
public:
    Observer(const Cluster& c, CustomDensityForce::NonbondedMethod method, bool includeSelf, const string& platform,
             const Vec3* box = NULL) {
        force = makeForce(c, method, includeSelf);
        sim = makeSimulation(force, c.positions, platform, box);
    }
    Observation at(const vector<Vec3>& positions, bool virials) {
        sim->context->setPositions(positions);
        Observation o;
        EnergyForces ef = evaluate(*sim->context);
        o.energy = ef.energy;
        o.forces = ef.forces;
        o.densities = force->getDensities(*sim->context);
        if (virials)
            o.virials = force->getParticleVirials(*sim->context);
        return o;
    }
private:
    CustomDensityForce* force;
    unique_ptr<Simulation> sim;
};

static Observation observe(const Cluster& c, CustomDensityForce::NonbondedMethod method, bool includeSelf, const string& platform,
                           bool virials, const Vec3* box = NULL) {
    return Observer(c, method, includeSelf, platform, box).at(c.positions, virials);
}

static void checkVirials(const vector<vector<double> >& got, const vector<vector<double> >& expected, double tol, const string& what) {
    if (got.size() != expected.size())
        fail(what + ": number of virials " + to_string(got.size()) + ", expected " + to_string(expected.size()));
    double scale = 0;
    for (const auto& w : expected) {
        if (w.size() != 6)
            fail(what + ": a virial has " + to_string(w.size()) + " components, expected 6");
        for (double x : w)
            scale = max(scale, fabs(x));
    }
    if (!(scale > 0))
        fail(what + ": all virials are zero");
    for (size_t i = 0; i < got.size(); i++)
        for (int k = 0; k < 6; k++)
            if (!(fabs(got[i][k] - expected[i][k]) <= tol * scale))
                fail(what + ": virial of particle " + to_string(i) + " component " + to_string(k) + " expected " +
                     number(expected[i][k]) + ", got " + number(got[i][k]));
}

/** W' = R W R^T, W stored as (xx, yy, zz, xy, xz, yz) */
static vector<double> rotateTensor(const Mat3& R, const vector<double>& w) {
    double W[3][3] = {{w[0], w[3], w[4]}, {w[3], w[1], w[5]}, {w[4], w[5], w[2]}}, out[3][3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            out[a][b] = 0;
            for (int k = 0; k < 3; k++)
                for (int l = 0; l < 3; l++)
                    out[a][b] += R.a[a][k] * W[k][l] * R.a[b][l];
        }
    return {out[0][0], out[1][1], out[2][2], out[0][1], out[0][2], out[1][2]};
}

static string methodName(CustomDensityForce::NonbondedMethod method) {
    return method == CustomDensityForce::NoCutoff ? "NoCutoff" : "CutoffNonPeriodic";
}

/* ---------------------------------------------------------------- translation */
static void testTranslation(const string& platform, CustomDensityForce::NonbondedMethod method, bool large = false) {
    string what = "translation, " + methodName(method) + (large ? ", large cluster" : "") + ", platform " + platform;
    // the large cluster spans several neighbour-list cells along each axis
    Cluster c = large ? makeCluster(21, 700, 3.8) : makeCluster(11, 140);
    Observer observer(c, method, true, platform);
    Observation base = observer.at(c.positions, false);
    Vec3 shifts[] = {Vec3(7.3, -12.9, 4.05), Vec3(-0.37, 0.61, 0.23), Vec3(0.5 * TWO_TYPE_CUTOFF, 0, 0), Vec3(-103.7, 55.1, 20.2)};
    for (int s = 0; s < 4; s++) {
        const Vec3& shift = shifts[s];
        Cluster moved = c;
        for (Vec3& p : moved.positions)
            p += shift;
        for (int fresh = 0; fresh < (s == 3 ? 2 : 1); fresh++) {
            Observation o = fresh ? observe(moved, method, true, platform, false) : observer.at(moved.positions, false);
            string w = what + " by (" + number(shift[0]) + ", " + number(shift[1]) + ", " + number(shift[2]) + ")" +
                       (fresh ? ", new Context" : "");
            checkRelative(o.energy, base.energy, tolerances(platform).invarianceEnergy, w + ": energy");
            checkForces(o.forces, base.forces, tolerances(platform).invarianceForce, w + ": forces");
            checkVector(o.densities, base.densities, tolerances(platform).invarianceEnergy, w + ": densities");
        }
    }
}

/* ---------------------------------------------------------------- rotation */
static void testRotation(const string& platform, CustomDensityForce::NonbondedMethod method, bool includeSelf) {
    string what = "rotation, " + methodName(method) + (includeSelf ? ", self density on" : ", self density off") + ", platform " + platform;
    Cluster c = makeCluster(12 + includeSelf, 140);
    Observer observer(c, method, includeSelf, platform);
    Observation base = observer.at(c.positions, true);
    Random random(1234);
    Vec3 centres[] = {Vec3(), Vec3(1.3, -0.7, 2.2)};
    for (int trial = 0; trial < 3; trial++) {
        Mat3 R = randomRotation(random);
        const Vec3& centre = centres[trial % 2];
        Cluster turned = c;
        for (Vec3& p : turned.positions)
            p = centre + R * (p - centre);
        bool fresh = (trial == 2);
        Observation o = fresh ? observe(turned, method, includeSelf, platform, true) : observer.at(turned.positions, true);
        string w = what + ", trial " + to_string(trial) + (fresh ? ", new Context" : "");
        checkRelative(o.energy, base.energy, tolerances(platform).invarianceEnergy, w + ": energy");
        vector<Vec3> expectedForces(base.forces.size());
        vector<vector<double> > expectedVirials(base.forces.size());
        for (size_t i = 0; i < base.forces.size(); i++) {
            expectedForces[i] = R * base.forces[i];
            expectedVirials[i] = rotateTensor(R, base.virials[i]);
        }
        checkForces(o.forces, expectedForces, tolerances(platform).invarianceForce, w + ": forces");
        checkVector(o.densities, base.densities, tolerances(platform).invarianceEnergy, w + ": densities");
        checkVirials(o.virials, expectedVirials, tolerances(platform).invarianceForce, w + ": virials");
        // the rotation is not trivial: forces did change
        double change = 0;
        for (size_t i = 0; i < base.forces.size(); i++)
            for (int k = 0; k < 3; k++)
                change = max(change, fabs(o.forces[i][k] - base.forces[i][k]));
        if (!(change > 1e-3 * maxNorm(base.forces)))
            fail(w + ": the rotation left the forces unchanged; the test would be empty");
    }
}

/* ---------------------------------------------------------------- permutation */
static void testPermutation(const string& platform, CustomDensityForce::NonbondedMethod method, const Vec3* box) {
    string what = string("permutation, ") + (box ? "CutoffPeriodic" : methodName(method)) + ", platform " + platform;
    Cluster c;
    int n = 140;
    Random random(13);
    if (box) {
        c.positions = randomPoints(random, n, box, 0, 0.3);
        randomTypesAndWeights(random, n, c.type, c.m);
    }
    else
        c = makeCluster(14, n);
    Observation base = observe(c, method, false, platform, true, box);
    vector<int> perm(n);
    for (int i = 0; i < n; i++)
        perm[i] = i;
    for (int i = n - 1; i > 0; i--)
        swap(perm[i], perm[random.integer(i + 1)]);
    Cluster p = c;
    for (int k = 0; k < n; k++) {   // new particle k is old particle perm[k]
        p.positions[k] = c.positions[perm[k]];
        p.type[k] = c.type[perm[k]];
        p.m[k] = c.m[perm[k]];
    }
    Observation o = observe(p, method, false, platform, true, box);
    checkRelative(o.energy, base.energy, tolerances(platform).sameEnergy, what + ": energy");
    vector<Vec3> expectedForces(n);
    vector<double> expectedDensities(n);
    vector<vector<double> > expectedVirials(n);
    for (int k = 0; k < n; k++) {
        expectedForces[k] = base.forces[perm[k]];
        expectedDensities[k] = base.densities[perm[k]];
        expectedVirials[k] = base.virials[perm[k]];
    }
    checkForces(o.forces, expectedForces, tolerances(platform).sameForce, what + ": forces");
    checkVector(o.densities, expectedDensities, tolerances(platform).sameEnergy, what + ": densities");
    checkVirials(o.virials, expectedVirials, tolerances(platform).invarianceForce, what + ": virials");
}

/* ---------------------------------------------------------------- periodic translation */
static void testPeriodicTranslation(const string& platform) {
    string what = "translation of a triclinic periodic system, platform " + platform;
    Vec3 box[3] = {Vec3(3.7, 0, 0), Vec3(-1.2, 3.5, 0), Vec3(1.4, -1.1, 3.4)};
    Random random(15);
    Cluster c;
    c.positions = randomPoints(random, 150, box, 0, 0.3);
    randomTypesAndWeights(random, 150, c.type, c.m);
    Observer observer(c, CustomDensityForce::CutoffPeriodic, true, platform, box);
    Observation base = observer.at(c.positions, false);
    Vec3 shifts[] = {Vec3(0.31, -0.77, 1.9), Vec3(-5.5, 8.25, 13.1)};
    for (const Vec3& shift : shifts) {
        Cluster moved = c;
        for (Vec3& x : moved.positions)
            x += shift;
        Observation o = observer.at(moved.positions, false);
        checkRelative(o.energy, base.energy, tolerances(platform).invarianceEnergy, what + ": energy");
        checkForces(o.forces, base.forces, tolerances(platform).invarianceForce, what + ": forces");
        checkVector(o.densities, base.densities, tolerances(platform).invarianceEnergy, what + ": densities");
    }
}

static void runTests(const string& platform) {
    for (auto method : {CustomDensityForce::CutoffNonPeriodic, CustomDensityForce::NoCutoff}) {
        testTranslation(platform, method);
        testRotation(platform, method, true);
        testPermutation(platform, method, NULL);
    }
    testRotation(platform, CustomDensityForce::CutoffNonPeriodic, false);
    testTranslation(platform, CustomDensityForce::CutoffNonPeriodic, true);
    Vec3 box[3] = {Vec3(3.6, 0, 0), Vec3(0, 3.8, 0), Vec3(0, 0, 3.7)};
    testPermutation(platform, CustomDensityForce::CutoffPeriodic, box);
    testPeriodicTranslation(platform);
    cout << "platform " << platform << ": ok" << endl;
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
