/* Compiling the model's expressions with Lepton for host-side evaluation. */

#include "internal/DensityExpressions.h"
#include "internal/GuardedTableFunction.h"
#include "internal/PiecewiseCubicFunction.h"
#include "lepton/Operation.h"
#include "lepton/ParsedExpression.h"

using namespace DensityPlugin;
using std::map;
using std::string;
using std::vector;

namespace {

/** Lepton's view of a PiecewiseCubicFunction (which must outlive it, as counts must); a value
 * outside its watched range is counted in counts (if not NULL). */
class PiecewiseCubicLeptonFunction : public Lepton::CustomFunction {
public:
    PiecewiseCubicLeptonFunction(const PiecewiseCubicFunction& function, TableRangeCounts* counts)
        : function(function), counts(counts) {
    }
    int getNumArguments() const override {
        return 1;
    }
    double evaluate(const double* arguments) const override {
        if (counts != NULL)
            counts->record(function, arguments[0]);
        double derivative;
        return function.evaluate(arguments[0], derivative);
    }
    double evaluateDerivative(const double* arguments, const int* order) const override {
        double derivative;
        double value = function.evaluate(arguments[0], derivative);
        if (order[0] == 0)
            return value;
        if (order[0] == 1)
            return derivative;
        if (order[0] == 2)
            return function.evaluateSecondDerivative(arguments[0]);
        return 0.0;
    }
    Lepton::CustomFunction* clone() const override {
        return new PiecewiseCubicLeptonFunction(function, counts);
    }
private:
    const PiecewiseCubicFunction& function;
    TableRangeCounts* counts;
};

/** The number of values along each argument of a discrete table (empty for other tables). */
vector<int> discreteTableSizes(const OpenMM::TabulatedFunction& table) {
    vector<double> values;
    if (const OpenMM::Discrete1DFunction* d = dynamic_cast<const OpenMM::Discrete1DFunction*>(&table)) {
        d->getFunctionParameters(values);
        return {(int) values.size()};
    }
    int x, y, z;
    if (const OpenMM::Discrete2DFunction* d = dynamic_cast<const OpenMM::Discrete2DFunction*>(&table)) {
        d->getFunctionParameters(x, y, values);
        return {x, y};
    }
    if (const OpenMM::Discrete3DFunction* d = dynamic_cast<const OpenMM::Discrete3DFunction*>(&table)) {
        d->getFunctionParameters(x, y, z, values);
        return {x, y, z};
    }
    return {};
}

/** The evaluators of the model's tables, by name; deletes them when it goes (Lepton clones what it keeps). */
struct TableEvaluators {
    map<string, Lepton::CustomFunction*> byName;
    TableEvaluators(const DensityModel& model, TableEvaluatorMaker makeTableEvaluator, TableRangeCounts* rangeCounts) {
        for (int i = 0; i < model.getNumTables(); i++) {
            const OpenMM::TabulatedFunction& table = model.getTable(i);
            const PiecewiseCubicFunction* cubic = dynamic_cast<const PiecewiseCubicFunction*>(&table);
            // Guarded: an exception (a Discrete1DFunction indexed past its end) must not leave
            // Lepton's code or a worker thread; it is recorded, naming the table.
            Lepton::CustomFunction* evaluator = cubic != NULL ? new PiecewiseCubicLeptonFunction(*cubic, rangeCounts)
                                                                   : makeTableEvaluator(table);
            byName[model.getTableName(i)] = new GuardedTableFunction(model.getTableName(i), evaluator, discreteTableSizes(table));
        }
    }
    ~TableEvaluators() {
        for (auto& entry : byName)
            delete entry.second;
    }
    /** The tree with every table call made through its evaluator (the model's call placeholders). */
    Lepton::ExpressionTreeNode evaluable(const Lepton::ExpressionTreeNode& node) const {
        vector<Lepton::ExpressionTreeNode> children;
        for (const Lepton::ExpressionTreeNode& child : node.getChildren())
            children.push_back(evaluable(child));
        const Lepton::Operation& op = node.getOperation();
        if (op.getId() == Lepton::Operation::CUSTOM) {
            auto found = byName.find(op.getName());
            if (found != byName.end()) {
                const std::vector<int>& order = dynamic_cast<const Lepton::Operation::Custom&>(op).getDerivOrder();
                return Lepton::ExpressionTreeNode(new Lepton::Operation::Custom(op.getName(), found->second->clone(), order), children);
            }
        }
        return Lepton::ExpressionTreeNode(op.clone(), children);
    }
    Lepton::CompiledExpression compile(const Lepton::ParsedExpression& expression) const {
        if (byName.empty())
            return expression.createCompiledExpression();
        return Lepton::ParsedExpression(evaluable(expression.getRootNode())).createCompiledExpression();
    }
};

} // namespace

DensityExpressions::DensityExpressions(std::shared_ptr<DensityModel> model, TableEvaluatorMaker makeTableEvaluator,
                                       TableRangeCounts* rangeCounts)
    : model(model) {
    TableEvaluators tables(*model, makeTableEvaluator, rangeCounts);
    parameterValues = model->getParameterDefaults();
    functions.resize(model->getNumFunctions());
    for (int i = 0; i < model->getNumFunctions(); i++) {
        const DensityFunction& source = model->getFunction(i);
        Function& function = functions[i];
        function.value = tables.compile(source.value);
        function.derivative = tables.compile(source.derivative);
        function.dependsOnParameter = source.dependsOnDerivativeParameter;
        for (size_t k = 0; k < source.parameterDerivatives.size(); k++)
            function.parameterDerivatives.push_back(source.dependsOnDerivativeParameter[k]
                                                        ? tables.compile(source.parameterDerivatives[k])
                                                        : Lepton::CompiledExpression());
    }
    bindVariables();
}

DensityExpressions::DensityExpressions(const DensityExpressions& other)
    : model(other.model), parameterValues(other.parameterValues), functions(other.functions) {
    bindVariables();
}

DensityExpressions::~DensityExpressions() {
}

void DensityExpressions::bindVariables() {
    map<string, double*> locations;
    locations["r"] = &r;
    locations["rho"] = &rho;
    locations["m"] = &m;
    const vector<string>& names = model->getParameterNames();
    for (int i = 0; i < (int) names.size(); i++)
        locations[names[i]] = &parameterValues[i];
    for (Function& function : functions) {
        function.value.setVariableLocations(locations);
        function.derivative.setVariableLocations(locations);
        for (size_t k = 0; k < function.parameterDerivatives.size(); k++)
            if (function.dependsOnParameter[k])
                function.parameterDerivatives[k].setVariableLocations(locations);
    }
}

double DensityExpressions::embedding(int t, double rhoValue, double mValue, double& dFdrho) {
    rho = rhoValue;
    m = mValue;
    Function& f = functions[model->getEmbeddingIndex(t)];
    dFdrho = f.derivative.evaluate();
    return f.value.evaluate();
}

double DensityExpressions::density(int a, int b, double rValue, double& dfdr) {
    r = rValue;
    Function& f = functions[model->getDensityIndex(a, b)];
    dfdr = f.derivative.evaluate();
    return f.value.evaluate();
}

double DensityExpressions::pair(int a, int b, double rValue, double& dphidr) {
    r = rValue;
    Function& f = functions[model->getPairIndex(a, b)];
    dphidr = f.derivative.evaluate();
    return f.value.evaluate();
}

void DensityExpressions::addEmbeddingParameterDerivatives(int t, double rhoValue, double mValue, double scale, double* out) {
    rho = rhoValue;
    m = mValue;
    Function& f = functions[model->getEmbeddingIndex(t)];
    for (size_t k = 0; k < f.parameterDerivatives.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += scale * f.parameterDerivatives[k].evaluate();
}

void DensityExpressions::addDensityParameterDerivatives(int a, int b, double rValue, double scale, double* out) {
    r = rValue;
    Function& f = functions[model->getDensityIndex(a, b)];
    for (size_t k = 0; k < f.parameterDerivatives.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += scale * f.parameterDerivatives[k].evaluate();
}

void DensityExpressions::addPairParameterDerivatives(int a, int b, double rValue, double* out) {
    r = rValue;
    Function& f = functions[model->getPairIndex(a, b)];
    for (size_t k = 0; k < f.parameterDerivatives.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += f.parameterDerivatives[k].evaluate();
}
