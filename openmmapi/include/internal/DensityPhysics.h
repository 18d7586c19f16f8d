#ifndef OPENMM_DENSITY_PHYSICS_H_
#define OPENMM_DENSITY_PHYSICS_H_

/* The physics of the force, written once for every kernel that evaluates expressions on the
 * host (Reference, CPU): the exact pass-1 and pass-2 terms of a pair, the virial, the energy
 * derivatives by global parameters, and the reports of non-finite densities and energies.
 * Kernels differ only in how they visit pairs: the templates take a visitor
 * forEachPair(visit) that calls visit(i, j, dx, dy, dz, r2) once per interacting pair
 * (i, j indices into the kernel's particle arrays, d = r_i - r_j, r2 = |d|^2). */

#include "internal/DensityExpressions.h"
#include "windowsExportDensity.h"
#include <cmath>

namespace DensityPlugin {

/** Throw the OpenMMException that reports a non-finite density or embedding energy of a
 * particle (what: "density" or "embedding energy (or its derivative)"). */
OPENMM_EXPORT_DENSITY void throwNotFinite(const char* what, int particle, double rho);

/**
 * Pass 1 of one pair, exactly: m_j f_ij(r) is added to rhoI and m_i f_ji(r) to rhoJ.
 */
inline void addExactPairDensity(DensityExpressions& e, int ti, int tj, double mi, double mj, double r, double& rhoI,
                                double& rhoJ) {
    double derivative;
    rhoI += mj * e.density(ti, tj, r, derivative);
    rhoJ += mi * e.density(tj, ti, r, derivative);
}

/** What pass 2 finds for one pair. */
struct PairTerm {
    double phi;    // the pair energy phi_ij(r)
    double scale;  // the force on i is scale * (r_i - r_j), on j its opposite (0 for r = 0)
};

/**
 * Pass 2 of one pair, exactly: dE/dr = F'(rho_i) m_j f'_ij + F'(rho_j) m_i f'_ji + phi'_ij.
 * Coincident particles (r = 0) have no direction and get no force.
 */
inline PairTerm exactPairTerm(DensityExpressions& e, int ti, int tj, double mi, double mj, double dFdrhoI, double dFdrhoJ,
                              double r) {
    double dfij, dfji;
    e.density(ti, tj, r, dfij);
    e.density(tj, ti, r, dfji);
    double dEdr = dFdrhoI * mj * dfij + dFdrhoJ * mi * dfji;
    PairTerm term{0.0, 0.0};
    if (e.hasPair(ti, tj)) {
        double dphidr;
        term.phi = e.pair(ti, tj, r, dphidr);
        dEdr += dphidr;
    }
    if (r != 0.0)
        term.scale = -dEdr / r;
    return term;
}

/** Half of a pair's virial d (x) F_i (xx, yy, zz, xy, xz, yz), the share of each particle. */
inline void halfPairVirial(double scale, double dx, double dy, double dz, double w[6]) {
    double half = 0.5 * scale;
    w[0] = half * dx * dx;
    w[1] = half * dy * dy;
    w[2] = half * dz * dz;
    w[3] = half * dx * dy;
    w[4] = half * dx * dz;
    w[5] = half * dy * dz;
}

/**
 * dE/dp_k = sum_i [dF_i/dp_k + F'(rho_i) d rho_i/dp_k] + sum_pairs dphi/dp_k, added to out[k]:
 * the particle terms for particles first..last-1, the pair terms for the pairs forEachPair
 * visits.  type, m, rho, dFdrho are indexed as the visitor's i and j.
 */
template <class ForEachPair>
void addParameterDerivatives(DensityExpressions& e, const int* type, const double* m, const double* rho, const double* dFdrho,
                             int first, int last, bool includeSelf, ForEachPair forEachPair, double* out) {
    for (int i = first; i < last; i++) {
        e.addEmbeddingParameterDerivatives(type[i], rho[i], m[i], 1.0, out);
        if (includeSelf)
            e.addDensityParameterDerivatives(type[i], type[i], 0.0, dFdrho[i] * m[i], out);
    }
    forEachPair([&](int i, int j, double dx, double dy, double dz, double r2) {
        double r = std::sqrt(r2);
        int ti = type[i], tj = type[j];
        e.addDensityParameterDerivatives(ti, tj, r, dFdrho[i] * m[j], out);
        e.addDensityParameterDerivatives(tj, ti, r, dFdrho[j] * m[i], out);
        if (e.hasPair(ti, tj))
            e.addPairParameterDerivatives(ti, tj, r, out);
    });
}

/** Half of phi_ij added to pairEnergy[i] and to pairEnergy[j] for each visited pair (the
 * pair part of the per-particle energies E_i = F(rho_i) + 1/2 sum_j phi_ij). */
template <class ForEachPair>
void addHalfPairEnergies(DensityExpressions& e, const int* type, ForEachPair forEachPair, double* pairEnergy) {
    forEachPair([&](int i, int j, double dx, double dy, double dz, double r2) {
        if (e.hasPair(type[i], type[j])) {
            double derivative;
            double half = 0.5 * e.pair(type[i], type[j], std::sqrt(r2), derivative);
            pairEnergy[i] += half;
            pairEnergy[j] += half;
        }
    });
}

/** F(rho_i) and F'(rho_i) of one particle (exactly); throws if rho, F or F' is not finite
 * (particle: the index reported). */
inline double checkedEmbedding(DensityExpressions& e, int type, double rho, double m, double& dFdrho, int particle) {
    if (!std::isfinite(rho))
        throwNotFinite("density", particle, rho);
    double energy = e.embedding(type, rho, m, dFdrho);
    if (!std::isfinite(energy) || !std::isfinite(dFdrho))
        throwNotFinite("embedding energy (or its derivative)", particle, rho);
    return energy;
}

} // namespace DensityPlugin

#endif
