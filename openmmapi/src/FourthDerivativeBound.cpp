/* Interval arithmetic over a symbolic fourth derivative (see FourthDerivativeBound.h). */

#include "internal/FourthDerivativeBound.h"
#include "internal/PiecewiseCubicFunction.h"
#include "lepton/Operation.h"
#include "lepton/ParsedExpression.h"
#include "openmm/TabulatedFunction.h"
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

using namespace DensityPlugin;
using Lepton::Operation;
using std::string;
using std::vector;

namespace {

const double infinity = std::numeric_limits<double>::infinity();
const double notANumber = std::numeric_limits<double>::quiet_NaN();
// The relative outward rounding of every result (see the header).
const double Margin = 1e-14;
// How far (in knot spacings) a table's argument may reach past a knot (see the header).
const double KnotSlack = 1e-9;
// The most operations a fourth derivative may have: a larger one would cost more than the
// exact evaluation it saves, and is left unbounded.
const size_t MaxSteps = 20000;

struct Range {
    double lo, hi;
};

const Range unknown = {notANumber, notANumber};

bool bad(const Range& x) {
    return !(x.lo <= x.hi);  // NaN, or empty
}

Range widen(Range x) {
    if (bad(x))
        return unknown;
    return Range{x.lo - std::fabs(x.lo) * Margin, x.hi + std::fabs(x.hi) * Margin};
}

Range point(double v) {
    return Range{v, v};
}

Range span(double a, double b, double c, double d) {
    return Range{std::min(std::min(a, b), std::min(c, d)), std::max(std::max(a, b), std::max(c, d))};
}

Range multiply(Range x, Range y) {
    if (bad(x) || bad(y))
        return unknown;
    // 0 * inf is NaN: an unbounded factor makes the product unbounded.
    Range p = span(x.lo * y.lo, x.lo * y.hi, x.hi * y.lo, x.hi * y.hi);
    return bad(p) ? Range{-infinity, infinity} : p;
}

Range reciprocal(Range x) {
    if (bad(x) || !(x.lo > 0 || x.hi < 0))
        return unknown;  // a singular point inside
    return Range{1.0 / x.hi, 1.0 / x.lo};
}

// Monotone increasing f.
template <class F>
Range increasing(Range x, F f) {
    return Range{f(x.lo), f(x.hi)};
}

// x^p for a constant p.
Range power(Range x, double p) {
    if (bad(x))
        return unknown;
    if (p == 0.0)
        return point(1.0);
    bool integer = (p == std::floor(p) && std::fabs(p) < 1e9);
    if (!integer && !(x.lo > 0))
        return unknown;  // fractional powers are singular (or undefined) at and below 0
    if (p < 0 && !(x.lo > 0 || x.hi < 0))
        return unknown;
    double a = std::pow(x.lo, p), b = std::pow(x.hi, p);
    Range r{std::min(a, b), std::max(a, b)};
    bool even = integer && std::fmod(p, 2.0) == 0.0;
    if (even && p > 0 && x.lo < 0 && x.hi > 0)
        r.lo = 0.0;
    return r;
}

// sin over x (cos is sin shifted by pi/2).
Range sine(Range x) {
    if (bad(x) || !std::isfinite(x.lo) || !std::isfinite(x.hi))
        return unknown;
    if (x.hi - x.lo >= 2 * M_PI)
        return Range{-1.0, 1.0};
    Range r{std::min(std::sin(x.lo), std::sin(x.hi)), std::max(std::sin(x.lo), std::sin(x.hi))};
    // A maximum pi/2 + 2 pi k or a minimum -pi/2 + 2 pi k inside the interval.
    double k = std::ceil((x.lo - M_PI / 2) / (2 * M_PI));
    if (M_PI / 2 + 2 * M_PI * k <= x.hi)
        r.hi = 1.0;
    k = std::ceil((x.lo + M_PI / 2) / (2 * M_PI));
    if (-M_PI / 2 + 2 * M_PI * k <= x.hi)
        r.lo = -1.0;
    return r;
}

// The range of c0 + c1 t + c2 t^2 + c3 t^3 over [t0, t1] (extremes at the ends or where the
// slope vanishes).
Range cubicRange(const double* c, double t0, double t1) {
    auto p = [&](double t) { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); };
    double lo = std::min(p(t0), p(t1)), hi = std::max(p(t0), p(t1));
    auto consider = [&](double t) {
        if (t > t0 && t < t1) {
            lo = std::min(lo, p(t));
            hi = std::max(hi, p(t));
        }
    };
    // slope c1 + 2 c2 t + 3 c3 t^2
    double a = 3 * c[3], b = 2 * c[2];
    if (a == 0.0) {
        if (b != 0.0)
            consider(-c[1] / b);
    }
    else {
        double d = b * b - 4 * a * c[1];
        if (d >= 0) {
            consider((-b + std::sqrt(d)) / (2 * a));
            consider((-b - std::sqrt(d)) / (2 * a));
        }
    }
    return Range{lo, hi};
}

// Second derivatives of the natural cubic spline through values on uniform knots.
vector<double> naturalSplineCurvatures(const vector<double>& y, double h) {
    int n = (int) y.size() - 1;
    vector<double> m(n + 1, 0.0), diagonal(n + 1, 4.0), rhs(n + 1, 0.0);
    for (int i = 1; i < n; i++)
        rhs[i] = 6.0 * (y[i + 1] - 2 * y[i] + y[i - 1]) / (h * h);
    // Rows i = 1..n-1 of M_{i-1} + 4 M_i + M_{i+1} = rhs_i with M_0 = M_n = 0 (Thomas algorithm).
    for (int i = 2; i < n; i++) {
        double w = 1.0 / diagonal[i - 1];
        diagonal[i] -= w;
        rhs[i] -= w * rhs[i - 1];
    }
    for (int i = n - 1; i >= 1; i--)
        m[i] = (rhs[i] - (i + 1 < n ? m[i + 1] : 0.0)) / diagonal[i];
    return m;
}

// node as constant * variable^variablePower * (the product of others, each to the power +1 or
// -1), looking through products, quotients, constants and negation.
void factorize(const Lepton::ExpressionTreeNode& node, double power, const string& variable, double& constant, double& variablePower,
               vector<std::pair<Lepton::ExpressionTreeNode, double> >& others) {
    const Operation& op = node.getOperation();
    const vector<Lepton::ExpressionTreeNode>& children = node.getChildren();
    switch (op.getId()) {
    case Operation::VARIABLE:
        if (op.getName() == variable) {
            variablePower += power;
            return;
        }
        break;
    case Operation::CONSTANT:
        constant *= std::pow(dynamic_cast<const Operation::Constant&>(op).getValue(), power);
        return;
    case Operation::MULTIPLY:
        factorize(children[0], power, variable, constant, variablePower, others);
        factorize(children[1], power, variable, constant, variablePower, others);
        return;
    case Operation::DIVIDE:
        factorize(children[0], power, variable, constant, variablePower, others);
        factorize(children[1], -power, variable, constant, variablePower, others);
        return;
    case Operation::RECIPROCAL:
        factorize(children[0], -power, variable, constant, variablePower, others);
        return;
    case Operation::MULTIPLY_CONSTANT:
        constant *= std::pow(dynamic_cast<const Operation::MultiplyConstant&>(op).getValue(), power);
        factorize(children[0], power, variable, constant, variablePower, others);
        return;
    case Operation::NEGATE:
        constant = -constant;
        factorize(children[0], power, variable, constant, variablePower, others);
        return;
    case Operation::POWER_CONSTANT:
        if (children[0].getOperation().getId() == Operation::VARIABLE && children[0].getOperation().getName() == variable) {
            variablePower += power * dynamic_cast<const Operation::PowerConstant&>(op).getValue();
            return;
        }
        break;
    default:
        break;
    }
    others.push_back(std::make_pair(node, power));
}

// variable * node with the variable's powers cancelled where node divides by it (r phi with
// phi = table(10*r)/(10*r), as in EAM): interval arithmetic cannot cancel r * (1/r) itself,
// and would bound the fourth derivative of r phi like that of 1/r.
Lepton::ExpressionTreeNode timesVariable(const Lepton::ExpressionTreeNode& node, const string& variable) {
    double constant = 1.0, variablePower = 1.0;
    vector<std::pair<Lepton::ExpressionTreeNode, double> > others;
    factorize(node, 1.0, variable, constant, variablePower, others);
    Lepton::ExpressionTreeNode product(new Operation::Constant(constant));
    for (const auto& other : others) {
        if (other.second > 0)
            product = Lepton::ExpressionTreeNode(new Operation::Multiply(), product, other.first);
        else
            product = Lepton::ExpressionTreeNode(new Operation::Divide(), product, other.first);
    }
    if (variablePower != 0.0) {
        Lepton::ExpressionTreeNode x(new Operation::Variable(variable));
        if (variablePower != 1.0)
            x = Lepton::ExpressionTreeNode(new Operation::PowerConstant(variablePower), x);
        product = Lepton::ExpressionTreeNode(new Operation::Multiply(), product, x);
    }
    return product;
}

} // namespace

bool FourthDerivativeBound::disabled() {
    const char* setting = std::getenv("OPENMM_DENSITY_CPU_TABLE_BOUND");
    return setting != NULL && string(setting) == "0";
}

FourthDerivativeBound::FourthDerivativeBound(const DensityModel& model, const Lepton::ExpressionTreeNode& function,
                                             const string& variable, bool timesVariable) {
    for (int i = 0; i < model.getNumTables(); i++) {
        const OpenMM::TabulatedFunction& t = model.getTable(i);
        Table table;
        table.name = model.getTableName(i);
        table.zeroFrom = infinity;
        if (const PiecewiseCubicFunction* p = dynamic_cast<const PiecewiseCubicFunction*>(&t)) {
            table.cubics = p->getCoefficients();
            table.origin = p->getOrigin();
            table.spacing = p->getSpacing();
            table.lo = table.origin;
            table.hi = std::min(table.origin + p->getNumIntervals() * table.spacing, p->getLinearFrom());
            table.zeroFrom = p->getZeroFrom();
        }
        else if (const OpenMM::Continuous1DFunction* c = dynamic_cast<const OpenMM::Continuous1DFunction*>(&t)) {
            vector<double> y;
            double min, max;
            c->getFunctionParameters(y, min, max);
            if (c->getPeriodic())
                y.clear();  // a periodic spline: not the natural one, not bounded here
            if (y.size() < 2 || !(max > min))
                continue;  // not one we know
            int n = (int) y.size() - 1;
            double h = (max - min) / n;
            vector<double> m = naturalSplineCurvatures(y, h);
            for (int k = 0; k < n; k++) {
                // y_k + b x + m_k x^2 / 2 + (m_{k+1} - m_k) x^3 / (6h), x = t h
                double b = (y[k + 1] - y[k]) / h - h * (2 * m[k] + m[k + 1]) / 6;
                double c4[4] = {y[k], b * h, 0.5 * m[k] * h * h, (m[k + 1] - m[k]) * h * h / 6};
                table.cubics.insert(table.cubics.end(), c4, c4 + 4);
            }
            table.origin = table.lo = min;
            table.spacing = h;
            table.hi = max;
        }
        else
            continue;
        for (int order = 0; order < 4; order++)
            table.scale[order] = std::pow(table.spacing, -order);
        tableIndex[table.name] = tables.size();
        tables.push_back(table);
    }
    try {
        Lepton::ParsedExpression g = (timesVariable ? Lepton::ParsedExpression(::timesVariable(function, variable)).optimize()
                                                    : Lepton::ParsedExpression(function));
        // The function itself first: Lepton differentiates step, select, min, max ... to the
        // branches' derivatives (step(r-0.5) r^2 has the fourth derivative 0), so a switch is
        // seen only where the function itself switches inside the interval.
        guard = flatten(g.getRootNode(), variable);
        for (int k = 0; k < 4; k++)
            g = g.differentiate(variable).optimize();
        flatten(g.getRootNode(), variable);
        if (program.size() > MaxSteps)
            program.clear();
    }
    catch (...) {
        program.clear();  // no bound (e.g. an operation that cannot be differentiated)
    }
    scratch.resize(program.size());
    for (const Step& step : program)
        selects |= (step.op == Operation::SELECT);
}

int FourthDerivativeBound::flatten(const Lepton::ExpressionTreeNode& node, const string& variable) {
    if (program.size() > MaxSteps)
        return -1;
    Step step{node.getOperation().getId(), -1, -1, -1, 0.0, -1, -1, 0};
    const vector<Lepton::ExpressionTreeNode>& children = node.getChildren();
    int operands[3] = {-1, -1, -1};
    for (size_t i = 0; i < children.size() && i < 3; i++)
        operands[i] = flatten(children[i], variable);
    step.a = operands[0];
    step.b = operands[1];
    step.c = operands[2];
    const Operation& op = node.getOperation();
    switch (step.op) {
    case Operation::CONSTANT:
        step.constant = dynamic_cast<const Operation::Constant&>(op).getValue();
        break;
    case Operation::VARIABLE:
        if (op.getName() != variable) {
            auto found = std::find(names.begin(), names.end(), op.getName());
            step.variable = found - names.begin();
            if (found == names.end())
                names.push_back(op.getName());
            step.constant = notANumber;
        }
        break;
    case Operation::ADD_CONSTANT:
        step.constant = dynamic_cast<const Operation::AddConstant&>(op).getValue();
        break;
    case Operation::MULTIPLY_CONSTANT:
        step.constant = dynamic_cast<const Operation::MultiplyConstant&>(op).getValue();
        break;
    case Operation::POWER_CONSTANT:
        step.constant = dynamic_cast<const Operation::PowerConstant&>(op).getValue();
        break;
    case Operation::CUSTOM: {
        const Operation::Custom& custom = dynamic_cast<const Operation::Custom&>(op);
        auto found = tableIndex.find(custom.getName());
        if (found != tableIndex.end() && custom.getDerivOrder().size() == 1) {
            step.table = found->second;
            step.order = custom.getDerivOrder()[0];
        }
        break;
    }
    default:
        break;
    }
    program.push_back(step);
    return program.size() - 1;
}

void FourthDerivativeBound::setValues(const std::map<string, double>& values) {
    for (Step& step : program)
        if (step.op == Operation::VARIABLE && step.variable >= 0) {
            auto found = values.find(names[step.variable]);
            step.constant = (found == values.end() ? notANumber : found->second);
        }
}

FourthDerivativeBound::Interval FourthDerivativeBound::tableBound(const Table& table, int order, Interval u) const {
    Range none{notANumber, notANumber};
    if (u.lo >= table.zeroFrom)
        return Interval{0.0, 0.0};
    if (!(u.hi < table.zeroFrom))
        return Interval{none.lo, none.hi};  // the cut to zero inside (a step, unless smooth)
    double s0 = (u.lo - table.origin) / table.spacing, s1 = (u.hi - table.origin) / table.spacing;
    int segments = (int) (table.cubics.size() / 4);
    double k = std::floor(s0 + KnotSlack);
    if (!(k >= 0 && k < segments && s1 <= k + 1 + KnotSlack && u.lo >= table.lo - KnotSlack * table.spacing &&
          u.hi <= table.hi + KnotSlack * table.spacing))
        return Interval{none.lo, none.hi};  // crosses a knot, or leaves the cubics' range
    if (order >= 4)
        return Interval{0.0, 0.0};
    // The order-th derivative of the cubic in t, scaled to the argument's units.
    const double* c = &table.cubics[4 * (size_t) k];
    double d[4] = {c[0], c[1], c[2], c[3]};
    for (int q = 0; q < order; q++) {
        d[0] = d[1];
        d[1] = 2 * d[2];
        d[2] = 3 * d[3];
        d[3] = 0.0;
    }
    Range r = cubicRange(d, s0 - k, s1 - k);
    const double scale = table.scale[order];
    // The coefficients are those of the spline up to rounding (ours, for a Continuous1DFunction):
    // a margin of 1e-12 of the segment's largest term.
    double size = std::fabs(d[0]) + std::fabs(d[1]) + std::fabs(d[2]) + std::fabs(d[3]);
    return Interval{(r.lo - 1e-12 * size) * scale, (r.hi + 1e-12 * size) * scale};
}

double FourthDerivativeBound::bound(double lo, double hi) {
    if (program.empty())
        return infinity;
    for (size_t i = 0; i < program.size(); i++) {
        const Step& s = program[i];
        Range a = (s.a >= 0 ? Range{scratch[s.a].lo, scratch[s.a].hi} : unknown);
        Range b = (s.b >= 0 ? Range{scratch[s.b].lo, scratch[s.b].hi} : unknown);
        Range c = (s.c >= 0 ? Range{scratch[s.c].lo, scratch[s.c].hi} : unknown);
        Range r = unknown;
        bool exact = false;  // no rounding to widen for
        switch (s.op) {
        case Operation::CONSTANT:
            r = point(s.constant);
            exact = true;
            break;
        case Operation::VARIABLE:
            r = (s.variable < 0 ? Range{lo, hi} : point(s.constant));
            exact = true;
            break;
        case Operation::CUSTOM:
            if (s.table >= 0 && !bad(a)) {
                Interval t = tableBound(tables[s.table], s.order, Interval{a.lo, a.hi});
                r = Range{t.lo, t.hi};
            }
            break;
        case Operation::ADD:
            r = Range{a.lo + b.lo, a.hi + b.hi};
            break;
        case Operation::SUBTRACT:
            r = Range{a.lo - b.hi, a.hi - b.lo};
            break;
        case Operation::MULTIPLY:
            r = multiply(a, b);
            break;
        case Operation::DIVIDE:
            r = multiply(a, reciprocal(b));
            break;
        case Operation::POWER:
            // A constant exponent (as a subtree), else exp(b log a) for a > 0.
            if (!bad(b) && b.lo == b.hi)
                r = power(a, b.lo);
            else if (!bad(a) && a.lo > 0 && !bad(b)) {
                Range exponent = widen(multiply(b, Range{std::log(a.lo), std::log(a.hi)}));
                r = Range{std::exp(exponent.lo), std::exp(exponent.hi)};
            }
            break;
        case Operation::NEGATE:
            r = Range{-a.hi, -a.lo};
            exact = true;
            break;
        case Operation::SQRT:
            if (a.lo > 0)
                r = increasing(a, [](double v) { return std::sqrt(v); });
            break;
        case Operation::EXP:
            r = increasing(a, [](double v) { return std::exp(v); });
            break;
        case Operation::LOG:
            if (a.lo > 0)
                r = increasing(a, [](double v) { return std::log(v); });
            break;
        case Operation::SIN:
            r = sine(a);
            break;
        case Operation::COS:
            r = sine(Range{a.lo + M_PI / 2, a.hi + M_PI / 2});
            break;
        case Operation::ASIN:
            if (a.lo > -1 && a.hi < 1)
                r = increasing(a, [](double v) { return std::asin(v); });
            break;
        case Operation::ACOS:
            if (a.lo > -1 && a.hi < 1)
                r = Range{std::acos(a.hi), std::acos(a.lo)};
            break;
        case Operation::ATAN:
            r = increasing(a, [](double v) { return std::atan(v); });
            break;
        case Operation::SINH:
            r = increasing(a, [](double v) { return std::sinh(v); });
            break;
        case Operation::COSH:
            if (!bad(a))
                r = Range{(a.lo <= 0 && a.hi >= 0) ? 1.0 : std::min(std::cosh(a.lo), std::cosh(a.hi)), std::max(std::cosh(a.lo), std::cosh(a.hi))};
            break;
        case Operation::TANH:
            r = increasing(a, [](double v) { return std::tanh(v); });
            break;
        case Operation::ERF:
            r = increasing(a, [](double v) { return std::erf(v); });
            break;
        case Operation::ERFC:
            r = Range{std::erfc(a.hi), std::erfc(a.lo)};
            break;
        case Operation::STEP:
            // step(x) = 1 for x >= 0: a switch inside [lo, hi) or at hi is not provable.
            if (a.lo >= 0)
                r = point(1.0);
            else if (a.hi < 0)
                r = point(0.0);
            exact = true;
            break;
        case Operation::DELTA:
            if (a.lo > 0 || a.hi < 0)
                r = point(0.0);
            exact = true;
            break;
        case Operation::SQUARE:
            r = power(a, 2.0);
            break;
        case Operation::CUBE:
            r = power(a, 3.0);
            break;
        case Operation::RECIPROCAL:
            r = reciprocal(a);
            break;
        case Operation::ADD_CONSTANT:
            r = Range{a.lo + s.constant, a.hi + s.constant};
            break;
        case Operation::MULTIPLY_CONSTANT:
            r = multiply(a, point(s.constant));
            break;
        case Operation::POWER_CONSTANT:
            r = power(a, s.constant);
            break;
        case Operation::MIN:
            if (a.hi < b.lo)
                r = a;
            else if (b.hi < a.lo)
                r = b;
            exact = true;
            break;
        case Operation::MAX:
            if (a.lo > b.hi)
                r = a;
            else if (b.lo > a.hi)
                r = b;
            exact = true;
            break;
        case Operation::ABS:
            if (a.lo > 0)
                r = a;
            else if (a.hi < 0)
                r = Range{-a.hi, -a.lo};
            exact = true;
            break;
        case Operation::FLOOR:
        case Operation::CEIL:
            // Constant between integers; an integer inside (or on an edge) is a step.
            if (!bad(a) && std::floor(a.lo) == std::floor(a.hi) && a.lo != std::floor(a.lo))
                r = point(s.op == Operation::FLOOR ? std::floor(a.lo) : std::ceil(a.lo));
            exact = true;
            break;
        case Operation::SELECT:
            // select(x, y, z) = y where x != 0, else z.
            if (a.lo > 0 || a.hi < 0)
                r = b;
            else if (a.lo == 0 && a.hi == 0)
                r = c;
            exact = true;
            break;
        default:
            break;  // sec, csc, tan, cot, atan2: not bounded
        }
        r = (exact ? (bad(r) ? unknown : r) : widen(r));
        // Every step is an operand of a later one up to the function (guard) or its fourth
        // derivative (the last), and every operation but select is unbounded when an operand
        // is: one unbounded step makes the result infinity (the test below), so stop here.
        // (Most chunks of a grid through a table's knots cross a knot, where the table's
        // cubics give no bound: this halves the time of the bounds there.)
        if (!selects && bad(r))
            return infinity;
        scratch[i] = Interval{r.lo, r.hi};
    }
    const Interval& top = scratch.back();
    if (!(top.lo <= top.hi) || !(scratch[guard].lo <= scratch[guard].hi))
        return infinity;
    double m = std::max(std::fabs(top.lo), std::fabs(top.hi));
    return (m == m ? m : infinity);
}
