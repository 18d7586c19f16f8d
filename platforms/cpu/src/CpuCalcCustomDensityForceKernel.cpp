/* The CPU platform's CustomDensityForce kernel: Verlet list, tables, threads, two passes. */

#include "CpuCalcCustomDensityForceKernel.h"
#include "internal/DensityPhysics.h"
#include "internal/ExpressionErrors.h"
#include "internal/NeighborSearch.h"
#include "openmm/OpenMMException.h"
#include "ReferencePlatform.h"
#include "ReferenceTabulatedFunction.h"
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

using namespace DensityPlugin;
using namespace DensityPlugin::CpuDensity;
using namespace OpenMM;
using std::string;
using std::vector;

struct CpuCalcCustomDensityForceKernel::ThreadData {
    std::unique_ptr<DensityExpressions> expressions;
    vector<double> rho, virial, scratch, derivatives;
    AlignedDoubles force;  // x, y, z, (unused) per particle
    vector<NearPair> near;
    PairsWithin within;  // the thread's listed pairs within the cutoff now (pass 1 writes them for pass 2)
    vector<double> rhoMin, rhoMax;  // per type, over the thread's particles
    double energy = 0;      // sum of F over the thread's particles
    double pairEnergy = 0;  // sum of phi over the thread's pairs
    bool notFinite = false;
    string error;
    int errorPhase = -1;    // the phase (of runPhases) that recorded error, or -1
};

namespace {

ReferencePlatform::PlatformData& referenceData(ContextImpl& context) {
    return *reinterpret_cast<ReferencePlatform::PlatformData*>(context.getPlatformData());
}

// (Thrown on a worker thread: runPhases carries it to the caller.)
void throwForceNotFinite(int i, int j, double r, double dEdr) {
    std::stringstream message;
    message << "CustomDensityForce: the force between particles " << std::min(i, j) << " and " << std::max(i, j) << " (r = " << r
            << ") is not finite (dE/dr = " << dEdr << "); check the derivatives of the density and pair functions at this distance";
    throw OpenMMException(message.str());
}

const char* environment(const char* name) {
    const char* value = std::getenv(name);
    return (value != NULL && value[0] != 0 ? value : NULL);
}

} // namespace

CpuCalcCustomDensityForceKernel::CpuCalcCustomDensityForceKernel(string name, const Platform& platform, ContextImpl& context)
    : CalcCustomDensityForceKernel(name, platform), cpuData(CpuPlatform::getPlatformData(context)),
      team(cpuData.threads) {
    passes = selectPassFunctions();
    clusterPasses = selectClusterFunctions(passes.name);
}

CpuCalcCustomDensityForceKernel::~CpuCalcCustomDensityForceKernel() {
}

void CpuCalcCustomDensityForceKernel::getDiagnostics(ContextImpl& context, std::map<string, string>& diagnostics) {
    const CpuCalcCustomDensityForceKernel& k = *this;
    diagnostics["kernel"] = "cpu";
    std::stringstream s;
    s << "isa=" << k.passes.name << "\nthreads=" << k.threadData.size() << "\nparticles=" << k.rho.size()
      << "\ntabulated=" << (k.useTables ? 1 : 0) << "\nlistBuilds=" << k.numListBuilds << "\ntableBuilds=" << k.numTableBuilds
      << "\nmemoryBytes=" << k.getMemoryBytes() << "\ntables=" << k.tableDescription << "\n";
    long entries = 0, dummies = 0, segments = 0, longest = 0;
    int dummy = k.list.getNumParticles();
    for (const auto& threadList : k.list.getThreadLists()) {
        entries += threadList.neighbors.size();
        segments += threadList.segments.size();
        longest = std::max(longest, (long) threadList.longestSegment);
        for (int j : threadList.neighbors)
            dummies += (j == dummy);
    }
    for (int t = 0; t < k.expressions->getNumTypes(); t++)
        s << "embedding" << t << "=" << k.embeddingTables.describe(t) << "\n";
    size_t near = 0;
    for (const ThreadData& data : k.threadData)
        near += data.near.size();
    s << "listEntries=" << entries << "\nlistPadding=" << dummies << "\nlistSegments=" << segments
      << "\nlongestSegment=" << longest << "\nexactPairs=" << near << "\n";
    // The cluster pairs: how many, and how full their lanes are (listed: bits of the half
    // list's pairs; withinCutoff: lanes the last density pass found within the cutoff).
    s << "pairStructure=" << (k.useClusters && k.clusters.isBuilt() ? "clusters" : "halfList") << "\n";
    if (k.useClusters && k.clusters.isBuilt()) {
        long clusterPairs = 0, listed = 0, within = 0;
        for (const auto& data : k.clusters.getThreadClusters()) {
            clusterPairs += data.pairs.size();
            within += data.lanesWithinCutoff;
            for (const auto& pair : data.pairs)
                listed += __builtin_popcountll(pair.mask);
        }
        const int w = k.clusters.getWidth();
        s << "clusterWidth=" << w << "\nclusters=" << k.clusters.getNumClusters() << "\nclusterPairs=" << clusterPairs
          << "\nclusterLanes=" << clusterPairs * w * w << "\nclusterLanesListed=" << listed
          << "\nclusterLanesWithinCutoff=" << within << "\n";
    }
    if (k.useTables) {
        Tables t = k.tables.getTables();
        s << "intervals=" << t.n << "\nrlo=" << t.rlo << "\nerrorRatio=" << k.tables.getErrorRatio()
          << "\nexactIntervals=" << k.tables.getNumExactIntervals() << "\n";
    }
    std::string line;
    while (std::getline(s, line)) {
        size_t equals = line.find('=');
        if (equals != string::npos)
            diagnostics[line.substr(0, equals)] = line.substr(equals + 1);
    }
}

void CpuCalcCustomDensityForceKernel::initialize(const System& system, const CustomDensityForce& force) {
    // OpenMM's Reference evaluators for OpenMM's tables (the model holds them as data).
    auto referenceTables = [](const TabulatedFunction& table) -> Lepton::CustomFunction* {
        return createReferenceTabulatedFunction(table);
    };
    // Counts of EAM densities outside their tables are this Context's (the kernel's).
    expressions.reset(new DensityExpressions(std::make_shared<DensityModel>(force), referenceTables, &getTableRangeCounts()));
    method = force.getNonbondedMethod();
    cutoff = force.getCutoffDistance();
    includeSelf = force.getIncludeSelfDensity();
    // Skin of the Verlet list: cutoff / 10 (OPENMM_DENSITY_CPU_SKIN, a fraction of the cutoff, overrides it).
    double skinFraction = 0.1;
    if (environment("OPENMM_DENSITY_CPU_SKIN") != NULL)
        skinFraction = std::min(1.0, std::max(0.0, std::atof(environment("OPENMM_DENSITY_CPU_SKIN"))));
    skin = skinFraction * cutoff;
    // OPENMM_DENSITY_CPU_TABLES=0 evaluates every pair exactly (for testing and comparison).
    const char* tablesSetting = environment("OPENMM_DENSITY_CPU_TABLES");
    tablesAllowed = (method != CustomDensityForce::NoCutoff) && !(tablesSetting != NULL && string(tablesSetting) == "0");
    // Systems with fewer listed pairs than this per pool thread run on the calling thread alone
    // (OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD; 0: always the whole pool).
    minPairsPerThread = 20000;
    if (environment("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD") != NULL)
        minPairsPerThread = std::max(0L, std::atol(environment("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD")));
    // OPENMM_DENSITY_CPU_CLUSTERS=1 or 0 forces the cluster pairs on or off (else chooseClusters()).
    clusterSetting = -1;
    if (environment("OPENMM_DENSITY_CPU_CLUSTERS") != NULL)
        clusterSetting = (string(environment("OPENMM_DENSITY_CPU_CLUSTERS")) == "0" ? 0 : 1);
    // The same positions give the same forces, bitwise (the canonical list,
    // CpuDensityNeighborList.h), unless OPENMM_DENSITY_CPU_DETERMINISTIC=0 or the cluster pairs,
    // which need the fast list, are forced on.
    list.setCanonical(!(environment("OPENMM_DENSITY_CPU_DETERMINISTIC") != NULL &&
                        string(environment("OPENMM_DENSITY_CPU_DETERMINISTIC")) == "0") &&
                      clusterSetting != 1);
    team.setSingle(false);
    threadData.clear();
    setTeamData();
    const DensityModel& model = expressions->getModel();
    const vector<string>& names = model.getParameterNames();
    parameterValues.assign(names.size(), std::nan(""));
    // Which global parameters the tabulated functions (f and phi of the types present) use,
    // and the embedding functions (from the model's trees).
    int numTypes = model.getNumTypes();
    vector<int> tabulated, embeddings;
    for (int a = 0; a < numTypes; a++) {
        embeddings.push_back(model.getEmbeddingIndex(a));
        for (int b = 0; b < numTypes; b++) {
            tabulated.push_back(model.getDensityIndex(a, b));
            tabulated.push_back(model.getPairIndex(a, b));
        }
    }
    // Each distinct function once (with many types most pairs share a few functions).
    std::sort(tabulated.begin(), tabulated.end());
    tabulated.erase(std::unique(tabulated.begin(), tabulated.end()), tabulated.end());
    auto usedBy = [&](const vector<int>& functions) {
        vector<bool> used(names.size(), false);
        for (int index : functions)
            if (index >= 0)
                for (const string& name : model.getFunction(index).parameters)
                    for (int k = 0; k < (int) names.size(); k++)
                        used[k] = used[k] || (names[k] == name);
        return used;
    };
    tablesUseParameter = usedBy(tabulated);
    embeddingUsesParameter = usedBy(embeddings);
    knotSpacings = DensityTables::findKnotSpacings(model, tabulated);
    breakpoints.initialize(model, tabulated);
    embeddingTables.setKnots(findKnots(model, embeddings, "rho"));
    setEmbeddingWeights();
    tablesValid = false;
    particlesChanged = true;
}

void CpuCalcCustomDensityForceKernel::setEmbeddingWeights() {
    // F_t is tabulated for a type whose particles all have the same weight.
    int numTypes = expressions->getNumTypes();
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    vector<double> weight(numTypes, std::nan("")), seen(numTypes, 0.0);
    for (size_t i = 0; i < type.size(); i++) {
        if (seen[type[i]] == 0.0)
            weight[type[i]] = m[i];
        else if (!(m[i] == weight[type[i]]))
            weight[type[i]] = INFINITY;
        seen[type[i]] = 1.0;
    }
    // F is evaluated exactly unless OPENMM_DENSITY_CPU_EMBEDDING_TABLES=1: a table covers the
    // densities met so far, so whether F(rho) came from one (and from which) would depend on
    // what the Context evaluated before, and the same positions must give the same forces
    // (a run restored from a checkpoint continues as the original).
    const char* embeddingSetting = environment("OPENMM_DENSITY_CPU_EMBEDDING_TABLES");
    const bool tabulateEmbedding = (embeddingSetting != NULL && string(embeddingSetting) == "1");
    for (double& w : weight)
        if (!tablesAllowed || !tabulateEmbedding || !std::isfinite(w))
            w = std::nan("");
    embeddingTables.setWeights(weight);
}

void CpuCalcCustomDensityForceKernel::copyParametersToContext(ContextImpl& context, const CustomDensityForce& force) {
    expressions->updateParticles(force);  // the model every thread's copy shares
    setEmbeddingWeights();
    particlesChanged = true;
}

void CpuCalcCustomDensityForceKernel::runThreads(const std::function<void(int)>& body) {
    runPhases({body});
    throwThreadError(0, 0);
}

int CpuCalcCustomDensityForceKernel::runPhases(const vector<std::function<void(int)> >& phases) {
    for (ThreadData& data : threadData) {
        data.error.clear();
        data.errorPhase = -1;
    }
    SpinBarrier barrier(threadData.size());
    std::atomic<bool> failed(false);
    stopPhases.store(false);
    team.run([&](int thread) {
        for (size_t phase = 0; phase < phases.size(); phase++) {
            if (phase > 0)
                barrier.wait();
            if (failed.load(std::memory_order_acquire) || stopPhases.load(std::memory_order_acquire))
                continue;  // (every thread sees the flags after the barrier: all skip alike)
            try {
                clearExpressionError();
                phases[phase](thread);
            }
            catch (const std::exception& e) {
                threadData[thread].error = e.what();
                threadData[thread].errorPhase = phase;
                failed.store(true, std::memory_order_release);
            }
            catch (...) {
                threadData[thread].error = "CustomDensityForce: unknown error in a worker thread";
                threadData[thread].errorPhase = phase;
                failed.store(true, std::memory_order_release);
            }
        }
    });
    int first = -1;
    for (const ThreadData& data : threadData)
        if (data.errorPhase >= 0 && (first < 0 || data.errorPhase < first))
            first = data.errorPhase;
    return first;
}

void CpuCalcCustomDensityForceKernel::throwThreadError(int fromPhase, int toPhase) {
    for (const ThreadData& data : threadData)
        if (data.errorPhase >= fromPhase && data.errorPhase <= toPhase)
            throw OpenMMException(data.error);
}

void CpuCalcCustomDensityForceKernel::refreshParticles() {
    const vector<int>& order = list.getOrder();
    const vector<int>& type = expressions->getParticleTypeIndices();
    const vector<double>& m = expressions->getParticleWeights();
    // Sorted order, plus the dummy particle n that pads the segments (type 0, weight 0, F' 0).
    int n = order.size();
    sortedType.assign(n + 1, 0);
    sortedWeight.assign(n + 1, 0.0);
    rank.resize(n);
    for (int k = 0; k < n; k++) {
        sortedType[k] = type[order[k]];
        sortedWeight[k] = m[order[k]];
        rank[order[k]] = k;
    }
    list.setWeights(sortedWeight);
    if (useClusters)
        clusters.setParticles(sortedWeight, sortedType);
    rho.resize(n);
    embeddingEnergy.resize(n);
    dFdrho.assign(n + 1, 0.0);
    size_t longest = 0;
    for (const auto& threadList : list.getThreadLists())
        longest = std::max(longest, (size_t) threadList.longestSegment);
    for (ThreadData& data : threadData) {
        data.rho.resize(n + 1);
        data.force.resize(4 * (n + 1));
        data.scratch.resize(9 * longest + 8);
    }
    particlesChanged = false;
}

void CpuCalcCustomDensityForceKernel::setTeamData() {
    // One ThreadData (expressions, buffers) per thread of the team.
    size_t size = team.getSize();
    size_t before = threadData.size();
    threadData.resize(size);
    for (size_t t = before; t < size; t++)
        threadData[t].expressions.reset(new DensityExpressions(*expressions));
    particlesChanged = true;
}

bool CpuCalcCustomDensityForceKernel::chooseClusters() const {
    if (list.isCanonical())
        return false;  // the clusters are built from the fast list
    // The measured rule (benchmarks/README.md, "Cluster pairs"): the half list, always.  Both
    // structures compute the half list's pairs from the same tables.  The cluster loops spend
    // less per lane (no gather of positions, no scatter of forces; about a third of the half
    // list's cost per pair with AVX2), but run width^2 lanes per cluster pair, and in the systems
    // measured only 18-45% of them held a pair within the cutoff (Cu_u3 FCC: 18% with clusters
    // of 4, 11% with 8; Hoover's drop: 45% and 32%), while the table rows are still read per
    // lane: the half list was faster in each (Cu 32000 and the drop, 1 thread, every ISA).
    // A model with many more neighbours per particle fills the lanes better:
    // OPENMM_DENSITY_CPU_CLUSTERS=1 tries it.
    if (clusterSetting >= 0)
        return clusterSetting == 1;
    return false;
}

bool CpuCalcCustomDensityForceKernel::chooseTeamSize() {
    // A visit of the thread pool costs tens of microseconds (CpuDensityThreads.h): for a few
    // hundred or thousand particles more than the pair loops themselves.  So a system with
    // fewer listed pairs than minPairsPerThread per pool thread runs on the calling thread (and
    // goes back to the pool only above 1.25 times that, so as not to switch back and forth).
    const int pool = team.getPoolSize();
    if (pool == 1)
        return false;
    double pairs = 0;
    if (list.isCanonical() && method != CustomDensityForce::NoCutoff)
        // From the number of particles (about 20 listed pairs each), not from the list: the
        // number of threads changes the sums, and the list depends on where it was built.
        pairs = 20.0 * list.getNumParticles();
    else if (method == CustomDensityForce::NoCutoff)
        pairs = 0.5 * list.getNumParticles() * (list.getNumParticles() - 1.0);
    else
        for (const auto& threadList : list.getThreadLists())
            pairs += threadList.neighbors.size();
    const double threshold = (double) minPairsPerThread * pool;
    const bool single = (team.getSize() == 1);
    const bool wantSingle = (single ? pairs <= 1.25 * threshold : pairs < threshold);
    if (wantSingle == single)
        return false;
    team.setSingle(wantSingle);
    setTeamData();
    return true;
}

void CpuCalcCustomDensityForceKernel::prepare(ContextImpl& context) {
    ReferencePlatform::PlatformData& data = referenceData(context);
    const vector<Vec3>& positions = *data.positions;
    const Vec3* box = (method == CustomDensityForce::CutoffPeriodic ? data.periodicBoxVectors : NULL);
    bool allFinite;
    bool valid = list.update(positions, box, skin, team, allFinite);
    if (!allFinite)
        checkPositionsFinite(positions);  // throws, naming the first particle
    if (box != NULL) {
        checkCutoffAgainstBox(cutoff, box);
        const double values[9] = {box[0][0], box[1][0], box[1][1], box[2][0], box[2][1], box[2][2],
                                  1.0 / box[0][0], 1.0 / box[1][1], 1.0 / box[2][2]};
        std::copy(values, values + 9, reducedBox.values);
    }
    if (!valid) {
        bool allPairs = (method == CustomDensityForce::NoCutoff);
        list.build(positions, box, cutoff + skin, allPairs, passes, team);
        numListBuilds++;
        if (chooseTeamSize())
            list.build(positions, box, cutoff + skin, allPairs, passes, team);  // for the new team
        useClusters = !allPairs && chooseClusters();
        if (useClusters)
            clusters.build(list, clusterPasses, team);
        else
            clusters.invalidate();
        particlesChanged = true;
    }
    if (particlesChanged)
        refreshParticles();
    prepareParameters(context);
}

void CpuCalcCustomDensityForceKernel::prepareParameters(ContextImpl& context) {
    // Global parameters: into every copy of the expressions; tables rebuilt if they use a changed one.
    const vector<string>& names = expressions->getParameterNames();
    bool changed = false;
    for (int k = 0; k < (int) names.size(); k++) {
        double value = context.getParameter(names[k]);
        if (!(value == parameterValues[k])) {
            changed = true;
            parameterValues[k] = value;
            expressions->setParameter(k, value);
            for (ThreadData& thread : threadData)
                thread.expressions->setParameter(k, value);
            if (tablesUseParameter[k])
                tablesValid = false;
            if (embeddingUsesParameter[k])
                embeddingTables.invalidate();
        }
    }
    if (changed) {
        try {
            expressions->getModel().checkParameters(parameterValues);  // e.g. a kernel's h <= 0
        }
        catch (...) {
            parameterValues.assign(names.size(), std::nan(""));  // check again next time
            throw;
        }
    }
    if (!tablesValid) {
        if (tablesAllowed) {
            vector<double> points;
            double resolution;
            string why;
            bool provable = breakpoints.find(names, parameterValues, cutoff, points, resolution, why);
            tables.setBreakpoints(points, resolution, provable, why);
        }
        useTables = tablesAllowed && tables.build(*expressions, cutoff, knotSpacings, tableDescription);
        numTableBuilds += (tablesAllowed ? 1 : 0);
        if (!tablesAllowed)
            tableDescription = (method == CustomDensityForce::NoCutoff ? "not tabulated (NoCutoff): every pair is evaluated exactly"
                                                                       : "not tabulated (OPENMM_DENSITY_CPU_TABLES=0): every pair is evaluated exactly");
        tablesValid = true;
    }
}

Particles CpuCalcCustomDensityForceKernel::particleView() const {
    return Particles{list.x.data(), list.y.data(), list.z.data(), sortedWeight.data(), sortedType.data(), list.getShifts(),
                     list.xyzm.data(), imageBox(), list.getNumParticles()};
}

const double* CpuCalcCustomDensityForceKernel::imageBox() const {
    return (list.isCanonical() && method == CustomDensityForce::CutoffPeriodic ? reducedBox.values : NULL);
}

template <class Visit>
void CpuCalcCustomDensityForceKernel::forEachPair(int thread, Visit visit) {
    const vector<double>& x = list.x;
    const vector<double>& y = list.y;
    const vector<double>& z = list.z;
    const CpuDensityNeighborList::ThreadList& threadList = list.getThreadLists()[thread];
    if (method == CustomDensityForce::NoCutoff) {
        int n = list.getNumParticles();
        for (int i = threadList.rowBegin; i < threadList.rowEnd; i++)
            for (int j = i + 1; j < n; j++) {
                double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
                visit(i, j, dx, dy, dz, dx * dx + dy * dy + dz * dz);
            }
        return;
    }
    double cutoff2 = cutoff * cutoff;
    const double* shifts = list.getShifts();
    const double* image = imageBox();
    const int dummy = list.getNumParticles();
    for (const Segment& segment : threadList.segments) {
        int i = segment.i;
        const double* s = shifts + 3 * segment.shift;
        double xi = x[i] + s[0], yi = y[i] + s[1], zi = z[i] + s[2];
        for (int k = segment.start; k < segment.end; k++) {
            int j = threadList.neighbors[k];
            double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
            if (image != NULL)
                CpuDensity::minimumImage(image, dx, dy, dz);
            double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 < cutoff2 && j != dummy)
                visit(i, j, dx, dy, dz, r2);
        }
    }
}

/** The pairs one thread visits, for the shared physics' templates (internal/DensityPhysics.h). */
struct CpuCalcCustomDensityForceKernel::ThreadPairs {
    CpuCalcCustomDensityForceKernel& kernel;
    int thread;
    template <class Visit>
    void operator()(Visit visit) const {
        kernel.forEachPair(thread, visit);
    }
};

void CpuCalcCustomDensityForceKernel::exactPairDensity(ThreadData& data, int i, int j, double r) {
    addExactPairDensity(*data.expressions, sortedType[i], sortedType[j], sortedWeight[i], sortedWeight[j], r, data.rho[i],
                        data.rho[j]);
}

void CpuCalcCustomDensityForceKernel::exactPairForce(ThreadData& data, int i, int j, double dx, double dy, double dz,
                                                     double r2, bool virial) {
    double r = std::sqrt(r2);
    PairTerm term = exactPairTerm(*data.expressions, sortedType[i], sortedType[j], sortedWeight[i], sortedWeight[j], dFdrho[i],
                                  dFdrho[j], r);
    data.pairEnergy += term.phi;
    if (r == 0.0)
        return;  // coincident particles: no direction, no force
    if (!std::isfinite(term.scale))
        throwForceNotFinite(list.getOrder()[i], list.getOrder()[j], r, -term.scale * r);
    double f[3] = {term.scale * dx, term.scale * dy, term.scale * dz};
    for (int k = 0; k < 3; k++) {
        data.force[4 * i + k] += f[k];
        data.force[4 * j + k] -= f[k];
    }
    if (virial) {
        double w[6];
        halfPairVirial(term.scale, dx, dy, dz, w);
        for (int k = 0; k < 6; k++) {
            data.virial[6 * i + k] += w[k];
            data.virial[6 * j + k] += w[k];
        }
    }
}

void CpuCalcCustomDensityForceKernel::beginEvaluation(ContextImpl& context) {
    prepare(context);
    if (useClusters)
        clusters.copyPositions(list, 0, 1);
    beginPasses();
}

void CpuCalcCustomDensityForceKernel::beginPasses() {
    int numTypes = expressions->getNumTypes();
    selfDensity.assign(numTypes, 0.0);
    if (includeSelf) {
        clearExpressionError();
        double derivative;
        for (int t = 0; t < numTypes; t++)
            selfDensity[t] = expressions->density(t, t, 0.0, derivative);
        throwIfExpressionError("CustomDensityForce (density function)");
    }
    currentParticles = particleView();
    currentTables = tables.getTables();
}

void CpuCalcCustomDensityForceKernel::nearSeparation(const NearPair& pair, double& dx, double& dy, double& dz) const {
    const double* s = list.getShifts() + 3 * pair.shift;
    dx = list.x[pair.i] + s[0] - list.x[pair.j];
    dy = list.y[pair.i] + s[1] - list.y[pair.j];
    dz = list.z[pair.i] + s[2] - list.z[pair.j];
    if (imageBox() != NULL)
        CpuDensity::minimumImage(imageBox(), dx, dy, dz);
}

void CpuCalcCustomDensityForceKernel::densityThread(int thread) {
    // Pass 1 over the thread's pairs, into its own buffer.
    ThreadData& data = threadData[thread];
    const CpuDensityNeighborList::ThreadList& threadList = list.getThreadLists()[thread];
    std::fill(data.rho.begin() + threadList.low, data.rho.begin() + threadList.high, 0.0);
    data.near.clear();
    if (useTables) {
        if (useClusters)
            clusters.densityPass(thread, currentTables, data.rho.data(), data.near);
        else
            passes.density(currentParticles, currentTables, threadList.segments.data(), threadList.segments.size(),
                           threadList.neighbors.data(), data.rho.data(), data.scratch.data(), data.near, data.within);
        for (const NearPair& pair : data.near) {
            double dx, dy, dz;
            nearSeparation(pair, dx, dy, dz);
            exactPairDensity(data, pair.i, pair.j, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
    }
    else
        forEachPair(thread, [&](int i, int j, double dx, double dy, double dz, double r2) {
            exactPairDensity(data, i, j, std::sqrt(r2));
        });
    throwIfExpressionError("CustomDensityForce (density function)");
}

void CpuCalcCustomDensityForceKernel::embeddingThread(int thread) {
    // Sum the buffers; F(rho) and F'(rho) for the thread's share of the particles (from the
    // embedding tables where they cover rho, else exactly), and the range of rho per type.
    const auto& lists = list.getThreadLists();
    const int numTypes = expressions->getNumTypes();
    ThreadData& data = threadData[thread];
    data.energy = 0.0;
    data.notFinite = false;
    data.rhoMin.assign(numTypes, INFINITY);
    data.rhoMax.assign(numTypes, -INFINITY);
    for (int k = list.first(thread); k < list.first(thread + 1); k++) {
        const int type = sortedType[k];
        double sum = (includeSelf ? sortedWeight[k] * selfDensity[type] : 0.0);
        for (int t = 0; t < (int) lists.size(); t++)
            if (k >= lists[t].low && k < lists[t].high)
                sum += threadData[t].rho[k];
        rho[k] = sum;
        if (!std::isfinite(sum)) {
            data.notFinite = true;
            continue;
        }
        data.rhoMin[type] = std::min(data.rhoMin[type], sum);
        data.rhoMax[type] = std::max(data.rhoMax[type], sum);
        double energy;
        if (!embeddingTables.evaluate(type, sum, energy, dFdrho[k]))
            energy = data.expressions->embedding(type, sum, sortedWeight[k], dFdrho[k]);
        embeddingEnergy[k] = energy;
        if (useClusters)
            clusters.setDFdrho(k, dFdrho[k]);
        if (!std::isfinite(energy) || !std::isfinite(dFdrho[k]))
            data.notFinite = true;
        data.energy += energy;
    }
    throwIfExpressionError("CustomDensityForce (embedding function)");
}

double CpuCalcCustomDensityForceKernel::finishDensities() {
    // New embedding tables where densities left the range of the current ones (for later
    // evaluations: this one has its F and F' already, exact where no table covered rho).
    const int numTypes = expressions->getNumTypes();
    for (int t = 0; t < numTypes; t++) {
        double low = INFINITY, high = -INFINITY;
        for (const ThreadData& data : threadData) {
            low = std::min(low, data.rhoMin[t]);
            high = std::max(high, data.rhoMax[t]);
        }
        if (low <= high && embeddingTables.wantsTable(t, low, high))
            embeddingTables.build(*expressions, t, low, high);
    }
    bool notFinite = false;
    double energy = 0.0;
    for (const ThreadData& data : threadData) {
        notFinite |= data.notFinite;
        energy += data.energy;
    }
    if (notFinite) {
        // Report the first such particle in the System's order, as the Reference kernel does.
        const vector<int>& order = list.getOrder();
        for (int i = 0; i < (int) order.size(); i++) {
            int k = rank[i];
            double derivative;
            checkedEmbedding(*expressions, sortedType[k], rho[k], sortedWeight[k], derivative, i);  // throws for the first
        }
    }
    return energy;
}

double CpuCalcCustomDensityForceKernel::computeDensities(ContextImpl& context) {
    beginEvaluation(context);
    runPhases({[&](int thread) { densityThread(thread); }, [&](int thread) { embeddingThread(thread); }});
    throwThreadError(0, 1);
    return finishDensities();
}

void CpuCalcCustomDensityForceKernel::forceThread(int thread, bool virial) {
    // Pass 2 over the thread's pairs, into its own force (and virial) buffers.
    ThreadData& data = threadData[thread];
    const CpuDensityNeighborList::ThreadList& threadList = list.getThreadLists()[thread];
    std::fill(data.force.data() + 4 * threadList.low, data.force.data() + 4 * threadList.high, 0.0);
    if (virial) {
        data.virial.resize(6 * (rho.size() + 1));
        std::fill(data.virial.begin() + 6 * threadList.low, data.virial.begin() + 6 * threadList.high, 0.0);
    }
    data.pairEnergy = 0.0;
    if (useTables && useClusters && !virial)
        data.pairEnergy = clusters.forcePass(thread, currentTables, data.force.data());
    else if (useTables) {
        // On the pairs within the cutoff that pass 1 found (the same positions); after pass 1 on
        // the cluster pairs (fast list, virials), on the whole half list: the loops mask the rest.
        const bool whole = useClusters;
        const vector<Segment>& segments = (whole ? threadList.segments : data.within.segments);
        const int* neighbors = (whole ? threadList.neighbors.data() : data.within.neighbors.data());
        data.pairEnergy = passes.force(currentParticles, currentTables, segments.data(), segments.size(), neighbors, dFdrho.data(),
                                       data.force.data(), virial ? data.virial.data() : NULL, data.scratch.data());
    }
    if (useTables) {
        for (const NearPair& pair : data.near) {
            double dx, dy, dz;
            nearSeparation(pair, dx, dy, dz);
            exactPairForce(data, pair.i, pair.j, dx, dy, dz, dx * dx + dy * dy + dz * dz, virial);
        }
    }
    else
        forEachPair(thread, [&](int i, int j, double dx, double dy, double dz, double r2) {
            exactPairForce(data, i, j, dx, dy, dz, r2, virial);
        });
    throwIfExpressionError("CustomDensityForce (pair function)");
}

void CpuCalcCustomDensityForceKernel::gatherThread(int thread, vector<Vec3>* forces, vector<vector<double> >* virials) {
    // Sum the threads' buffers for this thread's particles into the outputs (System order).
    const auto& lists = list.getThreadLists();
    const vector<int>& order = list.getOrder();
    const bool virial = (virials != NULL);
    for (int k = list.first(thread); k < list.first(thread + 1); k++) {
        double f[3] = {0, 0, 0}, w[6] = {0, 0, 0, 0, 0, 0};
        for (int t = 0; t < (int) lists.size(); t++)
            if (k >= lists[t].low && k < lists[t].high) {
                const ThreadData& data = threadData[t];
                for (int c = 0; c < 3; c++)
                    f[c] += data.force[4 * k + c];
                if (virial)
                    for (int c = 0; c < 6; c++)
                        w[c] += data.virial[6 * k + c];
            }
        if (!(std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2]))) {
            std::stringstream message;
            message << "CustomDensityForce: the force on particle " << order[k] << " is not finite (" << f[0] << ", " << f[1] << ", "
                    << f[2] << "); check the derivatives of the density and pair functions";
            throw OpenMMException(message.str());
        }
        if (forces != NULL)
            (*forces)[order[k]] += Vec3(f[0], f[1], f[2]);
        if (virial)
            for (int c = 0; c < 6; c++)
                (*virials)[order[k]][c] += w[c];
    }
}

double CpuCalcCustomDensityForceKernel::pairEnergy() const {
    double energy = 0.0;
    for (const ThreadData& data : threadData)
        energy += data.pairEnergy;
    return energy;
}

double CpuCalcCustomDensityForceKernel::computePairTerms(vector<Vec3>* forces, vector<vector<double> >* virials) {
    runPhases({[&](int thread) { forceThread(thread, virials != NULL); },
               [&](int thread) { gatherThread(thread, forces, virials); }});
    throwThreadError(0, 1);
    return pairEnergy();
}

double CpuCalcCustomDensityForceKernel::computeEnergyAndForces(ContextImpl& context, vector<Vec3>* forces) {
    // Both passes in one visit of the thread pool (see CpuDensityThreads.h), the phases
    // separated by barriers; errors are reported in the order the separate passes would meet
    // them: pass 1 and the embedding, then non-finite densities or F, then pass 2.  When the
    // list can be reused (the usual step), the copy of the positions and the check that the
    // list still holds are the first phases of the same visit; if it does not hold, the visit
    // stops there and the evaluation starts again on the slow path (prepare: rebuild).
    ReferencePlatform::PlatformData& data = referenceData(context);
    const vector<Vec3>& positions = *data.positions;
    const Vec3* box = (method == CustomDensityForce::CutoffPeriodic ? data.periodicBoxVectors : NULL);
    vector<std::function<void(int)> > phases = {[&](int thread) { densityThread(thread); },
                                                [&](int thread) { embeddingThread(thread); },
                                                [&](int thread) { forceThread(thread, false); },
                                                [&](int thread) { gatherThread(thread, forces, NULL); }};
    int first = 0;  // the index of the density phase
    bool fused = (list.isCurrent(positions.size()) && list.getNumThreads() == team.getSize() && !particlesChanged);
    vector<double> largest(team.getSize(), 0.0);
    vector<char> finite(team.getSize(), 1);
    if (fused) {
        prepareParameters(context);
        beginPasses();
        std::vector<std::function<void(int)> > copy = {
            [&](int thread) {
                bool ok;
                list.updateThread(positions, thread, largest[thread], ok);
                finite[thread] = ok;
            },
            [&](int thread) {
                // Every thread reaches the same verdict from the same data.
                bool allFinite = std::find(finite.begin(), finite.end(), 0) == finite.end();
                if (!allFinite || !list.stillValid(positions.size(), box, skin, largest))
                    stopPhases.store(true, std::memory_order_release);
                else if (useClusters)
                    clusters.copyPositions(list, thread, team.getSize());  // (read by the next phase)
            }};
        phases.insert(phases.begin(), copy.begin(), copy.end());
        first = 2;
    }
    else
        beginEvaluation(context);
    int failed = runPhases(phases);
    if (fused && stopPhases.load()) {
        // The list must be rebuilt (or a position is not finite: prepare reports it).
        beginEvaluation(context);
        phases.erase(phases.begin(), phases.begin() + 2);
        first = 0;
        failed = runPhases(phases);
    }
    if (failed >= first && failed <= first + 1)
        throwThreadError(first, first + 1);
    double energy = finishDensities();
    if (failed >= first + 2)
        throwThreadError(first + 2, first + 3);
    return energy + pairEnergy();
}

void CpuCalcCustomDensityForceKernel::computeParameterDerivatives(ContextImpl& context) {
    // dE/dp = sum_i [dF_i/dp + F'(rho_i) drho_i/dp] + sum_pairs dphi/dp, evaluated exactly.
    int numDerivatives = expressions->getNumDerivatives();
    if (numDerivatives == 0)
        return;
    runThreads([&](int thread) {
        ThreadData& data = threadData[thread];
        data.derivatives.assign(numDerivatives, 0.0);
        addParameterDerivatives(*data.expressions, sortedType.data(), sortedWeight.data(), rho.data(), dFdrho.data(),
                                list.first(thread), list.first(thread + 1), includeSelf, ThreadPairs{*this, thread},
                                data.derivatives.data());
        throwIfExpressionError("CustomDensityForce (parameter derivatives)");
    });
    std::map<string, double>& out = *referenceData(context).energyParameterDerivatives;
    for (int k = 0; k < numDerivatives; k++) {
        double sum = 0.0;
        for (const ThreadData& data : threadData)
            sum += data.derivatives[k];
        out[expressions->getDerivativeNames()[k]] += sum;
    }
}

double CpuCalcCustomDensityForceKernel::execute(ContextImpl& context, bool includeForces, bool includeEnergy) {
    double energy = computeEnergyAndForces(context, includeForces ? referenceData(context).forces : NULL);
    computeParameterDerivatives(context);
    if (includeEnergy)
        checkEnergyFinite(energy);
    return energy;
}

void CpuCalcCustomDensityForceKernel::getDensities(ContextImpl& context, vector<double>& densities) {
    computeDensities(context);
    densities.resize(rho.size());
    for (int i = 0; i < (int) rho.size(); i++)
        densities[i] = rho[rank[i]];
}

void CpuCalcCustomDensityForceKernel::getParticleVirials(ContextImpl& context, vector<vector<double> >& virials) {
    computeDensities(context);
    virials.assign(rho.size(), vector<double>(6, 0.0));
    computePairTerms(NULL, &virials);
    for (ThreadData& data : threadData) {
        data.virial.clear();
        data.virial.shrink_to_fit();
    }
}

void CpuCalcCustomDensityForceKernel::getParticleEnergies(ContextImpl& context, vector<double>& energies) {
    computeDensities(context);
    const auto& lists = list.getThreadLists();
    // Half of each phi to either particle, in the threads' density buffers.
    runThreads([&](int thread) {
        ThreadData& data = threadData[thread];
        std::fill(data.rho.begin() + lists[thread].low, data.rho.begin() + lists[thread].high, 0.0);
        addHalfPairEnergies(*data.expressions, sortedType.data(), ThreadPairs{*this, thread}, data.rho.data());
        throwIfExpressionError("CustomDensityForce (pair function)");
    });
    energies.resize(rho.size());
    const vector<int>& order = list.getOrder();
    // F(rho) as pass 1 found it (evaluated once per particle, as the Context counts it).
    runThreads([&](int thread) {
        for (int k = list.first(thread); k < list.first(thread + 1); k++) {
            double sum = embeddingEnergy[k];
            for (int t = 0; t < (int) lists.size(); t++)
                if (k >= lists[t].low && k < lists[t].high)
                    sum += threadData[t].rho[k];
            energies[order[k]] = sum;
        }
    });
}

size_t CpuCalcCustomDensityForceKernel::getMemoryBytes() const {
    size_t bytes = list.getMemoryBytes() + clusters.getMemoryBytes() + tables.getMemoryBytes() + embeddingTables.getMemoryBytes();
    bytes += (sortedWeight.capacity() + rho.capacity() + dFdrho.capacity()) * sizeof(double);
    bytes += (sortedType.capacity() + rank.capacity()) * sizeof(int);
    for (const ThreadData& data : threadData)
        bytes += (data.rho.capacity() + data.virial.capacity() + data.scratch.capacity()) * sizeof(double) + data.force.capacityBytes() +
                 data.near.capacity() * sizeof(NearPair) + data.within.neighbors.capacity() * sizeof(int) +
                 data.within.segments.capacity() * sizeof(Segment);
    return bytes;
}
