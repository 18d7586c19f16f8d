/* The CPU kernel's pair loops for AVX-512.
 *
 * Two versions: the compiler-vectorised loops of CpuDensityPassesImpl.h (every case), and,
 * without virials (pass 1 always), loops written with AVX-512 intrinsics, for one or several
 * particle types.  The
 * compiler's loops fetch every per-pair quantity with a gather instruction: three for the
 * position, one for the weight, four (pass 1) or seven (pass 2) for the table coefficients.
 * Here a lane's position and weight (x, y, z, m) are one 32-byte load, its table row (the
 * coefficients of f and phi of its interval) one or two, and eight lanes are transposed with
 * shuffles; the forces on the neighbours go back the same way, one 32-byte read-modify-write
 * per pair.  Both passes run in two stages per block of pairs (see densityPassExplicit).
 * Same arithmetic, same masks, same double precision: the two versions agree to rounding
 * (TestCpuTables compares each with the Reference kernel, for one type and for two).
 * OPENMM_DENSITY_CPU_ISA=avx512-auto selects the compiler's loops only. */

#define CPU_DENSITY_VARIANT passFunctionsAvx512Auto
#define CPU_DENSITY_VARIANT_NAME "avx512-auto"
#define CPU_DENSITY_VARIANT_WIDTH 8
#include "CpuDensityPassesImpl.h"

#include <algorithm>
#include <immintrin.h>

namespace DensityPlugin {
namespace CpuDensity {
namespace {

// Load 4 doubles from base + offset[l] for the 8 lanes l and transpose: v[c] = lanes' entry c.
inline void load4x8(const double* base, const int* offset, __m512d& v0, __m512d& v1, __m512d& v2, __m512d& v3) {
    __m512d p01 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(base + offset[0])), _mm256_load_pd(base + offset[1]), 1);
    __m512d p23 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(base + offset[2])), _mm256_load_pd(base + offset[3]), 1);
    __m512d p45 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(base + offset[4])), _mm256_load_pd(base + offset[5]), 1);
    __m512d p67 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(base + offset[6])), _mm256_load_pd(base + offset[7]), 1);
    // unpacklo(p01, p23) = [a0 of lanes 0 2, a2 of 0 2, a0 of 1 3, a2 of 1 3], and so on.
    __m512d t0 = _mm512_unpacklo_pd(p01, p23), t1 = _mm512_unpackhi_pd(p01, p23);
    __m512d t2 = _mm512_unpacklo_pd(p45, p67), t3 = _mm512_unpackhi_pd(p45, p67);
    const __m512i even = _mm512_set_epi64(13, 9, 12, 8, 5, 1, 4, 0), odd = _mm512_set_epi64(15, 11, 14, 10, 7, 3, 6, 2);
    v0 = _mm512_permutex2var_pd(t0, even, t2);
    v2 = _mm512_permutex2var_pd(t0, odd, t2);
    v1 = _mm512_permutex2var_pd(t1, even, t3);
    v3 = _mm512_permutex2var_pd(t1, odd, t3);
}

// The inverse for three vectors: subtract lane l's (x, y, z) from base[offset[l] .. + 2].
inline void subtract3x8(double* base, const int* offset, __m512d x, __m512d y, __m512d z) {
    const __m512d w = _mm512_setzero_pd();
    __m512d t0 = _mm512_unpacklo_pd(x, y), t1 = _mm512_unpackhi_pd(x, y);  // [x0 y0 x2 y2 ..], [x1 y1 x3 y3 ..]
    __m512d t2 = _mm512_unpacklo_pd(z, w), t3 = _mm512_unpackhi_pd(z, w);
    const __m512i first = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0), second = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
    __m512d q02 = _mm512_permutex2var_pd(t0, first, t2), q46 = _mm512_permutex2var_pd(t0, second, t2);
    __m512d q13 = _mm512_permutex2var_pd(t1, first, t3), q57 = _mm512_permutex2var_pd(t1, second, t3);
    __m256d lane[8] = {_mm512_castpd512_pd256(q02), _mm512_castpd512_pd256(q13), _mm512_extractf64x4_pd(q02, 1),
                       _mm512_extractf64x4_pd(q13, 1), _mm512_castpd512_pd256(q46), _mm512_castpd512_pd256(q57),
                       _mm512_extractf64x4_pd(q46, 1), _mm512_extractf64x4_pd(q57, 1)};
    for (int l = 0; l < 8; l++) {
        double* f = base + offset[l];
        _mm256_store_pd(f, _mm256_sub_pd(_mm256_load_pd(f), lane[l]));
    }
}

// Fraction t of distances r in their table intervals, and the offsets of their rows: 8 k for
// one type (rows of 8 doubles from the table of the one type pair), base + 12 k for several
// (rows of 12 doubles; base: the lane's type-pair table).
template <bool MULTI>
inline __m512d locate8(__m512d r, const Tables& tables, const int* base, int* rowOffset) {
    __m512d u = _mm512_mul_pd(_mm512_sub_pd(r, _mm512_set1_pd(tables.rlo)), _mm512_set1_pd(tables.invdr));
    u = _mm512_min_pd(_mm512_max_pd(u, _mm512_setzero_pd()), _mm512_set1_pd((double) tables.n));
    __m256i k = _mm256_min_epi32(_mm512_cvttpd_epi32(u), _mm256_set1_epi32(tables.n - 1));
    __m256i row = _mm256_slli_epi32(k, 3);
    if (MULTI)
        row = _mm256_add_epi32(_mm256_add_epi32(row, _mm256_slli_epi32(k, 2)), _mm256_load_si256((const __m256i*) base));
    _mm256_store_si256((__m256i*) rowOffset, row);
    return _mm512_sub_pd(u, _mm512_cvtepi32_pd(k));
}

// The offsets of the type-pair tables (t_i, t_j) of eight neighbours: rowsOfI[type[j]].
inline void pairTables8(const int* type, const int* rowsOfI, const int* js, int* base) {
    for (int l = 0; l < 8; l++)
        base[l] = rowsOfI[type[js[l]]];
}

inline __m512d cubic8(__m512d c0, __m512d c1, __m512d c2, __m512d c3, __m512d t) {
    return _mm512_fmadd_pd(_mm512_fmadd_pd(_mm512_fmadd_pd(c3, t, c2), t, c1), t, c0);
}

// d/dt: c1 + t (2 c2 + 3 t c3)
inline __m512d cubicSlope8(__m512d c1, __m512d c2, __m512d c3, __m512d t) {
    __m512d inner = _mm512_fmadd_pd(_mm512_mul_pd(_mm512_set1_pd(3.0), c3), t, _mm512_add_pd(c2, c2));
    return _mm512_fmadd_pd(inner, t, c1);
}

// Positions (minus the segment's particle i, shifted) of 8 neighbours: d = r_i - r_j, and m_j.
inline void separations8(const double* xyzm, const int* js, __m512d xi, __m512d yi, __m512d zi, __m512d& dx, __m512d& dy,
                         __m512d& dz, __m512d& mj, int* offset) {
    for (int l = 0; l < 8; l++)
        offset[l] = 4 * js[l];
    __m512d x, y, z;
    load4x8(xyzm, offset, x, y, z, mj);
    dx = _mm512_sub_pd(xi, x);
    dy = _mm512_sub_pd(yi, y);
    dz = _mm512_sub_pd(zi, z);
}

// minimumImage (CpuDensityPasses.h) for eight pairs: the canonical list in a periodic box.
inline void minimumImage8(const double* b, __m512d& dx, __m512d& dy, __m512d& dz) {
    const __m512d magic = _mm512_set1_pd(6755399441055744.0);
    const __m512d nc = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dz, _mm512_set1_pd(b[8])), magic), magic);
    dx = _mm512_fnmadd_pd(nc, _mm512_set1_pd(b[3]), dx);
    dy = _mm512_fnmadd_pd(nc, _mm512_set1_pd(b[4]), dy);
    dz = _mm512_fnmadd_pd(nc, _mm512_set1_pd(b[5]), dz);
    const __m512d nb = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dy, _mm512_set1_pd(b[7])), magic), magic);
    dx = _mm512_fnmadd_pd(nb, _mm512_set1_pd(b[1]), dx);
    dy = _mm512_fnmadd_pd(nb, _mm512_set1_pd(b[2]), dy);
    const __m512d na = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dx, _mm512_set1_pd(b[6])), magic), magic);
    dx = _mm512_fnmadd_pd(na, _mm512_set1_pd(b[0]), dx);
}

// The lanes of eight neighbours that are the padding particle.
inline __mmask8 padding8(const int* js, int dummy) {
    return _mm256_cmpeq_epi32_mask(_mm256_loadu_si256((const __m256i*) js), _mm256_set1_epi32(dummy));
}

inline __m512d squared8(__m512d dx, __m512d dy, __m512d dz) {
    return _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
}

// 1 / sqrt(r2) from the 14-bit estimate and two Newton steps (14 -> 28 -> 56 bits): within a
// few units in the last place, and much cheaper than vsqrtpd plus vdivpd, which share one
// unpipelined divider (about 16 cycles per 8 lanes each) and dominated the pair loops.
// r2 = 0 gives NaN (see distance8).
inline __m512d inverseRoot8(__m512d r2) {
    const __m512d half = _mm512_set1_pd(0.5), threeHalves = _mm512_set1_pd(1.5);
    const __m512d h = _mm512_mul_pd(half, r2);
    __m512d y = _mm512_rsqrt14_pd(r2);
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(h, y), y, threeHalves));
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(h, y), y, threeHalves));
    return y;
}

// r = r2 / sqrt(r2) from r2 and 1 / sqrt(r2), and 0 for coincident particles (r2 = 0, where
// the inverse root is NaN): their f(0) and phi(0) count like any other pair's.
inline __m512d distance8(__m512d r2, __m512d rinv) {
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(r2, _mm512_setzero_pd(), _CMP_NEQ_UQ), _mm512_mul_pd(r2, rinv));
}

// Pairs per block of the two-stage loops below (a multiple of 8).
const int Block = 64;

// Pass 1 in two stages per block of a segment's pairs (as pass 2 below: the table rows are
// found for the whole block before any is loaded).  MULTI: several types, rows of 12 doubles
// (f_ab, f_ba, phi_ab) from the tables of each lane's type pair.
template <bool MULTI, bool MINIMAGE>
void densityPassExplicit(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                         const int* neighbors, double* rho, double* scratch, std::vector<NearPair>& near, PairsWithin& inCutoff) {
    const double* xyzm = p.xyzm;
    const double* table = tables.coefficients + (MULTI ? 0 : tables.pairOffset[0]);
    const __m512d cutoff2 = _mm512_set1_pd(tables.cutoff2), rlo2 = _mm512_set1_pd(tables.rlo2);
    alignas(64) int offset[8], rowOffset[Block], base[8];
    alignas(64) double st[Block], sr2[Block], sm[Block];
    inCutoff.segments.clear();
    int used = 0;
    for (int s = 0; s < numSegments; s++) {
        const Segment& segment = segments[s];
        const int i = segment.i;
        const double* shift = p.shifts + 3 * segment.shift;
        const __m512d xi = _mm512_set1_pd(xyzm[4 * i] + shift[0]), yi = _mm512_set1_pd(xyzm[4 * i + 1] + shift[1]),
                      zi = _mm512_set1_pd(xyzm[4 * i + 2] + shift[2]), mi = _mm512_set1_pd(xyzm[4 * i + 3]);
        const int* rowsOfI = tables.pairOffset + (MULTI ? p.type[i] * tables.numTypes : 0);
        const int* js = neighbors + segment.start;
        const int count = segment.end - segment.start;
        // The terms of rho_i of the pairs within the cutoff, in list order (scratch), and
        // those pairs (within, for pass 2): compress-stored, so that a term's place is its rank.
        double* selfTerms = scratch;
        int* out = roomWithin(inCutoff, used, count, 8);
        int kept = 0;
        int nearCount = 0;
        for (int from = 0; from < count; from += Block) {
            const int size = std::min(Block, count - from);
            // Stage 1: distances and table rows.
            for (int k = 0; k < size; k += 8) {
                __m512d dx, dy, dz, mj;
                separations8(xyzm, js + from + k, xi, yi, zi, dx, dy, dz, mj, offset);
                if (MINIMAGE)
                    minimumImage8(p.box, dx, dy, dz);
                const __m512d r2 = squared8(dx, dy, dz);
                if (MULTI)
                    pairTables8(p.type, rowsOfI, js + from + k, base);
                _mm512_store_pd(st + k, locate8<MULTI>(distance8(r2, inverseRoot8(r2)), tables, base, rowOffset + k));
                _mm512_store_pd(sr2 + k, r2);
                _mm512_store_pd(sm + k, mj);
            }
            // Stage 2: f from the tables, into rho_i and (gathered and scattered) rho_j.
            for (int k = 0; k < size; k += 8) {
                const __m512d t = _mm512_load_pd(st + k);
                __m512d c0, c1, c2, c3;
                load4x8(table, rowOffset + k, c0, c1, c2, c3);
                const __m512d f = cubic8(c0, c1, c2, c3, t);  // f_ij (into rho_i)
                __m512d fji = f;                               // f_ji (into rho_j)
                if (MULTI) {
                    load4x8(table + 4, rowOffset + k, c0, c1, c2, c3);
                    fji = cubic8(c0, c1, c2, c3, t);
                }
                const __m512d r2 = _mm512_load_pd(sr2 + k);
                const __mmask8 within = _mm512_cmp_pd_mask(r2, cutoff2, _CMP_LT_OQ) & ~padding8(js + from + k, p.dummy);
                const __mmask8 exact = within & (_mm512_cmp_pd_mask(r2, rlo2, _CMP_LT_OQ) | _mm512_cmp_pd_mask(f, f, _CMP_UNORD_Q) |
                                                 _mm512_cmp_pd_mask(fji, fji, _CMP_UNORD_Q));
                const __m512d used = _mm512_maskz_mov_pd(within & ~exact, f);
                const __m512d usedji = (MULTI ? _mm512_maskz_mov_pd(within & ~exact, fji) : used);
                _mm512_mask_compressstoreu_pd(selfTerms + kept, within, _mm512_mul_pd(_mm512_load_pd(sm + k), used));
                _mm256_mask_compressstoreu_epi32(out + kept, within, _mm256_loadu_si256((const __m256i*) (js + from + k)));
                kept += __builtin_popcount(within);
                // The neighbours of one segment are distinct (the padding repeats the dummy, but
                // adds 0 to it), so a gather and a scatter do the eight updates at once.
                const __m256i jv = _mm256_loadu_si256((const __m256i*) (js + from + k));
                _mm512_i32scatter_pd(rho, jv, _mm512_fmadd_pd(mi, usedji, _mm512_i32gather_pd(jv, rho, 8)), 8);
                nearCount += __builtin_popcount(exact);
            }
        }
        __m512d sum = _mm512_setzero_pd();
        for (int k = 0; k < kept; k += 8) {
            const __mmask8 lanes = (kept - k >= 8 ? 0xFF : (__mmask8) ((1u << (kept - k)) - 1));
            sum = _mm512_add_pd(sum, _mm512_maskz_loadu_pd(lanes, selfTerms + k));
        }
        rho[i] += _mm512_reduce_add_pd(sum);
        closeWithin(segment, kept, 8, p.dummy, used, inCutoff);
        if (nearCount > 0)
            collectNearPairs<MULTI, MINIMAGE>(p, tables, segment, p.x[i] + shift[0], p.y[i] + shift[1], p.z[i] + shift[2], neighbors, near);
    }
}

// Pass 2 without virials (MULTI: several types, as pass 1), in two stages per block of a segment's pairs: first the
// separations, distances and table rows of the whole block, then the tables and forces.  In a
// single loop each lane's table load waits on its distance (gather, 1/sqrt, locate, through
// memory), a chain longer than the out-of-order window can hide; staged, the rows are known
// well before they are loaded.
template <bool MULTI, bool RPHI, bool MINIMAGE>
double forcePassExplicit(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                         const int* neighbors, const double* dFdrho, double* force) {
    const double* xyzm = p.xyzm;
    const double* table = tables.coefficients + (MULTI ? 0 : tables.pairOffset[0]);
    const int phiSlot = (MULTI ? 8 : 4);
    const __m512d cutoff2 = _mm512_set1_pd(tables.cutoff2), rlo2 = _mm512_set1_pd(tables.rlo2);
    const __m512d invdr = _mm512_set1_pd(tables.invdr), zero = _mm512_setzero_pd();
    const __m512d pairEnd = _mm512_set1_pd(tables.pairEnd);
    alignas(64) int offset[Block], rowOffset[Block], base[8];
    alignas(64) double sx[Block], sy[Block], sz[Block], sr[Block], srinv[Block], st[Block], sw[Block], swji[Block];
    double energy = 0.0;
    for (int s = 0; s < numSegments; s++) {
        const Segment& segment = segments[s];
        const int i = segment.i;
        const double* shift = p.shifts + 3 * segment.shift;
        const __m512d xi = _mm512_set1_pd(xyzm[4 * i] + shift[0]), yi = _mm512_set1_pd(xyzm[4 * i + 1] + shift[1]),
                      zi = _mm512_set1_pd(xyzm[4 * i + 2] + shift[2]), mi = _mm512_set1_pd(xyzm[4 * i + 3]);
        const __m512d fpi = _mm512_set1_pd(dFdrho[i]);
        const int* rowsOfI = tables.pairOffset + (MULTI ? p.type[i] * tables.numTypes : 0);
        __m512d fx = zero, fy = zero, fz = zero, pairEnergy = zero;
        for (int from = segment.start; from < segment.end; from += Block) {
            const int* js = neighbors + from;
            const int count = std::min(Block, segment.end - from);
            // Stage 1: geometry and table rows.
            for (int k = 0; k < count; k += 8) {
                __m512d dx, dy, dz, mj;
                separations8(xyzm, js + k, xi, yi, zi, dx, dy, dz, mj, offset + k);
                if (MINIMAGE)
                    minimumImage8(p.box, dx, dy, dz);
                const __m512d fpj = _mm512_i32gather_pd(_mm256_loadu_si256((const __m256i*) (js + k)), dFdrho, 8);
                const __m512d r2 = squared8(dx, dy, dz);
                const __m512d rinv = inverseRoot8(r2), r = distance8(r2, rinv);
                if (MULTI)
                    pairTables8(p.type, rowsOfI, js + k, base);
                _mm512_store_pd(st + k, locate8<MULTI>(r, tables, base, rowOffset + k));
                _mm512_store_pd(sx + k, dx);
                _mm512_store_pd(sy + k, dy);
                _mm512_store_pd(sz + k, dz);
                // Masked pairs (beyond the cutoff, closer than rlo: the latter are done exactly)
                // get r = +inf, which no test below passes.
                const __mmask8 use = _mm512_cmp_pd_mask(r2, cutoff2, _CMP_LT_OQ) & _mm512_cmp_pd_mask(r2, rlo2, _CMP_NLT_UQ) &
                                     ~padding8(js + k, p.dummy);
                _mm512_store_pd(sr + k, _mm512_mask_mov_pd(_mm512_set1_pd(INFINITY), use, r));
                _mm512_store_pd(srinv + k, rinv);
                if (MULTI) {
                    _mm512_store_pd(sw + k, _mm512_mul_pd(fpi, mj));    // F'_i m_j, times f'_ij
                    _mm512_store_pd(swji + k, _mm512_mul_pd(fpj, mi));  // F'_j m_i, times f'_ji
                }
                else
                    _mm512_store_pd(sw + k, _mm512_fmadd_pd(fpj, mi, _mm512_mul_pd(fpi, mj)));  // F'_i m_j + F'_j m_i
            }
            // Stage 2: tables, forces.
            for (int k = 0; k < count; k += 8) {
                const __m512d t = _mm512_load_pd(st + k), r = _mm512_load_pd(sr + k), rinv = _mm512_load_pd(srinv + k);
                __m512d f0, f1, f2, f3;
                load4x8(table, rowOffset + k, f0, f1, f2, f3);
                // sum over the two directions of F' m f' (times dr: the slopes are per unit t)
                __m512d densityTerm = _mm512_mul_pd(_mm512_load_pd(sw + k), cubicSlope8(f1, f2, f3, t));
                if (MULTI) {
                    load4x8(table + 4, rowOffset + k, f0, f1, f2, f3);
                    densityTerm = _mm512_fmadd_pd(_mm512_load_pd(swji + k), cubicSlope8(f1, f2, f3, t), densityTerm);
                }
                __m512d phi = zero, dphidr = zero;
                if (_mm512_cmp_pd_mask(r, pairEnd, _CMP_LT_OQ) != 0) {
                    // (Skipped where phi's table is zero for all eight: short-ranged pair functions.)
                    __m512d q0, q1, q2, q3;
                    load4x8(table + phiSlot, rowOffset + k, q0, q1, q2, q3);
                    const __m512d tabulated = cubic8(q0, q1, q2, q3, t);
                    const __m512d tabulatedSlope = _mm512_mul_pd(cubicSlope8(q1, q2, q3, t), invdr);
                    // With RPHI the table holds r phi: phi = (r phi) / r, phi' = ((r phi)' - phi) / r.
                    phi = (RPHI ? _mm512_mul_pd(tabulated, rinv) : tabulated);
                    dphidr = (RPHI ? _mm512_mul_pd(_mm512_sub_pd(tabulatedSlope, phi), rinv) : tabulatedSlope);
                }
                const __m512d dEdr = _mm512_fmadd_pd(densityTerm, invdr, dphidr);
                const __mmask8 use = _mm512_cmp_pd_mask(r, _mm512_set1_pd(INFINITY), _CMP_LT_OQ) &
                                     _mm512_cmp_pd_mask(dEdr, dEdr, _CMP_ORD_Q);
                pairEnergy = _mm512_mask_add_pd(pairEnergy, use, pairEnergy, phi);
                const __mmask8 push = use & _mm512_cmp_pd_mask(r, zero, _CMP_GT_OQ);
                const __m512d scale = _mm512_maskz_mov_pd(push, _mm512_mul_pd(_mm512_sub_pd(zero, dEdr), rinv));
                const __m512d gx = _mm512_mul_pd(scale, _mm512_load_pd(sx + k)), gy = _mm512_mul_pd(scale, _mm512_load_pd(sy + k)),
                              gz = _mm512_mul_pd(scale, _mm512_load_pd(sz + k));
                fx = _mm512_add_pd(fx, gx);
                fy = _mm512_add_pd(fy, gy);
                fz = _mm512_add_pd(fz, gz);
                subtract3x8(force, offset + k, gx, gy, gz);
            }
        }
        energy += _mm512_reduce_add_pd(pairEnergy);
        force[4 * i] += _mm512_reduce_add_pd(fx);
        force[4 * i + 1] += _mm512_reduce_add_pd(fy);
        force[4 * i + 2] += _mm512_reduce_add_pd(fz);
    }
    return energy;
}

void densityPassAvx512(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                       const int* neighbors, double* rho, double* scratch, std::vector<NearPair>& near, PairsWithin& inCutoff) {
    const bool multi = (tables.numTypes > 1), image = (p.box != NULL);
    (multi ? (image ? densityPassExplicit<true, true> : densityPassExplicit<true, false>)
           : (image ? densityPassExplicit<false, true> : densityPassExplicit<false, false>))(p, tables, segments, numSegments,
                                                                                              neighbors, rho, scratch, near, inCutoff);
}

template <bool RPHI, bool MINIMAGE>
double forcePassExplicitTypes(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                              const int* neighbors, const double* dFdrho, double* force) {
    if (tables.numTypes > 1)
        return forcePassExplicit<true, RPHI, MINIMAGE>(p, tables, segments, numSegments, neighbors, dFdrho, force);
    return forcePassExplicit<false, RPHI, MINIMAGE>(p, tables, segments, numSegments, neighbors, dFdrho, force);
}

double forcePassAvx512(const Particles& p, const Tables& tables, const Segment* segments, int numSegments,
                       const int* neighbors, const double* dFdrho, double* force, double* virial, double* scratch) {
    if (virial != NULL)
        return forcePassDispatch(p, tables, segments, numSegments, neighbors, dFdrho, force, virial, scratch);
    const bool image = (p.box != NULL);
    if (tables.pairTimesR)
        return (image ? forcePassExplicitTypes<true, true> : forcePassExplicitTypes<true, false>)(p, tables, segments, numSegments,
                                                                                                neighbors, dFdrho, force);
    return (image ? forcePassExplicitTypes<false, true> : forcePassExplicitTypes<false, false>)(p, tables, segments, numSegments,
                                                                                              neighbors, dFdrho, force);
}

// selectWithin with 8 candidates at a time (compress-store of the indices that pass).
int selectWithin8(const double* x, const double* y, const double* z, int from, int to, double xi, double yi, double zi,
                  double radius2, int exclude, int* out) {
    const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi), r2 = _mm512_set1_pd(radius2);
    const __m256i step = _mm256_set1_epi32(8), skip = _mm256_set1_epi32(exclude);
    __m256i index = _mm256_add_epi32(_mm256_set1_epi32(from), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    int count = 0, j = from;
    for (; j < to; j += 8) {
        // The last, partial group by masked loads (cells hold a dozen particles or so: a scalar
        // tail would be as long as the vector part).
        const __mmask8 active = (to - j >= 8 ? 0xFF : (__mmask8) ((1u << (to - j)) - 1));
        const __m512d dx = _mm512_sub_pd(vx, _mm512_maskz_loadu_pd(active, x + j)),
                      dy = _mm512_sub_pd(vy, _mm512_maskz_loadu_pd(active, y + j)),
                      dz = _mm512_sub_pd(vz, _mm512_maskz_loadu_pd(active, z + j));
        __mmask8 pass = active & _mm512_cmp_pd_mask(squared8(dx, dy, dz), r2, _CMP_LT_OQ) & ~_mm256_cmpeq_epi32_mask(index, skip);
        _mm256_mask_compressstoreu_epi32(out + count, pass, index);
        count += __builtin_popcount(pass);
        index = _mm256_add_epi32(index, step);
    }
    return count;
}

} // namespace

PassFunctions passFunctionsAvx512() {
    return PassFunctions{densityPassAvx512, forcePassAvx512, "avx512", 8, selectWithin8};
}

} // namespace CpuDensity
} // namespace DensityPlugin
