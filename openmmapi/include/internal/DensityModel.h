#ifndef OPENMM_DENSITY_MODEL_H_
#define OPENMM_DENSITY_MODEL_H_

/* The platform-neutral model of a CustomDensityForce: what every platform's kernel consumes.
 * Expressions are parsed, checked, expanded (built-in kernels become plain Lepton operations)
 * and differentiated here once; tables are plain data.  No evaluation state lives here. */

#include "CustomDensityForce.h"
#include "lepton/CustomFunction.h"
#include "lepton/ParsedExpression.h"
#include "openmm/TabulatedFunction.h"
#include "windowsExportDensity.h"
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

/** A built-in kernel's support radius h that depends only on global parameters: it must be
 * positive and finite, which DensityModel::checkParameters() tests for given values. */
struct SupportCheck {
    std::string kernel;             // e.g. "lucy2d"
    std::string where;              // "the density function of types (0, 1) 'lucy2d(r,h)'"
    Lepton::ParsedExpression h;     // in global parameters only
};

/** One of F_t, f_ab, phi_ab. */
struct DensityFunction {
    bool defined = false;           // phi_ab may be undefined (then zero)
    std::string expression;         // the user's text, for messages
    std::string description;        // "the density function of types (0, 1)" (the first user)
    std::string variable;           // "rho" for F (which also sees "m"), "r" for f and phi
    /** Optimized; the built-in kernels (lucy2d ...) are expanded into plain Lepton operations
     * (select, step, +, *, ^ ...), so the only custom-function calls left are the force's
     * tabulated functions, by name (a LammpsSplineFunction is a PiecewiseCubicFunction). */
    Lepton::ParsedExpression value;
    Lepton::ParsedExpression derivative;  // d value / d variable, optimized
    std::vector<std::string> parameters;  // global parameters the value uses (from the tree)
    /** One per DensityModel::getDerivativeNames() entry (the constant 0 where value does not
     * depend on it), optimized. */
    std::vector<Lepton::ParsedExpression> parameterDerivatives;
    std::vector<bool> dependsOnDerivativeParameter;  // per derivative name: uses it
    std::vector<SupportCheck> supportChecks;
};

/**
 * The force's functions for the particle types present, indexed by compact type indices
 * 0..getNumTypes()-1 (the distinct types carried by the particles, in increasing order), its
 * particles, parameters and tables.  Construction validates everything that can be checked
 * without positions and throws an OpenMMException naming the function, the type(s) and the
 * problem: unknown variables, expressions that fold to NaN or infinity (which would make
 * Lepton's optimizer loop), expressions nested too deeply (which would overflow the stack of
 * Lepton's recursive parser), a non-positive literal h of a built-in kernel, missing functions.
 *
 * Types whose settings give the same expression share one DensityFunction (parsed and
 * differentiated once): getFunction(getDensityIndex(a, b)) is getDensity(a, b).
 *
 * A model is immutable but for updateParticles() and not copyable (its trees refer to its
 * tables); share it through std::shared_ptr<const DensityModel>.
 */
class OPENMM_EXPORT_DENSITY DensityModel {
public:
    explicit DensityModel(const CustomDensityForce& force);
    ~DensityModel();
    DensityModel(const DensityModel&) = delete;
    DensityModel& operator=(const DensityModel&) = delete;

    /** The most deeply nested parentheses an expression may have. */
    static const int MaxNesting = 200;
    /** The most operators (+ - * / ^ and commas) an expression may have. */
    static const int MaxOperators = 10000;

    int getNumTypes() const {
        return types.size();
    }
    /** The user's type of a compact index. */
    int getType(int index) const {
        return types[index];
    }
    /** The compact type index of every particle. */
    const std::vector<int>& getParticleTypeIndices() const {
        return particleTypeIndex;
    }
    /** The density weight m of every particle. */
    const std::vector<double>& getParticleWeights() const {
        return particleWeight;
    }
    /** Refresh particle types and weights from the force (types must keep their functions). */
    void updateParticles(const CustomDensityForce& force);

    /** Names of the global parameters, in the force's order. */
    const std::vector<std::string>& getParameterNames() const {
        return parameterNames;
    }
    /** Default values of the global parameters, in the force's order. */
    const std::vector<double>& getParameterDefaults() const {
        return parameterDefaults;
    }
    /** Names of the parameters whose energy derivatives are requested. */
    const std::vector<std::string>& getDerivativeNames() const {
        return derivativeNames;
    }
    /**
     * Throw an OpenMMException if, for these values of the global parameters (the force's
     * order), the support radius h of a built-in kernel is not positive and finite.
     * Kernels call it whenever parameters change.
     */
    void checkParameters(const std::vector<double>& values) const;

    const DensityFunction& getEmbedding(int t) const {
        return functions[embeddingIndex[t]];
    }
    /** f_ab: the contribution of a type-b particle to the density at a type-a particle (not symmetric). */
    const DensityFunction& getDensity(int a, int b) const {
        return functions[densityIndex[a * types.size() + b]];
    }
    /** phi_ab (symmetric); getPair(a, b).defined is false where it is zero. */
    const DensityFunction& getPair(int a, int b) const {
        int index = pairIndex[a * types.size() + b];
        return index < 0 ? undefined : functions[index];
    }
    /** The distinct functions, and which of them each type (pair) uses (-1: no pair function). */
    int getNumFunctions() const {
        return functions.size();
    }
    const DensityFunction& getFunction(int index) const {
        return functions[index];
    }
    int getEmbeddingIndex(int t) const {
        return embeddingIndex[t];
    }
    int getDensityIndex(int a, int b) const {
        return densityIndex[a * types.size() + b];
    }
    int getPairIndex(int a, int b) const {
        return pairIndex[a * types.size() + b];
    }

    /** The force's tabulated functions, in its order, as plain data: copies of OpenMM's six
     * classes, and a PiecewiseCubicFunction in place of each LammpsSplineFunction.  The trees
     * call a table by its name through a placeholder that is never evaluated: a platform
     * replaces each call with its own evaluator (DensityExpressions does for host kernels). */
    int getNumTables() const {
        return tables.size();
    }
    const std::string& getTableName(int i) const {
        return tableNames[i];
    }
    const OpenMM::TabulatedFunction& getTable(int i) const {
        return *tables[i];
    }
    /** The number of arguments of table i (1, 2 or 3). */
    int getTableArguments(int i) const {
        return tableArgumentCounts[i];
    }

    CustomDensityForce::NonbondedMethod getNonbondedMethod() const {
        return method;
    }
    double getCutoff() const {
        return cutoff;
    }
    bool getIncludeSelfDensity() const {
        return includeSelf;
    }

private:
    int addFunction(const std::string& expression, const std::string& variable, const std::string& description,
                    std::map<std::string, int>& known);
    void build(DensityFunction& function, const std::string& expression, const std::string& variable,
               const std::vector<std::string>& allowed);
    /** The placeholders the trees call the tables through, by name; the caller owns them. */
    std::map<std::string, Lepton::CustomFunction*> createTablePlaceholders() const;

    std::vector<int> types;
    std::map<int, int> typeIndex;
    std::vector<int> particleTypeIndex;
    std::vector<double> particleWeight;
    std::vector<std::string> parameterNames, derivativeNames;
    std::vector<double> parameterDefaults;
    std::vector<std::unique_ptr<OpenMM::TabulatedFunction> > tables;
    std::vector<std::string> tableNames;
    std::vector<int> tableArgumentCounts;
    std::vector<DensityFunction> functions;
    std::vector<int> embeddingIndex, densityIndex, pairIndex;
    DensityFunction undefined;
    CustomDensityForce::NonbondedMethod method;
    double cutoff;
    bool includeSelf;
};

} // namespace DensityPlugin

#endif
