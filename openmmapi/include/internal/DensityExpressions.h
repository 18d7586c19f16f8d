#ifndef OPENMM_DENSITY_EXPRESSIONS_H_
#define OPENMM_DENSITY_EXPRESSIONS_H_

/* The force's three functions, parsed, checked, differentiated and compiled by Lepton for
 * the particle types actually present.  Shared by every platform. */

#include "CustomDensityForce.h"
#include "lepton/CompiledExpression.h"
#include "lepton/CustomFunction.h"
#include "openmm/TabulatedFunction.h"
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Compiled F_t(rho, m), f_ab(r) and phi_ab(r) with their derivatives, indexed by compact
 * type indices 0..numTypes-1 (the distinct types carried by the particles, in increasing
 * order).  Evaluation is not thread-safe; copy the object to get an independent one per
 * thread.  Errors in the expressions throw an OpenMMException naming the function, the
 * type(s) and the problem.
 */
class OPENMM_EXPORT_DENSITY DensityExpressions {
public:
    DensityExpressions(const CustomDensityForce& force);
    DensityExpressions(const DensityExpressions& other);
    DensityExpressions& operator=(const DensityExpressions& other) = delete;
    ~DensityExpressions();

    int getNumTypes() const {
        return types.size();
    }
    /** The user's type for a compact type index. */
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
    void setParameter(int index, double value) {
        parameterValues[index] = value;
    }
    /** Names of the parameters whose energy derivatives are requested. */
    const std::vector<std::string>& getDerivativeNames() const {
        return derivativeNames;
    }
    int getNumDerivatives() const {
        return derivativeNames.size();
    }

    /** F_t(rho, m); dFdrho receives dF/drho. */
    double embedding(int t, double rho, double m, double& dFdrho);
    /** f_ab(r), the contribution of a type-b particle at a type-a particle; dfdr receives df/dr. */
    double density(int a, int b, double r, double& dfdr);
    /** Whether phi_ab is defined (otherwise it is zero). */
    bool hasPair(int a, int b) const {
        return pairs[a * types.size() + b].defined;
    }
    /** phi_ab(r); dphidr receives dphi/dr. */
    double pair(int a, int b, double r, double& dphidr);
    /** Add dF_t/dp_k to out[k] for each derivative parameter k. */
    void addEmbeddingParameterDerivatives(int t, double rho, double m, double scale, double* out);
    /** Add scale * df_ab/dp_k (r) to out[k]. */
    void addDensityParameterDerivatives(int a, int b, double r, double scale, double* out);
    /** Add dphi_ab/dp_k (r) to out[k]. */
    void addPairParameterDerivatives(int a, int b, double r, double* out);

private:
    struct Function {
        bool defined = false;
        std::string expression;
        Lepton::CompiledExpression value, derivative;
        std::vector<Lepton::CompiledExpression> parameterDerivatives;
        std::vector<bool> dependsOnParameter;
    };
    void compile(Function& function, const std::string& expression, const std::string& variable,
                 const std::vector<std::string>& allowed, const std::string& description);
    void bindVariables();
    std::map<std::string, Lepton::CustomFunction*> makeFunctionTable() const;

    std::vector<int> types;
    std::map<int, int> typeIndex;
    std::vector<int> particleTypeIndex;
    std::vector<double> particleWeight;
    std::vector<std::string> parameterNames, derivativeNames;
    std::vector<double> parameterValues;
    double r = 0, rho = 0, m = 0;
    std::vector<Function> embeddings, densities, pairs;
    // Copies of the force's tabulated functions, shared with copies of this object
    // (Lepton's wrappers refer to them).
    std::shared_ptr<std::vector<std::unique_ptr<OpenMM::TabulatedFunction> > > tables;
    std::vector<std::string> tableNames;
};

} // namespace DensityPlugin

#endif
