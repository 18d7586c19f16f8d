/* openmm-density: LAMMPS' EAM table interpolation as an OpenMM TabulatedFunction, and the
 * Lepton function through which expressions call it.
 * Licensed under the MIT licence (see LICENSE). */

#include "LammpsSplineFunction.h"
#include "lepton/CustomFunction.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cmath>
#include <iostream>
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
    d->cubic.assign(4 * n, 0.0);
    d->slope.assign(3 * n, 0.0);
    for (int k = 0; k < n; k++) {
        double a2 = 0, a3 = 0;
        if (k < n - 1) {
            a2 = 3.0 * (f[k + 1] - f[k]) - 2.0 * s[k] - s[k + 1];
            a3 = s[k] + s[k + 1] - 2.0 * (f[k + 1] - f[k]);
        }
        double* c = &d->cubic[4 * k];
        c[0] = a3;
        c[1] = a2;
        c[2] = s[k];
        c[3] = f[k];
        double* g = &d->slope[3 * k];
        g[0] = 3.0 * a3 / spacing;
        g[1] = 2.0 * a2 / spacing;
        g[2] = s[k] / spacing;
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

namespace {

// The interval index k (0-based) and fraction p used for x, as LAMMPS picks them: the
// 1-based position x/dx + 1 truncated, held inside the table's intervals, with the
// fraction capped at 1 (and, for densities, not floored: below the table the first
// cubic is extended).
inline void locate(double x, double inverseSpacing, int n, int& k, double& p) {
    p = x * inverseSpacing + 1.0;
    int m = static_cast<int>(p);
    m = std::max(1, std::min(m, n - 1));
    p -= m;
    p = std::min(p, 1.0);
    k = m - 1;
}

} // namespace

double LammpsSplineFunction::compute(double x, double* derivative, bool count) const {
    const Data& d = *data;
    int n = d.values.size();
    if (d.extrapolation == Radial) {
        if (!(x < d.limit)) {
            if (derivative != NULL)
                *derivative = 0.0;
            return 0.0;
        }
        // Tables commonly end one spacing short of the cutoff, and LAMMPS then holds the
        // last value over that last bit; count only arguments beyond it.
        if (count && x > n * d.spacing)
            countOutOfRange(x);
    }
    int k;
    double p;
    locate(x, d.inverseSpacing, n, k, p);
    const double* g = &d.slope[3 * k];
    double slope = (g[0] * p + g[1]) * p + g[2];
    if (derivative != NULL)
        *derivative = slope;
    const double* c = &d.cubic[4 * k];
    double value = ((c[0] * p + c[1]) * p + c[2]) * p + c[3];
    if (d.extrapolation == Embedding) {
        if (x > d.limit) {
            value += slope * (x - d.limit);
            if (count)
                countOutOfRange(x);
        }
        else if (x < 0 && count)
            countOutOfRange(x);
    }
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
    const Data& d = *data;
    int n = d.values.size();
    if (d.extrapolation == Radial && !(x < d.limit))
        return 0.0;
    double p0 = x * d.inverseSpacing;
    // Where LAMMPS holds the fraction at 1 the slope is constant.
    if (p0 > n - 1)
        return 0.0;
    int k;
    double p;
    locate(x, d.inverseSpacing, n, k, p);
    const double* g = &d.slope[3 * k];
    return (2.0 * g[0] * p + g[1]) * d.inverseSpacing;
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

namespace {

/** Lepton's view of a LammpsSplineFunction. */
class LammpsSplineLeptonFunction : public Lepton::CustomFunction {
public:
    explicit LammpsSplineLeptonFunction(const LammpsSplineFunction& function) : function(function) {
    }
    int getNumArguments() const override {
        return 1;
    }
    double evaluate(const double* arguments) const override {
        return function.evaluate(arguments[0]);
    }
    double evaluateDerivative(const double* arguments, const int* derivOrder) const override {
        if (derivOrder[0] == 0)
            return function.evaluate(arguments[0]);
        if (derivOrder[0] == 2)
            return function.evaluateSecondDerivative(arguments[0]);
        if (derivOrder[0] > 2)
            return 0.0;
        // The slope alone: the value evaluation at the same point has counted it already.
        return function.evaluateDerivative(arguments[0]);
    }
    CustomFunction* clone() const override {
        return new LammpsSplineLeptonFunction(function);
    }

private:
    const LammpsSplineFunction& function;
};

} // namespace

Lepton::CustomFunction* DensityPlugin::createLammpsSplineLeptonFunction(const TabulatedFunction& function) {
    const LammpsSplineFunction* spline = dynamic_cast<const LammpsSplineFunction*>(&function);
    if (spline == NULL)
        return NULL;
    return new LammpsSplineLeptonFunction(*spline);
}
