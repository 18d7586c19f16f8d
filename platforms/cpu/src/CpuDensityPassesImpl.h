/* The pair loops of the CPU kernel.  Included once by each of CpuDensityPasses{Generic,Avx2,
 * Avx512}.cpp, which are compiled with different instruction sets; CPU_DENSITY_VARIANT names
 * the function returning that compilation's PassFunctions and CPU_DENSITY_VARIANT_WIDTH its
 * vector width in doubles.
 *
 * Each segment's inner loop is written for the compiler to vectorise (`omp simd`, checked with
 * -fopt-info-vec: OPENMM_DENSITY_CPU_VECTOR_REPORT=ON): positions, weights and F' are gathered
 * by neighbour index from structure-of-arrays data, the table coefficients by interval index;
 * conditions are blends, not branches; what goes to the neighbours is written to contiguous
 * scratch arrays and scattered by a scalar loop after (a neighbour appears once per segment,
 * but AVX2 has no scatter).  Pass 1 sums rho_i over the pairs within the cutoff moved to the
 * front, and writes those pairs for pass 2: so a pair's lane, and with it the order of the
 * vector sums, is its rank among the pairs within the cutoff (CpuDensityPasses.h).  In a
 * periodic box the canonical list's pairs take their minimum image in the loop (MINIMAGE), the
 * others their segment's shift.  Double precision throughout. */

#include "CpuDensityPasses.h"
#include "CpuTableLookup.h"
#include <cmath>

#ifndef CPU_DENSITY_VARIANT
#error "CPU_DENSITY_VARIANT must name the function to define"
#endif

namespace DensityPlugin {
namespace CpuDensity {
namespace {

// The pairs of a segment (its particle i seen at xi, yi, zi) that the tables do not cover:
// within the cutoff and closer than rlo, or in an interval flagged for exact evaluation (NaN
// in c1 of a density function).  Appended to near; called by pass 1 when it met any.
template <bool MULTI, bool MINIMAGE>
void collectNearPairs(const Particles& p, const Tables& tables, const Segment& segment, double xi, double yi, double zi,
                      const int* neighbors, std::vector<NearPair>& near) {
    const int stride = (MULTI ? 12 : 8);
    const int* rowOffset = tables.pairOffset + (MULTI ? p.type[segment.i] * tables.numTypes : 0);
    for (int k = segment.start; k < segment.end; k++) {
        const int j = neighbors[k];
        double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
        if (MINIMAGE)
            minimumImage(p.box, dx, dy, dz);
        const double r2 = dx * dx + dy * dy + dz * dz;
        double t;
        const int interval = locate(std::sqrt(r2), tables.rlo, tables.invdr, tables.n, tables.n - 1, t);
        const int at = (MULTI ? rowOffset[p.type[j]] : tables.pairOffset[0]) + interval * stride;
        const bool flagged = std::isnan(tables.coefficients[at + 1]) || (MULTI && std::isnan(tables.coefficients[at + 5]));
        if (r2 < tables.cutoff2 && j != p.dummy && (r2 < tables.rlo2 || flagged))
            near.push_back(NearPair{segment.i, j, segment.shift});
    }
}

// Room in inCutoff.neighbors for a segment of count entries (and its padding) from used on:
// grown by a quarter when short, never shrunk or cleared (no zeroing per evaluation), so that
// it holds about the pairs within the cutoff, not every listed pair.
inline int* roomWithin(PairsWithin& inCutoff, int used, int count, int width) {
    const size_t needed = (size_t) used + count + width;
    if (inCutoff.neighbors.size() < needed) {
        const size_t size = std::max(needed, inCutoff.neighbors.size() + inCutoff.neighbors.size() / 4);
        inCutoff.neighbors.reserve(size);  // (exactly: resize alone would double the capacity)
        inCutoff.neighbors.resize(size);
    }
    return inCutoff.neighbors.data() + used;
}

// Close a segment of within holding kept pairs from used on: pad it to the vector width.
inline void closeWithin(const Segment& segment, int kept, int width, int dummy, int& used, PairsWithin& inCutoff) {
    if (kept == 0)
        return;
    const int padded = (kept + width - 1) / width * width;
    int* out = inCutoff.neighbors.data() + used;
    for (int k = kept; k < padded; k++)
        out[k] = dummy;
    inCutoff.segments.push_back(Segment{segment.i, segment.shift, used, used + padded});
    used += padded;
}

template <bool MULTI, bool MINIMAGE>
void densityPass(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                 const int* neighbors, double* rho, double* scratch, std::vector<NearPair>& near, PairsWithin& inCutoff) {
    const int stride = (MULTI ? 12 : 8);
    const double* __restrict x = p.x;
    const double* __restrict y = p.y;
    const double* __restrict z = p.z;
    const double* __restrict m = p.m;
    const int* __restrict type = p.type;
    const double* __restrict table = tables.coefficients;
    const double* __restrict box = p.box;
    const double cutoff2 = tables.cutoff2, rlo2 = tables.rlo2, rlo = tables.rlo, invdr = tables.invdr, top = tables.n;
    const int last = tables.n - 1, single = tables.pairOffset[0], dummy = p.dummy;
    inCutoff.segments.clear();
    int used = 0;
    for (int s = 0; s < numSegments; s++) {
        const Segment& segment = segments[s];
        const int i = segment.i;
        const double* shift = p.shifts + 3 * segment.shift;
        const double xi = x[i] + shift[0], yi = y[i] + shift[1], zi = z[i] + shift[2];
        const double mi = m[i];
        const int* __restrict rowOffset = tables.pairOffset + (MULTI ? type[i] * tables.numTypes : 0);
        const int* __restrict js = neighbors + segment.start;
        const int count = segment.end - segment.start;
        double* __restrict toNeighbor = scratch;
        double* __restrict toSelf = scratch + count;
        double* __restrict keep = scratch + 2 * count;
        double nearCount = 0.0;  // (a double: GCC 12 does not vectorise mixed int/double reductions)
#pragma omp simd reduction(+ : nearCount)
        for (int k = 0; k < count; k++) {
            const int j = js[k];
            double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
            if (MINIMAGE)
                minimumImage(box, dx, dy, dz);
            const double r2 = dx * dx + dy * dy + dz * dz;
            double t;
            const int interval = locate(std::sqrt(r2), rlo, invdr, top, last, t);
            const int at = (MULTI ? rowOffset[type[j]] : single) + interval * stride;
            // Evaluate unconditionally (the index is clamped), then mask: no branches.
            const double cij = cubic(table, at, t);
            const double cji = (MULTI ? cubic(table, at + 4, t) : cij);
            const bool within = (r2 < cutoff2) & (j != dummy);
            const bool exact = within & ((r2 < rlo2) | (cij != cij) | (cji != cji));
            const bool use = within & !exact;
            toSelf[k] = m[j] * (use ? cij : 0.0);
            toNeighbor[k] = mi * (use ? cji : 0.0);
            keep[k] = (within ? 1.0 : 0.0);
            nearCount += (exact ? 1.0 : 0.0);
        }
        // Scatter to the neighbours; the pairs within the cutoff (and their terms of rho_i)
        // moved to the front, for pass 2 and for the sum below.
        int* __restrict out = roomWithin(inCutoff, used, count, CPU_DENSITY_VARIANT_WIDTH);
        int kept = 0;
        for (int k = 0; k < count; k++) {
            rho[js[k]] += toNeighbor[k];
            out[kept] = js[k];
            toSelf[kept] = toSelf[k];
            kept += (keep[k] != 0.0 ? 1 : 0);
        }
        double sum = 0.0;
#pragma omp simd reduction(+ : sum)
        for (int k = 0; k < kept; k++)
            sum += toSelf[k];
        rho[i] += sum;
        closeWithin(segment, kept, CPU_DENSITY_VARIANT_WIDTH, dummy, used, inCutoff);
        if (nearCount > 0.0)
            collectNearPairs<MULTI, MINIMAGE>(p, tables, segment, xi, yi, zi, neighbors, near);
    }
}

template <bool MULTI, bool VIRIAL, bool RPHI, bool MINIMAGE>
double forcePass(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                 const int* neighbors, const double* dFdrho, double* force, double* virial, double* scratch) {
    const int stride = (MULTI ? 12 : 8);
    const int phiAt = (MULTI ? 8 : 4);
    const double* __restrict x = p.x;
    const double* __restrict y = p.y;
    const double* __restrict z = p.z;
    const double* __restrict m = p.m;
    const int* __restrict type = p.type;
    const double* __restrict fp = dFdrho;
    const double* __restrict table = tables.coefficients;
    const double* __restrict box = p.box;
    const double cutoff2 = tables.cutoff2, rlo2 = tables.rlo2, rlo = tables.rlo, invdr = tables.invdr, top = tables.n;
    const int last = tables.n - 1, single = tables.pairOffset[0], dummy = p.dummy;
    double energy = 0.0;
    for (int s = 0; s < numSegments; s++) {
        const Segment& segment = segments[s];
        const int i = segment.i;
        const int count = segment.end - segment.start;
        // Scratch: forces on the neighbours (x, y, z), then 6 virial components, count each.
        double* __restrict sx = scratch;
        double* __restrict sy = sx + count;
        double* __restrict sz = sy + count;
        double* __restrict w = sz + count;
        const double* shift = p.shifts + 3 * segment.shift;
        const double xi = x[i] + shift[0], yi = y[i] + shift[1], zi = z[i] + shift[2];
        const double mi = m[i], fpi = fp[i];
        const int* __restrict rowOffset = tables.pairOffset + (MULTI ? type[i] * tables.numTypes : 0);
        const int* __restrict js = neighbors + segment.start;
        double fxi = 0, fyi = 0, fzi = 0, pairEnergy = 0;
        double wxx = 0, wyy = 0, wzz = 0, wxy = 0, wxz = 0, wyz = 0;
#pragma omp simd reduction(+ : fxi, fyi, fzi, pairEnergy, wxx, wyy, wzz, wxy, wxz, wyz)
        for (int k = 0; k < count; k++) {
            const int j = js[k];
            double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
            if (MINIMAGE)
                minimumImage(box, dx, dy, dz);
            const double r2 = dx * dx + dy * dy + dz * dz;
            const double r = std::sqrt(r2);
            double t;
            const int interval = locate(r, rlo, invdr, top, last, t);
            const int at = (MULTI ? rowOffset[type[j]] : single) + interval * stride;
            const double rinv = 1.0 / r;
            double dEdr;
            if (MULTI)
                dEdr = fpi * m[j] * cubicSlope(table, at, t) + fp[j] * mi * cubicSlope(table, at + 4, t);
            else
                dEdr = (fpi * m[j] + fp[j] * mi) * cubicSlope(table, at, t);
            const double tabulated = cubic(table, at + phiAt, t), tabulatedSlope = cubicSlope(table, at + phiAt, t) * invdr;
            // With RPHI the table holds r phi: phi = (r phi) / r, phi' = ((r phi)' - phi) / r.
            const double phi = (RPHI ? tabulated * rinv : tabulated);
            const double dphidr = (RPHI ? (tabulatedSlope - phi) * rinv : tabulatedSlope);
            dEdr = dEdr * invdr + dphidr;
            // Pairs beyond the cutoff, closer than rlo or in flagged intervals (NaN) add nothing
            // here (pass 1 listed the last two for exact evaluation), nor coincident particles,
            // nor the padding particle.
            const bool use = (r2 < cutoff2) & !(r2 < rlo2) & (dEdr == dEdr) & (j != dummy);
            pairEnergy += (use ? phi : 0.0);
            const double unmasked = -dEdr * rinv;  // force on i: -dE/dr d / r
            const double scale = (use & (r > 0.0) ? unmasked : 0.0);
            const double fx = scale * dx, fy = scale * dy, fz = scale * dz;
            fxi += fx;
            fyi += fy;
            fzi += fz;
            sx[k] = fx;
            sy[k] = fy;
            sz[k] = fz;
            if (VIRIAL) {
                const double half = 0.5 * scale;
                const double vxx = half * dx * dx, vyy = half * dy * dy, vzz = half * dz * dz;
                const double vxy = half * dx * dy, vxz = half * dx * dz, vyz = half * dy * dz;
                wxx += vxx;
                wyy += vyy;
                wzz += vzz;
                wxy += vxy;
                wxz += vxz;
                wyz += vyz;
                w[k] = vxx;
                w[count + k] = vyy;
                w[2 * count + k] = vzz;
                w[3 * count + k] = vxy;
                w[4 * count + k] = vxz;
                w[5 * count + k] = vyz;
            }
        }
        energy += pairEnergy;
        force[4 * i] += fxi;
        force[4 * i + 1] += fyi;
        force[4 * i + 2] += fzi;
        for (int k = 0; k < count; k++) {
            double* f = force + 4 * js[k];
            f[0] -= sx[k];
            f[1] -= sy[k];
            f[2] -= sz[k];
        }
        if (VIRIAL) {
            double* vi = virial + 6 * i;
            vi[0] += wxx;
            vi[1] += wyy;
            vi[2] += wzz;
            vi[3] += wxy;
            vi[4] += wxz;
            vi[5] += wyz;
            for (int k = 0; k < count; k++) {
                double* v = virial + 6 * js[k];
                for (int c = 0; c < 6; c++)
                    v[c] += w[c * count + k];
            }
        }
    }
    return energy;
}

void densityPassDispatch(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                         const int* neighbors, double* rho, double* scratch, std::vector<NearPair>& near, PairsWithin& inCutoff) {
    const bool multi = (tables.numTypes > 1), image = (p.box != NULL);
    (multi ? (image ? densityPass<true, true> : densityPass<true, false>) : (image ? densityPass<false, true> : densityPass<false, false>))(
        p, tables, segments, numSegments, neighbors, rho, scratch, near, inCutoff);
}

template <bool MULTI, bool VIRIAL, bool RPHI>
double forcePassImages(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                       const int* neighbors, const double* dFdrho, double* force, double* virial, double* scratch) {
    if (p.box != NULL)
        return forcePass<MULTI, VIRIAL, RPHI, true>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch);
    return forcePass<MULTI, VIRIAL, RPHI, false>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch);
}

template <bool MULTI, bool VIRIAL>
double forcePassModes(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                      const int* neighbors, const double* dFdrho, double* force, double* virial, double* scratch) {
    if (tables.pairTimesR)
        return forcePassImages<MULTI, VIRIAL, true>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch);
    return forcePassImages<MULTI, VIRIAL, false>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch);
}

double forcePassDispatch(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                         const int* neighbors, const double* dFdrho, double* force, double* virial, double* scratch) {
    if (tables.numTypes > 1)
        return (virial != 0 ? forcePassModes<true, true>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch)
                            : forcePassModes<true, false>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch));
    return (virial != 0 ? forcePassModes<false, true>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch)
                        : forcePassModes<false, false>(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch));
}

int selectWithin(const double* x, const double* y, const double* z, int from, int to, double xi, double yi, double zi,
                 double radius2, int exclude, int* out) {
    int count = 0;
    for (int j = from; j < to; j++) {
        const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
        out[count] = j;
        count += ((dx * dx + dy * dy + dz * dz < radius2) & (j != exclude) ? 1 : 0);
    }
    return count;
}

} // namespace

PassFunctions CPU_DENSITY_VARIANT() {
    return PassFunctions{densityPassDispatch, forcePassDispatch, CPU_DENSITY_VARIANT_NAME, CPU_DENSITY_VARIANT_WIDTH,
                         selectWithin};
}

} // namespace CpuDensity
} // namespace DensityPlugin
