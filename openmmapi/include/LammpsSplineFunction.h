#ifndef OPENMM_DENSITY_LAMMPS_SPLINE_FUNCTION_H_
#define OPENMM_DENSITY_LAMMPS_SPLINE_FUNCTION_H_

/* openmm-density: a tabulated function evaluated exactly as LAMMPS' pair_style eam does.
 * Licensed under the MIT licence (see LICENSE). */

#include "openmm/TabulatedFunction.h"
#include "internal/windowsExportDensity.h"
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
 * Evaluating the function changes nothing: it keeps no counts.  A Context counts, per
 * Context, the evaluations of an Embedding table outside [0, rho_max] that its kernel makes
 * (CustomDensityForce::getNumTableEvaluationsOutOfRange, getKernelDiagnostics, in Python
 * openmmdensity.eam.numOutOfRange) and warns once about the first.  A Radial table that ends
 * more than a spacing short of its cutoff holds its last value up to the cutoff, as LAMMPS
 * does; EAMPotential::createForce warns about such a table when it builds the force
 * (endsShortOfLimit()).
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
     * @param description  a name used in warnings about the table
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
    /** Whether a Radial table ends more than one spacing short of its cutoff (the last value
     * is then held over the gap, as LAMMPS does); a cutoff one spacing past the last point, to
     * round-off, is LAMMPS' usual layout. */
    bool endsShortOfLimit() const {
        return data->extrapolation == Radial && data->values.size() * data->spacing * (1.0 + 1e-12) < data->limit;
    }
    /** Replace the table. */
    void setFunctionParameters(const std::vector<double>& values, double spacing, Extrapolation extrapolation, double limit);
    void setDescription(const std::string& description);

    /** The value at x; if derivative is not NULL it receives df/dx. */
    double evaluate(double x, double* derivative = NULL) const;
    /** df/dx at x. */
    double evaluateDerivative(double x) const;
    /** d^2f/dx^2 of the cubic used at x (zero where value and slope are held constant). */
    double evaluateSecondDerivative(double x) const;

    /**
     * The same function as a generic piecewise cubic (the form every platform evaluates,
     * see internal/PiecewiseCubicFunction.h); an Embedding table's watches [0, rho_max], so
     * that kernels count the densities outside it.  The caller owns it.
     */
    PiecewiseCubicFunction* createPiecewiseCubic() const;

    LammpsSplineFunction* Copy() const override;
    /** Equal when table, spacing, extrapolation and limit are equal (description aside). */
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
    void build(const std::vector<double>& values, double spacing, Extrapolation extrapolation, double limit,
               const std::string& description);
    // Tables are immutable once built and shared between copies; setFunctionParameters replaces them.
    std::shared_ptr<const Data> data;
};

} // namespace DensityPlugin

#endif
