#ifndef OPENMM_CPU_DENSITY_TABLES_H_
#define OPENMM_CPU_DENSITY_TABLES_H_

/* Cubic Hermite tables of the density and pair functions, with a checked error bound: built
 * here, in the API library, so that every platform can use the same tables. */

#include "internal/DensityExpressions.h"
#include "internal/DensityTableLayout.h"
#include "internal/FourthDerivativeBound.h"
#include "internal/windowsExportDensity.h"
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace DensityPlugin {

/** Knots origin + k spacing of a piecewise cubic table, as a function of some variable, and
 * the range [lo, hi] of that variable over which the table is defined. */
struct KnotGrid {
    double spacing, origin, lo, hi;
};

/** The knots of the piecewise cubic tables (Continuous1DFunction, PiecewiseCubicFunction) that
 * the model's functions (indices into DensityModel::getFunction; -1 is skipped) call with an
 * argument linear in the variable (e.g. dens(r), rphi(10*r), F(rho)). */
OPENMM_EXPORT_DENSITY std::vector<KnotGrid> findKnots(const DensityModel& model, const std::vector<int>& functions, const std::string& variable);

/**
 * Cubic Hermite coefficients of g (g(x, g') returns the value and sets the derivative) on the
 * nodes x_k = lo + k dr, k = 0..n (the last evaluated at lastNode instead), written as
 * c0..c3 of interval k at table[k * stride + slot]; ratio[k] is raised to the interval's error
 * ratio, checked as described for DensityTables (infinite where g is not finite), with
 * the global error scale taken over the nodes x >= globalFrom (or from a quarter of the way to
 * where g becomes identically zero, if that is sooner); place[k] says where it peaked (only when
 * OPENMM_DENSITY_CPU_VERBOSE is set: formatting costs more than the check).  With fourth, the
 * error bound of Hermite interpolation from its bound of the fourth derivative raises ratio too.
 */
OPENMM_EXPORT_DENSITY void hermiteTable(const std::function<double(double, double&)>& g, double lo, double dr, int n, double lastNode,
                  double globalFrom, double* table, int stride, int slot, std::vector<double>& ratio,
                  std::vector<std::string>& place, const std::string& name, FourthDerivativeBound* fourth = nullptr);

/**
 * Tables of f_ab, f_ba and phi_ab (or r phi_ab, if that needs fewer intervals, as it does when
 * phi ~ 1/r at small r) for every ordered pair of types on a uniform grid over
 * [rlo, cutoff], built from exact values and derivatives (Lepton) at the nodes: on each
 * interval f is the cubic Hermite interpolant, and the force uses its exact derivative (so
 * forces remain the gradient of the tabulated energy).
 *
 * The error bound is checked, not assumed: at three points of every interval (its midpoint,
 * where the value error of a Hermite cubic peaks, and t = 1/2 +- sqrt(3)/6, where its
 * derivative error peaks) the tabulated value and derivative are compared with the exact ones,
 * and an interval meets the bound only if every error there is at most Tolerance times the larger of
 * the largest |g| (respectively |g'|) at the nodes beyond a quarter of its range (the cutoff, or
 * where g becomes identically zero if that is sooner) and that at the interval's own two
 * nodes (so relative to the function's magnitude where pairs are, and relative to its local
 * magnitude where it grows steeply at small r: r^-12 near r = 0 is held to 1e-10 of its own
 * value, not of the largest value of a sixteenth of the range).  Intervals holding a point
 * where a function switches branch or is singular (setBreakpoints: a step, a kink, the end of
 * a kernel's support or of a table's range), which no check point need see, are flagged.
 * The check points find the error of interpolating a smooth function, not a feature between
 * them (a Gaussian 1e-5 nm wide, a rounded cusp): each interval's error is also bounded, from
 * a provable bound M4 of |g''''| on it (FourthDerivativeBound: the symbolic fourth derivative
 * under interval arithmetic, over chunks of intervals split where the bound is too large), by
 * M4 h^4 / 384 (value) and sqrt(3) M4 h^3 / 216 (slope), held to the same allowed error; an
 * interval without a provable bound is flagged.
 * An interval where the bound is not met (one holding a kink or a step of the function, or a
 * value that is not finite) is flagged: the pair loops evaluate pairs falling in it exactly
 * with Lepton, as they do pairs closer than rlo.  A grid is accepted when at most 1/32 of its
 * intervals are flagged; the grid is refined (up to MaxIntervals intervals; grids through the
 * knots of tabulated functions of r are tried first, see findKnotSpacings()), and where a
 * function is singular or steep near r = 0 the table starts at a larger rlo.  If no grid is
 * accepted (e.g. a Discrete1DFunction of r with many steps), or evaluating a function records
 * an error, build() returns false and the kernel evaluates every pair exactly.  Set the environment
 * variable OPENMM_DENSITY_CPU_VERBOSE=1 to see each grid tried and its worst point.
 */
class OPENMM_EXPORT_DENSITY DensityTables {
public:
    static constexpr double Tolerance = 1e-10;
    static constexpr int MaxIntervals = 16384;
    /** The most memory the tables may take: beyond it (many types with distinct functions)
     * every pair is evaluated exactly. */
    static constexpr size_t MaxTableBytes = (size_t) 1 << 30;
    /** Tabulate the functions for the current parameter values of expressions; false if the
     * bound cannot be met.  description says what was done (grid, largest error found). */
    bool build(DensityExpressions& expressions, double cutoff, const std::vector<double>& knotSpacings,
               std::string& description);
    /**
     * Knot spacings, in r, of the piecewise cubic tables (Continuous1DFunction,
     * PiecewiseCubicFunction) that the given functions call with an argument linear in r, such
     * as dens(r) or rphi(10*r).  A grid whose nodes are the knots reproduces such a function
     * exactly, so build() tries these grids (knots every spacing / 2^k, ending at the cutoff)
     * before uniform ones.
     */
    static std::vector<double> findKnotSpacings(const DensityModel& model, const std::vector<int>& functions);
    /**
     * Where the functions switch branch or are singular (see TableBreakpoints): intervals
     * holding such a point are evaluated exactly, and no interval is wider than resolution.
     * With provable false (a switching point that cannot be located, for the reason why),
     * build() makes no table.
     */
    void setBreakpoints(const std::vector<double>& points, double resolution, bool provable, const std::string& why) {
        breakpoints = points;
        this->resolution = resolution;
        this->provable = provable;
        unprovable = why;
    }
    DensityTableLayout getTables() const;
    size_t getMemoryBytes() const {
        return storage.capacity() * sizeof(double) + offsets.capacity() * sizeof(int);
    }
    /** The largest error found, as a fraction of the allowed error (<= 1 when built). */
    double getErrorRatio() const {
        return errorRatio;
    }
    /** Intervals where the bound is not met (their pairs are evaluated exactly). */
    int getNumExactIntervals() const {
        return exactIntervals;
    }
private:
    struct GridCheck {
        bool valid;      // false: evaluating the functions recorded an error
        int flagged;     // intervals above the bound, flagged for exact evaluation
        double worst;    // the largest error ratio of the other intervals (<= 1)
        double excess;   // what refining must bring below 1: the (n/32 + 1)-th largest interval ratio
    };
    // Fill the tables on (rlo, n) and check them.
    GridCheck tryGrid(DensityExpressions& expressions, double cutoff, double rlo, int n, bool pairTimesR);
    // The bound of the fourth derivative of function (0: as f, 1: as phi, 2: as r phi), made
    // once per model and function (the symbolic differentiation is the costly part).
    FourthDerivativeBound& boundOf(const DensityModel& model, int function, int kind);
    std::map<std::pair<int, int>, FourthDerivativeBound> bounds;
    const DensityModel* boundsModel = nullptr;
    std::map<std::string, double> boundValues;  // the global parameters' values
    std::vector<std::pair<int, int> > blocks;     // a type pair (a, b) of each distinct block
    std::string invalidWhy;                        // why tryGrid's check was not valid
    std::vector<double> storage;  // over-allocated for 64 byte alignment
    double* coefficients = nullptr;
    std::vector<int> offsets;
    int numTypes = 0, stride = 8, n = 0;
    double rlo = 0, invdr = 0, cutoff2 = 0, errorRatio = 0;
    double pairEnd = 0;  // phi's coefficients are all zero from this distance on
    int exactIntervals = 0;
    bool pairTimesR = false;
    std::string worstPlace;     // where tryGrid found its largest error (below the bound)
    std::string flaggedPlaces;  // and the first intervals it flagged (for OPENMM_DENSITY_CPU_VERBOSE)
    std::vector<double> breakpoints;  // see setBreakpoints
    double resolution = INFINITY;
    bool provable = true;
    std::string unprovable;
};

} // namespace DensityPlugin

#endif
