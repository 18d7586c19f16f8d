#ifndef OPENMM_CPU_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_
#define OPENMM_CPU_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_

/* The CustomDensityForce kernel of OpenMM's CPU platform. */

#include "CpuClusterPairs.h"
#include "CpuDensityBreakpoints.h"
#include "CpuDensityNeighborList.h"
#include "CpuDensityPasses.h"
#include "internal/DensityTables.h"
#include "CpuEmbeddingTables.h"
#include "CustomDensityKernels.h"
#include "CpuPlatform.h"
#include "internal/DensityExpressions.h"
#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * The CPU platform's kernel.  It computes in double precision throughout (positions, tables,
 * sums, forces), like the Reference kernel, and keeps its two passes; energies agree with the
 * Reference kernel's to about 1e-12 (relative; the tables' bound is 1e-10 per function value).
 * What differs is how the work is organised:
 *
 *  - a Verlet half list of the pairs closer than cutoff + skin (skin = cutoff / 10), built
 *    through a cell grid by every thread for its own particles, reused until some particle has
 *    moved more than skin / 2 or the box has changed.  By default it is the canonical list
 *    (CpuDensityNeighborList.h): particles in System order, each pair under an owner chosen
 *    from the two indices, neighbours sorted, each pair's minimum image computed in the loops,
 *    and every sum formed over the pairs within the cutoff in list order (pass 1 moves them to
 *    the front and hands them to pass 2), so that the same positions give the same
 *    forces, bitwise, wherever the list was built (a run restored from a checkpoint continues
 *    the original exactly; the number of threads is chosen from the number of particles).
 *    OPENMM_DENSITY_CPU_DETERMINISTIC=0 (and the cluster pairs) use the fast list instead:
 *    particles sorted by cell (Morton order), periodic images resolved by a shift per list
 *    segment;
 *  - f and phi (or r phi) are read from cubic Hermite tables built at the first evaluation and
 *    rebuilt when a global parameter they use changes (DensityTables: the error is checked
 *    against exact values at build time to be at most 1e-10 of the functions' magnitude);
 *    pairs nearer than the table's start or in intervals where the bound is not met (kinks,
 *    steps), and all pairs when no table is accepted or with NoCutoff, are evaluated exactly
 *    with Lepton (one copy of the expressions per thread);
 *  - F(rho) and F'(rho) are read from tables of the densities in use, per type whose particles
 *    share one weight (CpuEmbeddingTables: same error bound), rebuilt when a density leaves
 *    their range; otherwise (and in flagged intervals) they are evaluated exactly with Lepton;
 *  - the pair loops are vectorised by the compiler (AVX-512, AVX2 or SSE2, chosen at run
 *    time; with AVX-512 and no virials, loops written with intrinsics that load whole table
 *    rows and particle records instead of gathering, CpuDensityPassesAvx512.cpp) and spread
 *    over the CPU platform's thread pool (its Threads property), which an evaluation visits
 *    once when the list can be reused: copying the positions, checking the list, both
 *    passes, with barriers between (CpuDensityThreads.h).
 *
 * A system with fewer than 20000 listed pairs per thread of the pool (with the canonical list:
 * fewer than 1000 particles per thread) runs on the calling thread alone (a visit of the pool
 * costs more than such pair loops gain from it).
 *
 * A second pair structure, cluster pairs (CpuClusterPairs.h), can carry both passes (not the
 * virials, which stay on the half list); chooseClusters() decides after each list build.
 *
 * Environment variables (for tests and comparisons): OPENMM_DENSITY_CPU_ISA (generic, avx2,
 * avx512, avx512-auto), OPENMM_DENSITY_CPU_CLUSTERS (1 or 0: cluster pairs or the half list,
 * whatever chooseClusters() says), OPENMM_DENSITY_CPU_DETERMINISTIC=0 (the fast list),
 * OPENMM_DENSITY_CPU_TABLES=0 (every pair exactly),
 * OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD (that 20000; 0: always every thread),
 * OPENMM_DENSITY_CPU_SKIN (the skin as a fraction of the cutoff), OPENMM_DENSITY_CPU_VERBOSE=1
 * (the table search on stderr).
 *
 * Parameter derivatives, per-particle energies and the exact pair terms are the shared physics of
 * internal/DensityPhysics.h, which the Reference kernel uses too (same checks, same messages).
 */
class CpuCalcCustomDensityForceKernel : public CalcCustomDensityForceKernel {
public:
    CpuCalcCustomDensityForceKernel(std::string name, const OpenMM::Platform& platform, OpenMM::ContextImpl& context);
    ~CpuCalcCustomDensityForceKernel();
    void initialize(const OpenMM::System& system, const CustomDensityForce& force) override;
    double execute(OpenMM::ContextImpl& context, bool includeForces, bool includeEnergy) override;
    void copyParametersToContext(OpenMM::ContextImpl& context, const CustomDensityForce& force) override;
    void getDensities(OpenMM::ContextImpl& context, std::vector<double>& densities) override;
    void getParticleVirials(OpenMM::ContextImpl& context, std::vector<std::vector<double> >& virials) override;
    /** F(rho_i) + 1/2 sum_j phi_ij for every particle (pairs evaluated exactly). */
    void getParticleEnergies(OpenMM::ContextImpl& context, std::vector<double>& energies) override;
    /** How this kernel evaluates the force (see CustomDensityForce::getKernelDiagnostics). */
    void getDiagnostics(OpenMM::ContextImpl& context, std::map<std::string, std::string>& diagnostics) override;
    /** How f and phi are evaluated (table grid and error, or why not tabulated). */
    const std::string& getTableDescription() const {
        return tableDescription;
    }
    /** Bytes this kernel holds, for memory reports. */
    size_t getMemoryBytes() const;
    /** Number of neighbour list builds so far. */
    int getNumListBuilds() const {
        return numListBuilds;
    }
    /** The instruction set of the pair loops in use. */
    const char* getInstructionSet() const {
        return passes.name;
    }
private:
    struct ThreadData;
    struct ThreadPairs;
    /** Positions, neighbour list, parameters and tables for the current state. */
    void prepare(OpenMM::ContextImpl& context);
    /** Before pass 1: prepare(), then beginPasses(). */
    void beginEvaluation(OpenMM::ContextImpl& context);
    /** The self densities and the views the passes read. */
    void beginPasses();
    /** The part of prepare() that does not depend on positions: parameters, tables. */
    void prepareParameters(OpenMM::ContextImpl& context);
    /** Pass 1: rho, F and F' of every particle (sorted order); returns sum_i F. */
    double computeDensities(OpenMM::ContextImpl& context);
    /** Pass 2: pair forces, phi and (optionally) virials, added to the outputs (System order). */
    double computePairTerms(std::vector<OpenMM::Vec3>* forces, std::vector<std::vector<double> >* virials);
    /** Both passes in one visit of the thread pool; returns the energy. */
    double computeEnergyAndForces(OpenMM::ContextImpl& context, std::vector<OpenMM::Vec3>* forces);
    // The phases of the passes, per thread, and what follows them on the calling thread.
    void densityThread(int thread);
    void embeddingThread(int thread);
    double finishDensities();
    void forceThread(int thread, bool virial);
    void gatherThread(int thread, std::vector<OpenMM::Vec3>* forces, std::vector<std::vector<double> >* virials);
    double pairEnergy() const;
    void computeParameterDerivatives(OpenMM::ContextImpl& context);
    template <class Visit>
    void forEachPair(int thread, Visit visit);
    /** r_i - r_j of a near pair (its image shift included). */
    void nearSeparation(const CpuDensity::NearPair& pair, double& dx, double& dy, double& dz) const;
    void exactPairDensity(ThreadData& data, int i, int j, double r);
    void exactPairForce(ThreadData& data, int i, int j, double dx, double dy, double dz, double r2, bool virial);
    /** body(thread) on every thread; throws the first thread's error. */
    void runThreads(const std::function<void(int)>& body);
    /** The phases one after another in one visit of the pool, the threads meeting at a barrier
     * between them; after an error no further phase runs.  Returns the first phase that
     * recorded an error, or -1. */
    int runPhases(const std::vector<std::function<void(int)> >& phases);
    std::atomic<bool> stopPhases{false};  // set by a phase: runPhases runs no further phase
    /** Throw the error of the first thread that recorded one in phases fromPhase..toPhase. */
    void throwThreadError(int fromPhase, int toPhase);
    void refreshParticles();
    /** Size threadData to the team. */
    void setTeamData();
    /** After a list build: the team for this many pairs; true if it changed (rebuild the list). */
    bool chooseTeamSize();
    void setEmbeddingWeights();
    CpuDensity::Particles particleView() const;
    /** The box for each pair's minimum image (the canonical list in a periodic box), else NULL. */
    const double* imageBox() const;
    /** After a list build: whether the passes run on the cluster pairs (the rule is in the .cpp). */
    bool chooseClusters() const;

    OpenMM::CpuPlatform::PlatformData& cpuData;
    ThreadTeam team;             // the pool's threads, or the calling thread alone (small systems)
    long minPairsPerThread = 0;  // below this many listed pairs per pool thread: the calling thread alone
    std::unique_ptr<DensityExpressions> expressions;
    std::vector<ThreadData> threadData;
    CpuDensityNeighborList list;
    DensityTables tables;  // f and phi
    CpuDensity::PassFunctions passes;
    CpuClusterPairs clusters;                  // the second pair structure (CpuClusterPairs.h)
    CpuDensity::ClusterFunctions clusterPasses;
    int clusterSetting = -1;                   // OPENMM_DENSITY_CPU_CLUSTERS: 1 on, 0 off, -1 chooseClusters()
    bool useClusters = false;                  // both passes (without virials) on the cluster pairs
    CpuDensity::ReducedBox reducedBox{};       // the periodic box of the last prepare()
    CustomDensityForce::NonbondedMethod method;
    double cutoff = 0, skin = 0;
    bool includeSelf = true;
    bool tablesAllowed = true, tablesValid = false, useTables = false, particlesChanged = true;
    std::string tableDescription;
    std::vector<double> parameterValues;
    std::vector<bool> tablesUseParameter;
    std::vector<double> knotSpacings;  // of tabulated functions of r, for table grids
    TableBreakpoints breakpoints;      // where f and phi switch branch: evaluated exactly
    CpuEmbeddingTables embeddingTables;
    std::vector<bool> embeddingUsesParameter;
    std::vector<double> sortedWeight, selfDensity, rho, dFdrho;  // sorted order (selfDensity: per type)
    std::vector<double> embeddingEnergy;  // F(rho) of the last pass 1, sorted order (per-particle energies)
    std::vector<int> sortedType, rank;                            // rank: System index -> sorted index
    CpuDensity::Particles currentParticles;  // what the passes of the current evaluation read
    DensityTableLayout currentTables;
    int numListBuilds = 0, numTableBuilds = 0;
};

} // namespace DensityPlugin

#endif
