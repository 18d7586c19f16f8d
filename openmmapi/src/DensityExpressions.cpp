/* Compiling the model's expressions with Lepton for host-side evaluation. */

#include "internal/DensityExpressions.h"

using namespace DensityPlugin;
using std::map;
using std::string;
using std::vector;

DensityExpressions::DensityExpressions(const CustomDensityForce& force)
    : DensityExpressions(std::make_shared<DensityModel>(force)) {
}

DensityExpressions::DensityExpressions(std::shared_ptr<DensityModel> model) : model(model) {
    parameterValues = model->getParameterDefaults();
    functions.resize(model->getNumFunctions());
    for (int i = 0; i < model->getNumFunctions(); i++) {
        const DensityFunction& source = model->getFunction(i);
        Function& function = functions[i];
        function.value = source.value.createCompiledExpression();
        function.derivative = source.derivative.createCompiledExpression();
        function.dependsOnParameter = source.dependsOnDerivativeParameter;
        for (size_t k = 0; k < source.parameterDerivatives.size(); k++)
            function.parameterDerivatives.push_back(source.dependsOnDerivativeParameter[k]
                                                        ? source.parameterDerivatives[k].createCompiledExpression()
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
