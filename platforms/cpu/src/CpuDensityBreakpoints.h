#ifndef OPENMM_CPU_DENSITY_BREAKPOINTS_H_
#define OPENMM_CPU_DENSITY_BREAKPOINTS_H_

/* Where the density and pair functions of r are not smooth: the points a table must not
 * interpolate across. */

#include "internal/DensityModel.h"
#include "lepton/ParsedExpression.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * The CPU kernel's tables check their error at three points of every interval, which finds
 * the error of interpolating a smooth function but not a feature between the check points: a
 * step, a kink, a narrow plateau (step(r-0.3)*step(0.3001-r)), the edge of a tabulated
 * function's range.  Such features come from the operations that switch between branches
 * (step, delta, select, min, max, abs, floor, ceil), from those singular at a point (sqrt,
 * log, division, negative or fractional powers, asin, acos), from the end of a built-in
 * kernel's support (and the middle of monaghan's), and from tabulated functions (the ends of
 * their range, the steps of a discrete one).  Their places are found from the expression
 * trees: where the switching argument is linear in r (as in step(1.2-r), max(0, 0.5-r),
 * lucy3d(r, h)) its root is exact, and the interval holding it is evaluated exactly.  Where a
 * branch switches at an argument that is not linear in r (step(1-r^2)), its place is not
 * proved, and no table is used (every pair is evaluated exactly).
 *
 * Tabulated functions of r also set a resolution: a table interval may not be wider than their
 * knot spacing, so that no feature of theirs lies between check points.
 */
class TableBreakpoints {
public:
    /** Parse the model's functions of the given indices (f and phi of the types present; -1:
     * none) from their text, with the built-in kernels as functions (not expanded). */
    void initialize(const DensityModel& model, const std::vector<int>& functions);
    /**
     * For the given global parameter values: the distances in (0, cutoff) where some function
     * switches branch or is singular (sorted), and the finest knot spacing of a tabulated
     * function of r (infinite if none).  False, with why set, if some switching point cannot
     * be located.
     */
    bool find(const std::vector<std::string>& parameterNames, const std::vector<double>& parameterValues, double cutoff,
              std::vector<double>& points, double& resolution, std::string& why) const;
private:
    struct Table {
        std::string name;
        int kind;                 // 0: continuous (range lo..hi, knots), 1: discrete (values 0..count-1), 2: other
        double lo, hi, spacing;
        int count;
    };
    std::vector<Lepton::ParsedExpression> parsed;
    std::vector<std::string> kernelNames;
    std::vector<Table> tables;
};

} // namespace DensityPlugin

#endif
