#ifndef OPENMM_DENSITY_PIECEWISE_CUBIC_FUNCTION_H_
#define OPENMM_DENSITY_PIECEWISE_CUBIC_FUNCTION_H_

/* A generic piecewise cubic on a uniform grid, as plain data, and the one inline function
 * that evaluates it on every platform (the GPU kernel mirrors it in device code). */

#include "openmm/TabulatedFunction.h"
#include "windowsExportDensity.h"
#include <limits>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Evaluate a piecewise cubic: interval k (0 .. numIntervals-1) covers
 * [origin + k spacing, origin + (k+1) spacing] and holds c0..c3 at c[4k .. 4k+3]; its value is
 * c0 + t (c1 + t (c2 + t c3)) in the fraction t of the interval.  t is found as LAMMPS' EAM
 * styles find it: u = (x - origin) / spacing + 1, m = int(u) held to [1, numIntervals],
 * k = m - 1, t = min(u - m, 1).  So below the origin the first cubic continues (t < 0), and
 * beyond the last knot the value and the slope of the end are held (t = 1).  Then:
 *
 *  - at and beyond zeroFrom, value and derivative are 0 (a radial function's cutoff);
 *  - beyond linearFrom the value grows linearly with the slope found at x,
 *    value += slope (x - linearFrom) (LAMMPS' guard for densities above an embedding table).
 *
 * Returns the value; derivative receives d value / dx (the cubic's slope; where t is held at 1
 * it is the end slope, as LAMMPS uses it).
 */
inline double evaluatePiecewiseCubic(const double* c, int numIntervals, double origin, double inverseSpacing,
                                     double zeroFrom, double linearFrom, double x, double& derivative) {
    if (!(x < zeroFrom)) {
        derivative = 0.0;
        return 0.0;
    }
    double u = (x - origin) * inverseSpacing + 1.0;
    // The interval, clamped to [1, numIntervals] before the conversion to int (which is
    // undefined for a u out of int's range: an x far outside the table, or infinite).
    int m = (!(u >= 1.0) ? 1 : (u >= numIntervals ? numIntervals : static_cast<int>(u)));
    double t = u - m;
    t = (t < 1.0 ? t : 1.0);
    const double* a = c + 4 * (m - 1);
    derivative = (a[1] + t * (2.0 * a[2] + 3.0 * t * a[3])) * inverseSpacing;
    double value = a[0] + t * (a[1] + t * (a[2] + t * a[3]));
    if (x > linearFrom)
        value += derivative * (x - linearFrom);
    return value;
}

/**
 * A function of one variable that is a cubic on each interval of a uniform grid, held as
 * plain data (see evaluatePiecewiseCubic for the layout and the behaviour outside the grid).
 * The platform-neutral model (DensityModel) gives EAM tables (LammpsSplineFunction) to every
 * platform in this form.  It may name a watched range [getWatchedLow(), getWatchedHigh()]
 * (an EAM embedding table's [0, rho_max]): kernels count the evaluations of its value outside
 * it, per Context (TableRangeCounts).  The range is plain data; evaluation changes nothing.
 */
class OPENMM_EXPORT_DENSITY PiecewiseCubicFunction : public OpenMM::TabulatedFunction {
public:
    /**
     * @param coefficients 4 per interval, c0..c3 in the fraction t of the interval
     * @param origin       the first knot
     * @param spacing      the knots' spacing (> 0)
     * @param zeroFrom     value and derivative are 0 for x >= zeroFrom (infinity: never)
     * @param linearFrom   the value grows linearly beyond it (infinity: never)
     */
    PiecewiseCubicFunction(const std::vector<double>& coefficients, double origin, double spacing,
                           double zeroFrom = std::numeric_limits<double>::infinity(),
                           double linearFrom = std::numeric_limits<double>::infinity());
    const std::vector<double>& getCoefficients() const {
        return coefficients;
    }
    int getNumIntervals() const {
        return coefficients.size() / 4;
    }
    double getOrigin() const {
        return origin;
    }
    double getSpacing() const {
        return spacing;
    }
    double getInverseSpacing() const {
        return inverseSpacing;
    }
    double getZeroFrom() const {
        return zeroFrom;
    }
    double getLinearFrom() const {
        return linearFrom;
    }
    /** The value at x; derivative receives df/dx. */
    double evaluate(double x, double& derivative) const {
        return evaluatePiecewiseCubic(coefficients.data(), getNumIntervals(), origin, inverseSpacing, zeroFrom, linearFrom, x,
                                      derivative);
    }
    /** d^2f/dx^2 of the cubic used at x (0 where t is held at 1 or beyond zeroFrom). */
    double evaluateSecondDerivative(double x) const;
    /** Watch [low, high]: kernels count value evaluations outside it (and below zeroFrom);
     * description names the table in the warning about the first. */
    void setWatchedRange(double low, double high, const std::string& description);
    /** Whether a range is watched (one of its ends is finite). */
    bool isWatched() const {
        return watchedLow > -std::numeric_limits<double>::infinity() || watchedHigh < std::numeric_limits<double>::infinity();
    }
    double getWatchedLow() const {
        return watchedLow;
    }
    double getWatchedHigh() const {
        return watchedHigh;
    }
    const std::string& getWatchDescription() const {
        return watchDescription;
    }
    /** Whether an evaluation at x is one to count: outside the watched range, below zeroFrom. */
    bool isWatchedOutside(double x) const {
        return (x < watchedLow || x > watchedHigh) && x < zeroFrom;
    }
    PiecewiseCubicFunction* Copy() const override;
    bool operator==(const OpenMM::TabulatedFunction& other) const override;

private:
    std::vector<double> coefficients;
    double origin, spacing, inverseSpacing, zeroFrom, linearFrom;
    double watchedLow = -std::numeric_limits<double>::infinity(), watchedHigh = std::numeric_limits<double>::infinity();
    std::string watchDescription;
};

} // namespace DensityPlugin

#endif
