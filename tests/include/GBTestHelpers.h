#ifndef OPENMM_DENSITY_GB_TEST_HELPERS_H_
#define OPENMM_DENSITY_GB_TEST_HELPERS_H_

/* Helpers of the physics-validation tests (TestCompareCustomGB, TestFiniteDifferences,
 * TestInvariances, TestPeriodic): a deterministic random generator, the built-in smoothing
 * kernels written out independently of the library (C++ and as explicit expressions for
 * OpenMM's CustomGBForce), a direct O(N^2) all-images implementation of the energy, densities
 * and forces, the shared test models, and assertion helpers that report numbers. */

#include "CustomDensityForce.h"
#include "DensityTestTolerances.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/Vec3.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace GBTest {

// The platforms' tolerances (DensityTestTolerances.h), by their short names here too.
using DensityTest::Tolerances;
using DensityTest::tolerances;

using OpenMM::Vec3;

const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------------------------------
 * Random numbers: a fixed 64-bit generator (splitmix64), so that every platform and
 * standard library sees exactly the same configurations.
 * --------------------------------------------------------------------------------------- */
class Random {
public:
    explicit Random(uint64_t seed) : state(seed) {}
    uint64_t next() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    /** uniform in [0, 1) */
    double uniform() { return (next() >> 11) * (1.0 / 9007199254740992.0); }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    /** standard normal (Box-Muller) */
    double gaussian() {
        double u1 = 1.0 - uniform(), u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * PI * u2);
    }
    int integer(int n) { return (int) (next() % (uint64_t) n); }
private:
    uint64_t state;
};

/* ---------------------------------------------------------------------------------------
 * The built-in smoothing kernels, written out from their definitions (DESIGN.md), with
 * their normalisations derived by hand (integral over the plane / space = 1):
 *   lucy      (1+3q)(1-q)^3                 2d 5/(pi h^2)     3d 105/(16 pi h^3)
 *   monaghan  1-6q^2+6q^3 (q<1/2), 2(1-q)^3 2d 40/(7 pi h^2)  3d 8/(pi h^3)
 *   quartic   (1-q^2)^2                     2d 3/(pi h^2)     3d 105/(32 pi h^3)
 *   wendland  (1-q)^4 (1+4q)                2d 7/(pi h^2)     3d 21/(2 pi h^3)
 * --------------------------------------------------------------------------------------- */
inline const std::vector<std::string>& kernelNames() {
    static const std::vector<std::string> names = {"lucy2d", "lucy3d", "monaghan2d", "monaghan3d",
                                                   "quartic2d", "quartic3d", "wendland2d", "wendland3d"};
    return names;
}

inline double kernelNormalisation(const std::string& name, double h) {
    bool threeD = name.substr(name.size() - 2) == "3d";
    std::string shape = name.substr(0, name.size() - 2);
    double c2 = 0, c3 = 0;
    if (shape == "lucy") { c2 = 5.0 / PI; c3 = 105.0 / (16.0 * PI); }
    else if (shape == "monaghan") { c2 = 40.0 / (7.0 * PI); c3 = 8.0 / PI; }
    else if (shape == "quartic") { c2 = 3.0 / PI; c3 = 105.0 / (32.0 * PI); }
    else if (shape == "wendland") { c2 = 7.0 / PI; c3 = 21.0 / (2.0 * PI); }
    else throw OpenMM::OpenMMException("GBTest: unknown kernel " + name);
    return threeD ? c3 / (h * h * h) : c2 / (h * h);
}

/** w(r, h) */
inline double kernelValue(const std::string& name, double r, double h) {
    if (r >= h)
        return 0.0;
    double q = r / h, c = kernelNormalisation(name, h);
    std::string shape = name.substr(0, name.size() - 2);
    if (shape == "lucy") return c * (1 + 3 * q) * std::pow(1 - q, 3);
    if (shape == "monaghan") return c * (q < 0.5 ? 1 - 6 * q * q + 6 * q * q * q : 2 * std::pow(1 - q, 3));
    if (shape == "quartic") return c * (1 - q * q) * (1 - q * q);
    return c * std::pow(1 - q, 4) * (1 + 4 * q);
}

/** dw/dr */
inline double kernelDerivative(const std::string& name, double r, double h) {
    if (r >= h)
        return 0.0;
    double q = r / h, c = kernelNormalisation(name, h) / h;
    std::string shape = name.substr(0, name.size() - 2);
    if (shape == "lucy") return -12 * c * q * (1 - q) * (1 - q);
    if (shape == "monaghan") return c * (q < 0.5 ? -12 * q + 18 * q * q : -6 * (1 - q) * (1 - q));
    if (shape == "quartic") return -4 * c * q * (1 - q * q);
    return -20 * c * q * std::pow(1 - q, 3);
}

inline std::string number(double x) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    return s.str();
}

/** The kernel as an explicit Lepton expression in the variable r (no built-in kernels), for
 * OpenMM's CustomGBForce. */
inline std::string explicitKernel(const std::string& name, double h) {
    std::string c = number(kernelNormalisation(name, h)), H = number(h);
    std::string q = "(r/" + H + ")";
    std::string shape = name.substr(0, name.size() - 2);
    std::string body;
    if (shape == "lucy")
        body = "(1+3*" + q + ")*(1-" + q + ")^3";
    else if (shape == "monaghan")
        body = "(step(0.5-" + q + ")*(1-6*" + q + "^2+6*" + q + "^3)+(1-step(0.5-" + q + "))*2*(1-" + q + ")^3)";
    else if (shape == "quartic")
        body = "(1-" + q + "^2)^2";
    else
        body = "(1-" + q + ")^4*(1+4*" + q + ")";
    return c + "*" + body + "*step(" + H + "-r)";
}

/* ---------------------------------------------------------------------------------------
 * Geometry
 * --------------------------------------------------------------------------------------- */
struct Mat3 {
    double a[3][3];
    Vec3 operator*(const Vec3& v) const {
        return Vec3(a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
                    a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
                    a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]);
    }
};

/** A uniformly random proper rotation (from a random unit quaternion). */
inline Mat3 randomRotation(Random& random) {
    double q[4], n = 0;
    for (double& x : q) { x = random.gaussian(); n += x * x; }
    n = std::sqrt(n);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    Mat3 R = {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
               {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
               {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
    return R;
}

/** Distance between the planes of the lattice spanned by two of the box vectors, for
 * each of the three pairs: the largest sphere that fits has half the smallest. */
inline double minimumBoxWidth(const Vec3 box[3]) {
    double volume = std::fabs(box[0].dot(box[1].cross(box[2])));
    double w0 = volume / std::sqrt(box[1].cross(box[2]).dot(box[1].cross(box[2])));
    double w1 = volume / std::sqrt(box[2].cross(box[0]).dot(box[2].cross(box[0])));
    double w2 = volume / std::sqrt(box[0].cross(box[1]).dot(box[0].cross(box[1])));
    return std::min(w0, std::min(w1, w2));
}

/** Length of the shortest nonzero lattice vector i a + j b + k c (|i|,|j|,|k| <= 3): when it
 * exceeds twice the cutoff, a particle sees at most one image of another within the cutoff. */
inline double shortestLatticeVector(const Vec3 box[3]) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = -3; i <= 3; i++)
        for (int j = -3; j <= 3; j++)
            for (int k = -3; k <= 3; k++)
                if (i != 0 || j != 0 || k != 0) {
                    Vec3 v = box[0] * i + box[1] * j + box[2] * k;
                    best = std::min(best, std::sqrt(v.dot(v)));
                }
    return best;
}

/** n random points in a parallelepiped (or sphere, if box == NULL and radius > 0), no two
 * closer than minDistance (checked over periodic images when box != NULL). */
inline std::vector<Vec3> randomPoints(Random& random, int n, const Vec3* box, double radius, double minDistance, int dims = 3) {
    std::vector<Vec3> points;
    int attempts = 0;
    while ((int) points.size() < n) {
        if (++attempts > 1000000)
            throw OpenMM::OpenMMException("GBTest::randomPoints: cannot place the points");
        Vec3 p;
        if (box != NULL) {
            double s[3] = {random.uniform(), random.uniform(), dims == 3 ? random.uniform() : 0.0};
            p = box[0] * s[0] + box[1] * s[1] + box[2] * s[2];
        }
        else {
            do {
                p = Vec3(random.uniform(-radius, radius), random.uniform(-radius, radius),
                         dims == 3 ? random.uniform(-radius, radius) : 0.0);
            } while (p.dot(p) > radius * radius);
        }
        bool ok = true;
        for (const Vec3& q : points) {
            Vec3 d = p - q;
            if (box != NULL) {
                for (int a = -1; a <= 1 && ok; a++)
                    for (int b = -1; b <= 1 && ok; b++)
                        for (int c = -1; c <= 1 && ok; c++) {
                            Vec3 e = d + box[0] * a + box[1] * b + box[2] * c;
                            if (e.dot(e) < minDistance * minDistance)
                                ok = false;
                        }
            }
            else if (d.dot(d) < minDistance * minDistance)
                ok = false;
            if (!ok)
                break;
        }
        if (ok)
            points.push_back(p);
    }
    return points;
}

/** The hexagonal patch of 1 + 3 n (n + 1) points of the triangular lattice with one point
 * per unit area (spacing sqrt(2/sqrt(3))), in the plane z = 0, each displaced at random by
 * up to +-displacement*spacing in x and y. */
inline std::vector<Vec3> hexagonalPatch(int n, Random& random, double displacement) {
    double a = std::sqrt(2.0 / std::sqrt(3.0));
    std::vector<Vec3> points;
    for (int i = -n; i <= n; i++)
        for (int j = -n; j <= n; j++) {
            if (std::abs(i + j) > n)
                continue;
            double x = a * (i + 0.5 * j), y = a * 0.5 * std::sqrt(3.0) * j;
            x += displacement * a * random.uniform(-1, 1);
            y += displacement * a * random.uniform(-1, 1);
            points.push_back(Vec3(x, y, 0));
        }
    return points;
}

/* ---------------------------------------------------------------------------------------
 * A direct, independent implementation of the energy: every pair, every periodic image
 * within the cutoff (no minimum-image shortcut), derivatives written by hand.
 * --------------------------------------------------------------------------------------- */
typedef std::function<double(double)> Radial;
typedef std::function<double(double, double)> Embedding;

struct DirectModel {
    int numTypes;
    std::vector<std::vector<Radial> > f, df;     // f[ti][tj](r): j's contribution at i
    std::vector<std::vector<Radial> > phi, dphi; // symmetric; empty function = zero
    std::vector<Embedding> F, dF;                // F[t](rho, m), dF/drho
    bool includeSelf;
    double cutoff;                               // infinity for NoCutoff
};

struct DirectResult {
    double energy;
    std::vector<double> rho;
    std::vector<Vec3> forces;
    int numImagePairs;   // number of (i, j, image) triples within the cutoff, i != j
};

/** p wrapped into the parallelepiped spanned by the box vectors (fractional coordinates in
 * [0, 1), found by Cramer's rule, valid for any box). */
inline Vec3 wrapIntoCell(const Vec3& p, const Vec3* box) {
    double volume = box[0].dot(box[1].cross(box[2]));
    double s[3] = {p.dot(box[1].cross(box[2])) / volume, p.dot(box[2].cross(box[0])) / volume, p.dot(box[0].cross(box[1])) / volume};
    Vec3 q = p;
    for (int k = 0; k < 3; k++)
        q -= box[k] * std::floor(s[k]);
    return q;
}

/** box == NULL: not periodic.  With a box, positions are first wrapped into the cell, then
 * images up to +-imageRange box vectors are searched.  The default (-1) searches enough of
 * them: wrapped positions differ by fractional coordinates in (-1, 1), and an image within
 * the cutoff has fractional coordinates below rc / w_k (w_k the distances between opposite
 * faces), so |n_k| < 1 + rc / w_k. */
inline DirectResult directCompute(const DirectModel& model, const std::vector<Vec3>& positions, const std::vector<int>& type,
                                  const std::vector<double>& m, const Vec3* box, int imageRange = -1) {
    int n = positions.size();
    std::vector<Vec3> pos = positions;
    if (box != NULL) {
        for (Vec3& p : pos)
            p = wrapIntoCell(p, box);
        if (imageRange < 0)
            imageRange = 1 + (int) std::floor(model.cutoff / minimumBoxWidth(box));
    }
    DirectResult result;
    result.rho.assign(n, 0.0);
    result.forces.assign(n, Vec3());
    result.energy = 0;
    result.numImagePairs = 0;
    std::vector<Vec3> shifts;
    if (box == NULL)
        shifts.push_back(Vec3());
    else
        for (int a = -imageRange; a <= imageRange; a++)
            for (int b = -imageRange; b <= imageRange; b++)
                for (int c = -imageRange; c <= imageRange; c++)
                    shifts.push_back(box[0] * a + box[1] * b + box[2] * c);
    struct Pair { int i, j; Vec3 d; double r; };
    std::vector<Pair> pairs;   // i < j, d = pos_i - (pos_j + shift)
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            for (const Vec3& s : shifts) {
                Vec3 d = pos[i] - (pos[j] + s);
                double r = std::sqrt(d.dot(d));
                if (!(r < model.cutoff))
                    continue;
                if (i == j) {
                    if (r > 0)
                        throw OpenMM::OpenMMException("GBTest::directCompute: a particle sees its own image; the box is too small for the cutoff");
                    continue;
                }
                result.numImagePairs++;
                if (i < j)
                    pairs.push_back(Pair{i, j, d, r});
            }
        }
    for (int i = 0; i < n; i++)
        if (model.includeSelf)
            result.rho[i] += m[i] * model.f[type[i]][type[i]](0.0);
    for (const Pair& p : pairs) {
        result.rho[p.i] += m[p.j] * model.f[type[p.i]][type[p.j]](p.r);
        result.rho[p.j] += m[p.i] * model.f[type[p.j]][type[p.i]](p.r);
    }
    std::vector<double> dFdrho(n);
    for (int i = 0; i < n; i++) {
        result.energy += model.F[type[i]](result.rho[i], m[i]);
        dFdrho[i] = model.dF[type[i]](result.rho[i], m[i]);
    }
    for (const Pair& p : pairs) {
        int ti = type[p.i], tj = type[p.j];
        double dEdr = dFdrho[p.i] * m[p.j] * model.df[ti][tj](p.r) + dFdrho[p.j] * m[p.i] * model.df[tj][ti](p.r);
        if (model.phi[ti][tj]) {
            result.energy += model.phi[ti][tj](p.r);
            dEdr += model.dphi[ti][tj](p.r);
        }
        Vec3 force = p.d * (-dEdr / p.r);   // on i; d points from j to i
        result.forces[p.i] += force;
        result.forces[p.j] -= force;
    }
    return result;
}

/* ---------------------------------------------------------------------------------------
 * The shared two-type 3D model (EAM-like, asymmetric density functions, weights m):
 *   f00 = 2 wendland3d(r, 1.1)        f01 = 0.7 (1 - r/0.9)^3 step(0.9 - r)
 *   f10 = 1.3 quartic3d(r, 1.2)       f11 = 0.5 exp(-2r) (1 - (r/1.2)^2)^2
 *   phi00 = 0.4 (1 - r)^2 step(1 - r) phi01 = 0.2 exp(-4 r^2) (1 - (r/1.2)^2)^2
 *   phi11 = 0.3 lucy3d(r, 1.2)
 *   F0 = -sqrt(rho)                   F1 = m (0.6 rho^2 - 1.1 rho)
 * cutoff 1.2.  With hardCutoff, f11 = 0.5 exp(-2r) does not vanish at the cutoff (tests that
 * the cutoff is applied as r < rc).
 * --------------------------------------------------------------------------------------- */
const double TWO_TYPE_CUTOFF = 1.2;

struct TwoTypeModel {
    bool hardCutoff;
    explicit TwoTypeModel(bool hardCutoff = false) : hardCutoff(hardCutoff) {}

    // --- expressions for CustomDensityForce (built-in kernels where natural) ---
    std::string density(int ti, int tj) const {
        if (ti == 0 && tj == 0) return "2*wendland3d(r,1.1)";
        if (ti == 0 && tj == 1) return "0.7*(1-r/0.9)^3*step(0.9-r)";
        if (ti == 1 && tj == 0) return "1.3*quartic3d(r,1.2)";
        return hardCutoff ? "0.5*exp(-2*r)" : "0.5*exp(-2*r)*(1-(r/1.2)^2)^2";
    }
    std::string pair(int ti, int tj) const {
        if (ti + tj == 0) return "0.4*(1-r)^2*step(1-r)";
        if (ti + tj == 1) return "0.2*exp(-4*r^2)*(1-(r/1.2)^2)^2";
        return "0.3*lucy3d(r,1.2)";
    }
    std::string embedding(int t) const {
        return t == 0 ? "-sqrt(rho)" : "m*(0.6*rho^2-1.1*rho)";
    }
    // --- the same functions written without built-in kernels (for CustomGBForce) ---
    std::string explicitDensity(int ti, int tj) const {
        if (ti == 0 && tj == 0) return "2*" + explicitKernel("wendland3d", 1.1);
        if (ti == 1 && tj == 0) return "1.3*" + explicitKernel("quartic3d", 1.2);
        return density(ti, tj);
    }
    std::string explicitPair(int ti, int tj) const {
        if (ti + tj == 2) return "0.3*" + explicitKernel("lucy3d", 1.2);
        return pair(ti, tj);
    }
    // --- C++ ---
    double f(int ti, int tj, double r) const {
        if (ti == 0 && tj == 0) return 2 * kernelValue("wendland3d", r, 1.1);
        if (ti == 0 && tj == 1) return r < 0.9 ? 0.7 * std::pow(1 - r / 0.9, 3) : 0.0;
        if (ti == 1 && tj == 0) return 1.3 * kernelValue("quartic3d", r, 1.2);
        double s = 1 - (r / 1.2) * (r / 1.2);
        return hardCutoff ? 0.5 * std::exp(-2 * r) : 0.5 * std::exp(-2 * r) * s * s;
    }
    double df(int ti, int tj, double r) const {
        if (ti == 0 && tj == 0) return 2 * kernelDerivative("wendland3d", r, 1.1);
        if (ti == 0 && tj == 1) return r < 0.9 ? -3 * 0.7 / 0.9 * std::pow(1 - r / 0.9, 2) : 0.0;
        if (ti == 1 && tj == 0) return 1.3 * kernelDerivative("quartic3d", r, 1.2);
        double s = 1 - (r / 1.2) * (r / 1.2), e = 0.5 * std::exp(-2 * r);
        return hardCutoff ? -2 * e : -2 * e * s * s + e * 2 * s * (-2 * r / (1.2 * 1.2));
    }
    double phi(int ti, int tj, double r) const {
        if (ti + tj == 0) return r < 1 ? 0.4 * (1 - r) * (1 - r) : 0.0;
        if (ti + tj == 1) { double s = 1 - (r / 1.2) * (r / 1.2); return 0.2 * std::exp(-4 * r * r) * s * s; }
        return 0.3 * kernelValue("lucy3d", r, 1.2);
    }
    double dphi(int ti, int tj, double r) const {
        if (ti + tj == 0) return r < 1 ? -0.8 * (1 - r) : 0.0;
        if (ti + tj == 1) {
            double s = 1 - (r / 1.2) * (r / 1.2), e = 0.2 * std::exp(-4 * r * r);
            return -8 * r * e * s * s + e * 2 * s * (-2 * r / (1.2 * 1.2));
        }
        return 0.3 * kernelDerivative("lucy3d", r, 1.2);
    }
    double F(int t, double rho, double m) const {
        return t == 0 ? -std::sqrt(rho) : m * (0.6 * rho * rho - 1.1 * rho);
    }
    double dF(int t, double rho, double m) const {
        return t == 0 ? -0.5 / std::sqrt(rho) : m * (1.2 * rho - 1.1);
    }

    /** Configure a CustomDensityForce with this model (types set per pair explicitly). */
    void configure(DensityPlugin::CustomDensityForce& force, bool includeSelf) const {
        for (int t = 0; t < 2; t++)
            force.setEmbeddingFunction(embedding(t), t);
        for (int ti = 0; ti < 2; ti++)
            for (int tj = 0; tj < 2; tj++)
                force.setDensityFunction(density(ti, tj), ti, tj);
        force.setPairFunction(pair(0, 0), 0, 0);
        force.setPairFunction(pair(0, 1), 0, 1);
        force.setPairFunction(pair(1, 1), 1, 1);
        force.setCutoffDistance(TWO_TYPE_CUTOFF);
        force.setIncludeSelfDensity(includeSelf);
    }

    DirectModel direct(bool includeSelf, double cutoff = TWO_TYPE_CUTOFF) const {
        DirectModel model;
        model.numTypes = 2;
        model.includeSelf = includeSelf;
        model.cutoff = cutoff;
        model.f.assign(2, std::vector<Radial>(2));
        model.df = model.phi = model.dphi = model.f;
        TwoTypeModel self = *this;
        for (int ti = 0; ti < 2; ti++) {
            model.F.push_back([self, ti](double rho, double m) { return self.F(ti, rho, m); });
            model.dF.push_back([self, ti](double rho, double m) { return self.dF(ti, rho, m); });
            for (int tj = 0; tj < 2; tj++) {
                model.f[ti][tj] = [self, ti, tj](double r) { return self.f(ti, tj, r); };
                model.df[ti][tj] = [self, ti, tj](double r) { return self.df(ti, tj, r); };
                model.phi[ti][tj] = [self, ti, tj](double r) { return self.phi(ti, tj, r); };
                model.dphi[ti][tj] = [self, ti, tj](double r) { return self.dphi(ti, tj, r); };
            }
        }
        return model;
    }
};

/** Random types (0/1, both present) and weights in [0.5, 1.5]. */
inline void randomTypesAndWeights(Random& random, int n, std::vector<int>& type, std::vector<double>& m) {
    type.resize(n);
    m.resize(n);
    for (int i = 0; i < n; i++) {
        type[i] = (i % 3 == 0 ? 1 : 0);   // about one third of type 1
        m[i] = random.uniform(0.5, 1.5);
    }
    for (int i = n - 1; i > 0; i--) {
        int k = random.integer(i + 1);
        std::swap(type[i], type[k]);
    }
}

/* ---------------------------------------------------------------------------------------
 * Contexts
 * --------------------------------------------------------------------------------------- */
struct Simulation {
    OpenMM::System system;
    DensityPlugin::CustomDensityForce* force;   // owned by system
    std::unique_ptr<OpenMM::VerletIntegrator> integrator;
    std::unique_ptr<OpenMM::Context> context;
};

/** Build a System of n particles holding force (takes ownership), optional box, and a
 * Context on the named platform. */
inline std::unique_ptr<Simulation> makeSimulation(DensityPlugin::CustomDensityForce* force, const std::vector<Vec3>& positions,
                                                  const std::string& platform, const Vec3* box = NULL) {
    std::unique_ptr<Simulation> sim(new Simulation());
    for (size_t i = 0; i < positions.size(); i++)
        sim->system.addParticle(1.0);
    if (box != NULL)
        sim->system.setDefaultPeriodicBoxVectors(box[0], box[1], box[2]);
    sim->force = force;
    sim->system.addForce(force);
    sim->integrator.reset(new OpenMM::VerletIntegrator(0.001));
    sim->context.reset(new OpenMM::Context(sim->system, *sim->integrator, OpenMM::Platform::getPlatformByName(platform)));
    sim->context->setPositions(positions);
    return sim;
}

/** A Simulation of the two-type model with random types and weights (randomTypesAndWeights,
 * from random) for the positions, self density as given, the nonbonded method, on the named
 * platform; type and m receive the types and weights. */
inline std::unique_ptr<Simulation> makeTwoTypeSimulation(const TwoTypeModel& model, bool includeSelf,
                                                         DensityPlugin::CustomDensityForce::NonbondedMethod method,
                                                         Random& random, const std::vector<Vec3>& positions,
                                                         std::vector<int>& type, std::vector<double>& m,
                                                         const std::string& platform, const Vec3* box = NULL) {
    randomTypesAndWeights(random, positions.size(), type, m);
    DensityPlugin::CustomDensityForce* force = new DensityPlugin::CustomDensityForce();
    model.configure(*force, includeSelf);
    force->setNonbondedMethod(method);
    for (size_t i = 0; i < positions.size(); i++)
        force->addParticle(type[i], m[i]);
    return makeSimulation(force, positions, platform, box);
}

struct EnergyForces {
    double energy;
    std::vector<Vec3> forces;
};

inline EnergyForces evaluate(OpenMM::Context& context, int groups = -1) {
    OpenMM::State state = context.getState(OpenMM::State::Energy | OpenMM::State::Forces, false, groups);
    EnergyForces result;
    result.energy = state.getPotentialEnergy();
    result.forces = state.getForces();
    return result;
}

inline double energyAt(OpenMM::Context& context, const std::vector<Vec3>& positions) {
    context.setPositions(positions);
    return context.getState(OpenMM::State::Energy).getPotentialEnergy();
}

/* ---------------------------------------------------------------------------------------
 * Assertions that report what was compared
 * --------------------------------------------------------------------------------------- */
inline double maxNorm(const std::vector<Vec3>& v) {
    double m = 0;
    for (const Vec3& x : v)
        for (int k = 0; k < 3; k++)
            m = std::max(m, std::fabs(x[k]));
    return m;
}

inline void fail(const std::string& message) {
    throw OpenMM::OpenMMException(message);
}

inline void checkFinite(double x, const std::string& what) {
    if (!std::isfinite(x))
        fail(what + ": not finite (" + number(x) + ")");
}

/** |got - expected| <= tol * max(|expected|, |got|, floor) */
inline void checkRelative(double got, double expected, double tol, const std::string& what, double floor = 0.0) {
    checkFinite(got, what + " (got)");
    checkFinite(expected, what + " (expected)");
    double scale = std::max(floor, std::max(std::fabs(got), std::fabs(expected)));
    double diff = std::fabs(got - expected);
    if (!(diff <= tol * scale))
        fail(what + ": expected " + number(expected) + ", got " + number(got) + " (relative difference " +
             number(scale > 0 ? diff / scale : diff) + ", tolerance " + number(tol) + ")");
}

/** max_i,k |got_ik - expected_ik| <= tol * max_i,k |expected_ik| */
inline void checkForces(const std::vector<Vec3>& got, const std::vector<Vec3>& expected, double tol, const std::string& what) {
    if (got.size() != expected.size())
        fail(what + ": size mismatch");
    double scale = maxNorm(expected);
    if (!(scale > 0))
        fail(what + ": the expected forces are all zero, the comparison would be empty");
    double worst = 0;
    int worstI = -1, worstK = -1;
    for (size_t i = 0; i < got.size(); i++)
        for (int k = 0; k < 3; k++) {
            checkFinite(got[i][k], what + " force component");
            double d = std::fabs(got[i][k] - expected[i][k]);
            if (d > worst) { worst = d; worstI = i; worstK = k; }
        }
    if (!(worst <= tol * scale)) {
        std::ostringstream s;
        s.precision(17);
        s << what << ": force on particle " << worstI << " component " << worstK << " expected " << expected[worstI][worstK]
          << ", got " << got[worstI][worstK] << " (difference " << worst / scale << " of max |F| = " << scale
          << ", tolerance " << tol << ")";
        fail(s.str());
    }
}

inline void checkNetForceZero(const std::vector<Vec3>& forces, double tol, const std::string& what) {
    Vec3 total;
    for (const Vec3& f : forces)
        total += f;
    double scale = maxNorm(forces);
    for (int k = 0; k < 3; k++)
        if (!(std::fabs(total[k]) <= tol * scale))
            fail(what + ": total force component " + std::to_string(k) + " = " + number(total[k]) + ", max |F| = " + number(scale));
}

inline void checkVector(const std::vector<double>& got, const std::vector<double>& expected, double tol, const std::string& what) {
    if (got.size() != expected.size())
        fail(what + ": size " + std::to_string(got.size()) + ", expected " + std::to_string(expected.size()));
    for (size_t i = 0; i < got.size(); i++)
        checkRelative(got[i], expected[i], tol, what + " [" + std::to_string(i) + "]", 1e-300);
}

/* ---------------------------------------------------------------------------------------
 * Finite differences
 * --------------------------------------------------------------------------------------- */
/** Central finite-difference forces -dE/dx for the listed particles (all if empty) and
 * the first dims coordinates; order 2 (E(x+-h)) or 4 (E(x+-h), E(x+-2h)). */
inline std::vector<Vec3> finiteDifferenceForces(OpenMM::Context& context, const std::vector<Vec3>& positions,
                                                const std::vector<int>& particles, double step, int order, int dims = 3) {
    std::vector<Vec3> result(positions.size());
    std::vector<Vec3> p = positions;
    for (int i : particles)
        for (int k = 0; k < dims; k++) {
            double x0 = positions[i][k];
            auto at = [&](double dx) { p[i][k] = x0 + dx; double e = energyAt(context, p); p[i][k] = x0; return e; };
            double d1 = at(step) - at(-step);
            if (order == 2)
                result[i][k] = -d1 / (2 * step);
            else {
                double d2 = at(2 * step) - at(-2 * step);
                result[i][k] = -(8 * d1 - d2) / (12 * step);
            }
        }
    context.setPositions(positions);
    return result;
}

} // namespace GBTest

#endif
