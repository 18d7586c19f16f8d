/* The reference CustomDensityForce kernel: cell list, pass 1 (densities), pass 2 (forces). */

#include "ReferenceCalcCustomDensityForceKernel.h"
#include "internal/KernelFunctions.h"
#include "openmm/OpenMMException.h"
#include "ReferencePlatform.h"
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

void throwNotFinite(const char* what, int particle, double rho) {
    std::stringstream message;
    message << "CustomDensityForce: the " << what << " of particle " << particle << " is not finite (rho = " << rho
            << "); check the embedding and density functions for this density";
    throw OpenMMException(message.str());
}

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
    expressions.reset(new DensityExpressions(force));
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
    pairDensityDerivatives.resize(2 * pairs.size());
    for (int p = 0; p < (int) pairs.size(); p++) {
        const NeighborPair& pair = pairs[p];
        int i = pair.i, j = pair.j;
        rho[i] += m[j] * expressions->density(type[i], type[j], pair.r, pairDensityDerivatives[2 * p]);
        rho[j] += m[i] * expressions->density(type[j], type[i], pair.r, pairDensityDerivatives[2 * p + 1]);
    }
    throwIfExpressionError("CustomDensityForce (density function)");

    // F(rho_i) and F'(rho_i).
    double embeddingEnergy = 0.0;
    dFdrho.resize(n);
    for (int i = 0; i < n; i++) {
        if (!std::isfinite(rho[i]))
            throwNotFinite("density", i, rho[i]);
        double energy = expressions->embedding(type[i], rho[i], m[i], dFdrho[i]);
        if (!std::isfinite(energy) || !std::isfinite(dFdrho[i]))
            throwNotFinite("embedding energy (or its derivative)", i, rho[i]);
        embeddingEnergy += energy;
    }
    throwIfExpressionError("CustomDensityForce (embedding function)");
    return embeddingEnergy;
}

double ReferenceCalcCustomDensityForceKernel::computePairTerms(vector<Vec3>* forces, vector<vector<double> >* virials,
                                                               vector<double>* particleEnergies) {
    // Pass 2: dE/dr_ij = F'(rho_i) m_j f'_ij + F'(rho_j) m_i f'_ji + phi'_ij over the same pairs.
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    double pairEnergy = 0.0;
    clearExpressionError();
    for (int p = 0; p < (int) pairs.size(); p++) {
        const NeighborPair& pair = pairs[p];
        int i = pair.i, j = pair.j;
        double dEdr = dFdrho[i] * m[j] * pairDensityDerivatives[2 * p] + dFdrho[j] * m[i] * pairDensityDerivatives[2 * p + 1];
        if (expressions->hasPair(type[i], type[j])) {
            double dphidr;
            double phi = expressions->pair(type[i], type[j], pair.r, dphidr);
            pairEnergy += phi;
            dEdr += dphidr;
            if (particleEnergies != NULL) {
                (*particleEnergies)[i] += 0.5 * phi;
                (*particleEnergies)[j] += 0.5 * phi;
            }
        }
        if (pair.r == 0.0)
            continue;  // coincident particles: no direction, no force
        if (!std::isfinite(dEdr))
            throwForceNotFinite(i, j, pair.r, dEdr);
        double scale = -dEdr / pair.r;  // force on i is scale * d
        if (forces != NULL) {
            Vec3 f = pair.d * scale;
            (*forces)[i] += f;
            (*forces)[j] -= f;
        }
        if (virials != NULL) {
            // w = d (x) F_i, shared equally by i and j.
            const Vec3& d = pair.d;
            double w[6] = {d[0] * d[0], d[1] * d[1], d[2] * d[2], d[0] * d[1], d[0] * d[2], d[1] * d[2]};
            for (int k = 0; k < 6; k++) {
                (*virials)[i][k] += 0.5 * scale * w[k];
                (*virials)[j][k] += 0.5 * scale * w[k];
            }
        }
    }
    throwIfExpressionError("CustomDensityForce (pair function)");
    return pairEnergy;
}

void ReferenceCalcCustomDensityForceKernel::computeParameterDerivatives(ContextImpl& context) {
    // dE/dp = sum_i [dF_i/dp + F'(rho_i) drho_i/dp] + sum_pairs dphi/dp
    int numDerivatives = expressions->getNumDerivatives();
    if (numDerivatives == 0)
        return;
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    int n = rho.size();
    vector<double> derivatives(numDerivatives, 0.0);
    clearExpressionError();
    for (int i = 0; i < n; i++) {
        expressions->addEmbeddingParameterDerivatives(type[i], rho[i], m[i], 1.0, &derivatives[0]);
        if (includeSelf)
            expressions->addDensityParameterDerivatives(type[i], type[i], 0.0, dFdrho[i] * m[i], &derivatives[0]);
    }
    for (const NeighborPair& pair : pairs) {
        int i = pair.i, j = pair.j;
        expressions->addDensityParameterDerivatives(type[i], type[j], pair.r, dFdrho[i] * m[j], &derivatives[0]);
        expressions->addDensityParameterDerivatives(type[j], type[i], pair.r, dFdrho[j] * m[i], &derivatives[0]);
        if (expressions->hasPair(type[i], type[j]))
            expressions->addPairParameterDerivatives(type[i], type[j], pair.r, &derivatives[0]);
    }
    throwIfExpressionError("CustomDensityForce (parameter derivatives)");
    std::map<string, double>& out = *platformData(context).energyParameterDerivatives;
    for (int k = 0; k < numDerivatives; k++)
        out[expressions->getDerivativeNames()[k]] += derivatives[k];
}

double ReferenceCalcCustomDensityForceKernel::execute(ContextImpl& context, bool includeForces, bool includeEnergy) {
    double energy = computeDensities(context);
    energy += computePairTerms(includeForces ? platformData(context).forces : NULL, NULL);
    computeParameterDerivatives(context);
    if (includeEnergy && !std::isfinite(energy))
        throw OpenMMException("CustomDensityForce: the energy is not finite");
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
    const vector<double>& m = expressions->getParticleWeights();
    energies.resize(rho.size());
    double derivative;
    for (int i = 0; i < (int) rho.size(); i++)
        energies[i] = expressions->embedding(type[i], rho[i], m[i], derivative);
    computePairTerms(NULL, NULL, &energies);
}
