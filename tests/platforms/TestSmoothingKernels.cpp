/* Tests of the eight built-in smoothing kernels (SmoothingKernel) against formulas written
 * out here independently, their normalisation, support, derivatives and continuity, and
 * the same kernels used inside a CustomDensityForce's expressions. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "internal/SmoothingKernel.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static const double PI = 3.14159265358979323846;
static const char* KERNEL_NAMES[] = {"lucy2d", "lucy3d", "monaghan2d", "monaghan3d",
                                     "quartic2d", "quartic3d", "wendland2d", "wendland3d"};

/** Throw with a description unless |expected - found| <= tol. */
static void checkClose(double expected, double found, double tol, const string& what) {
    if (!(fabs(expected - found) <= tol)) {
        stringstream message;
        message.precision(17);
        message << what << ": expected " << expected << ", found " << found << " (difference "
                << fabs(expected - found) << ", tolerance " << tol << ")";
        throw OpenMMException(message.str());
    }
}

static string label(const string& name, double r, double h) {
    stringstream s;
    s << name << "(r=" << r << ", h=" << h << ")";
    return s.str();
}

/** The kernels as written in the design document, independently of the library. */
static double explicitKernel(const string& name, double r, double h) {
    double q = r / h;
    if (q >= 1)
        return 0;
    double h2 = h * h, h3 = h * h * h;
    if (name == "lucy2d")
        return 5 / (PI * h2) * (1 + 3 * q) * pow(1 - q, 3);
    if (name == "lucy3d")
        return 105 / (16 * PI * h3) * (1 + 3 * q) * pow(1 - q, 3);
    if (name == "monaghan2d")
        return q < 0.5 ? 40 / (7 * PI * h2) * (1 - 6 * q * q + 6 * q * q * q) : 80 / (7 * PI * h2) * pow(1 - q, 3);
    if (name == "monaghan3d")
        return q < 0.5 ? 8 / (PI * h3) * (1 - 6 * q * q + 6 * q * q * q) : 16 / (PI * h3) * pow(1 - q, 3);
    if (name == "quartic2d")
        return 3 / (PI * h2) * pow(1 - q * q, 2);
    if (name == "quartic3d")
        return 105 / (32 * PI * h3) * pow(1 - q * q, 2);
    if (name == "wendland2d")
        return 7 / (PI * h2) * pow(1 - q, 4) * (1 + 4 * q);
    if (name == "wendland3d")
        return 21 / (2 * PI * h3) * pow(1 - q, 4) * (1 + 4 * q);
    throw OpenMMException("no explicit formula for " + name);
}

/** Gauss-Legendre nodes and weights on [-1, 1] (Newton's method on P_n). */
static void gaussLegendre(int n, vector<double>& x, vector<double>& w) {
    x.resize(n);
    w.resize(n);
    for (int i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5));
        double dp = 0;
        for (int iter = 0; iter < 100; iter++) {
            double p0 = 1, p1 = z;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16)
                break;
        }
        x[i] = z;
        w[i] = 2 / ((1 - z * z) * dp * dp);
    }
}

/** Integral of w over the plane or space: composite Gauss-Legendre split at q = 1/2. */
static double kernelIntegral(const SmoothingKernel& kernel, double h) {
    vector<double> x, w;
    gaussLegendre(12, x, w);
    int dims = kernel.getDimensions();
    double total = 0;
    const int pieces = 32;  // per half of the support
    for (int half = 0; half < 2; half++) {
        double a0 = 0.5 * h * half;
        double len = 0.5 * h / pieces;
        for (int p = 0; p < pieces; p++) {
            double a = a0 + p * len, mid = a + 0.5 * len;
            for (int k = 0; k < (int) x.size(); k++) {
                double r = mid + 0.5 * len * x[k];
                double measure = (dims == 2 ? 2 * PI * r : 4 * PI * r * r);
                total += 0.5 * len * w[k] * measure * kernel.value(r, h);
            }
        }
    }
    return total;
}

/** One-sided second-order estimate of d2w/dr2 from derivativeR (side = -1 left, +1 right). */
static double oneSidedSecondDerivative(const SmoothingKernel& kernel, double r, double h, double d, int side) {
    double f0 = kernel.derivativeR(r, h);
    double f1 = kernel.derivativeR(r + side * d, h);
    double f2 = kernel.derivativeR(r + 2 * side * d, h);
    return side * (-3 * f0 + 4 * f1 - f2) / (2 * d);
}

static void testNames() {
    const vector<string>& names = SmoothingKernel::names();
    ASSERT_EQUAL(8, (int) names.size());
    for (const char* expected : KERNEL_NAMES) {
        ASSERT(find(names.begin(), names.end(), string(expected)) != names.end());
        SmoothingKernel kernel = SmoothingKernel::byName(expected);
        ASSERT_EQUAL(string(expected), kernel.name());
        ASSERT_EQUAL(string(expected).find("2d") != string::npos ? 2 : 3, kernel.getDimensions());
    }
    DensityTest::assertThrowsWith([]() { SmoothingKernel::byName("gaussian3d"); }, "gaussian3d", "unknown kernel name");
}

static void testKernel(const string& name, double h) {
    SmoothingKernel kernel = SmoothingKernel::byName(name);
    double w0 = kernel.value(0, h);
    ASSERT(w0 > 0);
    double slopeScale = w0 / h, curvatureScale = w0 / (h * h);

    // Normalisation.
    checkClose(1.0, kernelIntegral(kernel, h), 1e-8, "integral of " + label(name, 0, h));

    // Values against the explicit formulas.
    const double qs[] = {0.0, 0.05, 0.2, 0.37, 0.4999, 0.5, 0.5001, 0.63, 0.8, 0.95, 0.999};
    for (double q : qs) {
        double r = q * h;
        double expected = explicitKernel(name, r, h);
        checkClose(expected, kernel.value(r, h), 1e-12 * w0, "value of " + label(name, r, h));
    }

    // Support: zero at and beyond h, derivatives too.
    const double outside[] = {1.0, 1.0 + 1e-12, 1.3, 2.0, 10.0};
    for (double q : outside) {
        double r = q * h;
        checkClose(0.0, kernel.value(r, h), 1e-15 * w0, "value outside the support " + label(name, r, h));
        checkClose(0.0, kernel.derivativeR(r, h), 1e-15 * slopeScale, "dw/dr outside the support " + label(name, r, h));
        checkClose(0.0, kernel.derivativeH(r, h), 1e-15 * slopeScale, "dw/dh outside the support " + label(name, r, h));
    }

    // dw/dr(0) = 0.
    checkClose(0.0, kernel.derivativeR(0, h), 1e-14 * slopeScale, "dw/dr at 0 " + label(name, 0, h));

    // Derivatives against central finite differences, away from the knots at q = 1/2, 1.
    double d = 1e-5 * h;
    for (double q = 0.013; q < 0.99; q += 0.0173) {
        if (fabs(q - 0.5) < 1e-3)
            continue;
        double r = q * h;
        double fdR = (kernel.value(r + d, h) - kernel.value(r - d, h)) / (2 * d);
        double dR = kernel.derivativeR(r, h);
        checkClose(fdR, dR, 1e-7 * fabs(fdR) + 1e-10 * slopeScale, "dw/dr vs finite difference " + label(name, r, h));
        double fdH = (kernel.value(r, h + d) - kernel.value(r, h - d)) / (2 * d);
        double dH = kernel.derivativeH(r, h);
        checkClose(fdH, dH, 1e-7 * fabs(fdH) + 1e-10 * slopeScale, "dw/dh vs finite difference " + label(name, r, h));
    }
    // dw/dh at r = 0 is the derivative of the normalisation: -d w0 / h.
    checkClose(-kernel.getDimensions() * w0 / h, kernel.derivativeH(0, h), 1e-12 * slopeScale, "dw/dh at 0 " + label(name, 0, h));

    // Continuity of w and dw/dr at the knots q = 1/2 (Monaghan's) and q = 1 (the support edge).
    double eps = 1e-12 * h;
    double knots[] = {0.5 * h, h};
    for (double rk : knots) {
        checkClose(kernel.value(rk - eps, h), kernel.value(rk + eps, h), 1e-8 * w0, "continuity of w at " + label(name, rk, h));
        checkClose(kernel.derivativeR(rk - eps, h), kernel.derivativeR(rk + eps, h), 1e-8 * slopeScale,
                   "continuity of dw/dr at " + label(name, rk, h));
        checkClose(kernel.derivativeR(rk - eps, h), kernel.derivativeR(rk, h), 1e-8 * slopeScale,
                   "dw/dr at the knot " + label(name, rk, h));
        checkClose(kernel.derivativeH(rk - eps, h), kernel.derivativeH(rk + eps, h), 1e-8 * slopeScale,
                   "continuity of dw/dh at " + label(name, rk, h));
    }

    // Second derivative at q = 1/2: continuous for every kernel (a real knot only for Monaghan).
    double d2 = 1e-4 * h;
    double leftHalf = oneSidedSecondDerivative(kernel, 0.5 * h - eps, h, d2, -1);
    double rightHalf = oneSidedSecondDerivative(kernel, 0.5 * h + eps, h, d2, +1);
    checkClose(leftHalf, rightHalf, 1e-5 * curvatureScale, "continuity of d2w/dr2 at " + label(name, 0.5 * h, h));
    ASSERT(fabs(leftHalf) > 1e-3 * curvatureScale);  // the check compares something nonzero
    // Second derivative at q = 1: zero from inside for the C2 kernels; quartic is only C1.
    double leftEdge = oneSidedSecondDerivative(kernel, h - eps, h, d2, -1);
    if (kernel.getShape() == SmoothingKernel::Quartic) {
        // (1 - q^2)^2 has second derivative 8 at q = 1: d2w/dr2 = 8 w0 / h^2.
        checkClose(8 * curvatureScale, leftEdge, 1e-5 * curvatureScale, "d2w/dr2 of the C1 kernel at " + label(name, h, h));
    }
    else
        checkClose(0.0, leftEdge, 1e-5 * curvatureScale, "continuity of d2w/dr2 at " + label(name, h, h));
}

/** The kernels inside a force's expressions give the values of SmoothingKernel. */
static void testKernelsInExpressions(const string& platformName) {
    const DensityTest::Tolerances tol = DensityTest::tolerances(platformName);
    const double hk = 2.7, hp = 1.3;
    const double distances[] = {1.1, 1.5};  // the second lies outside the pair kernel's support
    for (const char* name : KERNEL_NAMES) {
        SmoothingKernel kernel = SmoothingKernel::byName(name);
        for (double r : distances) {
            System system;
            system.addParticle(1.0);
            system.addParticle(1.0);
            CustomDensityForce* force = new CustomDensityForce();
            force->addGlobalParameter("hk", hk);
            force->setEmbeddingFunction("rho");
            force->setDensityFunction(string(name) + "(r,hk)");
            force->setPairFunction("0.5*" + string(name) + "(r,1.3)");
            force->addParticle(0, 1.0);
            force->addParticle(0, 1.0);
            system.addForce(force);
            VerletIntegrator integrator(0.001);
            Context context(system, integrator, Platform::getPlatformByName(platformName));
            vector<Vec3> positions = {Vec3(0.3, -0.2, 0.1), Vec3(0.3 + r * 0.6, -0.2 + r * 0.8, 0.1)};
            context.setPositions(positions);
            State state = context.getState(State::Energy | State::Forces);
            string what = platformName + " " + label(name, r, hk);
            double rho = kernel.value(0, hk) + kernel.value(r, hk);
            double expectedEnergy = 2 * rho + 0.5 * kernel.value(r, hp);
            checkClose(expectedEnergy, state.getPotentialEnergy(), tol.handEnergy * fabs(expectedEnergy), "energy, " + what);
            vector<double> densities = force->getDensities(context);
            ASSERT_EQUAL(2, (int) densities.size());
            // Against the kernel's own value: a hand sum (the GPU kernel sums rho in fixed point).
            checkClose(rho, densities[0], tol.handEnergy * rho, "density 0, " + what);
            checkClose(rho, densities[1], tol.handEnergy * rho, "density 1, " + what);
            // dE/dr = 2 w'(r, hk) + 0.5 w'(r, hp); the force on particle 1 is -dE/dr along (0.6, 0.8).
            double dEdr = 2 * kernel.derivativeR(r, hk) + 0.5 * kernel.derivativeR(r, hp);
            Vec3 expected(-dEdr * 0.6, -dEdr * 0.8, 0);
            double scale = fabs(dEdr) + 1e-12;
            for (int k = 0; k < 3; k++) {
                checkClose(expected[k], state.getForces()[1][k], tol.handForce * scale, "force on 1, " + what);
                checkClose(-expected[k], state.getForces()[0][k], tol.handForce * scale, "force on 0, " + what);
            }
        }
    }
}

static void runTests(const string& platform) {
    testNames();
    const double hs[] = {1.0, 2.7};
    for (const char* name : KERNEL_NAMES)
        for (double h : hs)
            testKernel(name, h);
    testKernelsInExpressions(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
