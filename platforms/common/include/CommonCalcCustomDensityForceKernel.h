#ifndef OPENMM_COMMON_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_
#define OPENMM_COMMON_CALC_CUSTOM_DENSITY_FORCE_KERNEL_H_

/* The GPU kernel of CustomDensityForce, written once against OpenMM's common compute API
 * (ComputeContext, ComputeArray, ComputeProgram): the OpenCL and CUDA factories create it. */

#include "CustomDensityKernels.h"
#include "internal/DensityModel.h"
#include "openmm/common/ComputeArray.h"
#include "openmm/common/ComputeContext.h"
#include "openmm/common/ComputeKernel.h"
#include "openmm/common/ComputeProgram.h"
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace DensityPlugin {

/**
 * A device kernel and its argument list, built in the device function's order by add().  The
 * arguments that are set again per evaluation are added under a role (add(role, value), or
 * mark(role) before the first of a group such as the five box vectors) and set by that role:
 * the index is the one the list had when the argument was added, so inserting or removing an
 * argument cannot leave a later set() on the wrong argument.  Setting a role that was never
 * added throws.
 */
class DensityKernelArguments {
public:
    enum Role {
        StoreReference,  ///< findBlockBounds: keep these positions as the reference
        NumCandidates,   ///< findBlockPairs: the candidate list's length
        MaxBlockPairs,   ///< every pass: the block-pair list's capacity
        MaxTilePairs,    ///< findTilePairsSerial: the pair lists' capacity
        Box,             ///< the first of the five box arguments (DENSITY_BOX_ARGS)
        NumRoles
    };
    DensityKernelArguments() : numArgs(0) {
        for (int& i : index)
            i = -1;
    }
    void create(OpenMM::ComputeProgram& program, const std::string& name) {
        kernel = program->createKernel(name);
        numArgs = 0;
        for (int& i : index)
            i = -1;
    }
    template <class T>
    typename std::enable_if<std::is_trivially_copyable<T>::value>::type add(const T& value) {
        kernel->addArg(value);
        numArgs++;
    }
    void add(OpenMM::ArrayInterface& value) {
        kernel->addArg(value);
        numArgs++;
    }
    /** The next argument added has this role. */
    void mark(Role role) {
        index[role] = numArgs;
    }
    template <class T>
    void add(Role role, const T& value) {
        mark(role);
        add(value);
    }
    /** The index of the (first) argument added with this role. */
    int indexOf(Role role) const;
    template <class T>
    void set(Role role, const T& value, int offset = 0) {
        kernel->setArg(indexOf(role) + offset, value);
    }
    void execute(int threads, int blockSize = -1) {
        kernel->execute(threads, blockSize);
    }
private:
    OpenMM::ComputeKernel kernel;
    int numArgs;
    int index[NumRoles];
};

/**
 * Evaluates a CustomDensityForce on a GPU (or any device of OpenMM's common compute API).
 * One evaluation is five device passes:
 *   1. findBlockBounds: boxes around blocks of 32 consecutive atoms (the force's Morton
 *      order), and whether an atom has moved half the skin since the candidates were built;
 *   2. findBlockPairs: of the candidate block pairs (within cutoff + skin, built on the host
 *      by a cell search when the atoms are sorted: DensityBlockCandidates.h), those closer
 *      than the cutoff now (the force's own list; the CPU devices' serial walk tests the
 *      candidates itself, and walks per-tile lists of the atom pairs within cutoff + skin
 *      that findTilePairsSerial builds when the candidates are new);
 *   3. computeDensities (pass 1): rho_i over those 32x32 tiles, fixed-point atomic sums;
 *   4. computeEmbedding: F(rho_i), F'(rho_i) per atom, with the non-finite check;
 *   5. computeForces (pass 2): phi' + F'_i m_j f'_ij + F'_j m_i f'_ji over the same tiles,
 *      into OpenMM's fixed-point force buffer, energies into its energy buffer.
 * Then one small read-back: the block-pair count (the list grows and the evaluation is
 * repeated if it overflowed), whether the candidates are stale (new ones, and the evaluation
 * again) and the first particle with a non-finite value, if any.
 */
class CommonCalcCustomDensityForceKernel : public CalcCustomDensityForceKernel {
public:
    CommonCalcCustomDensityForceKernel(std::string name, const OpenMM::Platform& platform, OpenMM::ComputeContext& cc,
                                       const OpenMM::System& system);
    ~CommonCalcCustomDensityForceKernel();
    void initialize(const OpenMM::System& system, const CustomDensityForce& force) override;
    double execute(OpenMM::ContextImpl& context, bool includeForces, bool includeEnergy) override;
    void copyParametersToContext(OpenMM::ContextImpl& context, const CustomDensityForce& force) override;
    void getDensities(OpenMM::ContextImpl& context, std::vector<double>& densities) override;
    void getParticleVirials(OpenMM::ContextImpl& context, std::vector<std::vector<double> >& virials) override;
    void getParticleEnergies(OpenMM::ContextImpl& context, std::vector<double>& energies) override;
    /** How the last evaluation of this Context ran: tiles, precision, blocks, block pairs, memory. */
    void getDiagnostics(OpenMM::ContextImpl& context, std::map<std::string, std::string>& diagnostics) override;

private:
    std::map<std::string, std::string> lastDiagnostics;  // of the last evaluation
    class ForceInfo;
    class ReorderListener;
    /** Which passes an evaluation runs. */
    enum Passes {
        DensitiesOnly,    ///< passes 1-4 (getDensities)
        ForcesAndEnergy,  ///< everything, into the context's buffers (execute)
        PerParticle       ///< everything, per-particle virials and energies into our own buffers
    };
    /** Generate and compile the device programs (first use: every force has registered its
     * energy-parameter derivatives by then). */
    void compilePrograms();
    /** The device program's source with the generated expression code put in. */
    std::string generateSource(bool perParticle);
    /** Write every program's final source (defines first) into folder, then throw: the
     * OPENMM_DENSITY_GPU_SOURCE_DIR test hook (see compilePrograms). */
    void writeSourcesAndStop(const std::string& folder, std::map<std::string, std::string> defines);
    /** The preprocessor definitions every program of this force shares (sizes, cutoff, periodicity, self term). */
    std::map<std::string, std::string> programDefines() const;
    /** Types and weights in the force's sorted order. */
    void uploadParticleParameters();
    /** A new sorted order (Morton order of the current positions) and the candidate block
     * pairs within cutoff + skin (DensityBlockCandidates.h), uploaded. */
    void rebuildNeighbors(OpenMM::ContextImpl& context);
    /** Argument lists shared by the main and the per-particle (analysis) programs. */
    void addBoxArgs(DensityKernelArguments& kernel);
    void addTableArgs(DensityKernelArguments& kernel);
    void addEmbeddingArgs(DensityKernelArguments& kernel, OpenMM::ArrayInterface& energy, bool withDerivatives);
    void addForceArgs(DensityKernelArguments& kernel, OpenMM::ArrayInterface& forces, OpenMM::ArrayInterface& energy,
                      bool withDerivatives);
    /** The user's index of our sorted atom k. */
    int userIndex(int k) const;
    /** Copy changed global parameter values to the device. */
    void updateGlobalParameters(OpenMM::ContextImpl& context);
    /** Run the passes; grows the block-pair list and repeats on overflow; throws on bad values. */
    void runPasses(OpenMM::ContextImpl& context, Passes passes);
    /** The current box into a kernel's Box arguments. */
    void setBoxArguments(DensityKernelArguments& kernel);
    void throwNonFinite(const std::vector<int>& status);
    /** Add the device's counts of EAM-table evaluations outside their range to this Context's (getTableRangeCounts()). */
    void reportOutOfRange(const std::vector<int>& status);
    /** Whether the serial walk's per-tile pair lists are used (serial walk with a cutoff). */
    bool hasTileLists() const;
    /** Profiling: the listed tiles' atom pairs, and those within the cutoff (diagnostics). */
    void countTilePairs();
    /** The status array's size: STATUS_SIZE (densityCommon.cc), then two slots per table. */
    int numStatusSlots() const;

    OpenMM::ComputeContext& cc;
    std::shared_ptr<DensityModel> model;  // the platform-neutral model: trees, tables, particles
    CustomDensityForce::NonbondedMethod method;
    double cutoff;
    bool includeSelf, compiled, hasAnalysisProgram;
    bool serialTiles;  // one thread per tile (devices that run a group's threads in turn)
    int numAtoms, numBlocks, maxBlockPairs;
    std::vector<double> globalValues;
    std::vector<int> sortedToDevice;  // the context's atom index of each sorted atom
    bool needSort;
    bool storeReference;          // the next evaluation keeps its positions as the reference
    int rebuilds, numCandidates;  // candidate lists built; candidate block pairs in the last
    int maxTilePairs, numTilePairs;  // the pair lists' capacity, and the pairs listed at their last build
    double skin, maxMove;         // candidates reach cutoff + skin; valid until an atom moves maxMove
    OpenMM::Vec3 candidateBox[3]; // the periodic box the candidates were built in
    ForceInfo* info;
    bool profile;                             // OPENMM_DENSITY_GPU_PROFILE: time each pass
    std::map<std::string, double> profileMs;  // milliseconds per pass, summed
    OpenMM::ComputeArray particleType, particleWeight, rhoFixed, rho, dFdrho, blockCenter, blockHalfWidth;
    OpenMM::ComputeArray blockPairs, status, globals, virialFixed, pairEnergyFixed, particleEnergy;
    OpenMM::ComputeArray scratchForces, scratchEnergy, sortedPositions, sortedToDeviceArray;
    OpenMM::ComputeArray candidatePairs, candidateStart, referencePositions;  // candidates grouped by first block
    OpenMM::ComputeArray tilePairRange, tilePairs;  // the serial walk's pair lists: per candidate (start, count), and the pairs
    std::vector<OpenMM::ComputeArray> tableArrays;  // one per table, in the model's order
    std::vector<std::string> tableArgumentTypes;
    std::vector<bool> tableIsCubic;                  // PiecewiseCubicFunction: our own device code
    DensityKernelArguments gatherKernel, boundsKernel, pairsKernel, tileListKernel, densityKernel, embeddingKernel, forceKernel;
    DensityKernelArguments analysisEmbeddingKernel, analysisForceKernel;
};

} // namespace DensityPlugin

#endif
