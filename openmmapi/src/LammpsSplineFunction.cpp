/* openmm-density: LAMMPS' EAM table interpolation as an OpenMM TabulatedFunction, built as a
 * generic piecewise cubic (internal/PiecewiseCubicFunction.h).
 * Licensed under the MIT licence (see LICENSE). */

#include "LammpsSplineFunction.h"
#include "internal/PiecewiseCubicFunction.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

LammpsSplineFunction::LammpsSplineFunction(const vector<double>& values, double spacing, Extrapolation extrapolation,
                                           double limit, const string& description) {
    build(values, spacing, extrapolation, limit, description);
}

void LammpsSplineFunction::build(const vector<double>& values, double spacing, Extrapolation extrapolation, double limit,
                                 const string& description) {
    std::stringstream problem;
    if (values.size() < 5)
        problem << "needs at least 5 table values, got " << values.size();
    else if (!(spacing > 0) || !std::isfinite(spacing))
        problem << "needs a positive spacing, got " << spacing;
    else if (extrapolation != Radial && extrapolation != Embedding)
        problem << "unknown extrapolation " << (int) extrapolation;
    else if (!std::isfinite(limit))
        problem << "needs a finite limit, got " << limit;
    else
        for (int k = 0; k < (int) values.size(); k++)
            if (!std::isfinite(values[k])) {
                problem << "table value " << k << " is not finite (" << values[k] << ")";
                break;
            }
    if (!problem.str().empty())
        throw OpenMMException("LammpsSplineFunction" + (description.empty() ? string() : " '" + description + "'") + ": " +
                              problem.str());

    std::shared_ptr<Data> d = std::make_shared<Data>();
    d->values = values;
    d->spacing = spacing;
    d->inverseSpacing = 1.0 / spacing;
    d->limit = limit;
    d->extrapolation = extrapolation;
    d->description = description;

    // Slopes per interval (df/dp, p the fraction of an interval) from finite differences:
    // one-sided at the two ends, second-order next to them, fourth-order inside.
    const vector<double>& f = values;
    int n = f.size();
    vector<double> s(n);
    s[0] = f[1] - f[0];
    s[1] = 0.5 * (f[2] - f[0]);
    s[n - 2] = 0.5 * (f[n - 1] - f[n - 3]);
    s[n - 1] = f[n - 1] - f[n - 2];
    for (int k = 2; k < n - 2; k++)
        s[k] = ((f[k - 2] - f[k + 2]) + 8.0 * (f[k + 1] - f[k - 1])) / 12.0;
    // Hermite cubic on [x_k, x_k+1]: f_k + s_k p + a2 p^2 + a3 p^3 with the end values and slopes.
    d->cubic.resize(4 * (n - 1));
    for (int k = 0; k < n - 1; k++) {
        double* c = &d->cubic[4 * k];
        c[0] = f[k];
        c[1] = s[k];
        c[2] = 3.0 * (f[k + 1] - f[k]) - 2.0 * s[k] - s[k + 1];
        c[3] = s[k] + s[k + 1] - 2.0 * (f[k + 1] - f[k]);
    }
    data = d;
}

void LammpsSplineFunction::getFunctionParameters(vector<double>& values, double& spacing, Extrapolation& extrapolation,
                                                 double& limit) const {
    values = data->values;
    spacing = data->spacing;
    extrapolation = data->extrapolation;
    limit = data->limit;
}

void LammpsSplineFunction::setFunctionParameters(const vector<double>& values, double spacing, Extrapolation extrapolation,
                                                 double limit) {
    build(values, spacing, extrapolation, limit, data->description);
}

void LammpsSplineFunction::setDescription(const string& description) {
    build(data->values, data->spacing, data->extrapolation, data->limit, description);
}

double LammpsSplineFunction::evaluate(double x, double* derivative) const {
    const Data& d = *data;
    const bool radial = (d.extrapolation == Radial);
    const double infinity = std::numeric_limits<double>::infinity();
    double slope;
    double value = evaluatePiecewiseCubic(d.cubic.data(), d.cubic.size() / 4, 0.0, d.inverseSpacing, radial ? d.limit : infinity,
                                          radial ? infinity : d.limit, x, slope);
    if (derivative != NULL)
        *derivative = slope;
    return value;
}

double LammpsSplineFunction::evaluateDerivative(double x) const {
    double slope;
    evaluate(x, &slope);
    return slope;
}

double LammpsSplineFunction::evaluateSecondDerivative(double x) const {
    std::unique_ptr<PiecewiseCubicFunction> cubic(createPiecewiseCubic());
    return cubic->evaluateSecondDerivative(x);
}

PiecewiseCubicFunction* LammpsSplineFunction::createPiecewiseCubic() const {
    const Data& d = *data;
    const bool radial = (d.extrapolation == Radial);
    const double infinity = std::numeric_limits<double>::infinity();
    PiecewiseCubicFunction* cubic =
        new PiecewiseCubicFunction(d.cubic, 0.0, d.spacing, radial ? d.limit : infinity, radial ? infinity : d.limit);
    // Densities outside [0, rho_max] are counted per Context (TableRangeCounts); a radial
    // table's gap before its cutoff is known when the force is built (endsShortOfLimit()).
    if (!radial)
        cubic->setWatchedRange(0.0, d.limit, d.description.empty() ? string("LammpsSplineFunction (embedding)") : d.description);
    return cubic;
}

LammpsSplineFunction* LammpsSplineFunction::Copy() const {
    return new LammpsSplineFunction(*this);  // shares the immutable tables
}

bool LammpsSplineFunction::operator==(const TabulatedFunction& other) const {
    const LammpsSplineFunction* o = dynamic_cast<const LammpsSplineFunction*>(&other);
    if (o == NULL)
        return false;
    const Data& a = *data;
    const Data& b = *o->data;
    return a.values == b.values && a.spacing == b.spacing && a.extrapolation == b.extrapolation && a.limit == b.limit;
}

