#ifndef OPENMM_CPU_CLUSTER_PAIRS_H_
#define OPENMM_CPU_CLUSTER_PAIRS_H_

/* The CPU kernel's second pair structure: particles in spatial clusters of 4 (an AVX2 vector
 * of doubles; 8, an AVX-512 one, filled fewer lanes) and a list of cluster pairs, in the
 * manner of GROMACS' nbnxm kernels. */

#include "CpuClusterPasses.h"
#include "CpuDensityNeighborList.h"
#include "CpuDensityThreads.h"
#include <vector>

namespace DensityPlugin {

/**
 * Clusters and cluster pairs derived from the Verlet half list (CpuDensityNeighborList) each
 * time it is built:
 *
 *  - each thread's particles (the list's range first(t) .. first(t+1), Morton-ordered cells)
 *    are split into clusters of `width` by recursive halving along the longest side of their
 *    bounding box (a k-d tree whose leaves hold `width` particles; only the thread's last
 *    cluster is partly padding), and given slots: cluster c holds slots c * width ..
 *    c * width + width - 1, where positions, weights, types and F' are stored contiguously;
 *  - each listed pair (i, j, shift) of the thread's segments sets one bit of the mask of the
 *    cluster pair (cluster of i, cluster of j, shift): the cluster loops compute exactly the
 *    half list's pairs, each once, so the threads' shares, the exact-evaluation fallback (near
 *    pairs, reported with the list's sorted indices) and the cutoff test are the half list's;
 *  - a thread's cluster pairs are ordered by i-cluster, then j-cluster and shift, so that a
 *    list built from the same half list gives the same sums in the same order.
 *
 * The passes accumulate into per-thread arrays in slot order, then add them into the kernel's
 * per-thread buffers (sorted order): rho, and forces as (x, y, z, unused) per particle.
 */
class CpuClusterPairs {
public:
    struct ThreadClusters {
        std::vector<CpuDensity::ClusterPair> pairs;
        int slotLow = 0, slotHigh = 0;  // the slots the thread's pairs touch (whole clusters)
        CpuDensity::AlignedDoubles rho, fx, fy, fz;  // slot order
        long lanesWithinCutoff = 0;     // of the last density pass
    };
    /** Clusters and pairs from a freshly built list (which holds its positions). */
    void build(const CpuDensityNeighborList& list, const CpuDensity::ClusterFunctions& functions, ThreadTeam& team);
    bool isBuilt() const {
        return built;
    }
    void invalidate() {
        built = false;
    }
    /** Weights and types (the list's sorted order, the dummy N included). */
    void setParticles(const std::vector<double>& sortedWeight, const std::vector<int>& sortedType);
    /** Positions of thread's share (of numThreads) of the slots, from the list's x, y, z. */
    void copyPositions(const CpuDensityNeighborList& list, int thread, int numThreads);
    /** F'(rho) of sorted particle k, for pass 2. */
    void setDFdrho(int k, double value) {
        dFdrho[slotOf[k]] = value;
    }
    /** Pass 1 over thread's cluster pairs, added to rho (sorted order). */
    void densityPass(int thread, const CpuDensity::Tables& tables, double* rho, std::vector<CpuDensity::NearPair>& near);
    /** Pass 2 over thread's cluster pairs, added to force (x, y, z, unused per sorted particle);
     * returns the sum of phi. */
    double forcePass(int thread, const CpuDensity::Tables& tables, double* force);
    const std::vector<ThreadClusters>& getThreadClusters() const {
        return threads;
    }
    int getWidth() const {
        return width;
    }
    int getNumClusters() const {
        return numClusters;
    }
    /** Bytes held (capacity), for memory reports. */
    size_t getMemoryBytes() const;
private:
    void clusterThread(const CpuDensityNeighborList& list, int thread);
    void pairThread(const CpuDensityNeighborList& list, int thread);
    CpuDensity::ClusterParticles view() const;
    CpuDensity::ClusterFunctions functions{};
    bool built = false;
    int width = 4, numParticles = 0, numClusters = 0;
    std::vector<int> clusterBase;          // per list thread: its first cluster (numThreads + 1 entries)
    std::vector<int> slotOf, sortedOf;     // sorted index -> slot; slot -> sorted index (N: padding)
    CpuDensity::AlignedDoubles x, y, z, m, dFdrho;  // slot order
    std::vector<int> type;                 // slot order
    const double* shifts = nullptr;        // the list's image shifts
    std::vector<ThreadClusters> threads;
};

} // namespace DensityPlugin

#endif
