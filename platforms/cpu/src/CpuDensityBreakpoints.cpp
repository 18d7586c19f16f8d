/* Finding the switching points of the density and pair functions from their expression trees. */

#include "CpuDensityBreakpoints.h"
#include "LammpsSplineFunction.h"
#include "internal/PiecewiseCubicFunction.h"
#include "internal/SmoothingKernel.h"
#include "lepton/CustomFunction.h"
#include "lepton/Operation.h"
#include "lepton/Parser.h"
#include "openmm/TabulatedFunction.h"
#include <algorithm>
#include <cmath>
#include <map>

using namespace DensityPlugin;
using Lepton::ExpressionTreeNode;
using Lepton::Operation;
using std::map;
using std::string;
using std::vector;

namespace {

// Stands in for a custom function while an expression is parsed only to be inspected.
class Stand : public Lepton::CustomFunction {
public:
    explicit Stand(int arguments) : arguments(arguments) {
    }
    int getNumArguments() const override {
        return arguments;
    }
    double evaluate(const double*) const override {
        return 0.0;
    }
    double evaluateDerivative(const double*, const int*) const override {
        return 0.0;
    }
    Lepton::CustomFunction* clone() const override {
        return new Stand(arguments);
    }
private:
    int arguments;
};

bool uses(const ExpressionTreeNode& node, const string& variable) {
    if (node.getOperation().getId() == Operation::VARIABLE && node.getOperation().getName() == variable)
        return true;
    for (const ExpressionTreeNode& child : node.getChildren())
        if (uses(child, variable))
            return true;
    return false;
}

bool callsCustom(const ExpressionTreeNode& node) {
    if (node.getOperation().getId() == Operation::CUSTOM)
        return true;
    for (const ExpressionTreeNode& child : node.getChildren())
        if (callsCustom(child))
            return true;
    return false;
}

// The state of one search: parameter values, and what was found.
struct Search {
    map<string, double> variables;
    double cutoff;
    vector<double> points;
    double resolution;
    string why;  // set when a switching point cannot be located
};

// Whether node is a + b r for constants a, b (checked at four irregular points: a polynomial
// or periodic function of r that happens to be linear at all four is not a realistic input).
bool linear(const ExpressionTreeNode& node, Search& search, double& a, double& b) {
    if (callsCustom(node))
        return false;
    const double at[4] = {0.137, 0.519, 0.883, 1.31};
    double value[4];
    Lepton::ParsedExpression expression(node);
    for (int k = 0; k < 4; k++) {
        search.variables["r"] = at[k];
        value[k] = expression.evaluate(search.variables);
        if (!std::isfinite(value[k]))
            return false;
    }
    b = (value[1] - value[0]) / (at[1] - at[0]);
    a = value[0] - b * at[0];
    for (int k = 2; k < 4; k++)
        if (!(std::fabs(a + b * at[k] - value[k]) <= 1e-12 * (std::fabs(a) + std::fabs(b * at[k]) + 1e-300)))
            return false;
    return true;
}

double constantValue(const ExpressionTreeNode& node, Search& search) {
    return Lepton::ParsedExpression(node).evaluate(search.variables);
}

void addPoint(Search& search, double r) {
    if (r > 0.0 && r < search.cutoff)
        search.points.push_back(r);
}

// Record where node (linear in r) takes each of the values; false if it is not linear (a
// switching point that cannot be located).
bool rootsOf(const ExpressionTreeNode& node, Search& search, const vector<double>& values, const string& what) {
    double a, b;
    if (!linear(node, search, a, b)) {
        if (search.why.empty())
            search.why = "the " + what + " switches where an argument not linear in r takes a value";
        return false;
    }
    if (b != 0.0)
        for (double value : values)
            addPoint(search, (value - a) / b);
    return true;
}

// Every integer (or, with offset 0.5, half-integer) value of node, linear in r, over [0, cutoff].
bool gridOf(const ExpressionTreeNode& node, Search& search, double offset, double from, double to, const string& what) {
    double a, b;
    if (!linear(node, search, a, b)) {
        if (search.why.empty())
            search.why = "the " + what + " has steps where an argument not linear in r takes integer values";
        return false;
    }
    if (b == 0.0)
        return true;
    double lo = std::min(a, a + b * search.cutoff), hi = std::max(a, a + b * search.cutoff);
    lo = std::max(lo, from);
    hi = std::min(hi, to);
    if (hi - lo > 100000) {
        search.why = "the " + what + " has too many steps within the cutoff";
        return false;
    }
    for (double v = std::ceil(lo - offset) + offset; v <= hi; v += 1.0)
        addPoint(search, (v - a) / b);
    return true;
}

} // namespace

void TableBreakpoints::initialize(const DensityModel& model, const vector<int>& functionIndices) {
    map<string, Lepton::CustomFunction*> functions;
    kernelNames = SmoothingKernel::names();
    for (const string& name : kernelNames)
        functions[name] = new Stand(2);
    tables.clear();
    for (int i = 0; i < model.getNumTables(); i++) {
        const OpenMM::TabulatedFunction& function = model.getTable(i);
        Table table{model.getTableName(i), 2, 0.0, 0.0, 0.0, 0};
        int arguments = 1;
        if (const OpenMM::Continuous1DFunction* c = dynamic_cast<const OpenMM::Continuous1DFunction*>(&function)) {
            vector<double> values;
            c->getFunctionParameters(values, table.lo, table.hi);
            table.kind = 0;
            table.spacing = (values.size() > 1 ? (table.hi - table.lo) / (values.size() - 1) : 0.0);
        }
        else if (const PiecewiseCubicFunction* p = dynamic_cast<const PiecewiseCubicFunction*>(&function)) {
            // Smooth between its knots; it switches (to zero, or to a line) where its table ends.
            table.kind = 0;
            table.lo = p->getOrigin();
            table.hi = std::min(p->getZeroFrom(), p->getLinearFrom());
            if (!std::isfinite(table.hi))
                table.hi = p->getOrigin() + p->getNumIntervals() * p->getSpacing();
            table.spacing = p->getSpacing();
        }
        else if (const LammpsSplineFunction* l = dynamic_cast<const LammpsSplineFunction*>(&function)) {
            table.kind = 0;
            table.lo = 0.0;
            table.hi = l->getLimit();
            table.spacing = l->getSpacing();
        }
        else if (const OpenMM::Discrete1DFunction* d = dynamic_cast<const OpenMM::Discrete1DFunction*>(&function)) {
            vector<double> values;
            d->getFunctionParameters(values);
            table.kind = 1;
            table.count = values.size();
        }
        else if (dynamic_cast<const OpenMM::Continuous2DFunction*>(&function) != NULL ||
                 dynamic_cast<const OpenMM::Discrete2DFunction*>(&function) != NULL)
            arguments = 2;
        else if (dynamic_cast<const OpenMM::Continuous3DFunction*>(&function) != NULL ||
                 dynamic_cast<const OpenMM::Discrete3DFunction*>(&function) != NULL)
            arguments = 3;
        if (functions.find(table.name) == functions.end())
            functions[table.name] = new Stand(arguments);
        tables.push_back(table);
    }
    vector<string> expressions;
    for (int index : functionIndices)
        if (index >= 0 && model.getFunction(index).defined)
            expressions.push_back(model.getFunction(index).expression);
    parsed.clear();
    for (const string& expression : expressions) {
        if (expression.empty())
            continue;
        try {
            parsed.push_back(Lepton::Parser::parse(expression, functions));
        }
        catch (...) {
            // DensityExpressions reports bad expressions
        }
    }
    for (auto& entry : functions)
        delete entry.second;
}

template <class Table>
static bool visitNode(const ExpressionTreeNode& node, Search& search, const vector<string>& kernelNames,
                      const map<string, const Table*>& tables) {
    if (!uses(node, "r"))
        return true;  // constant in r: smooth
    const Operation& op = node.getOperation();
    const vector<ExpressionTreeNode>& children = node.getChildren();
    bool ok = true;
    switch (op.getId()) {
    case Operation::STEP:
    case Operation::DELTA:
    case Operation::ABS:
        ok = rootsOf(children[0], search, {0.0}, op.getName());
        break;
    // Singular points: recorded where their argument is linear in r, else left to the check
    // points and the local error scale (a smooth function that is merely steep).
    case Operation::SQRT:
    case Operation::LOG:
    case Operation::RECIPROCAL:
        rootsOf(children[0], search, {0.0}, op.getName());
        break;
    case Operation::DIVIDE:
        if (uses(children[1], "r"))
            rootsOf(children[1], search, {0.0}, op.getName());
        break;
    case Operation::ASIN:
    case Operation::ACOS:
        rootsOf(children[0], search, {-1.0, 1.0}, op.getName());
        break;
    case Operation::POWER:
    case Operation::POWER_CONSTANT: {
        // x^p is smooth at x = 0 for a whole p >= 0.
        double p = NAN;
        if (op.getId() == Operation::POWER_CONSTANT)
            p = dynamic_cast<const Operation::PowerConstant&>(op).getValue();
        else if (!uses(children[1], "r") && !callsCustom(children[1]))
            p = constantValue(children[1], search);
        if (!(p >= 0.0 && p == std::floor(p)))
            rootsOf(children[0], search, {0.0}, "power");
        break;
    }
    case Operation::MIN:
    case Operation::MAX: {
        Lepton::ExpressionTreeNode difference(new Operation::Subtract(), children[0], children[1]);
        ok = rootsOf(difference, search, {0.0}, op.getName());
        break;
    }
    case Operation::FLOOR:
    case Operation::CEIL:
        ok = gridOf(children[0], search, 0.0, -INFINITY, INFINITY, op.getName());
        break;
    case Operation::SELECT: {
        const Operation::Id condition = children[0].getOperation().getId();
        if (uses(children[0], "r") && condition != Operation::STEP && condition != Operation::DELTA &&
            condition != Operation::FLOOR && condition != Operation::CEIL)
            ok = rootsOf(children[0], search, {0.0}, "select");
        break;
    }
    case Operation::CUSTOM: {
        const string& name = op.getName();
        if (std::find(kernelNames.begin(), kernelNames.end(), name) != kernelNames.end()) {
            if (uses(children[1], "r") || callsCustom(children[1])) {
                search.why = "the support h of " + name + " depends on r";
                return false;
            }
            double h = constantValue(children[1], search);
            vector<double> values = {h};
            if (name.compare(0, 8, "monaghan") == 0)
                values.push_back(0.5 * h);  // the cubic B-spline's two pieces
            ok = rootsOf(children[0], search, values, name);
            break;
        }
        auto found = tables.find(name);
        if (found == tables.end() || found->second->kind == 2 || children.size() != 1) {
            search.why = "the tabulated function " + name + " is not a function of one argument the tables can check";
            return false;
        }
        const Table& table = *found->second;
        if (table.kind == 0) {
            double a, b;
            if (!linear(children[0], search, a, b)) {
                search.why = "the argument of the tabulated function " + name + " is not linear in r";
                return false;
            }
            if (b != 0.0) {
                addPoint(search, (table.lo - a) / b);
                addPoint(search, (table.hi - a) / b);
                if (table.spacing > 0.0)
                    search.resolution = std::min(search.resolution, table.spacing / std::fabs(b));
            }
        }
        else
            ok = gridOf(children[0], search, 0.5, -0.5, table.count - 0.5, "tabulated function " + name);
        break;
    }
    default:
        break;
    }
    if (!ok)
        return false;
    search.why.clear();  // (a singular point that was not located)
    for (const ExpressionTreeNode& child : children)
        if (!visitNode(child, search, kernelNames, tables))
            return false;
    return true;
}

bool TableBreakpoints::find(const vector<string>& parameterNames, const vector<double>& parameterValues, double cutoff,
                            vector<double>& points, double& resolution, string& why) const {
    Search search;
    for (size_t k = 0; k < parameterNames.size(); k++)
        search.variables[parameterNames[k]] = parameterValues[k];
    search.cutoff = cutoff;
    search.resolution = INFINITY;
    map<string, const Table*> byName;
    for (const Table& table : tables)
        byName[table.name] = &table;
    bool ok = true;
    try {
        for (const Lepton::ParsedExpression& expression : parsed)
            if (!visitNode(expression.getRootNode(), search, kernelNames, byName)) {
                ok = false;
                break;
            }
    }
    catch (...) {
        ok = false;
        if (search.why.empty())
            search.why = "an expression could not be inspected";
    }
    std::sort(search.points.begin(), search.points.end());
    points.swap(search.points);
    resolution = search.resolution;
    why = (ok ? string() : search.why);
    return ok;
}
