#ifndef OPENMM_DENSITY_FOURTH_DERIVATIVE_BOUND_H_
#define OPENMM_DENSITY_FOURTH_DERIVATIVE_BOUND_H_

/* A provable bound on |g''''| over an interval, for the error bound of a cubic Hermite table
 * (internal/DensityTables.h): a feature narrower than the table's check points (a narrow
 * Gaussian, a steep end) cannot hide from it. */

#include "internal/DensityModel.h"
#include "lepton/ExpressionTreeNode.h"
#include "windowsExportDensity.h"
#include <map>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * The fourth derivative of one of the model's functions of one variable, differentiated
 * symbolically (Lepton) and flattened into a list of operations that interval arithmetic runs
 * over a whole interval of the variable at once.  Rounding is outward by a relative margin
 * (1e-14, far above the error of an operation or of the C library's functions, far below the
 * tables' 1e-10).  Where the arithmetic cannot prove a bound, bound() returns infinity:
 *  - an operation that switches branch (step, select, min, max, abs, floor, ceil, delta) with
 *    its switching point inside the interval (or on its edge), a singular operation at its
 *    singularity (sqrt, log, division, powers), an operation it does not know (sec, atan2 ...);
 *  - a tabulated function other than a non-periodic Continuous1DFunction (a natural cubic spline) or a
 *    PiecewiseCubicFunction, or one whose argument crosses a knot or leaves its range (a
 *    piecewise cubic's fourth derivative is a sum of deltas at its knots).  An argument may
 *    reach past a knot by 1e-9 of the knot spacing (rounding of grids through the knots): what
 *    that neglects, by the Peano kernel of Hermite interpolation, is below 1e-18 h^3 times the
 *    jump of the table's third derivative.
 * The function itself is evaluated too, and where it switches inside the interval there is no
 * bound: Lepton's derivatives of step, select, min ... are those of the branches.
 * Not thread-safe (scratch space); copies are independent.
 */
class OPENMM_EXPORT_DENSITY FourthDerivativeBound {
public:
    /**
     * @param model     the model whose tables the tree calls
     * @param function  the function's value tree (DensityFunction::value)
     * @param variable  the variable ("r", or "rho" for F)
     * @param timesVariable  bound (variable * function)'''' instead (r phi)
     */
    FourthDerivativeBound(const DensityModel& model, const Lepton::ExpressionTreeNode& function, const std::string& variable,
                          bool timesVariable);
    /** Values of the other variables (global parameters, m); unset ones are NaN (no bound). */
    void setValues(const std::map<std::string, double>& values);
    /** An upper bound of |g''''(x)| for x in [lo, hi] (infinity if none can be proved). */
    double bound(double lo, double hi);
    /** The number of operations of the fourth derivative (0: it could not be formed). */
    int size() const {
        return program.size();
    }
    /** Whether OPENMM_DENSITY_CPU_TABLE_BOUND=0 switched the bound off (for testing that the
     * adversarial tests need it: the tables are then checked at their check points only). */
    static bool disabled();
private:
    struct Interval {
        double lo, hi;
    };
    struct Step {
        int op;                // Lepton::Operation::Id
        int a, b, c;           // the operands' steps (-1: none)
        double constant;       // a constant, the constant of ADD_CONSTANT ..., a variable's value
        int variable;          // for VARIABLE: -1 the variable, else an index into names
        int table;             // for CUSTOM: index into tables (-1: not one we can bound)
        int order;             // for CUSTOM: the derivative's order
    };
    /** A tabulated function as cubics c0 + c1 t + c2 t^2 + c3 t^3 on knots origin + k spacing. */
    struct Table {
        std::string name;
        std::vector<double> cubics;
        double origin, spacing, lo, hi;  // lo..hi: where the cubics are the function
        double zeroFrom;                 // identically zero from here (infinity: never)
        double scale[4];                 // spacing^-order, d^order/dx^order of a cubic in t (set once, not per bound)
    };
    int flatten(const Lepton::ExpressionTreeNode& node, const std::string& variable);
    Interval tableBound(const Table& table, int order, Interval u) const;
    std::vector<Step> program;  // the function (up to guard), then its fourth derivative
    int guard = -1;
    // Whether the program selects (select(x, y, z)): the only operation whose result can be
    // bounded when an operand is not; without one, bound() stops at the first unbounded step.
    bool selects = false;
    std::vector<std::string> names;
    std::vector<Table> tables;
    std::map<std::string, int> tableIndex;
    std::vector<Interval> scratch;
};

} // namespace DensityPlugin

#endif
