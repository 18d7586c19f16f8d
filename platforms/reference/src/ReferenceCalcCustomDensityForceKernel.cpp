/* The reference CustomDensityForce kernel: cell list, pass 1 (densities), pass 2 (forces). */

#include "ReferenceCalcCustomDensityForceKernel.h"
#include "internal/DensityPhysics.h"
#include "internal/ExpressionErrors.h"
#include "openmm/OpenMMException.h"
#include "ReferencePlatform.h"
#include "ReferenceTabulatedFunction.h"
#include <cmath>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {

ReferencePlatform::PlatformData& platformData(ContextImpl& context) {
    return *reinterpret_cast<ReferencePlatform::PlatformData*>(context.getPlatformData());
}

// The pairs of the list, for the shared physics' templates (internal/DensityPhysics.h).
struct ListedPairs {
    const vector<NeighborPair>& pairs;
    template <class Visit>
    void operator()(Visit visit) const {
        for (const NeighborPair& pair : pairs)
            visit(pair.i, pair.j, pair.d[0], pair.d[1], pair.d[2], pair.d.dot(pair.d));
    }
};

// A pair force that is not finite (a derivative NaN or infinite where the value is finite,
// e.g. sqrt(max(0, 0.5-r)) past r = 0.5) must stop the run, not fill the positions with NaN.
void throwForceNotFinite(int i, int j, double r, double dEdr) {
    std::stringstream message;
    message << "CustomDensityForce: the force between particles " << i << " and " << j << " (r = " << r
            << ") is not finite (dE/dr = " << dEdr << "); check the derivatives of the density and pair functions at this distance";
    throw OpenMMException(message.str());
}

} // namespace

void ReferenceCalcCustomDensityForceKernel::initialize(const System& system, const CustomDensityForce& force) {
    // OpenMM's Reference evaluators for OpenMM's tables (the model holds them as data).
    auto referenceTables = [](const TabulatedFunction& table) -> Lepton::CustomFunction* {
        return createReferenceTabulatedFunction(table);
    };
    // Counts of EAM densities outside their tables are this Context's (the kernel's).
    expressions.reset(new DensityExpressions(std::make_shared<DensityModel>(force), referenceTables, &getTableRangeCounts()));
    method = force.getNonbondedMethod();
    cutoff = force.getCutoffDistance();
    includeSelf = force.getIncludeSelfDensity();
}

void ReferenceCalcCustomDensityForceKernel::copyParametersToContext(ContextImpl& context, const CustomDensityForce& force) {
    expressions->updateParticles(force);
}

double ReferenceCalcCustomDensityForceKernel::computeDensities(ContextImpl& context) {
    ReferencePlatform::PlatformData& data = platformData(context);
    const vector<Vec3>& positions = *data.positions;
    checkPositionsFinite(positions);
    const Vec3* box = NULL;
    if (method == CustomDensityForce::CutoffPeriodic) {
        box = data.periodicBoxVectors;
        checkCutoffAgainstBox(cutoff, box);
    }
    for (int k = 0; k < (int) expressions->getParameterNames().size(); k++)
        expressions->setParameter(k, context.getParameter(expressions->getParameterNames()[k]));
    expressions->getModel().checkParameters(expressions->getParameterValues());  // e.g. a kernel's h <= 0
    findNeighborPairs(positions, box, method == CustomDensityForce::NoCutoff ? 0.0 : cutoff, pairs);

    // Pass 1: rho_i = [self] m_i f_ii(0) + sum_j m_j f_ij(r_ij).
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    int n = positions.size();
    clearExpressionError();
    double derivative;
    rho.assign(n, 0.0);
    if (includeSelf)
        for (int i = 0; i < n; i++)
            rho[i] = m[i] * expressions->density(type[i], type[i], 0.0, derivative);
    for (const NeighborPair& pair : pairs)
        addExactPairDensity(*expressions, type[pair.i], type[pair.j], m[pair.i], m[pair.j], pair.r, rho[pair.i], rho[pair.j]);
    throwIfExpressionError("CustomDensityForce (density function)");

    // F(rho_i) and F'(rho_i).
    double energy = 0.0;
    dFdrho.resize(n);
    embeddingEnergy.resize(n);
    for (int i = 0; i < n; i++) {
        embeddingEnergy[i] = checkedEmbedding(*expressions, type[i], rho[i], m[i], dFdrho[i], i);
        energy += embeddingEnergy[i];
    }
    throwIfExpressionError("CustomDensityForce (embedding function)");
    return energy;
}

double ReferenceCalcCustomDensityForceKernel::computePairTerms(vector<Vec3>* forces, vector<vector<double> >* virials) {
    // Pass 2 over the same pairs.
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    double pairEnergy = 0.0;
    clearExpressionError();
    for (const NeighborPair& pair : pairs) {
        int i = pair.i, j = pair.j;
        PairTerm term = exactPairTerm(*expressions, type[i], type[j], m[i], m[j], dFdrho[i], dFdrho[j], pair.r);
        pairEnergy += term.phi;
        if (pair.r == 0.0)
            continue;  // coincident particles: no direction, no force
        if (!std::isfinite(term.scale))
            throwForceNotFinite(i, j, pair.r, -term.scale * pair.r);
        if (forces != NULL) {
            Vec3 f = pair.d * term.scale;
            (*forces)[i] += f;
            (*forces)[j] -= f;
        }
        if (virials != NULL) {
            double w[6];
            halfPairVirial(term.scale, pair.d[0], pair.d[1], pair.d[2], w);
            for (int k = 0; k < 6; k++) {
                (*virials)[i][k] += w[k];
                (*virials)[j][k] += w[k];
            }
        }
    }
    throwIfExpressionError("CustomDensityForce (pair function)");
    return pairEnergy;
}

void ReferenceCalcCustomDensityForceKernel::computeParameterDerivatives(ContextImpl& context) {
    int numDerivatives = expressions->getNumDerivatives();
    if (numDerivatives == 0)
        return;
    vector<double> derivatives(numDerivatives, 0.0);
    clearExpressionError();
    addParameterDerivatives(*expressions, expressions->getParticleTypeIndices().data(), expressions->getParticleWeights().data(),
                            rho.data(), dFdrho.data(), 0, rho.size(), includeSelf, ListedPairs{pairs}, derivatives.data());
    throwIfExpressionError("CustomDensityForce (parameter derivatives)");
    std::map<string, double>& out = *platformData(context).energyParameterDerivatives;
    for (int k = 0; k < numDerivatives; k++)
        out[expressions->getDerivativeNames()[k]] += derivatives[k];
}

double ReferenceCalcCustomDensityForceKernel::execute(ContextImpl& context, bool includeForces, bool includeEnergy) {
    double energy = computeDensities(context);
    energy += computePairTerms(includeForces ? platformData(context).forces : NULL, NULL);
    computeParameterDerivatives(context);
    if (includeEnergy)
        checkEnergyFinite(energy);
    return energy;
}

void ReferenceCalcCustomDensityForceKernel::getDensities(ContextImpl& context, vector<double>& densities) {
    computeDensities(context);
    densities = rho;
}

void ReferenceCalcCustomDensityForceKernel::getParticleVirials(ContextImpl& context, vector<vector<double> >& virials) {
    computeDensities(context);
    virials.assign(rho.size(), vector<double>(6, 0.0));
    computePairTerms(NULL, &virials);
}

void ReferenceCalcCustomDensityForceKernel::getParticleEnergies(ContextImpl& context, vector<double>& energies) {
    computeDensities(context);
    const vector<int>& type = expressions->getParticleTypeIndices();
    energies = embeddingEnergy;  // F(rho_i) as pass 1 found it (evaluated once, as the Context counts it)
    clearExpressionError();
    addHalfPairEnergies(*expressions, type.data(), ListedPairs{pairs}, energies.data());
    throwIfExpressionError("CustomDensityForce (pair function)");
}

void ReferenceCalcCustomDensityForceKernel::getDiagnostics(ContextImpl& context, std::map<string, string>& diagnostics) {
    const DensityModel& model = expressions->getModel();
    diagnostics["kernel"] = "reference";
    diagnostics["particles"] = std::to_string(model.getParticleTypeIndices().size());
    diagnostics["pairs"] = std::to_string(pairs.size());
    diagnostics["types"] = std::to_string(model.getNumTypes());
    diagnostics["functions"] = std::to_string(model.getNumFunctions());
}
