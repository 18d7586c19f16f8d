/* Parsing, checking, differentiating and compiling the force's expressions with Lepton. */

#include "internal/DensityExpressions.h"
#include "internal/GuardedTableFunction.h"
#include "internal/KernelFunctions.h"
#include "LammpsSplineFunction.h"
#include "lepton/Exception.h"
#include "lepton/ParsedExpression.h"
#include "lepton/Parser.h"
#include "openmm/OpenMMException.h"
#include "ReferenceTabulatedFunction.h"
#include <cctype>
#include <set>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::map;
using std::string;
using std::stringstream;
using std::vector;

namespace {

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

string typeName(int type) {
    stringstream s;
    s << type;
    return s.str();
}

} // namespace

DensityExpressions::DensityExpressions(const CustomDensityForce& force) {
    for (int i = 0; i < force.getNumGlobalParameters(); i++)
        parameterNames.push_back(force.getGlobalParameterName(i));
    parameterValues.resize(parameterNames.size());
    for (int i = 0; i < force.getNumGlobalParameters(); i++)
        parameterValues[i] = force.getGlobalParameterDefaultValue(i);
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
    for (const string& name : parameterNames)
        if (name == "r" || name == "rho" || name == "m")
            throw OpenMMException("CustomDensityForce: a global parameter may not be called '" + name +
                                  "' (the name of a variable of the force's expressions)");
    tables = std::make_shared<vector<std::unique_ptr<TabulatedFunction> > >();
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        tables->emplace_back(force.getTabulatedFunction(i).Copy());
        tableNames.push_back(force.getTabulatedFunctionName(i));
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

    // Parse and compile every function needed.
    vector<string> embeddingVariables = {"rho", "m"};
    vector<string> pairVariables = {"r"};
    int n = types.size();
    embeddings.resize(n);
    densities.resize(n * n);
    pairs.resize(n * n);
    for (int a = 0; a < n; a++) {
        string expression = force.getEmbeddingFunction(types[a]);
        if (expression.empty())
            throw OpenMMException("CustomDensityForce: particles of type " + typeName(types[a]) +
                                  " have no embedding function (set one with setEmbeddingFunction(expression, " +
                                  typeName(types[a]) + ") or for every type with type -1)");
        compile(embeddings[a], expression, "rho", embeddingVariables, "the embedding function of type " + typeName(types[a]));
    }
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            string pairName = "(" + typeName(types[a]) + ", " + typeName(types[b]) + ")";
            string expression = force.getDensityFunction(types[a], types[b]);
            if (expression.empty())
                throw OpenMMException("CustomDensityForce: no density function is defined for the type pair " + pairName +
                                      " (particles of type " + typeName(types[a]) + " and " + typeName(types[b]) +
                                      " are present; use setDensityFunction(expression, typeI, typeJ))");
            compile(densities[a * n + b], expression, "r", pairVariables, "the density function of types " + pairName);
            expression = force.getPairFunction(types[a], types[b]);
            if (!expression.empty())
                compile(pairs[a * n + b], expression, "r", pairVariables, "the pair function of types " + pairName);
        }
    bindVariables();
}

DensityExpressions::DensityExpressions(const DensityExpressions& other)
    : types(other.types), typeIndex(other.typeIndex), particleTypeIndex(other.particleTypeIndex),
      particleWeight(other.particleWeight), parameterNames(other.parameterNames), derivativeNames(other.derivativeNames),
      parameterValues(other.parameterValues), embeddings(other.embeddings), densities(other.densities),
      pairs(other.pairs), tables(other.tables), tableNames(other.tableNames) {
    bindVariables();
}

DensityExpressions::~DensityExpressions() {
}

void DensityExpressions::updateParticles(const CustomDensityForce& force) {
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

map<string, Lepton::CustomFunction*> DensityExpressions::makeFunctionTable() const {
    map<string, Lepton::CustomFunction*> table = createKernelFunctions();
    for (int i = 0; i < (int) tables->size(); i++) {
        if (table.find(tableNames[i]) != table.end()) {
            for (auto& entry : table)
                delete entry.second;
            throw OpenMMException("CustomDensityForce: the tabulated function '" + tableNames[i] +
                                  "' has the name of a built-in kernel");
        }
        // LAMMPS-exact EAM tables have their own Lepton function; everything else OpenMM's.
        const TabulatedFunction& function = *(*tables)[i];
        Lepton::CustomFunction* lepton = (dynamic_cast<const LammpsSplineFunction*>(&function) != NULL
                                              ? createLammpsSplineLeptonFunction(function)
                                              : createReferenceTabulatedFunction(function));
        table[tableNames[i]] = new GuardedTableFunction(tableNames[i], lepton);
    }
    return table;
}

namespace {
// Deletes the Lepton functions of a table when it goes out of scope (Lepton clones them).
struct FunctionTableOwner {
    map<string, Lepton::CustomFunction*>& table;
    ~FunctionTableOwner() {
        for (auto& entry : table)
            delete entry.second;
    }
};
}

void DensityExpressions::compile(Function& function, const string& expression, const string& variable,
                                 const vector<string>& allowed, const string& description) {
    map<string, Lepton::CustomFunction*> table = makeFunctionTable();
    FunctionTableOwner owner{table};
    function.expression = expression;
    function.defined = true;
    try {
        Lepton::ParsedExpression parsed = Lepton::Parser::parse(expression, table).optimize();
        function.value = parsed.createCompiledExpression();
        const std::set<string>& used = function.value.getVariables();
        for (const string& name : used) {
            bool known = false;
            for (const string& a : allowed)
                known |= (a == name);
            for (const string& p : parameterNames)
                known |= (p == name);
            if (!known) {
                stringstream message;
                message << "CustomDensityForce: unknown variable '" << name << "'";
                int position = findIdentifier(expression, name);
                if (position >= 0)
                    message << " at position " << position;
                message << " in " << description << " '" << expression << "' (it may use ";
                for (int i = 0; i < (int) allowed.size(); i++)
                    message << (i > 0 ? ", " : "") << allowed[i];
                message << " and the force's global parameters)";
                throw OpenMMException(message.str());
            }
        }
        function.derivative = parsed.differentiate(variable).optimize().createCompiledExpression();
        function.parameterDerivatives.clear();
        function.dependsOnParameter.clear();
        for (const string& name : derivativeNames) {
            bool depends = used.find(name) != used.end();
            function.dependsOnParameter.push_back(depends);
            if (depends)
                function.parameterDerivatives.push_back(parsed.differentiate(name).optimize().createCompiledExpression());
            else
                function.parameterDerivatives.push_back(Lepton::CompiledExpression());
        }
    }
    catch (const Lepton::Exception& e) {
        throw OpenMMException("CustomDensityForce: error in " + description + " '" + expression + "': " + e.what());
    }
}

void DensityExpressions::bindVariables() {
    map<string, double*> locations;
    locations["r"] = &r;
    locations["rho"] = &rho;
    locations["m"] = &m;
    for (int i = 0; i < (int) parameterNames.size(); i++)
        locations[parameterNames[i]] = &parameterValues[i];
    for (vector<Function>* list : {&embeddings, &densities, &pairs})
        for (Function& function : *list) {
            if (!function.defined)
                continue;
            function.value.setVariableLocations(locations);
            function.derivative.setVariableLocations(locations);
            for (Lepton::CompiledExpression& e : function.parameterDerivatives)
                e.setVariableLocations(locations);
        }
}

double DensityExpressions::embedding(int t, double rhoValue, double mValue, double& dFdrho) {
    rho = rhoValue;
    m = mValue;
    Function& f = embeddings[t];
    dFdrho = f.derivative.evaluate();
    return f.value.evaluate();
}

double DensityExpressions::density(int a, int b, double rValue, double& dfdr) {
    r = rValue;
    Function& f = densities[a * types.size() + b];
    dfdr = f.derivative.evaluate();
    return f.value.evaluate();
}

double DensityExpressions::pair(int a, int b, double rValue, double& dphidr) {
    r = rValue;
    Function& f = pairs[a * types.size() + b];
    dphidr = f.derivative.evaluate();
    return f.value.evaluate();
}

void DensityExpressions::addEmbeddingParameterDerivatives(int t, double rhoValue, double mValue, double scale, double* out) {
    rho = rhoValue;
    m = mValue;
    Function& f = embeddings[t];
    for (int k = 0; k < (int) derivativeNames.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += scale * f.parameterDerivatives[k].evaluate();
}

void DensityExpressions::addDensityParameterDerivatives(int a, int b, double rValue, double scale, double* out) {
    r = rValue;
    Function& f = densities[a * types.size() + b];
    for (int k = 0; k < (int) derivativeNames.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += scale * f.parameterDerivatives[k].evaluate();
}

void DensityExpressions::addPairParameterDerivatives(int a, int b, double rValue, double* out) {
    r = rValue;
    Function& f = pairs[a * types.size() + b];
    for (int k = 0; k < (int) derivativeNames.size(); k++)
        if (f.dependsOnParameter[k])
            out[k] += f.parameterDerivatives[k].evaluate();
}
