#ifndef OPENMM_CPU_CLUSTER_PASSES_H_
#define OPENMM_CPU_CLUSTER_PASSES_H_

/* The pair loops of the CPU kernel's cluster-pair structure (CpuClusterPairs.h), as plain
 * functions on plain arrays, compiled once per instruction set like CpuDensityPasses.h.
 * Double precision throughout. */

#include "CpuDensityPasses.h"
#include <cstdint>
#include <vector>

namespace DensityPlugin {
namespace CpuDensity {

/**
 * A pair of clusters of `width` particles (cluster c holds slots c * width .. c * width +
 * width - 1), the j-cluster seen through an image shift (an index into ClusterParticles::shifts,
 * added to the i-cluster's positions as in Segment).  Bit (li * width + lj) of mask says that
 * the half list holds the particle pair (slot li of cluster i, slot lj of cluster j) with this
 * shift: exactly the half list's pairs are computed, each once, whatever the clusters' overlap
 * (a cluster with itself included).  Pairs beyond the cutoff are masked again by distance.
 */
struct ClusterPair {
    int i, j, shift;
    uint64_t mask;
};

/** Particle data in slot order: `width` consecutive slots per cluster; padding slots sit far
 * away with weight 0 and no mask bits. */
struct ClusterParticles {
    const double *x, *y, *z;  // positions (the half list's wrapped ones)
    const double* m;          // density weights
    const double* dFdrho;     // F'(rho), for pass 2
    const int* type;          // compact type indices
    const int* sorted;        // slot -> the half list's sorted index (N for a padding slot)
    const double* shifts;     // 27 periodic image shifts (x, y, z), as Particles::shifts
};

/**
 * Pass 1 over cluster pairs: rho[slot] += m_j f_ij(r) for every pair in the masks with
 * rlo <= r < rc, both ways.  Pairs with r < rlo or in an interval flagged for exact evaluation
 * (within the cutoff) are appended to near, with the half list's sorted indices, for the
 * caller's exact evaluation.  Returns the number of lanes that were within the cutoff
 * (for the masked-lane fraction).
 */
typedef long (*ClusterDensityFunction)(const ClusterParticles& particles, const Tables& tables, const ClusterPair* pairs,
                                       int numPairs, double* rho, std::vector<NearPair>& near);
/**
 * Pass 2 over the same cluster pairs: pair forces added to fx, fy, fz (slot order; on i, and
 * the opposite on j); returns the sum of phi.  Near pairs are skipped (evaluated exactly by the
 * caller).
 */
typedef double (*ClusterForceFunction)(const ClusterParticles& particles, const Tables& tables, const ClusterPair* pairs,
                                       int numPairs, double* fx, double* fy, double* fz);

struct ClusterFunctions {
    ClusterDensityFunction density;
    ClusterForceFunction force;
    const char* name;
    int width;  // particles per cluster
};

ClusterFunctions clusterFunctionsGeneric();  // clusters of 4, loops vectorised for SSE2
ClusterFunctions clusterFunctionsAvx2();     // clusters of 4 (one AVX2 vector of doubles)
ClusterFunctions clusterFunctionsAvx512();   // clusters of 4 with AVX-512 instructions (8 filled too few lanes)
/** The cluster loops of the instruction set the half list's passes use (PassFunctions::name). */
ClusterFunctions selectClusterFunctions(const char* passesName);

} // namespace CpuDensity
} // namespace DensityPlugin

#endif
