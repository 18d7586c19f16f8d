#ifndef OPENMM_DENSITY_LAMMPS_SPLINE_FUNCTION_H_
#define OPENMM_DENSITY_LAMMPS_SPLINE_FUNCTION_H_

/* openmm-density: a tabulated function evaluated exactly as LAMMPS' pair_style eam does.
 * Licensed under the MIT licence (see LICENSE). */

#include "openmm/TabulatedFunction.h"
#include "internal/windowsExportDensity.h"
#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

class PiecewiseCubicFunction;

/**
 * A function of one variable tabulated at uniformly spaced points x_k = k * spacing
 * (k = 0 .. n-1) and interpolated with the piecewise cubic that LAMMPS' EAM pair styles
 * (eam, eam/alloy, eam/fs) use, so that a CustomDensityForce built from an EAM potential
 * file gives LAMMPS' numbers to round-off.
 *
 * The cubic on interval k takes the table's values at its two ends and slopes estimated
 * there by finite differences: the fourth-order central difference
 * [(f_{k-2} - f_{k+2}) + 8 (f_{k+1} - f_{k-1})] / 12 inside, second-order ones next to the
 * ends and one-sided ones at the ends.  It is C1: value and first derivative are
 * continuous; the derivative returned is that of the cubic, as LAMMPS uses it for forces.
 *
 * Beyond the table the function behaves as in LAMMPS:
 *
 *  - <b>Radial</b> (densities rho(r) and pair terms r*phi(r)): past the last point the
 *    value stays at the last value and the derivative at the last cubic's end slope
 *    (LAMMPS clamps the interval fraction to 1); at and beyond the cutoff (the limit)
 *    value and derivative are zero, as LAMMPS interacts only pairs with r < cutoff.
 *  - <b>Embedding</b> (F(rho)): below 0 the first cubic is extended; past the last point
 *    the value and derivative stay at the last point's; past rho_max (the limit) the
 *    value grows linearly, F += F'(end) (rho - rho_max), LAMMPS' guard for densities
 *    above the table after a close approach.
 *
 * Every evaluation outside the table (Embedding: x < 0 or x > limit; Radial: more than
 * one spacing past the last point but inside the cutoff, i.e. a table that ends short of
 * the cutoff) is counted.  The count is shared by all copies of the
 * function (a Context works on copies of a force's functions), so it can be read from the
 * function held by the force: getNumOutOfRange().  The first such evaluation also prints
 * one warning on stderr (per function and its copies), naming the function's description.
 */
class OPENMM_EXPORT_DENSITY LammpsSplineFunction : public OpenMM::TabulatedFunction {
public:
    /** How the function continues beyond its table (see the class description). */
    enum Extrapolation {
        Radial = 0,
        Embedding = 1
    };
    /**
     * @param values       f(x_k) at x_k = k * spacing, k = 0 .. n-1 (n >= 5)
     * @param spacing      the table's spacing (> 0)
     * @param extrapolation Radial or Embedding
     * @param limit        Radial: the cutoff (f = 0 for x >= limit); Embedding: rho_max,
     *                     past which F grows linearly
     * @param description  a name used in the warning about evaluations outside the table
     */
    LammpsSplineFunction(const std::vector<double>& values, double spacing, Extrapolation extrapolation,
                         double limit, const std::string& description = "");

    /** Get the table, spacing, extrapolation and limit. */
    void getFunctionParameters(std::vector<double>& values, double& spacing, Extrapolation& extrapolation, double& limit) const;
    const std::vector<double>& getValues() const {
        return data->values;
    }
    double getSpacing() const {
        return data->spacing;
    }
    Extrapolation getExtrapolation() const {
        return data->extrapolation;
    }
    double getLimit() const {
        return data->limit;
    }
    const std::string& getDescription() const {
        return data->description;
    }
    /** Replace the table (the counter of out-of-range evaluations is kept). */
    void setFunctionParameters(const std::vector<double>& values, double spacing, Extrapolation extrapolation, double limit);
    void setDescription(const std::string& description);

    /** The value at x; if derivative is not NULL it receives df/dx.  Counts out-of-range x. */
    double evaluate(double x, double* derivative = NULL) const;
    /** df/dx at x, without counting x as out of range (the value's evaluation does). */
    double evaluateDerivative(double x) const;
    /** d^2f/dx^2 of the cubic used at x (zero where value and slope are held constant). */
    double evaluateSecondDerivative(double x) const;

    /** How many evaluations (of the value) fell outside the table, in this function and all its copies. */
    long long getNumOutOfRange() const {
        return counter->count.load();
    }
    /** The x of the first evaluation counted by getNumOutOfRange() (0 if none). */
    double getFirstOutOfRangeArgument() const {
        return counter->first.load();
    }
    /** Reset the count (and re-arm the warning). */
    void resetOutOfRangeCount() const;

    /**
     * The same function as a generic piecewise cubic (the form every platform evaluates,
     * see internal/PiecewiseCubicFunction.h); its evaluations outside the table are counted
     * here (getNumOutOfRange()) as this function's own are.  The caller owns it.
     */
    PiecewiseCubicFunction* createPiecewiseCubic() const;

    LammpsSplineFunction* Copy() const override;
    /** Equal when table, spacing, extrapolation and limit are equal (description and counter aside). */
    bool operator==(const OpenMM::TabulatedFunction& other) const override;

private:
    struct Data {
        std::vector<double> values;
        double spacing, inverseSpacing, limit;
        Extrapolation extrapolation;
        std::string description;
        // Per interval k: the cubic's coefficients c0..c3 in the fraction of the interval
        // (the layout of evaluatePiecewiseCubic).
        std::vector<double> cubic;
    };
    struct Counter {
        std::atomic<long long> count{0};
        std::atomic<double> first{0.0};
        std::atomic<bool> warned{false};
    };
    void build(const std::vector<double>& values, double spacing, Extrapolation extrapolation, double limit,
               const std::string& description);
    void countOutOfRange(double x) const;
    double compute(double x, double* derivative, bool count) const;
    // Tables are immutable once built and shared between copies; setFunctionParameters replaces them.
    std::shared_ptr<const Data> data;
    std::shared_ptr<Counter> counter;
};

} // namespace DensityPlugin

#endif
