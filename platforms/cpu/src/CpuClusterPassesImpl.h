/* The cluster-pair loops of the CPU kernel.  Included once by each of
 * CpuClusterPasses{Generic,Avx2,Avx512}.cpp, compiled with different instruction sets;
 * CPU_CLUSTER_VARIANT names the function returning that compilation's ClusterFunctions and
 * CPU_CLUSTER_WIDTH its cluster size (the vector width in doubles).
 *
 * For each cluster pair the j-cluster's positions, weights, types and F' are contiguous slots
 * (whole-vector loads, no gathers by particle index); each row li of the i-cluster is one
 * vector operation over the j lanes, its sum reduced into the i slot; what goes to the j lanes
 * is accumulated over the rows in registers and added to the j slots once per cluster pair
 * (no scatter).  Lanes outside the half list's mask, beyond the cutoff, closer than the
 * table's start or in flagged intervals are blended to zero.  The table rows are still read
 * per lane (a gather by interval index): the distance decides the row. */

#include "CpuClusterPasses.h"
#include "CpuTableLookup.h"
#include <cmath>

#ifndef CPU_CLUSTER_VARIANT
#error "CPU_CLUSTER_VARIANT must name the function to define"
#endif

namespace DensityPlugin {
namespace CpuDensity {
namespace {

const int W = CPU_CLUSTER_WIDTH;
const unsigned RowBits = (W >= 32 ? 0xffffffffu : (1u << W) - 1u);

inline unsigned rowOf(uint64_t mask, int li) {
    return (unsigned) (mask >> (li * W)) & RowBits;
}

// The lanes of a cluster pair that the tables do not cover (the same test as the half list's
// collectNearPairs), appended to near with sorted indices.
template <bool MULTI>
void collectNearPairs(const ClusterParticles& p, const Tables& tables, const ClusterPair& pair, std::vector<NearPair>& near) {
    const int stride = (MULTI ? 12 : 8);
    const int i0 = pair.i * W, j0 = pair.j * W;
    const double* sh = p.shifts + 3 * pair.shift;
    for (int li = 0; li < W; li++) {
        const unsigned bits = rowOf(pair.mask, li);
        const int i = i0 + li;
        for (int lj = 0; lj < W; lj++) {
            if (((bits >> lj) & 1u) == 0)
                continue;
            const int j = j0 + lj;
            const double dx = p.x[i] + sh[0] - p.x[j], dy = p.y[i] + sh[1] - p.y[j], dz = p.z[i] + sh[2] - p.z[j];
            const double r2 = dx * dx + dy * dy + dz * dz;
            double t;
            const int interval = locate(std::sqrt(r2), tables.rlo, tables.invdr, tables.n, tables.n - 1, t);
            const int at = tables.pairOffset[MULTI ? p.type[i] * tables.numTypes + p.type[j] : 0] + interval * stride;
            const bool flagged = std::isnan(tables.coefficients[at + 1]) || (MULTI && std::isnan(tables.coefficients[at + 5]));
            if (r2 < tables.cutoff2 && (r2 < tables.rlo2 || flagged))
                near.push_back(NearPair{p.sorted[i], p.sorted[j], pair.shift});
        }
    }
}

template <bool MULTI>
long densityPass(const ClusterParticles& p, const Tables& tables, const ClusterPair* pairs, int numPairs, double* rho,
                 std::vector<NearPair>& near) {
    const int stride = (MULTI ? 12 : 8);
    const double* __restrict table = tables.coefficients;
    const double cutoff2 = tables.cutoff2, rlo2 = tables.rlo2, rlo = tables.rlo, invdr = tables.invdr, top = tables.n;
    const int last = tables.n - 1, single = tables.pairOffset[0];
    long inside = 0;
    for (int q = 0; q < numPairs; q++) {
        const ClusterPair& pair = pairs[q];
        const int i0 = pair.i * W, j0 = pair.j * W;
        const double* sh = p.shifts + 3 * pair.shift;
        const double* __restrict xj = p.x + j0;
        const double* __restrict yj = p.y + j0;
        const double* __restrict zj = p.z + j0;
        const double* __restrict mj = p.m + j0;
        const int* __restrict tj = p.type + j0;
        double toJ[W];
        for (int lj = 0; lj < W; lj++)
            toJ[lj] = 0.0;
        double nearCount = 0.0, withinCount = 0.0;
        for (int li = 0; li < W; li++) {
            const unsigned bits = rowOf(pair.mask, li);
            if (bits == 0)
                continue;
            const int i = i0 + li;
            const double xi = p.x[i] + sh[0], yi = p.y[i] + sh[1], zi = p.z[i] + sh[2], mi = p.m[i];
            const int* __restrict rowOffset = tables.pairOffset + (MULTI ? p.type[i] * tables.numTypes : 0);
            double sum = 0.0;
#pragma omp simd reduction(+ : sum, nearCount, withinCount)
            for (int lj = 0; lj < W; lj++) {
                const double dx = xi - xj[lj], dy = yi - yj[lj], dz = zi - zj[lj];
                const double r2 = dx * dx + dy * dy + dz * dz;
                double t;
                const int interval = locate(std::sqrt(r2), rlo, invdr, top, last, t);
                const int at = (MULTI ? rowOffset[tj[lj]] : single) + interval * stride;
                const double cij = cubic(table, at, t);
                const double cji = (MULTI ? cubic(table, at + 4, t) : cij);
                const bool listed = ((bits >> lj) & 1u) != 0;
                const bool within = listed & (r2 < cutoff2);
                const bool exact = within & ((r2 < rlo2) | (cij != cij) | (cji != cji));
                const bool use = within & !exact;
                sum += mj[lj] * (use ? cij : 0.0);
                toJ[lj] += mi * (use ? cji : 0.0);
                nearCount += (exact ? 1.0 : 0.0);
                withinCount += (within ? 1.0 : 0.0);
            }
            rho[i] += sum;
        }
        double* __restrict rhoJ = rho + j0;
        for (int lj = 0; lj < W; lj++)
            rhoJ[lj] += toJ[lj];
        inside += (long) withinCount;
        if (nearCount > 0.0)
            collectNearPairs<MULTI>(p, tables, pair, near);
    }
    return inside;
}

template <bool MULTI, bool RPHI>
double forcePass(const ClusterParticles& p, const Tables& tables, const ClusterPair* pairs, int numPairs, double* fx,
                 double* fy, double* fz) {
    const int stride = (MULTI ? 12 : 8);
    const int phiAt = (MULTI ? 8 : 4);
    const double* __restrict table = tables.coefficients;
    const double cutoff2 = tables.cutoff2, rlo2 = tables.rlo2, rlo = tables.rlo, invdr = tables.invdr, top = tables.n;
    const int last = tables.n - 1, single = tables.pairOffset[0];
    double energy = 0.0;
    for (int q = 0; q < numPairs; q++) {
        const ClusterPair& pair = pairs[q];
        const int i0 = pair.i * W, j0 = pair.j * W;
        const double* sh = p.shifts + 3 * pair.shift;
        const double* __restrict xj = p.x + j0;
        const double* __restrict yj = p.y + j0;
        const double* __restrict zj = p.z + j0;
        const double* __restrict mj = p.m + j0;
        const double* __restrict fpj = p.dFdrho + j0;
        const int* __restrict tj = p.type + j0;
        double jx[W], jy[W], jz[W];
        for (int lj = 0; lj < W; lj++)
            jx[lj] = jy[lj] = jz[lj] = 0.0;
        double pairEnergy = 0.0;
        for (int li = 0; li < W; li++) {
            const unsigned bits = rowOf(pair.mask, li);
            if (bits == 0)
                continue;
            const int i = i0 + li;
            const double xi = p.x[i] + sh[0], yi = p.y[i] + sh[1], zi = p.z[i] + sh[2], mi = p.m[i], fpi = p.dFdrho[i];
            const int* __restrict rowOffset = tables.pairOffset + (MULTI ? p.type[i] * tables.numTypes : 0);
            double fxi = 0, fyi = 0, fzi = 0;
#pragma omp simd reduction(+ : fxi, fyi, fzi, pairEnergy)
            for (int lj = 0; lj < W; lj++) {
                const double dx = xi - xj[lj], dy = yi - yj[lj], dz = zi - zj[lj];
                const double r2 = dx * dx + dy * dy + dz * dz;
                const double r = std::sqrt(r2);
                double t;
                const int interval = locate(r, rlo, invdr, top, last, t);
                const int at = (MULTI ? rowOffset[tj[lj]] : single) + interval * stride;
                const double rinv = 1.0 / r;
                double dEdr;
                if (MULTI)
                    dEdr = fpi * mj[lj] * cubicSlope(table, at, t) + fpj[lj] * mi * cubicSlope(table, at + 4, t);
                else
                    dEdr = (fpi * mj[lj] + fpj[lj] * mi) * cubicSlope(table, at, t);
                const double tabulated = cubic(table, at + phiAt, t), tabulatedSlope = cubicSlope(table, at + phiAt, t) * invdr;
                const double phi = (RPHI ? tabulated * rinv : tabulated);
                const double dphidr = (RPHI ? (tabulatedSlope - phi) * rinv : tabulatedSlope);
                dEdr = dEdr * invdr + dphidr;
                const bool listed = ((bits >> lj) & 1u) != 0;
                const bool use = listed & (r2 < cutoff2) & !(r2 < rlo2) & (dEdr == dEdr);
                pairEnergy += (use ? phi : 0.0);
                const double scale = (use & (r > 0.0) ? -dEdr * rinv : 0.0);
                const double gx = scale * dx, gy = scale * dy, gz = scale * dz;
                fxi += gx;
                fyi += gy;
                fzi += gz;
                jx[lj] -= gx;
                jy[lj] -= gy;
                jz[lj] -= gz;
            }
            fx[i] += fxi;
            fy[i] += fyi;
            fz[i] += fzi;
        }
        energy += pairEnergy;
        double* __restrict outX = fx + j0;
        double* __restrict outY = fy + j0;
        double* __restrict outZ = fz + j0;
        for (int lj = 0; lj < W; lj++) {
            outX[lj] += jx[lj];
            outY[lj] += jy[lj];
            outZ[lj] += jz[lj];
        }
    }
    return energy;
}

long densityDispatch(const ClusterParticles& p, const Tables& tables, const ClusterPair* pairs, int numPairs, double* rho,
                     std::vector<NearPair>& near) {
    if (tables.numTypes > 1)
        return densityPass<true>(p, tables, pairs, numPairs, rho, near);
    return densityPass<false>(p, tables, pairs, numPairs, rho, near);
}

double forceDispatch(const ClusterParticles& p, const Tables& tables, const ClusterPair* pairs, int numPairs, double* fx,
                     double* fy, double* fz) {
    if (tables.numTypes > 1)
        return (tables.pairTimesR ? forcePass<true, true>(p, tables, pairs, numPairs, fx, fy, fz)
                                  : forcePass<true, false>(p, tables, pairs, numPairs, fx, fy, fz));
    return (tables.pairTimesR ? forcePass<false, true>(p, tables, pairs, numPairs, fx, fy, fz)
                              : forcePass<false, false>(p, tables, pairs, numPairs, fx, fy, fz));
}

} // namespace

ClusterFunctions CPU_CLUSTER_VARIANT() {
    return ClusterFunctions{densityDispatch, forceDispatch, CPU_CLUSTER_VARIANT_NAME, CPU_CLUSTER_WIDTH};
}

} // namespace CpuDensity
} // namespace DensityPlugin
