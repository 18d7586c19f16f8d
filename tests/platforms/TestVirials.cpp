/* CustomDensityForce::getParticleVirials: each particle's share of the virial tensor
 * W = sum over pairs r_ij (x) F_ij, half to each particle of the pair, as six components
 * (xx, yy, zz, xy, xz, yz).  Checked against computations that do not use the kernel's
 * pair loop:
 *
 *  1. Two particles, with functions whose derivatives are written out here by hand:
 *     W_1 = W_2 = (1/2) d (x) F_1, d = r_1 - r_2, F_1 = -(dE/dr) d / r.
 *  2. A non-periodic 3D cluster (two types, varied weights, NoCutoff and CutoffNonPeriodic,
 *     placed far from the origin): sum_i W_i = sum_i r_i (x) F_i with F_i the forces the
 *     Context reports, to 1e-10 relative.  (Translation invariance holds because the net
 *     force is zero.)
 *  3. A periodic box (cubic and triclinic): every component of sum_i W_i against a finite
 *     difference of the energy under a homogeneous deformation of box and positions.
 *
 * The relation in 3: deform every position and box vector by x -> (I + e E_ab) x, where E_ab
 * is the matrix with a single 1 in row a, column b.  Every minimum-image separation then
 * transforms the same way, d -> d + e d_b u_a, so r_ij changes at rate d_a d_b / r and
 *     dE/de |_{e=0} = sum_pairs (dE/dr) d_a d_b / r = - sum_pairs d_a F_b = - W_ab,
 * since the force on i from the pair is F = -(dE/dr) d / r.  The embedding terms depend on
 * positions only through the r_ij (the self term is constant), so this is exact.  For the
 * uniform scaling x -> s x (all three diagonal strains at once) it gives
 *     trace W = - dE/ds |_{s=1} = - 3 V dE/dV.
 * The deformations used (diagonal ones, and x += e y, x += e z, y += e z for the off-diagonal
 * ones) keep OpenMM's reduced box form.  A fourth-order central difference with step 1e-4 is
 * compared to 1e-7 relative to the largest component. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

void fail(const string& message) {
    throw OpenMMException(message);
}

string str(double x) {
    stringstream s;
    s.precision(12);
    s << x;
    return s.str();
}

double uniform(mt19937& generator) {
    return (generator() + 0.5) / 4294967296.0;
}

/** n random points in a box (or a sphere of the given radius about centre when box is NULL),
 * no two closer than minDistance (minimum image in the box). */
vector<Vec3> randomPoints(mt19937& generator, int n, const Vec3* box, double radius, Vec3 centre, double minDistance) {
    vector<Vec3> points;
    int tries = 0;
    while ((int) points.size() < n) {
        if (++tries > 1000000)
            fail("randomPoints: could not place the points");
        Vec3 p;
        if (box != NULL) {
            double u[3] = {uniform(generator), uniform(generator), uniform(generator)};
            p = box[0] * u[0] + box[1] * u[1] + box[2] * u[2];
        }
        else {
            Vec3 q(2 * uniform(generator) - 1, 2 * uniform(generator) - 1, 2 * uniform(generator) - 1);
            if (q.dot(q) > 1)
                continue;
            p = centre + q * radius;
        }
        bool ok = true;
        for (const Vec3& other : points) {
            Vec3 d = p - other;
            if (box != NULL) {
                d -= box[2] * round(d[2] / box[2][2]);
                d -= box[1] * round(d[1] / box[1][1]);
                d -= box[0] * round(d[0] / box[0][0]);
            }
            if (sqrt(d.dot(d)) < minDistance) {
                ok = false;
                break;
            }
        }
        if (ok)
            points.push_back(p);
    }
    return points;
}

struct Setup {
    System system;
    VerletIntegrator integrator;
    unique_ptr<Context> context;
    CustomDensityForce* force;
    Setup() : integrator(0.001), force(NULL) {}
};

/** A two-type 3D model: every function nontrivial, all vanishing smoothly at the cutoff 1.2. */
CustomDensityForce* twoTypeForce(int n, mt19937& generator) {
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.7*(rho-1.5)^2 + 0.05*m*rho^3", 0);
    force->setEmbeddingFunction("-sqrt(rho+0.1)", 1);
    force->setDensityFunction("lucy3d(r,1.2)", 0, 0);
    force->setDensityFunction("0.6*wendland3d(r,1.2)", 0, 1);
    force->setDensityFunction("1.3*lucy3d(r,1.1)", 1, 0);
    force->setDensityFunction("wendland3d(r,1.0)", 1, 1);
    force->setPairFunction("0.4*wendland3d(r,0.9)", 0, 0);
    force->setPairFunction("0.2*lucy3d(r,1.2) - 0.1*wendland3d(r,1.2)", 0, 1);
    force->setPairFunction("0.3*lucy3d(r,0.8)", 1, 1);
    for (int i = 0; i < n; i++)
        force->addParticle(generator() % 2, 0.5 + uniform(generator));
    return force;
}

void makeContext(Setup& s, CustomDensityForce* force, const vector<Vec3>& positions, const string& platform, const Vec3* box) {
    for (size_t i = 0; i < positions.size(); i++)
        s.system.addParticle(1.0);
    if (box != NULL)
        s.system.setDefaultPeriodicBoxVectors(box[0], box[1], box[2]);
    s.system.addForce(force);
    s.force = force;
    s.context.reset(new Context(s.system, s.integrator, Platform::getPlatformByName(platform)));
    if (box != NULL)
        s.context->setPeriodicBoxVectors(box[0], box[1], box[2]);
    s.context->setPositions(positions);
}

vector<double> sumVirials(const vector<vector<double> >& virials) {
    vector<double> sum(6, 0.0);
    for (const vector<double>& w : virials) {
        if (w.size() != 6)
            fail("getParticleVirials returned a tensor with " + to_string(w.size()) + " components, expected 6");
        for (int k = 0; k < 6; k++)
            sum[k] += w[k];
    }
    return sum;
}

double maxAbs(const vector<double>& v) {
    double m = 0;
    for (double x : v)
        m = max(m, fabs(x));
    return m;
}

const int COMPONENT_A[6] = {0, 1, 2, 0, 0, 1};
const int COMPONENT_B[6] = {0, 1, 2, 1, 2, 2};
const char* COMPONENT_NAME[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};

/* ------------------------------------------------------------------ 1. two particles */
void testPair(const string& platform) {
    string what = "two particles, platform " + platform;
    // E = F(rho_1) + F(rho_2) + phi(r), rho_i = f(0) + f(r) (one type, weight 1)
    // F = rho^3/3, f = (2 - r)^2 = 4 - 4r + r^2 (r < 2), phi = 0.5 r^2
    // dE/dr = 2 F'(rho) f'(r) + phi'(r) = 2 rho^2 (2r - 4) + r, rho = 4 + (2 - r)^2
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("rho^3/3");
    force->setDensityFunction("(2-r)^2");
    force->setPairFunction("0.5*r^2");
    force->addParticle();
    force->addParticle();
    Vec3 r1(0.3, -0.2, 0.4), r2(1.0, 0.5, -0.1);
    vector<Vec3> positions = {r1, r2};
    Setup s;
    makeContext(s, force, positions, platform, NULL);
    Vec3 d = r1 - r2;
    double r = sqrt(d.dot(d));
    double rho = 4 + (2 - r) * (2 - r);
    double dEdr = 2 * rho * rho * (2 * r - 4) + r;
    Vec3 f1 = d * (-dEdr / r);
    vector<vector<double> > virials = force->getParticleVirials(*s.context);
    if (virials.size() != 2)
        fail(what + ": expected 2 tensors, got " + to_string(virials.size()));
    double scale = fabs(dEdr * r);
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 6; k++) {
            double expected = 0.5 * d[COMPONENT_A[k]] * f1[COMPONENT_B[k]];
            if (fabs(virials[i][k] - expected) > DensityTest::tolerances(platform).sameEnergy * scale)
                fail(what + ": W_" + to_string(i) + " " + COMPONENT_NAME[k] + " = " + str(virials[i][k]) + ", expected " + str(expected));
        }
    cout << what << ": W_1 = W_2 = d (x) F / 2 (trace " << virials[0][0] + virials[0][1] + virials[0][2] << ")" << endl;
}

/* ------------------------------------------------------------------ 2. non-periodic cluster */
void testCluster(const string& platform, CustomDensityForce::NonbondedMethod method) {
    string what = string("non-periodic cluster (") + (method == CustomDensityForce::NoCutoff ? "NoCutoff" : "CutoffNonPeriodic") +
                  "), platform " + platform;
    mt19937 generator(17 + method);
    int n = 90;
    vector<Vec3> positions = randomPoints(generator, n, NULL, 2.0, Vec3(7.5, -4.0, 2.5), 0.35);
    CustomDensityForce* force = twoTypeForce(n, generator);
    force->setNonbondedMethod(method);
    force->setCutoffDistance(1.2);
    Setup s;
    makeContext(s, force, positions, platform, NULL);
    vector<vector<double> > virials = force->getParticleVirials(*s.context);
    if ((int) virials.size() != n)
        fail(what + ": expected " + to_string(n) + " tensors, got " + to_string(virials.size()));
    vector<double> got = sumVirials(virials);
    vector<Vec3> forces = s.context->getState(State::Forces).getForces();
    vector<double> expected(6, 0.0);
    Vec3 net;
    for (int i = 0; i < n; i++) {
        net += forces[i];
        for (int k = 0; k < 6; k++)
            expected[k] += positions[i][COMPONENT_A[k]] * forces[i][COMPONENT_B[k]];
    }
    // sum_i r_i (x) F_i is symmetric only because the pair forces are central: check it too
    double yx = 0, zx = 0, zy = 0;
    for (int i = 0; i < n; i++) {
        yx += positions[i][1] * forces[i][0];
        zx += positions[i][2] * forces[i][0];
        zy += positions[i][2] * forces[i][1];
    }
    double scale = maxAbs(expected);
    if (!(scale > 1.0))
        fail(what + ": the virial is tiny (" + str(scale) + "); the comparison would be weak");
    const double tol = DensityTest::tolerances(platform).sameForce;
    if (fabs(yx - expected[3]) > tol * scale || fabs(zx - expected[4]) > tol * scale || fabs(zy - expected[5]) > tol * scale)
        fail(what + ": sum r_i (x) F_i is not symmetric");
    double worst = 0;
    for (int k = 0; k < 6; k++) {
        double err = fabs(got[k] - expected[k]) / scale;
        worst = max(worst, err);
        if (err > tol)
            fail(what + ": sum_i W_i " + COMPONENT_NAME[k] + " = " + str(got[k]) + ", sum_i r_i (x) F_i = " + str(expected[k]));
    }
    // the tensors are per particle, not all piled on one: no single particle holds the total
    double largestShare = 0;
    for (const vector<double>& w : virials)
        largestShare = max(largestShare, fabs(w[0] + w[1] + w[2]));
    if (largestShare > 0.5 * fabs(got[0] + got[1] + got[2]) && n > 10)
        fail(what + ": one particle holds more than half the trace");
    cout << what << ": |sum W - sum r (x) F| / max = " << worst << " (trace " << got[0] + got[1] + got[2] << ")" << endl;
}

/* ------------------------------------------------------------------ 3. periodic box */
double deformedEnergy(Setup& s, const vector<Vec3>& positions, const Vec3* box, int a, int b, double e) {
    // x -> x + e x_b u_a for positions and box vectors
    auto deform = [&](Vec3 v) {
        v[a] += e * v[b];
        return v;
    };
    vector<Vec3> p(positions.size());
    for (size_t i = 0; i < positions.size(); i++)
        p[i] = deform(positions[i]);
    s.context->setPeriodicBoxVectors(deform(box[0]), deform(box[1]), deform(box[2]));
    s.context->setPositions(p);
    return s.context->getState(State::Energy).getPotentialEnergy();
}

double uniformScaledEnergy(Setup& s, const vector<Vec3>& positions, const Vec3* box, double scale) {
    vector<Vec3> p(positions.size());
    for (size_t i = 0; i < positions.size(); i++)
        p[i] = positions[i] * scale;
    s.context->setPeriodicBoxVectors(box[0] * scale, box[1] * scale, box[2] * scale);
    s.context->setPositions(p);
    return s.context->getState(State::Energy).getPotentialEnergy();
}

template <class Energy>
double fourthOrderDerivative(Energy energy, double x0, double step) {
    return (energy(x0 - 2 * step) - 8 * energy(x0 - step) + 8 * energy(x0 + step) - energy(x0 + 2 * step)) / (12 * step);
}

void testPeriodic(const string& platform, bool triclinic) {
    string what = string("periodic ") + (triclinic ? "triclinic" : "cubic") + " box, platform " + platform;
    Vec3 box[3];
    if (triclinic) {
        box[0] = Vec3(3.4, 0, 0);
        box[1] = Vec3(0.9, 3.2, 0);
        box[2] = Vec3(-0.7, 1.0, 3.1);
    }
    else {
        box[0] = Vec3(3.0, 0, 0);
        box[1] = Vec3(0, 3.0, 0);
        box[2] = Vec3(0, 0, 3.0);
    }
    mt19937 generator(triclinic ? 99 : 7);
    int n = 110;
    vector<Vec3> positions = randomPoints(generator, n, box, 0, Vec3(), 0.3);
    CustomDensityForce* force = twoTypeForce(n, generator);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    force->setCutoffDistance(1.2);
    Setup s;
    makeContext(s, force, positions, platform, box);
    vector<double> got = sumVirials(force->getParticleVirials(*s.context));
    double scale = maxAbs(got);
    if (!(scale > 1.0))
        fail(what + ": the virial is tiny (" + str(scale) + "); the comparison would be weak");
    const double step = 1e-4, tol = DensityTest::tolerances(platform).virialFiniteDifference;
    double worst = 0;
    for (int k = 0; k < 6; k++) {
        int a = COMPONENT_A[k], b = COMPONENT_B[k];
        double dEde = fourthOrderDerivative([&](double e) { return deformedEnergy(s, positions, box, a, b, e); }, 0.0, step);
        double err = fabs(got[k] - (-dEde)) / scale;
        worst = max(worst, err);
        if (err > tol)
            fail(what + ": sum W_" + COMPONENT_NAME[k] + " = " + str(got[k]) + " but -dE/de_" + COMPONENT_NAME[k] + " = " + str(-dEde));
    }
    // uniform scaling: trace W = -dE/ds at s = 1
    double dEds = fourthOrderDerivative([&](double x) { return uniformScaledEnergy(s, positions, box, x); }, 1.0, step);
    double trace = got[0] + got[1] + got[2];
    double err = fabs(trace + dEds) / max(fabs(trace), scale);
    if (err > tol)
        fail(what + ": trace W = " + str(trace) + " but -dE/ds = " + str(-dEds));
    worst = max(worst, err);
    // the deformation really changes the energy: a virial of zero would not pass
    if (!(fabs(dEds) > 1.0))
        fail(what + ": dE/ds is tiny; the comparison would be weak");
    cout << what << ": trace W = " << trace << ", -dE/ds = " << -dEds << ", worst relative difference " << worst << endl;
}

static void runTests(const string& platform) {
    testPair(platform);
    testCluster(platform, CustomDensityForce::NoCutoff);
    testCluster(platform, CustomDensityForce::CutoffNonPeriodic);
    testPeriodic(platform, false);
    testPeriodic(platform, true);
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
