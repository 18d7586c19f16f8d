/* openmm-density: a piecewise cubic on a uniform grid as plain data.
 * Licensed under the MIT licence (see LICENSE). */

#include "internal/PiecewiseCubicFunction.h"
#include "openmm/OpenMMException.h"
#include <cmath>

using namespace DensityPlugin;
using std::vector;

PiecewiseCubicFunction::PiecewiseCubicFunction(const vector<double>& coefficients, double origin, double spacing,
                                               double zeroFrom, double linearFrom)
    : coefficients(coefficients), origin(origin), spacing(spacing), inverseSpacing(1.0 / spacing), zeroFrom(zeroFrom),
      linearFrom(linearFrom) {
    if (coefficients.empty() || coefficients.size() % 4 != 0)
        throw OpenMM::OpenMMException("PiecewiseCubicFunction: needs 4 coefficients per interval and at least one interval");
    if (!(spacing > 0) || !std::isfinite(spacing) || !std::isfinite(origin))
        throw OpenMM::OpenMMException("PiecewiseCubicFunction: needs a finite origin and a positive, finite spacing");
}

double PiecewiseCubicFunction::evaluateSecondDerivative(double x) const {
    if (!(x < zeroFrom))
        return 0.0;
    int n = getNumIntervals();
    double u = (x - origin) * inverseSpacing + 1.0;
    int m = (!(u >= 1.0) ? 1 : (u >= n ? n : static_cast<int>(u)));  // clamped before the conversion, as in evaluatePiecewiseCubic
    double t = u - m;
    if (t > 1.0)
        return 0.0;  // value and slope held beyond the end
    const double* a = &coefficients[4 * (m - 1)];
    return (2.0 * a[2] + 6.0 * t * a[3]) * inverseSpacing * inverseSpacing;
}

void PiecewiseCubicFunction::setWatchedRange(double low, double high, const std::string& description) {
    watchedLow = low;
    watchedHigh = high;
    watchDescription = description;
}

PiecewiseCubicFunction* PiecewiseCubicFunction::Copy() const {
    return new PiecewiseCubicFunction(*this);
}

bool PiecewiseCubicFunction::operator==(const OpenMM::TabulatedFunction& other) const {
    const PiecewiseCubicFunction* o = dynamic_cast<const PiecewiseCubicFunction*>(&other);
    return o != NULL && coefficients == o->coefficients && origin == o->origin && spacing == o->spacing &&
           zeroFrom == o->zeroFrom && linearFrom == o->linearFrom;
}
