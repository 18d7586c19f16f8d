/* CustomDensityForce: the user-facing definition of the force (settings only; the
 * computation lives in CustomDensityForceImpl and the platform kernels). */

#include "CustomDensityForce.h"
#include "internal/CustomDensityForceImpl.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/AssertionUtilities.h"
#include <cmath>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::make_pair;
using std::map;
using std::string;
using std::stringstream;
using std::swap;
using std::vector;

namespace {

void checkType(int type, const char* what) {
    if (type < -1) {
        stringstream message;
        message << "CustomDensityForce: " << what << ": type " << type << " is invalid (types are >= 0, or -1 for every type)";
        throw OpenMMException(message.str());
    }
}

template <class T>
void checkIndex(int index, const vector<T>& list, const char* what) {
    if (index < 0 || index >= (int) list.size()) {
        stringstream message;
        message << "CustomDensityForce: " << what << " index " << index << " out of range (0.." << (int) list.size() - 1 << ")";
        throw OpenMMException(message.str());
    }
}

// Lookup with wildcards: the most specific setting wins.
string lookupOrdered(const map<std::pair<int, int>, string>& table, int typeI, int typeJ) {
    const std::pair<int, int> keys[] = {make_pair(typeI, typeJ), make_pair(typeI, -1), make_pair(-1, typeJ), make_pair(-1, -1)};
    for (const auto& key : keys) {
        auto found = table.find(key);
        if (found != table.end())
            return found->second;
    }
    return "";
}

std::pair<int, int> symmetricKey(int typeI, int typeJ) {
    // -1 (any) sorts last so that (a, -1) and (-1, a) are the same setting.
    if (typeI == -1 || (typeJ != -1 && typeJ < typeI))
        swap(typeI, typeJ);
    return make_pair(typeI, typeJ);
}

} // namespace

CustomDensityForce::CustomDensityForce() : method(NoCutoff), cutoff(1.0), includeSelf(true) {
}

CustomDensityForce::~CustomDensityForce() {
    for (FunctionInfo& info : functions)
        delete info.function;
}

void CustomDensityForce::setEmbeddingFunction(const string& expression, int type) {
    checkType(type, "setEmbeddingFunction");
    embeddingFunctions[type] = expression;
}

string CustomDensityForce::getEmbeddingFunction(int type) const {
    checkType(type, "getEmbeddingFunction");
    auto found = embeddingFunctions.find(type);
    if (found == embeddingFunctions.end())
        found = embeddingFunctions.find(-1);
    return found == embeddingFunctions.end() ? "" : found->second;
}

void CustomDensityForce::setDensityFunction(const string& expression, int typeI, int typeJ) {
    checkType(typeI, "setDensityFunction");
    checkType(typeJ, "setDensityFunction");
    densityFunctions[make_pair(typeI, typeJ)] = expression;
}

string CustomDensityForce::getDensityFunction(int typeI, int typeJ) const {
    checkType(typeI, "getDensityFunction");
    checkType(typeJ, "getDensityFunction");
    return lookupOrdered(densityFunctions, typeI, typeJ);
}

void CustomDensityForce::setPairFunction(const string& expression, int typeI, int typeJ) {
    checkType(typeI, "setPairFunction");
    checkType(typeJ, "setPairFunction");
    pairFunctions[symmetricKey(typeI, typeJ)] = expression;
}

string CustomDensityForce::getPairFunction(int typeI, int typeJ) const {
    checkType(typeI, "getPairFunction");
    checkType(typeJ, "getPairFunction");
    std::pair<int, int> key = symmetricKey(typeI, typeJ);
    const std::pair<int, int> keys[] = {key, symmetricKey(typeI, -1), symmetricKey(typeJ, -1), make_pair(-1, -1)};
    for (const auto& k : keys) {
        auto found = pairFunctions.find(k);
        if (found != pairFunctions.end())
            return found->second;
    }
    return "";
}

vector<std::pair<int, string> > CustomDensityForce::getEmbeddingFunctionSettings() const {
    return vector<std::pair<int, string> >(embeddingFunctions.begin(), embeddingFunctions.end());
}

vector<std::pair<std::pair<int, int>, string> > CustomDensityForce::getDensityFunctionSettings() const {
    return vector<std::pair<std::pair<int, int>, string> >(densityFunctions.begin(), densityFunctions.end());
}

vector<std::pair<std::pair<int, int>, string> > CustomDensityForce::getPairFunctionSettings() const {
    return vector<std::pair<std::pair<int, int>, string> >(pairFunctions.begin(), pairFunctions.end());
}

int CustomDensityForce::addGlobalParameter(const string& name, double defaultValue) {
    for (const GlobalParameterInfo& info : globalParameters)
        if (info.name == name)
            throw OpenMMException("CustomDensityForce: global parameter '" + name + "' is already defined");
    globalParameters.push_back(GlobalParameterInfo{name, defaultValue});
    return globalParameters.size() - 1;
}

int CustomDensityForce::getNumGlobalParameters() const {
    return globalParameters.size();
}

const string& CustomDensityForce::getGlobalParameterName(int index) const {
    checkIndex(index, globalParameters, "global parameter");
    return globalParameters[index].name;
}

void CustomDensityForce::setGlobalParameterName(int index, const string& name) {
    checkIndex(index, globalParameters, "global parameter");
    globalParameters[index].name = name;
}

double CustomDensityForce::getGlobalParameterDefaultValue(int index) const {
    checkIndex(index, globalParameters, "global parameter");
    return globalParameters[index].defaultValue;
}

void CustomDensityForce::setGlobalParameterDefaultValue(int index, double defaultValue) {
    checkIndex(index, globalParameters, "global parameter");
    globalParameters[index].defaultValue = defaultValue;
}

void CustomDensityForce::addEnergyParameterDerivative(const string& name) {
    for (const string& existing : energyParameterDerivatives)
        if (existing == name)
            throw OpenMMException("CustomDensityForce: energy parameter derivative '" + name + "' is already requested");
    energyParameterDerivatives.push_back(name);
}

int CustomDensityForce::getNumEnergyParameterDerivatives() const {
    return energyParameterDerivatives.size();
}

const string& CustomDensityForce::getEnergyParameterDerivativeName(int index) const {
    checkIndex(index, energyParameterDerivatives, "energy parameter derivative");
    return energyParameterDerivatives[index];
}

int CustomDensityForce::addTabulatedFunction(const string& name, TabulatedFunction* function) {
    if (function == NULL)
        throw OpenMMException("CustomDensityForce: addTabulatedFunction('" + name + "') was given no function");
    for (const FunctionInfo& info : functions)
        if (info.name == name)
            throw OpenMMException("CustomDensityForce: tabulated function '" + name + "' is already defined");
    functions.push_back(FunctionInfo{name, function});
    return functions.size() - 1;
}

int CustomDensityForce::getNumTabulatedFunctions() const {
    return functions.size();
}

const TabulatedFunction& CustomDensityForce::getTabulatedFunction(int index) const {
    checkIndex(index, functions, "tabulated function");
    return *functions[index].function;
}

TabulatedFunction& CustomDensityForce::getTabulatedFunction(int index) {
    checkIndex(index, functions, "tabulated function");
    return *functions[index].function;
}

const string& CustomDensityForce::getTabulatedFunctionName(int index) const {
    checkIndex(index, functions, "tabulated function");
    return functions[index].name;
}

int CustomDensityForce::addParticle(int type, double m) {
    particles.push_back(ParticleInfo{0, 1.0});
    try {
        setParticleParameters(particles.size() - 1, type, m);
    }
    catch (...) {
        particles.pop_back();
        throw;
    }
    return particles.size() - 1;
}

int CustomDensityForce::getNumParticles() const {
    return particles.size();
}

void CustomDensityForce::getParticleParameters(int index, int& type, double& m) const {
    checkIndex(index, particles, "particle");
    type = particles[index].type;
    m = particles[index].m;
}

void CustomDensityForce::setParticleParameters(int index, int type, double m) {
    checkIndex(index, particles, "particle");
    if (type < 0) {
        stringstream message;
        message << "CustomDensityForce: particle " << index << " has type " << type << "; types must be >= 0";
        throw OpenMMException(message.str());
    }
    if (!std::isfinite(m)) {
        stringstream message;
        message << "CustomDensityForce: particle " << index << " has a weight m that is not finite";
        throw OpenMMException(message.str());
    }
    particles[index].type = type;
    particles[index].m = m;
}

CustomDensityForce::NonbondedMethod CustomDensityForce::getNonbondedMethod() const {
    return method;
}

void CustomDensityForce::setNonbondedMethod(NonbondedMethod method) {
    if (method != NoCutoff && method != CutoffNonPeriodic && method != CutoffPeriodic)
        throw OpenMMException("CustomDensityForce: setNonbondedMethod: unknown method");
    this->method = method;
}

double CustomDensityForce::getCutoffDistance() const {
    return cutoff;
}

void CustomDensityForce::setCutoffDistance(double distance) {
    if (!(distance > 0) || !std::isfinite(distance)) {
        stringstream message;
        message << "CustomDensityForce: the cutoff distance must be positive and finite (got " << distance << ")";
        throw OpenMMException(message.str());
    }
    cutoff = distance;
}

bool CustomDensityForce::getIncludeSelfDensity() const {
    return includeSelf;
}

void CustomDensityForce::setIncludeSelfDensity(bool include) {
    includeSelf = include;
}

vector<double> CustomDensityForce::getDensities(Context& context) const {
    return dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .getDensities(const_cast<CustomDensityForce*>(this)->getContextImpl(context));
}

vector<vector<double> > CustomDensityForce::getParticleVirials(Context& context) const {
    return dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .getParticleVirials(const_cast<CustomDensityForce*>(this)->getContextImpl(context));
}

vector<double> CustomDensityForce::getParticleEnergies(Context& context) const {
    return dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .getParticleEnergies(const_cast<CustomDensityForce*>(this)->getContextImpl(context));
}

std::map<std::string, std::string> CustomDensityForce::getKernelDiagnostics(Context& context) const {
    return dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .getKernelDiagnostics(const_cast<CustomDensityForce*>(this)->getContextImpl(context));
}

long long CustomDensityForce::getNumTableEvaluationsOutOfRange(Context& context) const {
    return dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .getNumTableEvaluationsOutOfRange();
}

void CustomDensityForce::resetTableEvaluationsOutOfRange(Context& context) const {
    dynamic_cast<CustomDensityForceImpl&>(const_cast<CustomDensityForce*>(this)->getImplInContext(context))
        .resetTableEvaluationsOutOfRange();
}

void CustomDensityForce::updateParametersInContext(Context& context) {
    dynamic_cast<CustomDensityForceImpl&>(getImplInContext(context)).updateParametersInContext(getContextImpl(context));
}

bool CustomDensityForce::usesPeriodicBoundaryConditions() const {
    return method == CutoffPeriodic;
}

ForceImpl* CustomDensityForce::createImpl() const {
    return new CustomDensityForceImpl(*this);
}
