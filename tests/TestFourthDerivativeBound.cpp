/* The bound of |g''''| that the CPU kernel's tables rest on (FourthDerivativeBound):
 *  - it is a bound: on intervals of several widths it is at least |g''''| found by finite
 *    differences of the exact function (Lepton, OpenMM's Reference tables) at points inside,
 *    for smooth expressions (exp, sin, powers, a narrow Gaussian, a built-in kernel's smooth
 *    part), a natural cubic spline (Continuous1DFunction) and r phi of EAM's form
 *    table(10 r) / (10 r);
 *  - it is useful: on narrow intervals it is within a factor 10 of that;
 *  - where it cannot be proved it is infinite: a step or the end of a kernel's support inside,
 *    sqrt at 0, a table's knot inside, a periodic spline. */

#include "CustomDensityForce.h"
#include "ReferenceTabulatedFunction.h"
#include "internal/DensityExpressions.h"
#include "internal/DensityModel.h"
#include "internal/FourthDerivativeBound.h"
#include "openmm/TabulatedFunction.h"
#include <cmath>
#include <iostream>
#include <memory>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

struct Subject {
    shared_ptr<DensityModel> model;
    unique_ptr<DensityExpressions> expressions;
    unique_ptr<FourthDerivativeBound> bound;
};

// f = expression (or, timesR, phi = expression and g = r phi), with a 21-knot natural spline
// "tab" on [0, 2] available.
Subject makeSubject(const string& expression, bool timesR) {
    CustomDensityForce force;
    force.setEmbeddingFunction("rho");
    force.setDensityFunction(timesR ? "r" : expression);
    if (timesR)
        force.setPairFunction(expression);
    vector<double> values;
    for (int k = 0; k <= 20; k++)
        values.push_back(exp(-0.1 * k) * cos(0.7 * k));
    force.addTabulatedFunction("tab", new Continuous1DFunction(values, 0.0, 2.0));
    values.back() = values.front();
    force.addTabulatedFunction("ptab", new Continuous1DFunction(values, 0.0, 2.0, true));
    force.setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force.setCutoffDistance(2.0);
    force.addParticle(0, 1.0);
    force.addParticle(0, 1.0);
    Subject s;
    s.model = make_shared<DensityModel>(force);
    s.expressions.reset(new DensityExpressions(s.model, [](const TabulatedFunction& table) -> Lepton::CustomFunction* {
        return createReferenceTabulatedFunction(table);
    }));
    const DensityFunction& function = (timesR ? s.model->getPair(0, 0) : s.model->getDensity(0, 0));
    s.bound.reset(new FourthDerivativeBound(*s.model, function.value.getRootNode(), "r", timesR));
    s.bound->setValues({});
    return s;
}

double g(Subject& s, bool timesR, double r) {
    double derivative;
    return timesR ? r * s.expressions->pair(0, 0, r, derivative) : s.expressions->density(0, 0, r, derivative);
}

// The largest |g''''| found by central differences (step h) at 9 points of [lo, hi], their
// stencils inside it.
// rounding receives what rounding of the values (a few eps each, 16 in all) may add to it.
double sampledFourth(Subject& s, bool timesR, double lo, double hi, double h, double& rounding) {
    double largest = 0;
    rounding = 0;
    h = min(h, (hi - lo) / 8);
    for (int k = 0; k <= 8; k++) {
        double x = lo + 2 * h + (hi - lo - 4 * h) * k / 8.0;
        double v[5], size = 0;
        for (int q = 0; q < 5; q++) {
            v[q] = g(s, timesR, x + (q - 2) * h);
            size = max(size, fabs(v[q]));
        }
        double d = (v[0] - 4 * v[1] + 6 * v[2] - 4 * v[3] + v[4]) / pow(h, 4);
        largest = max(largest, fabs(d));
        rounding = max(rounding, 64 * 2.3e-16 * size / pow(h, 4));  // a few operations per value
    }
    return largest;
}

void checkBounds(const string& expression, bool timesR, double lo, double hi, double h, double floor = 0) {
    Subject s = makeSubject(expression, timesR);
    if (s.bound->size() == 0)
        throw OpenMMException(expression + ": no fourth derivative formed");
    for (double width : {hi - lo, (hi - lo) / 16, (hi - lo) / 256}) {
        for (double a = lo; a + width <= hi * (1 + 1e-12); a += width) {
            if (width < (hi - lo) / 16 && a > lo + 8 * width)
                break;  // a few narrow intervals suffice
            double bound = s.bound->bound(a, a + width);
            // The sampled value is short of the true one by up to h^2 g^(6) / 6 (h small).
            double rounding, sampled = sampledFourth(s, timesR, a, a + width, h, rounding);
            if (!(bound >= 0.99 * (sampled - rounding) - floor))
                throw OpenMMException(expression + (timesR ? " (times r)" : "") + " on [" + to_string(a) + ", " + to_string(a + width) +
                                      "]: bound " + to_string(bound) + " below the sampled |g''''| " + to_string(sampled));
            if (width == (hi - lo) / 256 && !(bound <= 10 * (sampled + rounding) + 10 * floor))
                throw OpenMMException(expression + " on [" + to_string(a) + ", " + to_string(a + width) + "]: bound " + to_string(bound) +
                                      " more than 10 times the sampled " + to_string(sampled));
        }
    }
    cout << expression << (timesR ? " (times r)" : "") << ": bounds at least the sampled |g''''| on [" << lo << ", " << hi << "]" << endl;
}

void checkUnbounded(const string& expression, double lo, double hi) {
    Subject s = makeSubject(expression, false);
    double bound = s.bound->bound(lo, hi);
    if (!std::isinf(bound))
        throw OpenMMException(expression + " on [" + to_string(lo) + ", " + to_string(hi) + "]: bound " + to_string(bound) + ", expected none");
    cout << expression << ": no bound on [" << lo << ", " << hi << "]" << endl;
}

void runTests() {
    checkBounds("exp(-3*r)*sin(7*r)", false, 0.1, 1.1, 1e-3);
    checkBounds("1e-6*r^-12", false, 0.2, 0.6, 1e-4);
    checkBounds("(r^2+0.1)^(-1.5)+log(r+0.2)*cos(r)", false, 0.0, 1.0, 1e-3);
    checkBounds("exp(-((r-0.5)/0.05)^2)", false, 0.3, 0.7, 1e-4);
    checkBounds("lucy3d(r,0.9)", false, 0.05, 0.85, 1e-3);
    // Within the spline's segments (knots every 0.1): a cubic each, times r^2 a quintic.
    checkBounds("tab(r)*r^2", false, 0.3, 0.4, 1e-3, 1e-6);
    checkBounds("exp(tab(r))", false, 1.2, 1.3, 1e-3, 1e-6);
    // EAM's r phi = table(10 r) / (10 r) * (10 r)... : the bound is the table's, not 1/r's.
    checkBounds("tab(10*r)/(10*r)", true, 0.05, 0.06, 1e-3, 1e-3);
    checkUnbounded("step(r-0.5)*r^2", 0.45, 0.55);
    checkUnbounded("lucy3d(r,0.9)", 0.85, 0.95);
    checkUnbounded("sqrt(r)", 0.0, 0.1);
    checkUnbounded("tab(r)", 0.35, 0.45);
    checkUnbounded("ptab(r)", 0.32, 0.38);  // a periodic spline (not a natural one)
}

} // namespace

int main() {
    try {
        runTests();
    }
    catch (const std::exception& e) {
        cout << "exception: " << e.what() << endl;
        return 1;
    }
    cout << "Done" << endl;
    return 0;
}
