/* openmm-density: LAMMPS' EAM table interpolation as an OpenMM TabulatedFunction, built as a
 * generic piecewise cubic (internal/PiecewiseCubicFunction.h).
 * Licensed under the MIT licence (see LICENSE). */

#include "LammpsSplineFunction.h"
#include "internal/PiecewiseCubicFunction.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {
string numberText(double x) {
    std::stringstream s;
    s << x;
    return s.str();
}
} // namespace

LammpsSplineFunction::LammpsSplineFunction(const vector<double>& values, double spacing, Extrapolation extrapolation,
                                           double limit, const string& description)
    : counter(std::make_shared<Counter>()) {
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

void LammpsSplineFunction::countOutOfRange(double x) const {
    if (counter->count.fetch_add(1) == 0)
        counter->first.store(x);
    if (!counter->warned.exchange(true)) {
        const Data& d = *data;
        std::stringstream message;
        message << "openmm-density warning: LammpsSplineFunction";
        if (!d.description.empty())
            message << " '" << d.description << "'";
        if (d.extrapolation == Embedding)
            message << " evaluated at " << x << (x < 0 ? ", below 0" : ", above rho_max = ") << (x < 0 ? "" : numberText(d.limit))
                    << "; continuing as LAMMPS does (the end cubic below, linearly with the end slope above). "
                       "Further cases are only counted (LammpsSplineFunction::getNumOutOfRange).";
        else
            message << " evaluated at " << x << ", more than a spacing past its last table point " << (d.values.size() - 1) * d.spacing
                    << " but inside the cutoff " << d.limit
                    << "; the last value is used, as LAMMPS does. Further cases are only counted "
                       "(LammpsSplineFunction::getNumOutOfRange).";
        std::cerr << message.str() << std::endl;
    }
}

void LammpsSplineFunction::resetOutOfRangeCount() const {
    counter->count.store(0);
    counter->first.store(0.0);
    counter->warned.store(false);
}

double LammpsSplineFunction::compute(double x, double* derivative, bool count) const {
    const Data& d = *data;
    const bool radial = (d.extrapolation == Radial);
    const double infinity = std::numeric_limits<double>::infinity();
    double slope;
    double value = evaluatePiecewiseCubic(d.cubic.data(), d.cubic.size() / 4, 0.0, d.inverseSpacing, radial ? d.limit : infinity,
                                          radial ? infinity : d.limit, x, slope);
    if (derivative != NULL)
        *derivative = slope;
    // Tables commonly end one spacing short of the cutoff, and LAMMPS then holds the last
    // value over that last bit: count only arguments beyond it.
    if (count && (radial ? (x < d.limit && x > d.values.size() * d.spacing) : (x < 0 || x > d.limit)))
        countOutOfRange(x);
    return value;
}

double LammpsSplineFunction::evaluate(double x, double* derivative) const {
    return compute(x, derivative, true);
}

double LammpsSplineFunction::evaluateDerivative(double x) const {
    double slope;
    compute(x, &slope, false);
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
    // The range outside which evaluations are counted (see compute()); the observer shares
    // this function's counter.
    std::shared_ptr<LammpsSplineFunction> self(Copy());
    if (radial)
        cubic->setObserver(-infinity, d.values.size() * d.spacing, [self](double x) { self->countOutOfRange(x); });
    else
        cubic->setObserver(0.0, d.limit, [self](double x) { self->countOutOfRange(x); });
    return cubic;
}

LammpsSplineFunction* LammpsSplineFunction::Copy() const {
    LammpsSplineFunction* copy = new LammpsSplineFunction(*this);  // shares the tables and the counter
    return copy;
}

bool LammpsSplineFunction::operator==(const TabulatedFunction& other) const {
    const LammpsSplineFunction* o = dynamic_cast<const LammpsSplineFunction*>(&other);
    if (o == NULL)
        return false;
    const Data& a = *data;
    const Data& b = *o->data;
    return a.values == b.values && a.spacing == b.spacing && a.extrapolation == b.extrapolation && a.limit == b.limit;
}

