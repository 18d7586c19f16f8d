/* The common-compute CustomDensityForce kernel: host side (arrays, code generation, passes). */

#include "CommonCalcCustomDensityForceKernel.h"
#include "CommonDensityKernelSources.h"
#include "DensityBlockCandidates.h"
#include "internal/PiecewiseCubicFunction.h"
#include "internal/NeighborSearch.h"
#include "openmm/OpenMMException.h"
#include "openmm/common/ComputeForceInfo.h"
#include "openmm/common/ContextSelector.h"
#include "openmm/common/ExpressionUtilities.h"
#include "openmm/TabulatedFunction.h"
#include "openmm/internal/ContextImpl.h"
#include "lepton/Operation.h"
#include "lepton/ParsedExpression.h"
#include "lepton/Parser.h"
#include <algorithm>
#include <chrono>
#include <functional>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::map;
using std::pair;
using std::string;
using std::stringstream;
using std::vector;

namespace {

/** Threads per work group of the tile passes: one per atom of a block. */
const int TileSize = 32;

/** Status slots (densityCommon.cc): STATUS_MOVED, STATUS_TILE_PAIRS, STATUS_LIST_OVERFLOW and STATUS_SIZE. */
const int StatusMoved = 6, StatusTilePairs = 7, StatusListOverflow = 8, StatusSize = 9;

/** The skin of the candidate block pairs, as a fraction of the cutoff: candidates within
 * cutoff (1 + SkinFraction), rebuilt when an atom has moved 0.95 of half the skin (the 5%
 * cover the device's float positions against the host's doubles).  A wide skin costs only
 * the per-evaluation test of more candidates (findBlockPairs), not more tiles. */
const double SkinFraction = 0.25;

bool isZero(const Lepton::ParsedExpression& expression) {
    const Lepton::Operation& op = expression.getRootNode().getOperation();
    return op.getId() == Lepton::Operation::CONSTANT && dynamic_cast<const Lepton::Operation::Constant&>(op).getValue() == 0.0;
}

/** Download a float or double array as doubles. */
void downloadAsDouble(ComputeArray& array, vector<double>& values) {
    if (array.getElementSize() == sizeof(double)) {
        array.download(values);
        return;
    }
    vector<float> floats;
    array.download(floats);
    values.assign(floats.begin(), floats.end());
}

/** The calls of the named tables in a tree (value and derivative nodes), each once. */
void findTableCalls(const Lepton::ExpressionTreeNode& node, const vector<string>& names, vector<const Lepton::ExpressionTreeNode*>& calls) {
    const Lepton::Operation& op = node.getOperation();
    if (op.getId() == Lepton::Operation::CUSTOM && std::find(names.begin(), names.end(), op.getName()) != names.end()) {
        for (const Lepton::ExpressionTreeNode* known : calls)
            if (*known == node)
                return;
        calls.push_back(&node);
        return;
    }
    for (const Lepton::ExpressionTreeNode& child : node.getChildren())
        findTableCalls(child, names, calls);
}

/** The number of values along each index of a Discrete1D/2D/3DFunction (empty for any other table). */
vector<int> discreteSizes(const TabulatedFunction& table) {
    vector<double> values;
    int x, y, z;
    if (const Discrete1DFunction* d = dynamic_cast<const Discrete1DFunction*>(&table)) {
        d->getFunctionParameters(values);
        return {(int) values.size()};
    }
    if (const Discrete2DFunction* d = dynamic_cast<const Discrete2DFunction*>(&table)) {
        d->getFunctionParameters(x, y, values);
        return {x, y};
    }
    if (const Discrete3DFunction* d = dynamic_cast<const Discrete3DFunction*>(&table)) {
        d->getFunctionParameters(x, y, z, values);
        return {x, y, z};
    }
    return {};
}

} // namespace

/** Tells OpenMM's atom reordering which particles this force treats alike (same type and weight). */
class CommonCalcCustomDensityForceKernel::ForceInfo : public ComputeForceInfo {
public:
    explicit ForceInfo(const CustomDensityForce& force) {
        update(force);
    }
    void update(const CustomDensityForce& force) {
        type.resize(force.getNumParticles());
        weight.resize(force.getNumParticles());
        for (int i = 0; i < force.getNumParticles(); i++)
            force.getParticleParameters(i, type[i], weight[i]);
    }
    bool areParticlesIdentical(int particle1, int particle2) override {
        return type[particle1] == type[particle2] && weight[particle1] == weight[particle2];
    }
private:
    vector<int> type;
    vector<double> weight;
};

/** Keeps the per-particle arrays in the context's atom order when OpenMM reorders atoms. */
class CommonCalcCustomDensityForceKernel::ReorderListener : public ComputeContext::ReorderListener {
public:
    explicit ReorderListener(CommonCalcCustomDensityForceKernel& owner) : owner(owner) {
    }
    void execute() override {
        owner.needSort = true;  // our order refers to the context's: make a new one
    }
private:
    CommonCalcCustomDensityForceKernel& owner;
};

CommonCalcCustomDensityForceKernel::CommonCalcCustomDensityForceKernel(string name, const Platform& platform, ComputeContext& cc,
                                                                       const System& system)
    : CalcCustomDensityForceKernel(name, platform), cc(cc), compiled(false), hasAnalysisProgram(false), needSort(true),
      storeReference(true), rebuilds(0), numCandidates(0), info(NULL), profile(getenv("OPENMM_DENSITY_GPU_PROFILE") != NULL) {
}

CommonCalcCustomDensityForceKernel::~CommonCalcCustomDensityForceKernel() {
}

void CommonCalcCustomDensityForceKernel::initialize(const System& system, const CustomDensityForce& force) {
    ContextSelector selector(cc);
    if (cc.getNumContexts() > 1)
        throw OpenMMException("CustomDensityForce: the " + getPlatform().getName() +
                              " kernel runs on one device; select a single device (DeviceIndex property)");
    if (!cc.getSupports64BitGlobalAtomics())
        throw OpenMMException("CustomDensityForce: the " + getPlatform().getName() +
                              " device lacks 64-bit integer atomics, which the kernel's fixed-point sums need");
    // The shared model checks the expressions (unknown variables, missing functions, ...)
    // with the same messages on every platform, expands the built-in kernels and gives the
    // differentiated trees, compact types and weights.
    model = std::make_shared<DensityModel>(force);
    method = model->getNonbondedMethod();
    cutoff = model->getCutoff();
    includeSelf = model->getIncludeSelfDensity();
    numAtoms = cc.getNumAtoms();
    numBlocks = (numAtoms + TileSize - 1) / TileSize;
    globalValues = model->getParameterDefaults();
    model->checkParameters(globalValues);
    for (int i = 0; i < force.getNumEnergyParameterDerivatives(); i++)
        cc.addEnergyParameterDerivative(force.getEnergyParameterDerivativeName(i));

    // Device arrays.  Per-particle arrays are padded to whole blocks (the tiles read them).
    int padded = cc.getPaddedNumAtoms();
    bool useDouble = cc.getUseDoublePrecision();
    int realSize = useDouble ? sizeof(double) : sizeof(float);
    int mixedSize = (useDouble || cc.getUseMixedPrecision()) ? sizeof(double) : sizeof(float);
    particleType.initialize<int>(cc, padded, "densityParticleType");
    particleWeight.initialize(cc, padded, realSize, "densityParticleWeight");
    rhoFixed.initialize<long long>(cc, padded, "densityRhoFixed");
    rho.initialize(cc, padded, mixedSize, "densityRho");
    dFdrho.initialize(cc, padded, realSize, "densityEmbeddingDerivative");
    blockCenter.initialize(cc, numBlocks, 4 * realSize, "densityBlockCenter");
    blockHalfWidth.initialize(cc, numBlocks, 4 * realSize, "densityBlockHalfWidth");
    // The block-pair lists are sized when the candidates are built (rebuildNeighbors).
    maxBlockPairs = 1;
    blockPairs.initialize(cc, 1, 2 * sizeof(int), "densityBlockPairs");
    candidatePairs.initialize(cc, 1, 2 * sizeof(int), "densityCandidateBlockPairs");
    candidateStart.initialize<int>(cc, numBlocks + 1, "densityCandidateStart");
    // The serial walk's pair lists (one range per candidate; sized when they are built).
    tilePairRange.initialize(cc, 1, 2 * sizeof(int), "densityTilePairRange");
    tilePairs.initialize<int>(cc, 1, "densityTilePairs");
    maxTilePairs = 1;
    numTilePairs = 0;
    referencePositions.initialize(cc, padded, 4 * realSize, "densityReferencePositions");
    skin = (method == CustomDensityForce::NoCutoff ? 0.0 : SkinFraction * cutoff);
    maxMove = (method == CustomDensityForce::NoCutoff ? 1e30 : 0.95 * 0.5 * skin);
    // STATUS_SIZE (densityCommon.cc) slots, then two per table (out-of-range counts).
    status.initialize<int>(cc, numStatusSlots(), "densityStatus");
    globals.initialize(cc, std::max<int>(1, globalValues.size()), realSize, "densityGlobals");
    sortedPositions.initialize(cc, padded, 4 * realSize, "densitySortedPositions");
    sortedToDeviceArray.initialize<int>(cc, padded, "densitySortedToDevice");
    sortedToDevice.resize(padded);
    for (int k = 0; k < padded; k++)
        sortedToDevice[k] = k;
    sortedToDeviceArray.upload(sortedToDevice);
    uploadParticleParameters();
    info = new ForceInfo(force);
    cc.addForce(info);
    cc.addReorderListener(new ReorderListener(*this));
}

int CommonCalcCustomDensityForceKernel::numStatusSlots() const {
    return StatusSize + 2 * model->getNumTables();
}

void CommonCalcCustomDensityForceKernel::uploadParticleParameters() {
    // Sorted slot k holds the user's particle userIndex(k); padding slots get weight 0.
    const vector<int>& type = model->getParticleTypeIndices();
    const vector<double>& weight = model->getParticleWeights();
    int padded = cc.getPaddedNumAtoms();
    vector<int> deviceType(padded, 0);
    vector<double> deviceWeight(padded, 0.0);
    for (int k = 0; k < numAtoms; k++) {
        deviceType[k] = type[userIndex(k)];
        deviceWeight[k] = weight[userIndex(k)];
    }
    particleType.upload(deviceType);
    particleWeight.upload(deviceWeight, true);
}

int CommonCalcCustomDensityForceKernel::userIndex(int k) const {
    return cc.getAtomIndex()[sortedToDevice[k]];
}

void CommonCalcCustomDensityForceKernel::rebuildNeighbors(ContextImpl& context) {
    auto started = std::chrono::steady_clock::now();
    // Morton (Z-order) codes of the positions on a 1024^3 grid over their bounding box (in
    // the box for periodic systems): consecutive atoms of this order are close in space, so
    // the blocks of 32 are compact and few block pairs are within the cutoff.
    vector<Vec3> positions;
    context.getPositions(positions);
    Vec3 box[3];
    cc.getPeriodicBoxVectors(box[0], box[1], box[2]);
    bool periodic = (method == CustomDensityForce::CutoffPeriodic);
    Vec3 low(1e300, 1e300, 1e300), high(-1e300, -1e300, -1e300);
    for (Vec3& p : positions) {
        if (periodic)
            for (int k = 2; k >= 0; k--)
                p -= box[k] * std::floor(p[k] / box[k][k]);
        for (int k = 0; k < 3; k++)
            if (std::isfinite(p[k])) {
                low[k] = std::min(low[k], p[k]);
                high[k] = std::max(high[k], p[k]);
            }
    }
    vector<pair<unsigned long long, int> > codes(numAtoms);
    for (int i = 0; i < numAtoms; i++) {
        unsigned long long code = 0;
        int cell[3];
        for (int k = 0; k < 3; k++) {
            double extent = high[k] - low[k];
            double x = (std::isfinite(positions[i][k]) && extent > 0 ? (positions[i][k] - low[k]) / extent : 0.0);
            cell[k] = std::min(1023, std::max(0, (int) (x * 1024)));
        }
        for (int bit = 9; bit >= 0; bit--)
            for (int k = 0; k < 3; k++)
                code = (code << 1) | ((cell[k] >> bit) & 1);
        codes[i] = std::make_pair(code, i);
    }
    std::sort(codes.begin(), codes.end());
    const vector<int>& atomIndex = cc.getAtomIndex();
    vector<int> deviceOf(numAtoms);
    for (int d = 0; d < numAtoms; d++)
        deviceOf[atomIndex[d]] = d;
    for (int k = 0; k < numAtoms; k++)
        sortedToDevice[k] = deviceOf[codes[k].second];
    sortedToDeviceArray.upload(sortedToDevice);
    uploadParticleParameters();
    needSort = false;

    // The candidate block pairs: within cutoff + skin of each other now.  The device keeps
    // these positions as the reference (storeReference) and asks for new candidates when an
    // atom has moved maxMove from it.
    vector<pair<int, int> > candidates;
    if (method == CustomDensityForce::NoCutoff) {
        for (int x = 0; x < numBlocks; x++)
            for (int y = x; y < numBlocks; y++)
                candidates.push_back(std::make_pair(x, y));
    }
    else {
        vector<Vec3> sorted(numAtoms);
        for (int k = 0; k < numAtoms; k++)
            sorted[k] = positions[codes[k].second];
        vector<BlockBox> boxes;
        computeBlockBoxes(sorted, TileSize, periodic ? box : NULL, boxes);
        findCandidateBlockPairs(boxes, periodic ? box : NULL, cutoff + skin, candidates);
    }
    // Grouped by first block, for the serial walk (one thread per first block).
    std::sort(candidates.begin(), candidates.end());
    vector<mm_int2> list(candidates.size());
    vector<int> start(numBlocks + 1, 0);
    for (int c = 0; c < (int) candidates.size(); c++) {
        list[c] = mm_int2(candidates[c].first, candidates[c].second);
        start[candidates[c].first + 1]++;
    }
    for (int b = 0; b < numBlocks; b++)
        start[b + 1] += start[b];
    numCandidates = list.size();
    if (numCandidates > candidatePairs.getSize()) {
        candidatePairs.resize(numCandidates);
        blockPairs.resize(numCandidates);
        tilePairRange.resize(numCandidates);
    }
    // The pair lists are built on the device in the next evaluation (storeReference); a first
    // guess of their size, enlarged there if they do not fit.
    if (hasTileLists() && tilePairs.getSize() < 32LL * numCandidates) {
        maxTilePairs = 32 * numCandidates;
        tilePairs.resize(maxTilePairs);
    }
    list.resize(candidatePairs.getSize(), mm_int2(0, 0));  // an upload fills the whole array
    candidatePairs.upload(list.data());
    candidateStart.upload(start);
    maxBlockPairs = numCandidates;  // the pruned list is never longer
    for (int k = 0; k < 3; k++)
        candidateBox[k] = box[k];
    storeReference = true;
    rebuilds++;
    if (profile)
        profileMs["hostRebuild"] += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
}

void CommonCalcCustomDensityForceKernel::copyParametersToContext(ContextImpl& context, const CustomDensityForce& force) {
    ContextSelector selector(cc);
    if (force.getNumParticles() != numAtoms)
        throw OpenMMException("CustomDensityForce: updateParametersInContext: the number of particles has changed");
    model->updateParticles(force);
    uploadParticleParameters();
    info->update(force);
    cc.invalidateMolecules(info);
}

void CommonCalcCustomDensityForceKernel::updateGlobalParameters(ContextImpl& context) {
    bool changed = false;
    const vector<string>& names = model->getParameterNames();
    for (int i = 0; i < (int) names.size(); i++) {
        double value = context.getParameter(names[i]);
        if (value != globalValues[i]) {
            globalValues[i] = value;
            changed = true;
        }
    }
    if (changed) {
        model->checkParameters(globalValues);  // a built-in kernel's h must stay positive
        globals.upload(globalValues, true);
    }
}

map<string, string> CommonCalcCustomDensityForceKernel::programDefines() const {
    map<string, string> defines;
    defines["NUM_ATOMS"] = cc.intToString(numAtoms);
    defines["PADDED_NUM_ATOMS"] = cc.intToString(cc.getPaddedNumAtoms());
    defines["NUM_BLOCKS"] = cc.intToString(numBlocks);
    defines["NUM_STATUS_SLOTS"] = cc.intToString(numStatusSlots());
    if (method != CustomDensityForce::NoCutoff) {
        defines["USE_CUTOFF"] = "1";
        defines["CUTOFF"] = cc.doubleToString(cutoff);
        defines["CUTOFF_SQUARED"] = cc.doubleToString(cutoff * cutoff);
        defines["DENSITY_LIST_REACH"] = cc.doubleToString(cutoff + skin);
    }
    if (method == CustomDensityForce::CutoffPeriodic)
        defines["USE_PERIODIC"] = "1";
    if (includeSelf)
        defines["INCLUDE_SELF"] = "1";
    return defines;
}

string CommonCalcCustomDensityForceKernel::generateSource(bool perParticle) {
    // The model's trees are turned into device code by OpenMM's ExpressionUtilities.  Pair
    // functions are evaluated in "real", the embedding in "mixed" (see densityEmbedding.cc).
    // OpenMM's six tabulated-function classes are ExpressionUtilities' own; the EAM tables
    // (PiecewiseCubicFunction) are calls of densityCubic() (densityCommon.cc), put in for
    // their nodes in the trees.
    int numTypes = model->getNumTypes();
    bool useDouble = cc.getUseDoublePrecision();
    bool useMixed = cc.getUseMixedPrecision();
    string realType = useDouble ? "double" : "float";
    string mixedType = (useDouble || useMixed) ? "double" : "float";
    ExpressionUtilities& utilities = cc.getExpressionUtilities();

    vector<const TabulatedFunction*> functionList;
    vector<pair<string, string> > functionNames;
    vector<string> cubicNames, discreteNames;
    map<string, int> cubicIndex, discreteIndex;
    stringstream tableArgs, tableNames;
    for (int i = 0; i < model->getNumTables(); i++) {
        string arrayName = "densityTable" + cc.intToString(i);
        tableArgs << ", GLOBAL const " << tableArgumentTypes[i] << "* RESTRICT " << arrayName;
        tableNames << ", " << arrayName;
        if (tableIsCubic[i]) {
            cubicNames.push_back(model->getTableName(i));
            cubicIndex[model->getTableName(i)] = i;
        }
        else {
            if (!discreteSizes(model->getTable(i)).empty()) {
                discreteNames.push_back(model->getTableName(i));
                discreteIndex[model->getTableName(i)] = i;
            }
            functionList.push_back(&model->getTable(i));
            functionNames.push_back(make_pair(model->getTableName(i), arrayName));
        }
    }
    // The EAM tables' grid constants are "mixed" numbers: in mixed precision they must be
    // written with double's 17 digits (ComputeContext::doubleToString gives a float literal
    // there, whose 1e-8 error in the inverse spacing moves the interval fraction t by up to
    // 1e-8 times the number of intervals).
    auto number = [&](double x) {
        if (!std::isfinite(x))
            return string("1e30");
        stringstream s;
        s.precision(17);
        s << std::scientific << x;
        return s.str() + (mixedType == "double" ? "" : "f");
    };
    int blockCount = 0;
    // Code for a set of expressions: the arguments of EAM-table calls first, then the rest.
    auto emit = [&](const map<string, Lepton::ParsedExpression>& expressions, const map<string, string>& variables,
                    const string& tempType) {
        string prefix = "dx" + cc.intToString(blockCount++) + "_";
        stringstream out;
        vector<pair<Lepton::ExpressionTreeNode, string> > nodes;
        for (auto& v : variables)
            nodes.push_back(make_pair(Lepton::ExpressionTreeNode(new Lepton::Operation::Variable(v.first)), v.second));
        vector<const Lepton::ExpressionTreeNode*> calls;
        for (auto& e : expressions)
            findTableCalls(e.second.getRootNode(), cubicNames, calls);
        for (int k = 0; k < (int) calls.size(); k++) {
            const Lepton::Operation::Custom& op = dynamic_cast<const Lepton::Operation::Custom&>(calls[k]->getOperation());
            int table = cubicIndex[op.getName()];
            if (op.getDerivOrder()[0] > 1)
                throw OpenMMException("CustomDensityForce: the " + getPlatform().getName() + " kernel evaluates EAM table '" +
                                      op.getName() + "' and its first derivative only");
            string argument = prefix + "arg" + cc.intToString(k);
            map<string, Lepton::ParsedExpression> argumentExpression;
            argumentExpression[argument + " = "] = Lepton::ParsedExpression(calls[k]->getChildren()[0]);
            out << tempType << " " << argument << ";\n{\n"
                << utilities.createExpressions(argumentExpression, nodes, functionList, functionNames, prefix + "a" + cc.intToString(k) + "_", tempType)
                << "}\n";
            const PiecewiseCubicFunction& cubic = dynamic_cast<const PiecewiseCubicFunction&>(model->getTable(table));
            // Value evaluations outside the table's watched range are counted, one per value
            // as on the host (the host adds them to the Context's count: reportOutOfRange).
            stringstream outside;
            if (std::isfinite(cubic.getWatchedLow()))
                outside << argument << " < " << number(cubic.getWatchedLow());
            if (std::isfinite(cubic.getWatchedHigh()))
                outside << (outside.str().empty() ? "" : " || ") << argument << " > " << number(cubic.getWatchedHigh());
            if (!outside.str().empty() && op.getDerivOrder()[0] == 0) {
                string slot = "STATUS_SIZE+" + cc.intToString(2 * table);
                out << "if ((" << outside.str() << ")" << (std::isfinite(cubic.getZeroFrom()) ? " && " + argument + " < " + number(cubic.getZeroFrom()) : "")
                    << ") {\n    ATOMIC_ADD(&status[" << slot << "], 1);\n    status[" << slot << "+1] = DENSITY_FLOAT_BITS((float) " << argument
                    << ");\n}\n";
            }
            stringstream call;
            call << "densityCubic(densityTable" << table << ", " << cubic.getNumIntervals() << ", " << number(cubic.getOrigin()) << ", "
                 << number(cubic.getInverseSpacing()) << ", " << number(cubic.getZeroFrom()) << ", " << number(cubic.getLinearFrom())
                 << ", " << argument << ", " << (op.getDerivOrder()[0] == 1 ? "1" : "0") << ")";
            nodes.push_back(make_pair(*calls[k], call.str()));
        }
        // A Discrete1D/2D/3DFunction indexed outside its values (each index rounded, as the
        // Reference kernel's guard does) records the table in a status slot, so that the host
        // names it in an exception.  The indices are computed once here; the table call, which
        // ExpressionUtilities writes, reuses them.
        vector<const Lepton::ExpressionTreeNode*> discreteCalls;
        for (auto& e : expressions)
            findTableCalls(e.second.getRootNode(), discreteNames, discreteCalls);
        for (int k = 0; k < (int) discreteCalls.size(); k++) {
            const string& name = discreteCalls[k]->getOperation().getName();
            int table = discreteIndex[name];
            vector<int> sizes = discreteSizes(model->getTable(table));
            stringstream inRange;
            for (int a = 0; a < (int) sizes.size(); a++) {
                const Lepton::ExpressionTreeNode& child = discreteCalls[k]->getChildren()[a];
                bool known = false;
                for (auto& node : nodes)
                    known = known || node.first == child;
                string index = prefix + "index" + cc.intToString(k) + "_" + cc.intToString(a);
                if (!known) {
                    map<string, Lepton::ParsedExpression> indexExpression;
                    indexExpression[index + " = "] = Lepton::ParsedExpression(child);
                    out << tempType << " " << index << ";\n{\n"
                        << utilities.createExpressions(indexExpression, nodes, functionList, functionNames, index + "_", tempType)
                        << "}\n";
                    nodes.push_back(make_pair(child, index));
                }
                else
                    for (auto& node : nodes)
                        if (node.first == child)
                            index = node.second;
                // round(x) in [0, size): x > -0.5 and x < size - 0.5 (false for NaN too).
                inRange << (a > 0 ? " && " : "") << index << " > (" << tempType << ") -0.5 && " << index << " < (" << tempType
                        << ") " << sizes[a] << "-(" << tempType << ") 0.5";
            }
            out << "if (!(" << inRange.str() << "))\n    DENSITY_ATOMIC_MIN(&status[STATUS_BAD_TABLE], " << table << ");\n";
        }
        out << utilities.createExpressions(expressions, nodes, functionList, functionNames, prefix, tempType);
        return out.str();
    };

    const vector<string>& parameterNames = model->getParameterNames();
    const vector<string>& derivativeNames = model->getDerivativeNames();
    map<string, string> pairVariables, embeddingVariables, selfVariables;
    pairVariables["r"] = "r";
    selfVariables["r"] = "0";
    embeddingVariables["rho"] = "rho";
    embeddingVariables["m"] = "m";
    for (int i = 0; i < (int) parameterNames.size(); i++) {
        string value = "globals[" + cc.intToString(i) + "]";
        pairVariables[parameterNames[i]] = value;
        embeddingVariables[parameterNames[i]] = value;
        selfVariables[parameterNames[i]] = value;
    }
    const vector<string>& allDerivatives = cc.getEnergyParamDerivNames();
    int numDerivatives = derivativeNames.size();
    auto derivativeVariable = [&](int k) { return "energyDerivs[" + cc.intToString(k) + "]"; };

    stringstream density, pairTerms, pairDerivatives, self, embedding, embeddingDerivatives;
    string pairTypeLine = numTypes > 1 ? "const int pairType = typeI*" + cc.intToString(numTypes) + "+typeJ;\n" : "";
    density << pairTypeLine;
    pairTerms << pairTypeLine;  // COMPUTE_PAIR and the pair derivatives share a scope
    for (int a = 0; a < numTypes; a++)
        for (int b = 0; b < numTypes; b++) {
            string condition = numTypes > 1 ? "if (pairType == " + cc.intToString(a * numTypes + b) + ") " : "";
            const DensityFunction& fab = model->getDensity(a, b);
            const DensityFunction& fba = model->getDensity(b, a);
            const DensityFunction& phi = model->getPair(a, b);
            map<string, Lepton::ParsedExpression> values, forces, derivs;
            values["fij = "] = fab.value;
            values["fji = "] = fba.value;
            forces["dfij = "] = fab.derivative;
            forces["dfji = "] = fba.derivative;
            if (phi.defined) {
                forces["phi = "] = phi.value;
                forces["dphi = "] = phi.derivative;
            }
            for (int k = 0; k < numDerivatives; k++) {
                string target = derivativeVariable(k) + " += ";
                if (!isZero(fab.parameterDerivatives[k]))
                    derivs[target + "dFdrhoI*weightJ*"] = fab.parameterDerivatives[k];
                if (!isZero(fba.parameterDerivatives[k]))
                    derivs[target + "(diagonal ? (real) 0 : dFdrhoJ*weightI)*"] = fba.parameterDerivatives[k];
                if (phi.defined && !isZero(phi.parameterDerivatives[k]))
                    derivs[target + "pairShare*"] = phi.parameterDerivatives[k];
            }
            density << condition << "{\n" << emit(values, pairVariables, realType) << "}\n";
            pairTerms << condition << "{\n" << emit(forces, pairVariables, realType) << "}\n";
            if (!derivs.empty())
                pairDerivatives << condition << "{\n" << emit(derivs, pairVariables, realType) << "}\n";
        }
    for (int a = 0; a < numTypes; a++) {
        string condition = numTypes > 1 ? "if (typeI == " + cc.intToString(a) + ") " : "";
        const DensityFunction& F = model->getEmbedding(a);
        const DensityFunction& faa = model->getDensity(a, a);
        map<string, Lepton::ParsedExpression> values, selfValue, derivs, selfDerivs;
        values["F = "] = F.value;
        values["dFdrho = "] = F.derivative;
        selfValue["selfDensity = "] = faa.value;
        for (int k = 0; k < numDerivatives; k++) {
            if (!isZero(F.parameterDerivatives[k]))
                derivs[derivativeVariable(k) + " += "] = F.parameterDerivatives[k];
            if (includeSelf && !isZero(faa.parameterDerivatives[k]))
                selfDerivs[derivativeVariable(k) + " += dFdrho*m*"] = faa.parameterDerivatives[k];
        }
        self << condition << "{\n" << emit(selfValue, selfVariables, mixedType) << "}\n";
        embedding << condition << "{\n" << emit(values, embeddingVariables, mixedType) << "}\n";
        if (!derivs.empty())
            embeddingDerivatives << condition << "{\n" << emit(derivs, embeddingVariables, mixedType) << "}\n";
        if (!selfDerivs.empty())
            embeddingDerivatives << condition << "{\n" << emit(selfDerivs, selfVariables, mixedType) << "}\n";
    }

    map<string, string> replacements;
    replacements["COMPUTE_DENSITY"] = density.str();
    replacements["COMPUTE_PAIR"] = pairTerms.str();
    replacements["COMPUTE_SELF_DENSITY"] = self.str();
    replacements["COMPUTE_EMBEDDING"] = embedding.str();
    replacements["PARAMETER_ARGS"] = tableArgs.str();
    replacements["PARAMETER_NAMES"] = tableNames.str();
    bool derivatives = numDerivatives > 0 && !perParticle;
    // The pair passes hand energyDerivs to densityPairForce (densityPairs.cc) even without
    // derivatives: one slot at least.
    stringstream init, save;
    int numSlots = std::max(1, derivatives ? numDerivatives : 0);
    init << "mixed energyDerivs[" << numSlots << "];\nfor (int slot = 0; slot < " << numSlots << "; slot++)\n    energyDerivs[slot] = 0;\n";
    for (int k = 0; k < numDerivatives && derivatives; k++) {
        int index = std::find(allDerivatives.begin(), allDerivatives.end(), derivativeNames[k]) - allDerivatives.begin();
        save << "energyParamDerivs[GLOBAL_ID*" << allDerivatives.size() << "+" << index << "] += " << derivativeVariable(k) << ";\n";
    }
    replacements["ENERGY_DERIV_ARGS"] = derivatives ? ", GLOBAL mixed* RESTRICT energyParamDerivs" : "";
    replacements["INIT_ENERGY_DERIVS"] = init.str();
    replacements["SAVE_ENERGY_DERIVS"] = save.str();
    replacements["ACCUMULATE_EMBEDDING_DERIVS"] = derivatives ? embeddingDerivatives.str() : "";
    replacements["ACCUMULATE_PAIR_DERIVS"] = derivatives ? pairDerivatives.str() : "";
    // Only the tile walk this device uses (serialTiles, set before): a CPU OpenCL compiler
    // (PoCL) spends most of a Context's set-up compiling, and the walk it skips is half the code.
    string source = CommonDensityKernelSources::densityCommon + CommonDensityKernelSources::densityBlocks +
                    CommonDensityKernelSources::densityPairs + CommonDensityKernelSources::densityEmbedding +
                    (serialTiles ? CommonDensityKernelSources::densityTilesSerial : CommonDensityKernelSources::densityPass);
    return cc.replaceStrings(source, replacements);
}

void CommonCalcCustomDensityForceKernel::compilePrograms() {
    int padded = cc.getPaddedNumAtoms();
    tableArrays.resize(model->getNumTables());  // once: kernels keep references to the arrays
    for (int i = 0; i < model->getNumTables(); i++) {
        const PiecewiseCubicFunction* cubic = dynamic_cast<const PiecewiseCubicFunction*>(&model->getTable(i));
        tableIsCubic.push_back(cubic != NULL);
        if (cubic != NULL) {
            // EAM tables: coefficients in "mixed" (double in mixed precision: F(rho) of a metal
            // is a large number whose differences matter).
            tableArrays[i].initialize(cc, cubic->getCoefficients().size(), rho.getElementSize(), "densityCubicTable");
            tableArrays[i].upload(cubic->getCoefficients(), true);
            tableArgumentTypes.push_back("mixed");
            continue;
        }
        int width;
        vector<float> coefficients = cc.getExpressionUtilities().computeFunctionCoefficients(model->getTable(i), width);
        tableArrays[i].initialize<float>(cc, coefficients.size(), "densityTable");
        tableArrays[i].upload(coefficients);
        tableArgumentTypes.push_back(width > 1 ? "float" + cc.intToString(width) : "float");
    }
    map<string, string> defines = programDefines();
    // A CPU device (PoCL) runs a work group's threads one after another: there the warp-style
    // tile walk pays a barrier per step, and one thread per tile is faster.
    // OPENMM_DENSITY_GPU_TILES=warp|serial overrides the choice (the tests run both on PoCL).
    serialTiles = cc.getIsCPU();
    const char* tiles = getenv("OPENMM_DENSITY_GPU_TILES");
    if (tiles != NULL)
        serialTiles = (string(tiles) == "serial");
    // OPENMM_DENSITY_GPU_SOURCE_DIR=<folder>: write the final sources there and compile nothing
    // (tests/TestCudaSource.cpp compiles them as CUDA on a machine without a GPU).
    const char* sourceFolder = getenv("OPENMM_DENSITY_GPU_SOURCE_DIR");
    if (sourceFolder != NULL)
        writeSourcesAndStop(sourceFolder, defines);
    string suffix = serialTiles ? "Serial" : "";
    ComputeProgram program = cc.compileProgram(generateSource(false), defines);
    gatherKernel.create(program, "gatherPositions");
    boundsKernel.create(program, "findBlockBounds");
    pairsKernel.create(program, "findBlockPairs");
    densityKernel.create(program, "computeDensities" + suffix);
    embeddingKernel.create(program, "computeEmbedding");
    forceKernel.create(program, "computeForces" + suffix);
    if (hasTileLists())
        tileListKernel.create(program, "findTilePairsSerial");

    bool derivatives = !model->getDerivativeNames().empty();
    virialFixed.initialize<long long>(cc, 6 * padded, "densityVirials");
    pairEnergyFixed.initialize<long long>(cc, padded, "densityPairEnergies");
    particleEnergy.initialize(cc, padded, rho.getElementSize(), "densityParticleEnergies");

    // Argument lists (the device functions' order); box arguments are set per evaluation.
    gatherKernel.add(cc.getPosq());
    gatherKernel.add(sortedToDeviceArray);
    gatherKernel.add(sortedPositions);
    gatherKernel.add(status);
    boundsKernel.add(sortedPositions);
    boundsKernel.add(blockCenter);
    boundsKernel.add(blockHalfWidth);
    boundsKernel.add(status);
    boundsKernel.add(referencePositions);
    boundsKernel.add(DensityKernelArguments::StoreReference, 1);  // set per evaluation
    if (cc.getUseDoublePrecision())
        boundsKernel.add(maxMove * maxMove);
    else
        boundsKernel.add((float) (maxMove * maxMove));
    addBoxArgs(boundsKernel);

    pairsKernel.add(blockCenter);
    pairsKernel.add(blockHalfWidth);
    pairsKernel.add(candidatePairs);
    pairsKernel.add(DensityKernelArguments::NumCandidates, numCandidates);
    pairsKernel.add(blockPairs);
    pairsKernel.add(status);
    pairsKernel.add(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
    addBoxArgs(pairsKernel);

    if (hasTileLists()) {
        tileListKernel.add(sortedPositions);
        tileListKernel.add(candidatePairs);
        tileListKernel.add(candidateStart);
        tileListKernel.add(blockCenter);
        tileListKernel.add(blockHalfWidth);
        tileListKernel.add(tilePairRange);
        tileListKernel.add(tilePairs);
        tileListKernel.add(status);
        tileListKernel.add(DensityKernelArguments::MaxTilePairs, maxTilePairs);
        addBoxArgs(tileListKernel);
    }

    densityKernel.add(sortedPositions);
    densityKernel.add(particleType);
    densityKernel.add(particleWeight);
    // The warp walk's tiles are findBlockPairs' list; the serial walk prunes the candidates itself.
    densityKernel.add(serialTiles ? candidatePairs : blockPairs);
    densityKernel.add(candidateStart);
    densityKernel.add(blockCenter);
    densityKernel.add(blockHalfWidth);
    densityKernel.add(tilePairRange);
    densityKernel.add(tilePairs);
    densityKernel.add(status);
    densityKernel.add(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
    densityKernel.add(rhoFixed);
    densityKernel.add(globals);
    addBoxArgs(densityKernel);
    addTableArgs(densityKernel);
    addEmbeddingArgs(embeddingKernel, cc.getEnergyBuffer(), derivatives);
    addForceArgs(forceKernel, cc.getLongForceBuffer(), cc.getEnergyBuffer(), derivatives);
    if (!globalValues.empty())
        globals.upload(globalValues, true);  // the defaults; runPasses sends changes
    compiled = true;
}

void CommonCalcCustomDensityForceKernel::writeSourcesAndStop(const string& folder, map<string, string> defines) {
    // Every program this force can compile: the main and the per-particle one (runPasses),
    // each with either tile walk.  A file holds the defines as #define lines, then the
    // source: what a context's compileProgram puts after its own prelude.
    bool deviceTiles = serialTiles;
    vector<string> written;
    for (int perParticle = 0; perParticle < 2; perParticle++) {
        if (perParticle)
            defines["PER_PARTICLE_OUTPUT"] = defines["PER_PARTICLE_ENERGY"] = "1";
        for (int serial = 0; serial < 2; serial++) {
            serialTiles = (serial == 1);
            string path = folder + "/" + (perParticle ? "analysis" : "main") + (serial ? "-serial" : "-warp") + ".src";
            std::ofstream file(path.c_str());
            for (const auto& define : defines)
                file << "#define " << define.first << " " << define.second << "\n";
            file << generateSource(perParticle == 1);
            if (!file)
                throw OpenMMException("CustomDensityForce: cannot write " + path + " (OPENMM_DENSITY_GPU_SOURCE_DIR)");
            written.push_back(path);
        }
    }
    serialTiles = deviceTiles;
    // The tables are on the device and the kernels unmade: this force cannot be evaluated in
    // this Context any more, which is what the variable asks for.
    throw OpenMMException("CustomDensityForce: " + cc.intToString(written.size()) + " device sources written to " + folder +
                          " (OPENMM_DENSITY_GPU_SOURCE_DIR is set: nothing compiled)");
}

void CommonCalcCustomDensityForceKernel::addBoxArgs(DensityKernelArguments& kernel) {
    kernel.mark(DensityKernelArguments::Box);
    for (int k = 0; k < 5; k++) {
        if (cc.getUseDoublePrecision())
            kernel.add(mm_double4(0, 0, 0, 0));
        else
            kernel.add(mm_float4(0, 0, 0, 0));
    }
}

void CommonCalcCustomDensityForceKernel::addTableArgs(DensityKernelArguments& kernel) {
    for (ComputeArray& table : tableArrays)
        kernel.add(table);
}

void CommonCalcCustomDensityForceKernel::addEmbeddingArgs(DensityKernelArguments& kernel, ArrayInterface& energy, bool withDerivatives) {
    kernel.add(particleType);
    kernel.add(particleWeight);
    kernel.add(rhoFixed);
    kernel.add(rho);
    kernel.add(dFdrho);
    kernel.add(status);
    kernel.add(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
    kernel.add(energy);
    kernel.add(particleEnergy);
    kernel.add(globals);
    if (withDerivatives)
        kernel.add(cc.getEnergyParamDerivBuffer());
    addTableArgs(kernel);
}

void CommonCalcCustomDensityForceKernel::addForceArgs(DensityKernelArguments& kernel, ArrayInterface& forces, ArrayInterface& energy,
                                                      bool withDerivatives) {
    kernel.add(sortedPositions);
    kernel.add(particleType);
    kernel.add(particleWeight);
    kernel.add(serialTiles ? candidatePairs : blockPairs);
    kernel.add(candidateStart);
    kernel.add(blockCenter);
    kernel.add(blockHalfWidth);
    kernel.add(tilePairRange);
    kernel.add(tilePairs);
    kernel.add(status);
    kernel.add(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
    kernel.add(dFdrho);
    kernel.add(forces);
    kernel.add(sortedToDeviceArray);
    kernel.add(energy);
    kernel.add(virialFixed);
    kernel.add(pairEnergyFixed);
    kernel.add(globals);
    addBoxArgs(kernel);
    if (withDerivatives)
        kernel.add(cc.getEnergyParamDerivBuffer());
    addTableArgs(kernel);
}

int DensityKernelArguments::indexOf(Role role) const {
    if (index[role] < 0)
        throw OpenMMException("CustomDensityForce: internal error: a kernel argument set by role was never added");
    return index[role];
}

void CommonCalcCustomDensityForceKernel::setBoxArguments(DensityKernelArguments& kernel) {
    const DensityKernelArguments::Role box = DensityKernelArguments::Box;
    Vec3 a, b, c;
    cc.getPeriodicBoxVectors(a, b, c);
    double size[3] = {a[0], b[1], c[2]};
    if (cc.getUseDoublePrecision()) {
        kernel.set(box, mm_double4(size[0], size[1], size[2], 0));
        kernel.set(box, mm_double4(1 / size[0], 1 / size[1], 1 / size[2], 0), 1);
        kernel.set(box, mm_double4(a[0], a[1], a[2], 0), 2);
        kernel.set(box, mm_double4(b[0], b[1], b[2], 0), 3);
        kernel.set(box, mm_double4(c[0], c[1], c[2], 0), 4);
    }
    else {
        kernel.set(box, mm_float4(size[0], size[1], size[2], 0));
        kernel.set(box, mm_float4(1 / size[0], 1 / size[1], 1 / size[2], 0), 1);
        kernel.set(box, mm_float4(a[0], a[1], a[2], 0), 2);
        kernel.set(box, mm_float4(b[0], b[1], b[2], 0), 3);
        kernel.set(box, mm_float4(c[0], c[1], c[2], 0), 4);
    }
}

void CommonCalcCustomDensityForceKernel::runPasses(ContextImpl& context, Passes passes) {
    if (!compiled)
        compilePrograms();
    updateGlobalParameters(context);
    if (passes != ForcesAndEnergy && !hasAnalysisProgram) {
        // Densities, per-particle virials and energies: a second build of the program that
        // also writes per-particle values, run on scratch force and energy buffers so that
        // the context's are untouched (an integrator may reuse the forces of its last step).
        map<string, string> defines = programDefines();
        defines["PER_PARTICLE_OUTPUT"] = "1";
        defines["PER_PARTICLE_ENERGY"] = "1";
        ComputeProgram program = cc.compileProgram(generateSource(true), defines);
        analysisEmbeddingKernel.create(program, "computeEmbedding");
        analysisForceKernel.create(program, serialTiles ? "computeForcesSerial" : "computeForces");
        scratchForces.initialize<long long>(cc, 3 * cc.getPaddedNumAtoms(), "densityScratchForces");
        scratchEnergy.initialize(cc, cc.getEnergyBuffer().getSize(), cc.getEnergyBuffer().getElementSize(), "densityScratchEnergy");
        // The same argument lists as the main kernels, without energy derivatives.
        addEmbeddingArgs(analysisEmbeddingKernel, scratchEnergy, false);
        addForceArgs(analysisForceKernel, scratchForces, scratchEnergy, false);
        hasAnalysisProgram = true;
    }
    if (method == CustomDensityForce::CutoffPeriodic) {
        Vec3 box[3];
        cc.getPeriodicBoxVectors(box[0], box[1], box[2]);
        checkCutoffAgainstBox(cutoff, box);
    }
    // A new order and candidate list when OpenMM reordered its atoms or the box changed;
    // later also when some atom moved half the skin (the loop below).
    Vec3 box[3];
    cc.getPeriodicBoxVectors(box[0], box[1], box[2]);
    bool boxChanged = false;
    for (int k = 0; k < 3; k++)
        boxChanged = boxChanged || box[k] != candidateBox[k];
    if (needSort || (method == CustomDensityForce::CutoffPeriodic && boxChanged))
        rebuildNeighbors(context);
    setBoxArguments(boundsKernel);
    setBoxArguments(pairsKernel);
    setBoxArguments(densityKernel);
    if (hasTileLists())
        setBoxArguments(tileListKernel);
    DensityKernelArguments& embedding = (passes == ForcesAndEnergy ? embeddingKernel : analysisEmbeddingKernel);
    DensityKernelArguments& forces = (passes == ForcesAndEnergy ? forceKernel : analysisForceKernel);
    if (passes != DensitiesOnly)
        setBoxArguments(forces);
    // As many threads as the context's energy buffer has slots (each thread adds to its own).
    int numThreads = std::max<int>(TileSize, (int) (cc.getEnergyBuffer().getSize() / TileSize * TileSize));
    while (true) {
        boundsKernel.set(DensityKernelArguments::StoreReference, storeReference ? 1 : 0);
        pairsKernel.set(DensityKernelArguments::NumCandidates, numCandidates);
        pairsKernel.set(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
        densityKernel.set(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
        embedding.set(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
        forces.set(DensityKernelArguments::MaxBlockPairs, maxBlockPairs);
        if (hasTileLists())
            tileListKernel.set(DensityKernelArguments::MaxTilePairs, maxTilePairs);
        cc.clearBuffer(rhoFixed);
        if (passes == PerParticle) {
            cc.clearBuffer(virialFixed);
            cc.clearBuffer(pairEnergyFixed);
        }
        // OPENMM_DENSITY_GPU_PROFILE=1: each pass waited for and timed (diagnostics "ms.*",
        // summed over evaluations), for benchmarks/profile_gpu.py.  Off, the passes queue up.
        vector<int> result;
        auto timed = [&](const char* name, const std::function<void()>& pass) {
            if (!profile) {
                pass();
                return;
            }
            status.download(result);
            auto started = std::chrono::steady_clock::now();
            pass();
            status.download(result);
            profileMs[name] += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
        };
        timed("gather", [&] { gatherKernel.execute(cc.getPaddedNumAtoms()); });
        timed("bounds", [&] { boundsKernel.execute(numBlocks); });
        // New candidates: the serial walk's pair lists, from the positions just stored as the reference.
        bool buildLists = storeReference && hasTileLists();
        if (buildLists)
            timed("tileLists", [&] { tileListKernel.execute(numThreads, 1); });
        // The serial walk tests the candidates itself (the list only for the profile's counts).
        if (!serialTiles || profile)
            timed("blockPairs", [&] { pairsKernel.execute(std::max(1, numCandidates)); });
        int tileGroup = serialTiles ? 1 : TileSize;
        timed("density", [&] { densityKernel.execute(numThreads, tileGroup); });
        timed("embedding", [&] { embedding.execute(numThreads); });
        if (passes != DensitiesOnly)
            timed("forces", [&] { forces.execute(numThreads, tileGroup); });
        status.download(result);
        if (result[StatusMoved] != 0) {
            // Some atom moved half the skin: nothing was added anywhere (the passes check);
            // new candidates from the current positions, and the evaluation again.
            rebuildNeighbors(context);
            continue;
        }
        if (buildLists && result[StatusListOverflow] != 0) {
            // The pair lists did not fit: nothing was added anywhere; a larger array, and the
            // lists and the evaluation again.
            maxTilePairs = (int) std::min<long long>(std::numeric_limits<int>::max(), (long long) (1.2 * result[StatusTilePairs]) + 1024);
            tilePairs.resize(maxTilePairs);
            continue;
        }
        if (result[0] <= maxBlockPairs) {
            if (buildLists)
                numTilePairs = result[StatusTilePairs];
            storeReference = false;
            long long bytes = 0;
            for (ComputeArray* array : {&particleType, &particleWeight, &rhoFixed, &rho, &dFdrho, &blockCenter, &blockHalfWidth,
                                        &blockPairs, &candidatePairs, &candidateStart, &referencePositions, &tilePairRange, &tilePairs, &status, &globals, &virialFixed, &pairEnergyFixed, &particleEnergy,
                                        &scratchForces, &scratchEnergy, &sortedPositions, &sortedToDeviceArray})
                if (array->isInitialized())
                    bytes += (long long) array->getSize() * array->getElementSize();
            lastDiagnostics["tiles"] = serialTiles ? "serial" : "warp";
            lastDiagnostics["precision"] = cc.getUseDoublePrecision() ? "double" : cc.getUseMixedPrecision() ? "mixed" : "single";
            lastDiagnostics["atoms"] = std::to_string(numAtoms);
            lastDiagnostics["blocks"] = std::to_string(numBlocks);
            if (!serialTiles || profile)
                lastDiagnostics["blockPairs"] = std::to_string(result[0]);
            lastDiagnostics["maxBlockPairs"] = std::to_string(maxBlockPairs);
            lastDiagnostics["candidateBlockPairs"] = std::to_string(numCandidates);
            if (hasTileLists())
                lastDiagnostics["tilePairsListed"] = std::to_string(numTilePairs);
            lastDiagnostics["neighborRebuilds"] = std::to_string(rebuilds);
            lastDiagnostics["skin"] = std::to_string(skin);
            lastDiagnostics["deviceBytes"] = std::to_string(bytes);
            if (profile) {
                profileMs["evaluations"] += 1;
                for (const auto& entry : profileMs)
                    lastDiagnostics["ms." + entry.first] = std::to_string(entry.second);
                if (numAtoms <= 300000)  // the counts take O(tiles x 1024) host time
                    countTilePairs();
            }
            reportOutOfRange(result);
            throwNonFinite(result);
            return;
        }
        // The list was too short (it holds every candidate, so this should not happen):
        // nothing was added anywhere (the passes check first).
        maxBlockPairs = std::min(numCandidates, (int) (1.25 * result[0]) + TileSize);
        blockPairs.resize(maxBlockPairs);
    }
}

bool CommonCalcCustomDensityForceKernel::hasTileLists() const {
    return serialTiles && method != CustomDensityForce::NoCutoff;
}

void CommonCalcCustomDensityForceKernel::countTilePairs() {
    // Profiling only (O(tiles x 1024) on the host): of the atom pairs of the listed tiles, how
    // many the serial walk computes a distance for (with pair lists, the listed pairs of the
    // tiles near now; without, those near both boxes) and how many are within the cutoff, the
    // work that counts.
    vector<int> result;
    status.download(result);
    vector<mm_int2> pairs;
    blockPairs.download(pairs);
    auto download4 = [&](ComputeArray& array) {
        vector<double> values(4 * array.getSize());
        if (cc.getUseDoublePrecision())
            array.download(values.data());
        else {
            vector<float> single(values.size());
            array.download(single.data());
            values.assign(single.begin(), single.end());
        }
        vector<Vec3> vectors(array.getSize());
        for (int k = 0; k < (int) vectors.size(); k++)
            vectors[k] = Vec3(values[4 * k], values[4 * k + 1], values[4 * k + 2]);
        return vectors;
    };
    vector<Vec3> pos = download4(sortedPositions), center = download4(blockCenter), halfWidth = download4(blockHalfWidth);
    Vec3 box[3];
    cc.getPeriodicBoxVectors(box[0], box[1], box[2]);
    const Vec3* periodicBox = (method == CustomDensityForce::CutoffPeriodic ? box : NULL);
    // The serial walk's row and column tests (densityTilesSerial.cc), in double.
    auto nearBox = [&](const Vec3& p, int block) {
        return method == CustomDensityForce::NoCutoff || blockBoxesNear(BlockBox{p, Vec3()}, BlockBox{center[block], halfWidth[block]}, periodicBox, cutoff);
    };
    long long visited = 0, walked = 0, inside = 0;
    if (hasTileLists()) {
        // The serial walk computes a distance for the listed pairs of the candidates whose
        // boxes are near now.
        vector<mm_int2> candidates, ranges;
        candidatePairs.download(candidates);
        tilePairRange.download(ranges);
        for (int c = 0; c < numCandidates; c++) {
            int x = candidates[c].x, y = candidates[c].y;
            if (x == y || blockBoxesNear(BlockBox{center[x], halfWidth[x]}, BlockBox{center[y], halfWidth[y]}, periodicBox, cutoff))
                walked += ranges[c].y;
        }
    }
    for (int t = 0; t < result[0] && t < (int) pairs.size(); t++)
        for (int a = 0; a < TileSize; a++)
            for (int b = 0; b < TileSize; b++) {
                int x = pairs[t].x, y = pairs[t].y, i = x * TileSize + a, j = y * TileSize + b;
                if (i >= numAtoms || j >= numAtoms || (x == y && b <= a))
                    continue;
                visited++;
                if (!hasTileLists())
                    walked += (x == y || (nearBox(pos[i], y) && nearBox(pos[j], x)));
                Vec3 d = pos[j] - pos[i];
                if (periodicBox != NULL)
                    d = minimumImage(d, box);
                inside += (method == CustomDensityForce::NoCutoff || d.dot(d) < cutoff * cutoff);
            }
    lastDiagnostics["tilePairsVisited"] = std::to_string(visited);
    lastDiagnostics["tilePairsWalked"] = std::to_string(walked);
    lastDiagnostics["tilePairsInCutoff"] = std::to_string(inside);
}

void CommonCalcCustomDensityForceKernel::reportOutOfRange(const vector<int>& result) {
    for (int t = 0; t < model->getNumTables(); t++) {
        int count = result[StatusSize + 2 * t];
        if (count == 0 || !tableIsCubic[t])
            continue;
        float x;
        std::memcpy(&x, &result[StatusSize + 2 * t + 1], sizeof(float));
        const PiecewiseCubicFunction& cubic = dynamic_cast<const PiecewiseCubicFunction&>(model->getTable(t));
        // The argument came back as a float: one rounded onto the watched range goes back
        // just outside it, on its side.
        double value = x, low = cubic.getWatchedLow(), high = cubic.getWatchedHigh();
        if (!(value < low || value > high))
            value = (value - low < high - value ? std::nextafter(low, -HUGE_VAL) : std::nextafter(high, HUGE_VAL));
        getTableRangeCounts().add(cubic, count, value);  // this Context's count, as the host kernels'
    }
}

void CommonCalcCustomDensityForceKernel::throwNonFinite(const vector<int>& result) {
    const int none = std::numeric_limits<int>::max();
    if (result[4] != none)
        throw OpenMMException("CustomDensityForce: particle " + cc.intToString(userIndex(result[4])) +
                              " has a coordinate that is not finite (NaN or infinite); the simulation has probably blown up");
    if (result[5] != none)
        throw OpenMMException("CustomDensityForce: the tabulated function '" + model->getTableName(result[5]) +
                              "' was indexed outside its values (an index that rounds to below 0 or past its last value)");
    const char* what = NULL;
    int slot = 0;
    if (result[1] != none) {
        what = "density";
        slot = 1;
    }
    else if (result[2] != none) {
        what = "embedding energy (or its derivative)";
        slot = 2;
    }
    else if (result[3] != none) {
        what = "pair energy (or the force)";
        slot = 3;
    }
    if (what == NULL)
        return;
    vector<double> values;
    downloadAsDouble(rho, values);
    stringstream message;
    message << "CustomDensityForce: the " << what << " of particle " << userIndex(result[slot]) << " is not finite (rho = "
            << values[result[slot]] << "); check the embedding and density functions for this density";
    if (slot == 1) {
        // As DENSITY_RHO_LIMIT (densityCommon.cc): 2^62 units of the fixed-point sums.
        double limit = std::ldexp(1.0, cc.getUseDoublePrecision() ? 22 : 30);
        message.str("");
        message << "CustomDensityForce: the density of particle " << userIndex(result[slot])
                << " is not finite, or beyond the range of the " << getPlatform().getName()
                << " kernel's fixed-point sums (|rho| < " << limit << " in this precision); check the density function and the weights";
    }
    if (slot == 3)
        message.str("CustomDensityForce: a pair term of particle " + cc.intToString(userIndex(result[slot])) +
                    " is not finite; check the pair and density functions at its neighbour distances");
    throw OpenMMException(message.str());
}

double CommonCalcCustomDensityForceKernel::execute(ContextImpl& context, bool includeForces, bool includeEnergy) {
    ContextSelector selector(cc);
    runPasses(context, ForcesAndEnergy);
    return 0.0;  // the energy is in the context's energy buffer
}

void CommonCalcCustomDensityForceKernel::getDensities(ContextImpl& context, vector<double>& densities) {
    ContextSelector selector(cc);
    runPasses(context, DensitiesOnly);
    vector<double> values;
    downloadAsDouble(rho, values);
    densities.resize(numAtoms);
    for (int k = 0; k < numAtoms; k++)
        densities[userIndex(k)] = values[k];
}

void CommonCalcCustomDensityForceKernel::getParticleVirials(ContextImpl& context, vector<vector<double> >& virials) {
    ContextSelector selector(cc);
    runPasses(context, PerParticle);
    vector<long long> values;
    virialFixed.download(values);
    virials.assign(numAtoms, vector<double>(6, 0.0));
    for (int k = 0; k < numAtoms; k++)
        for (int c = 0; c < 6; c++)
            virials[userIndex(k)][c] = values[6 * k + c] / (double) 0x100000000LL;
}

void CommonCalcCustomDensityForceKernel::getParticleEnergies(ContextImpl& context, vector<double>& energies) {
    ContextSelector selector(cc);
    runPasses(context, PerParticle);
    vector<double> embedding;
    downloadAsDouble(particleEnergy, embedding);
    vector<long long> pairs;
    pairEnergyFixed.download(pairs);
    energies.resize(numAtoms);
    for (int k = 0; k < numAtoms; k++)
        energies[userIndex(k)] = embedding[k] + pairs[k] / (double) 0x100000000LL;
}

void CommonCalcCustomDensityForceKernel::getDiagnostics(ContextImpl& context, std::map<string, string>& diagnostics) {
    diagnostics["kernel"] = "common";  // as Reference and CPU name theirs ("reference", "cpu")
    for (const auto& entry : lastDiagnostics)
        diagnostics[entry.first] = entry.second;
}
