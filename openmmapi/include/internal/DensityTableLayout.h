#ifndef OPENMM_DENSITY_TABLE_LAYOUT_H_
#define OPENMM_DENSITY_TABLE_LAYOUT_H_

/* The layout of the checked cubic tables of f and phi (internal/DensityTables.h), as plain
 * data that pair loops read (no OpenMM or Lepton types). */

namespace DensityPlugin {

/**
 * Cubic Hermite tables of f and phi on a uniform grid r_k = rlo + k / invdr, k = 0..n, built
 * from exact values and derivatives (see DensityTables.h).  For the ordered type pair (a, b)
 * the table starts at coefficients + pairOffset[a * numTypes + b] (type pairs with the same
 * three functions share one block: with many types most offsets are equal); each interval holds
 * `stride` doubles: the four coefficients c0..c3 of f_ab (p(t) = c0 + t(c1 + t(c2 + t c3)),
 * t in [0,1)), then (stride 12 only) those of f_ba, then those of phi_ab (or of r phi_ab, see
 * pairTimesR).  With a single type,
 * stride is 8 and f_ba = f_ab is not stored.
 */
struct DensityTableLayout {
    const double* coefficients;
    const int* pairOffset;
    int numTypes, stride, n;
    double rlo, invdr, cutoff2, rlo2;
    int pairTimesR;  // 1: the pair table holds r phi(r) (phi = table / r), 0: phi(r)
    double pairEnd;  // phi's coefficients are all zero from this distance on
};

} // namespace DensityPlugin

#endif
