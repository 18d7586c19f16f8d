#ifndef OPENMM_DENSITY_EXPRESSIONS_H_
#define OPENMM_DENSITY_EXPRESSIONS_H_

/* The model's functions compiled by Lepton, for kernels that evaluate expressions on the
 * host (Reference, CPU): one object per thread. */

#include "internal/DensityModel.h"
#include "internal/TableRangeCounts.h"
#include "lepton/CompiledExpression.h"
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Makes the Lepton function that evaluates one of OpenMM's tabulated functions (the caller
 * owns it).  The model holds tables as data; a platform that evaluates expressions on the
 * host supplies its evaluator (Reference and CPU: OpenMM's createReferenceTabulatedFunction,
 * from their own libraries).  PiecewiseCubicFunction tables need none: they are ours.
 */
typedef Lepton::CustomFunction* (*TableEvaluatorMaker)(const OpenMM::TabulatedFunction& table);

/**
 * Compiled F_t(rho, m), f_ab(r) and phi_ab(r) of a DensityModel with their derivatives,
 * indexed by compact type indices 0..numTypes-1.  Each distinct function of the model is
 * compiled once, every table call evaluated by makeTableEvaluator's function behind a
 * GuardedTableFunction (which never throws; see there).  Value evaluations of watched tables
 * (EAM embedding tables) outside their range are counted into the kernel's TableRangeCounts
 * if one is given.  Evaluation is not thread-safe; copy the object to get an independent one
 * per thread (copies share the model and the counts, which must outlive them).
 */
class OPENMM_EXPORT_DENSITY DensityExpressions {
public:
    DensityExpressions(std::shared_ptr<DensityModel> model, TableEvaluatorMaker makeTableEvaluator,
                       TableRangeCounts* rangeCounts = NULL);
    DensityExpressions(const DensityExpressions& other);
    DensityExpressions& operator=(const DensityExpressions& other) = delete;
    ~DensityExpressions();

    const DensityModel& getModel() const {
        return *model;
    }
    int getNumTypes() const {
        return model->getNumTypes();
    }
    /** The user's type for a compact type index. */
    int getType(int index) const {
        return model->getType(index);
    }
    /** The compact type index of every particle. */
    const std::vector<int>& getParticleTypeIndices() const {
        return model->getParticleTypeIndices();
    }
    /** The density weight m of every particle. */
    const std::vector<double>& getParticleWeights() const {
        return model->getParticleWeights();
    }
    /** Refresh the (shared) model's particle types and weights from the force. */
    void updateParticles(const CustomDensityForce& force) {
        model->updateParticles(force);
    }

    /** Names of the global parameters, in the force's order. */
    const std::vector<std::string>& getParameterNames() const {
        return model->getParameterNames();
    }
    void setParameter(int index, double value) {
        parameterValues[index] = value;
    }
    const std::vector<double>& getParameterValues() const {
        return parameterValues;
    }
    /** The global parameters' current values by name (as FourthDerivativeBound::setValues takes them). */
    std::map<std::string, double> getParameterValueMap() const {
        std::map<std::string, double> values;
        for (size_t k = 0; k < parameterValues.size(); k++)
            values[getParameterNames()[k]] = parameterValues[k];
        return values;
    }
    /** Names of the parameters whose energy derivatives are requested. */
    const std::vector<std::string>& getDerivativeNames() const {
        return model->getDerivativeNames();
    }
    int getNumDerivatives() const {
        return model->getDerivativeNames().size();
    }

    /** F_t(rho, m); dFdrho receives dF/drho. */
    double embedding(int t, double rho, double m, double& dFdrho);
    /** f_ab(r), the contribution of a type-b particle at a type-a particle; dfdr receives df/dr. */
    double density(int a, int b, double r, double& dfdr);
    /** Whether phi_ab is defined (otherwise it is zero). */
    bool hasPair(int a, int b) const {
        return model->getPairIndex(a, b) >= 0;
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
        Lepton::CompiledExpression value, derivative;
        std::vector<Lepton::CompiledExpression> parameterDerivatives;
        std::vector<bool> dependsOnParameter;
    };
    void bindVariables();

    std::shared_ptr<DensityModel> model;
    std::vector<double> parameterValues;
    double r = 0, rho = 0, m = 0;
    std::vector<Function> functions;  // one per distinct function of the model
};

} // namespace DensityPlugin

#endif
