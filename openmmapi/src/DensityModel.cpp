/* The platform-neutral model: parsing, checking, expanding and differentiating the force's
 * expressions once, for every platform. */

#include "internal/DensityModel.h"
#include "internal/PiecewiseCubicFunction.h"
#include "internal/SmoothingKernel.h"
#include "LammpsSplineFunction.h"
#include "lepton/Exception.h"
#include "lepton/Operation.h"
#include "lepton/Parser.h"
#include "openmm/OpenMMException.h"
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using Lepton::ExpressionTreeNode;
using Lepton::Operation;
using std::map;
using std::string;
using std::vector;

namespace {

string typeName(int type) {
    std::stringstream s;
    s << type;
    return s.str();
}

string numberText(double x) {
    std::stringstream s;
    s.precision(17);
    s << x;
    return s.str();
}

// Position (0-based) of name as a whole identifier in expression, or -1.
int findIdentifier(const string& expression, const string& name) {
    size_t pos = expression.find(name);
    while (pos != string::npos) {
        bool startOk = pos == 0 || !(std::isalnum((unsigned char) expression[pos - 1]) || expression[pos - 1] == '_');
        size_t end = pos + name.size();
        bool endOk = end >= expression.size() || !(std::isalnum((unsigned char) expression[end]) || expression[end] == '_');
        if (startOk && endOk)
            return pos;
        pos = expression.find(name, pos + 1);
    }
    return -1;
}

// The expression for a message: long ones shortened.
string shortened(const string& expression) {
    if (expression.size() <= 120)
        return expression;
    return expression.substr(0, 60) + " ... " + expression.substr(expression.size() - 40) + " (" +
           std::to_string(expression.size()) + " characters)";
}

bool isKernelName(const string& name) {
    for (const string& kernel : SmoothingKernel::names())
        if (kernel == name)
            return true;
    return false;
}

/** Stands in for a built-in kernel while an expression is parsed: the model expands every
 * call into plain operations before anything evaluates it. */
class KernelPlaceholder : public Lepton::CustomFunction {
public:
    explicit KernelPlaceholder(const string& name) : kernel(SmoothingKernel::byName(name)) {
    }
    int getNumArguments() const override {
        return 2;
    }
    double evaluate(const double* arguments) const override {
        return kernel.value(arguments[0], arguments[1]);
    }
    double evaluateDerivative(const double* arguments, const int* order) const override {
        return order[0] == 1 ? kernel.derivativeR(arguments[0], arguments[1]) : kernel.derivativeH(arguments[0], arguments[1]);
    }
    Lepton::CustomFunction* clone() const override {
        return new KernelPlaceholder(kernel.name());
    }
private:
    SmoothingKernel kernel;
};

/** Stands in for a tabulated function in the model's trees, which hold tables as plain data:
 * a platform replaces every call by its own evaluator (DensityExpressions does for the host
 * kernels; the GPU kernel writes device code), so this is never evaluated. */
class TablePlaceholder : public Lepton::CustomFunction {
public:
    TablePlaceholder(const string& name, int arguments) : name(name), arguments(arguments) {
    }
    int getNumArguments() const override {
        return arguments;
    }
    double evaluate(const double* values) const override {
        throw OpenMMException("CustomDensityForce: the tabulated function '" + name +
                              "' was evaluated through the model's trees (internal error: a kernel must make tables evaluable)");
    }
    double evaluateDerivative(const double* values, const int* order) const override {
        return evaluate(values);
    }
    Lepton::CustomFunction* clone() const override {
        return new TablePlaceholder(name, arguments);
    }
private:
    string name;
    int arguments;
};

/** A copy of a table.  OpenMM's Copy() of a continuous function drops its periodic flag (7.7;
 * the copy is then a natural spline of the same values, silently another function): those
 * are made anew with it. */
TabulatedFunction* copyTable(const TabulatedFunction& table) {
    vector<double> values;
    double min[3], max[3];
    int size[3];
    if (const Continuous1DFunction* c = dynamic_cast<const Continuous1DFunction*>(&table)) {
        c->getFunctionParameters(values, min[0], max[0]);
        return new Continuous1DFunction(values, min[0], max[0], c->getPeriodic());
    }
    if (const Continuous2DFunction* c = dynamic_cast<const Continuous2DFunction*>(&table)) {
        c->getFunctionParameters(size[0], size[1], values, min[0], max[0], min[1], max[1]);
        return new Continuous2DFunction(size[0], size[1], values, min[0], max[0], min[1], max[1], c->getPeriodic());
    }
    if (const Continuous3DFunction* c = dynamic_cast<const Continuous3DFunction*>(&table)) {
        c->getFunctionParameters(size[0], size[1], size[2], values, min[0], max[0], min[1], max[1], min[2], max[2]);
        return new Continuous3DFunction(size[0], size[1], size[2], values, min[0], max[0], min[1], max[1], min[2], max[2],
                                        c->getPeriodic());
    }
    return table.Copy();
}

/** The number of arguments of a tabulated function (one of OpenMM's six classes or ours). */
int tableArguments(const string& name, const TabulatedFunction& table) {
    if (dynamic_cast<const PiecewiseCubicFunction*>(&table) != NULL ||
        dynamic_cast<const Continuous1DFunction*>(&table) != NULL || dynamic_cast<const Discrete1DFunction*>(&table) != NULL)
        return 1;
    if (dynamic_cast<const Continuous2DFunction*>(&table) != NULL || dynamic_cast<const Discrete2DFunction*>(&table) != NULL)
        return 2;
    if (dynamic_cast<const Continuous3DFunction*>(&table) != NULL || dynamic_cast<const Discrete3DFunction*>(&table) != NULL)
        return 3;
    throw OpenMMException("CustomDensityForce: the tabulated function '" + name +
                          "' is of a class the force cannot evaluate (use one of OpenMM's Continuous1D/2D/3DFunction, "
                          "Discrete1D/2D/3DFunction or a LammpsSplineFunction)");
}

// Deletes the functions of a table when it goes out of scope (Lepton clones what it keeps).
struct FunctionTableOwner {
    map<string, Lepton::CustomFunction*>& table;
    ~FunctionTableOwner() {
        for (auto& entry : table)
            delete entry.second;
    }
};

/** Refuse text nested so deeply that Lepton's recursive parser (and every recursive walk of
 * the tree after it) could overflow the stack. */
void checkNesting(const string& expression, const string& where) {
    int depth = 0, deepest = 0, operators = 0;
    for (char c : expression) {
        if (c == '(')
            deepest = std::max(deepest, ++depth);
        else if (c == ')')
            depth--;
        else if (c == '+' || c == '-' || c == '*' || c == '/' || c == '^' || c == ',' || c == ';')
            operators++;
    }
    if (deepest > DensityModel::MaxNesting)
        throw OpenMMException("CustomDensityForce: " + where + " nests parentheses " + typeName(deepest) +
                              " deep; at most " + typeName(DensityModel::MaxNesting) + " are allowed");
    if (operators > DensityModel::MaxOperators)
        throw OpenMMException("CustomDensityForce: " + where + " has " + typeName(operators) + " operators; at most " +
                              typeName(DensityModel::MaxOperators) + " are allowed");
}

/**
 * Evaluate every constant subtree (one without variables) bottom-up; throw if one is not
 * finite.  Lepton's optimizer repeats until the tree stops changing, and a NaN constant never
 * equals itself, so it must never see one.  Returns whether node is constant (value in value).
 */
bool checkConstants(const ExpressionTreeNode& node, double& value, const string& where) {
    const Operation& op = node.getOperation();
    if (op.getId() == Operation::VARIABLE)
        return false;
    const vector<ExpressionTreeNode>& children = node.getChildren();
    vector<double> arguments(children.size());
    bool constant = true;
    for (size_t i = 0; i < children.size(); i++)
        constant &= checkConstants(children[i], arguments[i], where);
    // A table call is left to the kernels (the model holds tables as data, and Lepton never
    // folds custom functions), whose guarded evaluators report a bad argument naming the table.
    if (!constant || op.getId() == Operation::CUSTOM)
        return false;
    std::map<string, double> none;
    value = op.evaluate(arguments.data(), none);
    if (!std::isfinite(value)) {
        std::stringstream message;
        message << "CustomDensityForce: " << where << " has a constant part that is not finite: "
                << node << " = " << value
                << " (an argument outside a function's domain, such as log of a negative number or 0/0)";
        throw OpenMMException(message.str());
    }
    return true;
}

/** The optimized form of a tree whose constants have been checked. */
Lepton::ParsedExpression checkedOptimize(const Lepton::ParsedExpression& expression, const string& where) {
    double value;
    checkConstants(expression.getRootNode(), value, where);
    Lepton::ParsedExpression optimized = expression.optimize();
    checkConstants(optimized.getRootNode(), value, where);  // simplification may make new constants
    return optimized;
}

void collectVariables(const ExpressionTreeNode& node, std::set<string>& names) {
    if (node.getOperation().getId() == Operation::VARIABLE)
        names.insert(node.getOperation().getName());
    for (const ExpressionTreeNode& child : node.getChildren())
        collectVariables(child, names);
}

bool usesVariable(const ExpressionTreeNode& node, const std::set<string>& names) {
    if (node.getOperation().getId() == Operation::VARIABLE && names.count(node.getOperation().getName()) > 0)
        return true;
    for (const ExpressionTreeNode& child : node.getChildren())
        if (usesVariable(child, names))
            return true;
    return false;
}

/** template with its variables replaced by the given subtrees. */
ExpressionTreeNode substitute(const ExpressionTreeNode& node, const map<string, const ExpressionTreeNode*>& replacements) {
    const Operation& op = node.getOperation();
    if (op.getId() == Operation::VARIABLE) {
        auto found = replacements.find(op.getName());
        if (found != replacements.end())
            return *found->second;
    }
    vector<ExpressionTreeNode> children;
    for (const ExpressionTreeNode& child : node.getChildren())
        children.push_back(substitute(child, replacements));
    return ExpressionTreeNode(op.clone(), children);
}

/**
 * node with every built-in kernel call replaced by its plain expression.  A support radius h
 * that uses only global parameters is checked here if constant, else recorded for
 * checkParameters(); one that varies with r, rho or m makes the kernel NaN where h is not
 * positive and finite (the kernels' non-finite checks then stop the evaluation).
 */
ExpressionTreeNode expandKernels(const ExpressionTreeNode& node, const std::set<string>& variables, const string& where,
                                 vector<SupportCheck>& checks) {
    const Operation& op = node.getOperation();
    vector<ExpressionTreeNode> children;
    for (const ExpressionTreeNode& child : node.getChildren())
        children.push_back(expandKernels(child, variables, where, checks));
    if (op.getId() != Operation::CUSTOM || !isKernelName(op.getName()))
        return ExpressionTreeNode(op.clone(), children);
    const string name = op.getName();
    const ExpressionTreeNode& h = children[1];
    Lepton::ParsedExpression shape = Lepton::Parser::parse(SmoothingKernel::byName(name).expression());
    map<string, const ExpressionTreeNode*> replacements = {{"r", &children[0]}, {"h", &h}};
    ExpressionTreeNode expanded = substitute(shape.getRootNode(), replacements);
    std::set<string> used;
    collectVariables(h, used);
    if (usesVariable(h, variables)) {
        // sqrt(h)/sqrt(h): exactly 1 for a positive finite h, NaN otherwise.
        ExpressionTreeNode root(new Operation::Sqrt(), h);
        ExpressionTreeNode one(new Operation::Divide(), root, root);
        return ExpressionTreeNode(new Operation::Multiply(), one, expanded);
    }
    if (used.empty()) {
        double value = Lepton::ParsedExpression(h).evaluate();
        if (!(value > 0 && std::isfinite(value)))
            throw OpenMMException("CustomDensityForce: in " + where + ": " + name +
                                  "(r, h): the support radius h must be positive and finite, got h = " + numberText(value));
    }
    else
        checks.push_back(SupportCheck{name, where, Lepton::ParsedExpression(h)});
    return expanded;
}

} // namespace

DensityModel::DensityModel(const CustomDensityForce& force) {
    method = force.getNonbondedMethod();
    cutoff = force.getCutoffDistance();
    includeSelf = force.getIncludeSelfDensity();
    for (int i = 0; i < force.getNumGlobalParameters(); i++) {
        parameterNames.push_back(force.getGlobalParameterName(i));
        parameterDefaults.push_back(force.getGlobalParameterDefaultValue(i));
    }
    for (const string& name : parameterNames)
        if (name == "r" || name == "rho" || name == "m")
            throw OpenMMException("CustomDensityForce: a global parameter may not be called '" + name +
                                  "' (the name of a variable of the force's expressions)");
    for (int i = 0; i < force.getNumEnergyParameterDerivatives(); i++) {
        string name = force.getEnergyParameterDerivativeName(i);
        bool known = false;
        for (const string& p : parameterNames)
            known |= (p == name);
        if (!known)
            throw OpenMMException("CustomDensityForce: an energy derivative is requested for '" + name +
                                  "', which is not a global parameter of the force");
        derivativeNames.push_back(name);
    }
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        const string& name = force.getTabulatedFunctionName(i);
        if (isKernelName(name))
            throw OpenMMException("CustomDensityForce: the tabulated function '" + name + "' has the name of a built-in kernel");
        const TabulatedFunction& table = force.getTabulatedFunction(i);
        const LammpsSplineFunction* spline = dynamic_cast<const LammpsSplineFunction*>(&table);
        tables.emplace_back(spline != NULL ? spline->createPiecewiseCubic() : copyTable(table));
        tableNames.push_back(name);
        tableArgumentCounts.push_back(tableArguments(name, *tables.back()));
    }

    // The distinct types in use, in increasing order.
    std::set<int> used;
    for (int i = 0; i < force.getNumParticles(); i++) {
        int type;
        double weight;
        force.getParticleParameters(i, type, weight);
        used.insert(type);
    }
    types.assign(used.begin(), used.end());
    for (int i = 0; i < (int) types.size(); i++)
        typeIndex[types[i]] = i;
    updateParticles(force);

    // Every function needed, each distinct expression once.
    int n = types.size();
    map<string, int> known;
    embeddingIndex.resize(n);
    densityIndex.resize(n * n);
    pairIndex.assign(n * n, -1);
    for (int a = 0; a < n; a++) {
        string expression = force.getEmbeddingFunction(types[a]);
        if (expression.empty())
            throw OpenMMException("CustomDensityForce: particles of type " + typeName(types[a]) +
                                  " have no embedding function (set one with setEmbeddingFunction(expression, " +
                                  typeName(types[a]) + ") or for every type with type -1)");
        embeddingIndex[a] = addFunction(expression, "rho", "the embedding function of type " + typeName(types[a]), known);
    }
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            string pairName = "(" + typeName(types[a]) + ", " + typeName(types[b]) + ")";
            string expression = force.getDensityFunction(types[a], types[b]);
            if (expression.empty())
                throw OpenMMException("CustomDensityForce: no density function is defined for the type pair " + pairName +
                                      " (particles of type " + typeName(types[a]) + " and " + typeName(types[b]) +
                                      " are present; use setDensityFunction(expression, typeI, typeJ))");
            densityIndex[a * n + b] = addFunction(expression, "r", "the density function of types " + pairName, known);
            if (b < a)
                pairIndex[a * n + b] = pairIndex[b * n + a];  // symmetric
            else {
                expression = force.getPairFunction(types[a], types[b]);
                if (!expression.empty())
                    pairIndex[a * n + b] = addFunction(expression, "r", "the pair function of types " + pairName, known);
            }
        }
}

DensityModel::~DensityModel() {
}

void DensityModel::updateParticles(const CustomDensityForce& force) {
    particleTypeIndex.resize(force.getNumParticles());
    particleWeight.resize(force.getNumParticles());
    for (int i = 0; i < force.getNumParticles(); i++) {
        int type;
        force.getParticleParameters(i, type, particleWeight[i]);
        auto found = typeIndex.find(type);
        if (found == typeIndex.end())
            throw OpenMMException("CustomDensityForce: particle " + typeName(i) + " now has type " + typeName(type) +
                                  ", which no particle had when the Context was created; updateParametersInContext "
                                  "cannot add types (reinitialize the Context instead)");
        particleTypeIndex[i] = found->second;
    }
}

map<string, Lepton::CustomFunction*> DensityModel::createTablePlaceholders() const {
    map<string, Lepton::CustomFunction*> functions;
    for (int i = 0; i < (int) tables.size(); i++)
        functions[tableNames[i]] = new TablePlaceholder(tableNames[i], tableArgumentCounts[i]);
    return functions;
}

int DensityModel::addFunction(const string& expression, const string& variable, const string& description,
                              map<string, int>& known) {
    string key = variable + ":" + expression;
    auto found = known.find(key);
    if (found != known.end())
        return found->second;
    DensityFunction function;
    function.description = description;
    vector<string> allowed = (variable == "rho" ? vector<string>{"rho", "m"} : vector<string>{"r"});
    build(function, expression, variable, allowed);
    functions.push_back(function);
    known[key] = functions.size() - 1;
    return functions.size() - 1;
}

void DensityModel::build(DensityFunction& function, const string& expression, const string& variable,
                         const vector<string>& allowed) {
    const string where = function.description + " '" + shortened(expression) + "'";
    function.expression = expression;
    function.variable = variable;
    function.defined = true;
    checkNesting(expression, where);
    map<string, Lepton::CustomFunction*> table = createTablePlaceholders();
    FunctionTableOwner owner{table};
    for (const string& name : SmoothingKernel::names())
        table[name] = new KernelPlaceholder(name);
    try {
        Lepton::ParsedExpression parsed = Lepton::Parser::parse(expression, table);
        std::set<string> used;
        collectVariables(parsed.getRootNode(), used);
        for (const string& name : used) {
            bool ok = false;
            for (const string& a : allowed)
                ok |= (a == name);
            for (const string& p : parameterNames)
                ok |= (p == name);
            if (!ok) {
                std::stringstream message;
                message << "CustomDensityForce: unknown variable '" << name << "'";
                int position = findIdentifier(expression, name);
                if (position >= 0)
                    message << " at position " << position;
                message << " in " << where << " (it may use ";
                for (int i = 0; i < (int) allowed.size(); i++)
                    message << (i > 0 ? ", " : "") << allowed[i];
                message << " and the force's global parameters)";
                throw OpenMMException(message.str());
            }
        }
        std::set<string> variables(allowed.begin(), allowed.end());
        Lepton::ParsedExpression expanded(expandKernels(parsed.getRootNode(), variables, where, function.supportChecks));
        function.value = checkedOptimize(expanded, where);
        std::set<string> remaining;
        collectVariables(function.value.getRootNode(), remaining);
        for (const string& p : parameterNames)
            if (remaining.count(p) > 0)
                function.parameters.push_back(p);
        function.derivative = checkedOptimize(function.value.differentiate(variable), "the derivative of " + where);
        for (const string& name : derivativeNames) {
            bool depends = remaining.count(name) > 0;
            function.dependsOnDerivativeParameter.push_back(depends);
            if (depends)
                function.parameterDerivatives.push_back(
                    checkedOptimize(function.value.differentiate(name), "the derivative by " + name + " of " + where));
            else
                function.parameterDerivatives.push_back(Lepton::Parser::parse("0"));
        }
    }
    catch (const Lepton::Exception& e) {
        throw OpenMMException("CustomDensityForce: error in " + where + ": " + e.what());
    }
}

void DensityModel::checkParameters(const vector<double>& values) const {
    map<string, double> variables;
    for (int i = 0; i < (int) parameterNames.size(); i++)
        variables[parameterNames[i]] = values[i];
    for (const DensityFunction& function : functions)
        for (const SupportCheck& check : function.supportChecks) {
            double h = check.h.evaluate(variables);
            if (!(h > 0 && std::isfinite(h)))
                throw OpenMMException("CustomDensityForce: in " + check.where + ": " + check.kernel +
                                      "(r, h): the support radius h must be positive and finite, got h = " + numberText(h));
        }
}
