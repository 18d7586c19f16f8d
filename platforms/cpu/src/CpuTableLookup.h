#ifndef OPENMM_DENSITY_CPU_TABLE_LOOKUP_H_
#define OPENMM_DENSITY_CPU_TABLE_LOOKUP_H_

/* Reading the checked cubic tables (internal/DensityTableLayout.h) in the CPU pair loops: one
 * copy for the half-list loops (CpuDensityPassesImpl.h) and the cluster-pair loops
 * (CpuClusterPassesImpl.h).  The functions sit in an unnamed namespace on purpose: each pass
 * file includes them into a translation unit compiled for its own instruction set. */

namespace DensityPlugin {
namespace CpuDensity {
namespace {

// Interval index and fraction t of a distance.  Distances outside [rlo, rc] are clamped
// (their contributions are masked off by the caller).  Table entries are addressed by integer
// offsets from the table start, not through pointers: GCC 12 recognises table[index] as a
// gather, but not loads through a pointer computed per lane.
inline int locate(double r, double rlo, double invdr, double top, int last, double& t) {
    double u = (r - rlo) * invdr;
    u = (u < 0.0 ? 0.0 : u);
    u = (u > top ? top : u);
    int k = (int) u;
    k = (k > last ? last : k);
    t = u - k;
    return k;
}

// The cubic c0 + t (c1 + t (c2 + t c3)) whose coefficients start at table[at], and d/dt of it.
// An interval flagged for exact evaluation has c1 = NaN in its density functions: the value
// and slope come out NaN there, which the loops detect.
inline double cubic(const double* __restrict table, int at, double t) {
    return table[at] + t * (table[at + 1] + t * (table[at + 2] + t * table[at + 3]));
}

inline double cubicSlope(const double* __restrict table, int at, double t) {
    return table[at + 1] + t * (2.0 * table[at + 2] + 3.0 * t * table[at + 3]);
}

} // namespace
} // namespace CpuDensity
} // namespace DensityPlugin

#endif
