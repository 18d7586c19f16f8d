#ifndef OPENMM_CPU_DENSITY_NEIGHBOR_LIST_H_
#define OPENMM_CPU_DENSITY_NEIGHBOR_LIST_H_

/* The CPU kernel's Verlet list: a half list (each pair once) of the pairs closer than
 * cutoff + skin, built through a cell grid and reused until some particle has moved more
 * than skin / 2 (or the periodic box has changed). */

#include "CpuDensityPasses.h"
#include "CpuDensityThreads.h"
#include "openmm/Vec3.h"
#include <vector>

namespace DensityPlugin {

/**
 * Two forms, chosen by setCanonical() before a build:
 *
 * Canonical (the kernel's default): the same positions give the same forces, bitwise, from
 * whatever positions the list was built (a run restored from a checkpoint builds its list
 * elsewhere than the original run did, and must continue it exactly).  Particles stay in
 * System order at their given coordinates; pair (i, j) is listed once, under i or j by a rule
 * of the two indices alone (the lower index if i + j is odd, else the higher: each particle
 * owns about half its pairs, whatever the System's order); each particle's neighbours are one
 * segment, sorted by index; in a periodic box each pair takes its minimum image in the pair
 * loops (Particles::box).  With the passes' sums over the pairs within the cutoff, in lanes
 * given by their rank among those pairs (CpuDensityPasses.h), a list built elsewhere differs
 * only in pairs beyond the cutoff, which change nothing.
 *
 * Fast (OPENMM_DENSITY_CPU_DETERMINISTIC=0, and the cluster pairs): particles sorted by cell
 * (for locality); in a periodic box the list is built after wrapping every particle into the
 * box, and each pair is stored with the lattice shift that makes it the minimum image, so that
 * the pair loops need no minimum-image arithmetic: particle k (sorted) is at
 * positions[order[k]] + wrap[k], and a segment's shift is added to its particle i.  Sums then
 * follow the cell order of the positions the list was built from.
 *
 * Thread t owns the particles [first(t), first(t+1)) and the segments listing their pairs.
 */
class CpuDensityNeighborList {
public:
    struct ThreadList {
        std::vector<CpuDensity::Segment> segments;
        std::vector<int> neighbors;
        int low = 0, high = 0;      // every particle a segment touches lies in [low, high)
        int longestSegment = 0;
        int rowBegin = 0, rowEnd = 0;   // all pairs: this thread visits (i, j > i) for i in [rowBegin, rowEnd)
    };
    /**
     * Build the list of pairs closer than radius.  box is NULL for a non-periodic system.
     * With allPairs (no cutoff) nothing is listed: each thread visits the pairs (i, j > i) of
     * its rows, chosen so that the threads get equal numbers of pairs, in System order.
     * Every segment is padded to a multiple of passes.width (the vector width of the pair loops)
     * with the dummy particle N, which sits far from everything (x, y, z have N + 1 entries).
     */
    void build(const std::vector<OpenMM::Vec3>& positions, const OpenMM::Vec3* box, double radius, bool allPairs,
               const CpuDensity::PassFunctions& passes, ThreadTeam& threads);
    /** Whether the list is still valid for new positions (built, same box, nobody moved more
     * than skin / 2); if so, the positions are copied in (x, y, z, xyzm) on the way.  Also
     * reports whether every coordinate is finite. */
    bool update(const std::vector<OpenMM::Vec3>& positions, const OpenMM::Vec3* box, double skin,
                ThreadTeam& threads, bool& allFinite);
    /** update() in parts, for a caller that runs them on its own threads: thread's share of
     * the copy (of numThreads(), the list's), its largest squared displacement and whether its
     * coordinates are finite; then the decision, from every thread's largest displacement. */
    void updateThread(const std::vector<OpenMM::Vec3>& positions, int thread, double& largest, bool& finite);
    bool stillValid(int numParticles, const OpenMM::Vec3* box, double skin, const std::vector<double>& largest) const;
    /** The canonical form (see above) for the next build; the default is the fast one. */
    void setCanonical(bool value) {
        if (value != canonical)
            built = false;
        canonical = value;
    }
    bool isCanonical() const {
        return canonical;
    }
    /** Whether the list is built, for numParticles particles. */
    bool isCurrent(int numParticles) const {
        return built && numParticles == (int) builtPositions.size();
    }
    /** The number of threads the list was built for. */
    int getNumThreads() const {
        return numThreads;
    }
    /** Copy positions into the sorted, wrapped structure-of-arrays x, y, z (and xyzm). */
    void copyPositions(const std::vector<OpenMM::Vec3>& positions, ThreadTeam& threads);
    /** Set the weights (sorted order, N + 1 with the dummy's 0) in the fourth entries of xyzm. */
    void setWeights(const std::vector<double>& sortedWeights);
    int getNumParticles() const {
        return order.size();
    }
    /** first(t): the first sorted particle of thread t (first(numThreads) = N). */
    int first(int thread) const {
        return (int) ((long long) order.size() * thread / numThreads);
    }
    /** Sorted index -> the particle's index in the System. */
    const std::vector<int>& getOrder() const {
        return order;
    }
    const std::vector<ThreadList>& getThreadLists() const {
        return lists;
    }
    const double* getShifts() const {
        return shifts;
    }
    /** Bytes held (capacity), for memory reports. */
    size_t getMemoryBytes() const;
    std::vector<double> x, y, z;
    CpuDensity::AlignedDoubles xyzm;  // (x, y, z, m) per sorted particle, the dummy N included
    std::vector<int> order;
private:
    void sortIntoCells(const std::vector<OpenMM::Vec3>& positions, const OpenMM::Vec3* box, double radius, bool allPairs);
    void buildThread(int thread, const OpenMM::Vec3* box, double radius, bool allPairs, const CpuDensity::PassFunctions& passes);
    void buildCanonicalThread(int thread, const OpenMM::Vec3* box, double radius, const CpuDensity::PassFunctions& passes);
    void allPairRows(int thread, ThreadList& list) const;
    /** The cell at offset (ox, oy, oz) from cell (cx, cy, cz): its rank (Morton order) and the
     * image shift that brings it next to the first; false beyond a non-periodic grid. */
    bool neighborCell(int cx, int cy, int cz, int ox, int oy, int oz, bool periodic, int& rank, int& shift) const;
    void useSystemOrder();
    int numThreads = 1;
    bool built = false, canonical = false;
    // The canonical form's search: wrapped positions in cell order (searchX..), the particle of
    // each (searchOrder) and the place of each particle (searchRank).
    std::vector<double> searchX, searchY, searchZ;
    std::vector<int> searchOrder, searchRank;
    int largestCell = 0;
    std::vector<double> wrapX, wrapY, wrapZ;   // per sorted particle
    std::vector<OpenMM::Vec3> builtPositions;  // per System particle, when built
    OpenMM::Vec3 builtBox[3];
    bool builtPeriodic = false;
    int cells[3] = {1, 1, 1};
    std::vector<int> cellRank;                 // cell (x fastest, then y, z) -> its place in Morton order
    std::vector<int> cellStart;                // sorted particles of the cell of rank r: [cellStart[r], cellStart[r + 1])
    std::vector<int> cellOf;                   // per sorted particle: its cell (x fastest)
    std::vector<ThreadList> lists;
    double shifts[27 * 3];
};

} // namespace DensityPlugin

#endif
