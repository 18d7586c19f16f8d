#ifndef OPENMM_DENSITY_SMOOTHING_KERNEL_H_
#define OPENMM_DENSITY_SMOOTHING_KERNEL_H_

/* The built-in smoothing kernels (SPH weights / EAM density shapes) and their exact
 * derivatives.  Shared by every platform; Lepton wrappers are in KernelFunctions.h. */

#include "windowsExportDensity.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * A radial weight w(r, h) with support radius h (w = 0 for r >= h), normalised so that its
 * integral over the plane (2 dimensions) or over space (3 dimensions) is 1.
 */
class OPENMM_EXPORT_DENSITY SmoothingKernel {
public:
    enum Shape {
        Lucy,      ///< (1 + 3q)(1 - q)^3, q = r/h; C2
        Monaghan,  ///< the cubic B-spline with support h; C2
        Quartic,   ///< (1 - q^2)^2, the embedded-atom weight; C1
        Wendland   ///< Wendland C2: (1 - q)^4 (1 + 4q)
    };
    SmoothingKernel(Shape shape, int dimensions);
    /** The kernel called name ("lucy2d", ..., "wendland3d"); throws OpenMMException if unknown. */
    static SmoothingKernel byName(const std::string& name);
    /** The names of all built-in kernels, as used in expressions. */
    static const std::vector<std::string>& names();
    std::string name() const;
    Shape getShape() const { return shape; }
    int getDimensions() const { return dimensions; }
    /** w(r, h); r >= 0, h > 0 */
    double value(double r, double h) const;
    /** dw/dr */
    double derivativeR(double r, double h) const;
    /** dw/dh */
    double derivativeH(double r, double h) const;
    /**
     * The kernel as a plain Lepton expression in the variables r and h (select and step for
     * the pieces; no custom function), equal to value(r, h) to round-off for h > 0.  Lepton
     * differentiates it exactly in r and in h.  It does not check h (DensityModel does).
     */
    std::string expression() const;
private:
    double normalisation(double h) const;  // the factor in front, as a function of h
    double shapeValue(double q) const;     // the unnormalised profile
    double shapeDerivative(double q) const;
    Shape shape;
    int dimensions;
};

} // namespace DensityPlugin

#endif
