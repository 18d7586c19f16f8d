/* Building and checking the CPU kernel's Hermite tables. */

#include "internal/DensityTables.h"
#include "internal/ExpressionErrors.h"
#include "internal/FourthDerivativeBound.h"
#include "internal/PiecewiseCubicFunction.h"
#include "lepton/Operation.h"
#include "lepton/ParsedExpression.h"
#include "lepton/Parser.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <array>
#include <functional>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

using namespace DensityPlugin;
using std::string;
using std::vector;

constexpr double DensityTables::Tolerance;
constexpr int DensityTables::MaxIntervals;
constexpr size_t DensityTables::MaxTableBytes;

namespace {

const double infinity = std::numeric_limits<double>::infinity();

// Whether evaluating an expression recorded an error (e.g. a kernel with h <= 0); forgets it.
bool takeExpressionError() {
    bool recorded = false;
    try {
        throwIfExpressionError("");
    }
    catch (const OpenMM::OpenMMException&) {
        recorded = true;
    }
    clearExpressionError();
    return recorded;
}

// One function of r to tabulate: f_ab, f_ba or phi_ab.
// One function of r to tabulate: f_ab, f_ba, phi_ab, or r phi_ab (PairTimesR).
struct Function {
    enum Kind { Density, Pair, PairTimesR } kind;
    int a, b;
    double evaluate(DensityExpressions& expressions, double r, double& derivative) const {
        if (kind == Density)
            return expressions.density(a, b, r, derivative);
        double phi = expressions.pair(a, b, r, derivative);
        if (kind == Pair)
            return phi;
        derivative = phi + r * derivative;
        return r * phi;
    }
};

// Whether OPENMM_DENSITY_CPU_VERBOSE asks where the errors are.
bool describePlaces() {
    const char* setting = std::getenv("OPENMM_DENSITY_CPU_VERBOSE");
    return setting != NULL && setting[0] != 0 && setting[0] != '0';
}

// The error of the cubic Hermite interpolant of g on an interval of width h is at most
// M4 h^4 / 384 in value and sqrt(3) M4 h^3 / 216 in slope, M4 the largest |g''''| on it.
// Chunks of intervals are bounded at once (a smooth function's M4 over a wide chunk is
// already small enough) and split where the bound is too large for some interval of theirs,
// down to single intervals, whose ratio is raised to (bound / allowed).
void addHermiteErrorBound(FourthDerivativeBound& fourth, double lo, double dr, int n, double lastNode,
                          const vector<double>& allowedValues, const vector<double>& allowedSlopes, vector<double>& ratio,
                          vector<string>& place, const string& name) {
    const double valueFactor = std::pow(dr, 4) / 384.0, slopeFactor = std::sqrt(3.0) * std::pow(dr, 3) / 216.0;
    auto fraction = [](double error, double allowed) { return error == 0.0 ? 0.0 : error / allowed; };
    const bool describe = describePlaces();  // see hermiteTable
    std::function<void(int, int)> visit = [&](int k0, int k1) {
        double m4 = fourth.bound(lo + k0 * dr, k1 < n ? lo + k1 * dr : lastNode);
        double errorValue = m4 * valueFactor, errorSlope = m4 * slopeFactor;
        double worst = 0.0;
        for (int k = k0; k < k1 && worst <= 1.0; k++)
            worst = std::max(worst, std::max(fraction(errorValue, allowedValues[k]), fraction(errorSlope, allowedSlopes[k])));
        if (!(worst <= 1.0) && k1 - k0 > 1) {
            int middle = k0 + (k1 - k0) / 2;
            visit(k0, middle);
            visit(middle, k1);
            return;
        }
        for (int k = k0; k < k1; k++) {
            double r = std::max(fraction(errorValue, allowedValues[k]), fraction(errorSlope, allowedSlopes[k]));
            if (!(r <= ratio[k])) {
                ratio[k] = (r == r ? r : infinity);
                if (!(r <= 1.0) && describe) {
                    std::stringstream where;
                    where << name << " on [" << lo + k * dr << ", " << lo + (k + 1) * dr << "]: |4th derivative| bound " << m4;
                    place[k] = where.str();
                }
            }
        }
    };
    if (n > 0)
        visit(0, n);
}

} // namespace

void DensityPlugin::hermiteTable(const std::function<double(double, double&)>& g, double lo, double dr, int n, double lastNode,
                                 double globalFrom, double* table, int stride, int slot, vector<double>& ratio,
                                 vector<string>& place, const string& name, FourthDerivativeBound* fourth) {
    const double checkPoints[3] = {0.5, 0.5 - std::sqrt(3.0) / 6.0, 0.5 + std::sqrt(3.0) / 6.0};
    const double Tolerance = DensityTables::Tolerance;
    vector<double> value(n + 1), slope(n + 1);
    for (int k = 0; k <= n; k++)
        value[k] = g(k < n ? lo + k * dr : lastNode, slope[k]);
    // The scales of the allowed error: the largest |g| (|g'|) at nodes beyond globalFrom, and
    // that at the interval's own nodes.  A function that is
    // zero from some node on (a pair function shorter-ranged than the cutoff) has its global
    // scale from a quarter of its own range: else it would have none, and near the end of its
    // range, where it goes smoothly to zero, every interval would fail the bound.
    double supportEnd = lo;
    for (int k = 0; k <= n; k++)
        if (std::isfinite(value[k]) && std::isfinite(slope[k]) && (value[k] != 0.0 || slope[k] != 0.0))
            supportEnd = (k < n ? lo + k * dr : lastNode);
    globalFrom = std::min(globalFrom, lo + 0.25 * (supportEnd - lo));
    double globalValue = 0.0, globalSlope = 0.0;
    for (int k = 0; k <= n; k++) {
        if (!std::isfinite(value[k]) || !std::isfinite(slope[k]))
            continue;
        if (lo + k * dr >= globalFrom) {
            globalValue = std::max(globalValue, std::fabs(value[k]));
            globalSlope = std::max(globalSlope, std::fabs(slope[k]));
        }
    }
    vector<double> allowedValues(n), allowedSlopes(n);
    // Where the error peaked is said only for OPENMM_DENSITY_CPU_VERBOSE: formatting it for
    // every interval of every grid tried took half of the set-up time.
    const bool describe = describePlaces();
    for (int k = 0; k < n; k++) {
        // Hermite cubic in t = (x - x_k) / dr from values and slopes at both ends.
        double y0 = value[k], y1 = value[k + 1], m0 = slope[k] * dr, m1 = slope[k + 1] * dr;
        double* c = table + (size_t) k * stride + slot;
        c[0] = y0;
        c[1] = m0;
        c[2] = 3.0 * (y1 - y0) - 2.0 * m0 - m1;
        c[3] = 2.0 * (y0 - y1) + m0 + m1;
        // Relative to the global scale, or to the function's own size on this interval where
        // it is larger (a steep end: the error at a pair there is relative to the value there).
        double allowedValue = std::max(globalValue, std::max(std::fabs(y0), std::fabs(y1)));
        double allowedSlope = std::max(globalSlope, std::max(std::fabs(slope[k]), std::fabs(slope[k + 1])));
        allowedValue *= Tolerance;
        allowedSlope *= Tolerance;
        allowedValues[k] = allowedValue;
        allowedSlopes[k] = allowedSlope;
        for (double t : checkPoints) {
            double exactSlope;
            double exact = g(lo + (k + t) * dr, exactSlope);
            double p = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
            double pSlope = (c[1] + t * (2.0 * c[2] + 3.0 * t * c[3])) / dr;
            double errorValue = std::fabs(p - exact), errorSlope = std::fabs(pSlope - exactSlope);
            double r = std::max(errorValue == 0.0 ? 0.0 : errorValue / allowedValue, errorSlope == 0.0 ? 0.0 : errorSlope / allowedSlope);
            if (!std::isfinite(errorValue) || !std::isfinite(errorSlope))
                r = infinity;
            if (r > ratio[k]) {
                ratio[k] = r;
                if (!describe)
                    continue;
                std::stringstream where;
                where << name << " at " << lo + (k + t) * dr << ": value " << p << " (exact " << exact << "), slope " << pSlope
                      << " (exact " << exactSlope << ")";
                place[k] = where.str();
            }
        }
    }
    if (fourth != nullptr && !FourthDerivativeBound::disabled())
        addHermiteErrorBound(*fourth, lo, dr, n, lastNode, allowedValues, allowedSlopes, ratio, place, name);
}

DensityTables::GridCheck DensityTables::tryGrid(DensityExpressions& expressions, double cutoff, double rloValue, int intervals,
                                                      bool timesR) {
    numTypes = expressions.getNumTypes();
    pairTimesR = timesR;
    stride = (numTypes == 1 ? 8 : 12);
    n = intervals;
    rlo = rloValue;
    const double dr = (cutoff - rlo) / n;
    invdr = 1.0 / dr;
    cutoff2 = cutoff * cutoff;
    size_t perPair = (size_t) n * stride;
    GridCheck check{true, 0, 0.0, 0.0};
    // One block of coefficients per distinct (f_ab, f_ba, phi_ab) of the model (type pairs with
    // the same functions share it), within an int's offsets and MaxTableBytes.
    const DensityModel& model = expressions.getModel();
    std::map<std::array<int, 3>, int> blockOf;
    blocks.clear();
    offsets.resize(numTypes * numTypes);
    for (int a = 0; a < numTypes; a++)
        for (int b = 0; b < numTypes; b++) {
            std::array<int, 3> key = {model.getDensityIndex(a, b), numTypes > 1 ? model.getDensityIndex(b, a) : -1,
                                      model.getPairIndex(a, b)};
            auto found = blockOf.emplace(key, (int) blocks.size());
            if (found.second)
                blocks.push_back(std::make_pair(a, b));
            offsets[a * numTypes + b] = found.first->second;
        }
    if (perPair * blocks.size() > std::min((size_t) std::numeric_limits<int>::max(), MaxTableBytes / sizeof(double))) {
        storage.clear();
        coefficients = nullptr;
        check.valid = false;  // too many distinct functions to tabulate: every pair exactly
        invalidWhy = "the distinct functions of the type pairs would take more than MaxTableBytes";
        return check;
    }
    if (dr > resolution * (1 + 1e-9)) {
        // Wider than a tabulated function's knots: every interval would be flagged (below),
        // so the functions are not evaluated.
        storage.clear();
        coefficients = nullptr;
        worstPlace.clear();
        flaggedPlaces.clear();
        check.flagged = n;
        check.excess = infinity;
        return check;
    }
    storage.assign(perPair * blocks.size() + 8, 0.0);
    coefficients = storage.data();
    while (reinterpret_cast<std::uintptr_t>(coefficients) % 64 != 0)
        coefficients++;
    for (int& offset : offsets)
        offset = (int) (offset * perPair);

    vector<double> ratio(n, 0.0);  // largest error ratio in each interval, over all functions
    vector<string> place(n);
    clearExpressionError();
    std::map<std::pair<int, int>, const double*> tabulated;  // (function, kind) -> its first table
    for (const std::pair<int, int>& block : blocks) {
        const int a = block.first, b = block.second;
        double* table = coefficients + offsets[a * numTypes + b];
        vector<std::pair<Function, int> > functions;  // and where in an interval its coefficients go
        functions.push_back(std::make_pair(Function{Function::Density, a, b}, 0));
        if (numTypes > 1)
            functions.push_back(std::make_pair(Function{Function::Density, b, a}, 4));
        if (expressions.hasPair(a, b))
            functions.push_back(std::make_pair(Function{timesR ? Function::PairTimesR : Function::Pair, a, b}, stride - 4));
        for (const auto& entry : functions) {
            const Function& g = entry.first;
            // Blocks that share a function (the same expression, DensityModel) share its
            // table: the first one's coefficients are copied (its errors are in ratio already).
            int shared = (g.kind == Function::Density ? model.getDensityIndex(g.a, g.b) : model.getPairIndex(g.a, g.b));
            std::pair<int, int> key(shared, (int) g.kind);
            auto done = tabulated.find(key);
            if (done != tabulated.end()) {
                for (int k = 0; k < n; k++)
                    std::copy(done->second + (size_t) k * stride, done->second + (size_t) k * stride + 4,
                              table + (size_t) k * stride + entry.second);
                continue;
            }
            tabulated[key] = table + entry.second;
            std::stringstream name;
            name << (g.kind == Function::Density ? "f" : (g.kind == Function::Pair ? "phi" : "r phi")) << "(" << a << "," << b << ")";
            // The last node is evaluated just inside the cutoff: pairs have r < rc, and a
            // function may be undefined at rc (e.g. a Discrete1DFunction indexed by r).
            hermiteTable([&](double r, double& slope) { return g.evaluate(expressions, r, slope); }, rlo, dr, n,
                         std::nextafter(cutoff, 0.0), 0.25 * cutoff, table, stride, entry.second, ratio, place, name.str(),
                         &boundOf(model, shared, (int) g.kind));
        }
    }
    if (takeExpressionError()) {
        check.valid = false;  // e.g. a kernel with h <= 0: let the exact evaluation report it
        invalidWhy = "evaluating the functions recorded an error";
        return check;
    }
    if (timesR && rlo <= 0.0)
        ratio[0] = infinity;  // phi = (r phi) / r is not defined at r = 0: exact evaluation there
    // Steps, kinks and singular points: exact evaluation in the interval holding each (both
    // intervals, if it is a node); and no interval wider than a tabulated function's knots.
    for (double point : breakpoints) {
        const double u = (point - rlo) / dr;
        if (!(u >= -1e-9 && u < n + 1e-9))
            continue;
        const int k = std::min(n - 1, (int) std::floor(u));
        ratio[std::max(0, k)] = infinity;
        if (std::fabs(u - std::round(u)) <= 1e-9 * std::max(1.0, u)) {
            const int node = (int) std::round(u);
            for (int q = node - 1; q <= node; q++)
                if (q >= 0 && q < n)
                    ratio[q] = infinity;
        }
    }
    if (dr > resolution * (1 + 1e-9))
        std::fill(ratio.begin(), ratio.end(), infinity);
    // Intervals above the bound are flagged (NaN in c1 of the density functions, which both
    // passes read) and evaluated exactly; a grid may flag at most n / 32 of them.
    const int allowed = n / 32;
    vector<double> sorted(ratio);
    std::sort(sorted.begin(), sorted.end(), std::greater<double>());
    check.excess = sorted[std::min(allowed, n - 1)];
    worstPlace.clear();
    flaggedPlaces.clear();
    for (int k = 0; k < n; k++) {
        if (ratio[k] > 1.0) {
            if (check.flagged < 4) {
                std::stringstream where;
                where << "\n    flagged: ratio " << ratio[k] << ", " << place[k];
                flaggedPlaces += where.str();
            }
            check.flagged++;
            for (const std::pair<int, int>& block : blocks) {
                double* c = coefficients + offsets[block.first * numTypes + block.second] + (size_t) k * stride;
                c[1] = std::nan("");
                if (numTypes > 1)
                    c[5] = std::nan("");
            }
        }
        else if (ratio[k] >= check.worst) {
            check.worst = ratio[k];
            worstPlace = place[k];
        }
    }
    // Where phi's table is zero to the end (a pair function of short range): the force loops
    // skip phi beyond it.
    int end = n;
    while (end > 0) {
        bool zero = true;
        for (size_t p = 0; p < blocks.size() && zero; p++)
            for (int c = 0; c < 4; c++)
                zero &= (coefficients[offsets[blocks[p].first * numTypes + blocks[p].second] + (size_t) (end - 1) * stride + stride - 4 + c] == 0.0);
        if (!zero)
            break;
        end--;
    }
    pairEnd = rlo + end / invdr;
    return check;
}

namespace {

bool callsCustomFunction(const Lepton::ExpressionTreeNode& node) {
    if (node.getOperation().getId() == Lepton::Operation::CUSTOM)
        return true;
    for (const Lepton::ExpressionTreeNode& child : node.getChildren())
        if (callsCustomFunction(child))
            return true;
    return false;
}

// Knots x0 + k dx and domain [lo, hi] of a piecewise cubic 1D table (dx = 0 if it is not one).
KnotGrid knotsOf(const OpenMM::TabulatedFunction& function) {
    KnotGrid knots{0.0, 0.0, 0.0, 0.0};
    if (const OpenMM::Continuous1DFunction* c = dynamic_cast<const OpenMM::Continuous1DFunction*>(&function)) {
        vector<double> values;
        double min, max;
        c->getFunctionParameters(values, min, max);
        if (values.size() > 1)
            knots = KnotGrid{(max - min) / (values.size() - 1), min, min, max};
    }
    else if (const PiecewiseCubicFunction* p = dynamic_cast<const PiecewiseCubicFunction*>(&function)) {
        // Defined (as the table) up to where it turns zero or linear, else to its last knot.
        double end = std::min(p->getZeroFrom(), p->getLinearFrom());
        if (!std::isfinite(end))
            end = p->getOrigin() + p->getNumIntervals() * p->getSpacing();
        knots = KnotGrid{p->getSpacing(), p->getOrigin(), p->getOrigin(), end};
    }
    return knots;
}

void collectKnots(const Lepton::ExpressionTreeNode& node, const std::map<string, const OpenMM::TabulatedFunction*>& tables,
                  const std::map<string, double>& parameters, const string& variable, vector<KnotGrid>& found) {
    const Lepton::Operation& op = node.getOperation();
    auto table = tables.find(op.getName());
    if (op.getId() == Lepton::Operation::CUSTOM && table != tables.end() && node.getChildren().size() == 1 &&
        !callsCustomFunction(node.getChildren()[0])) {
        KnotGrid knots = knotsOf(*table->second);
        try {
            // The argument as a + b v, if it is linear in the variable v (and uses nothing else
            // that varies: the embedding function's other variable m is tried at two values).
            Lepton::ParsedExpression argument(node.getChildren()[0]);
            std::map<string, double> variables = parameters;
            double at[4];
            for (int k = 0; k < 4; k++) {
                variables[variable] = (k < 3 ? k : 1);
                variables["m"] = (k < 3 ? 1.0 : 2.0);
                at[k] = argument.evaluate(variables);
            }
            double a = at[0], b = at[1] - at[0];
            bool linear = std::fabs(at[2] - a - 2 * b) <= 1e-12 * std::fabs(b) && at[3] == at[1];
            if (knots.spacing > 0 && b != 0 && linear) {
                double lo = (knots.lo - a) / b, hi = (knots.hi - a) / b;
                found.push_back(KnotGrid{knots.spacing / std::fabs(b), (knots.origin - a) / b, std::min(lo, hi), std::max(lo, hi)});
            }
        }
        catch (...) {
            // not a function of the variable alone
        }
    }
    for (const Lepton::ExpressionTreeNode& child : node.getChildren())
        collectKnots(child, tables, parameters, variable, found);
}

} // namespace

vector<KnotGrid> DensityPlugin::findKnots(const DensityModel& model, const vector<int>& functions, const string& variable) {
    std::map<string, const OpenMM::TabulatedFunction*> tables;
    for (int i = 0; i < model.getNumTables(); i++)
        tables[model.getTableName(i)] = &model.getTable(i);
    std::map<string, double> parameters;
    for (int i = 0; i < (int) model.getParameterNames().size(); i++)
        parameters[model.getParameterNames()[i]] = model.getParameterDefaults()[i];
    vector<KnotGrid> found;
    for (int index : functions)
        if (index >= 0 && model.getFunction(index).defined)
            collectKnots(model.getFunction(index).value.getRootNode(), tables, parameters, variable, found);
    return found;
}

vector<double> DensityTables::findKnotSpacings(const DensityModel& model, const vector<int>& functions) {
    vector<double> spacings;
    for (const KnotGrid& knots : findKnots(model, functions, "r"))
        spacings.push_back(knots.spacing);
    std::sort(spacings.begin(), spacings.end());
    vector<double> unique;
    for (double s : spacings)
        if (unique.empty() || s > unique.back() * (1 + 1e-12))
            unique.push_back(s);
    return unique;
}

bool DensityTables::build(DensityExpressions& expressions, double cutoff, const vector<double>& knotSpacings,
                             std::string& description) {
    const double starts[] = {0.0, 1.0 / 64, 1.0 / 32, 1.0 / 16, 1.0 / 8, 1.0 / 4};
    if (!provable) {
        storage.clear();
        offsets.clear();
        coefficients = nullptr;
        errorRatio = infinity;
        exactIntervals = 0;
        description = "not tabulated (" + unprovable + "): every pair is evaluated exactly";
        return false;
    }
    // The bounds of the fourth derivatives see the current values of the global parameters.
    boundValues = expressions.getParameterValueMap();
    for (auto& bound : bounds)
        bound.second.setValues(boundValues);
    const char* setting = std::getenv("OPENMM_DENSITY_CPU_VERBOSE");
    bool verbose = (setting != NULL && setting[0] != 0 && setting[0] != '0');
    std::stringstream report;
    report.precision(3);
    double lastExcess = infinity;
    bool invalid = false;
    // Refinement expected to bring the error ratio below 1 (a Hermite cubic's error falls as
    // n^-4 on a smooth function), by a factor of at least 1.15 and at most 16.
    auto refine = [](int count, double ratio, int multiple) {
        double factor = std::min(16.0, std::max(1.15, std::pow(ratio, 0.25) * 1.05));
        if (!std::isfinite(factor))
            factor = 16.0;
        return (int) (std::ceil(count * factor / multiple) * multiple);
    };
    // The smallest rlo (pairs closer than rlo cost an exact evaluation each) that has an
    // acceptable grid of at most SmallTable intervals (512 KiB per type pair: the table's cost
    // in the pair loops, cache misses, is then small), with the fewest intervals; failing
    // that, the acceptable grid with the fewest intervals.
    const int SmallTable = 8192;
    double bestRlo = 0;
    int bestIntervals = 0;
    bool bestTimesR = false, timesR = false;
    double bestStart = 0, currentStart = 0;
    // Try a grid; true when there is no point refining it further.  A grid must have fewer
    // intervals than the best so far, except that phi ties with r phi from the same start.
    auto consider = [&](double rloValue, int intervals) {
        if (invalid || (bestIntervals > 0 && (intervals > bestIntervals ||
                                              (intervals == bestIntervals && !(bestTimesR && !timesR && bestStart == currentStart)))))
            return true;
        GridCheck check = tryGrid(expressions, cutoff, rloValue, intervals, timesR);
        if (verbose)
            std::cerr << "DensityTables: " << (timesR ? "r phi, " : "") << "rlo " << rlo << ", " << intervals << " intervals: " << check.flagged
                      << " above the bound, largest error ratio of the rest " << check.worst
                      << (worstPlace.empty() ? "" : " (" + worstPlace + ")") << flaggedPlaces << std::endl;
        if (!check.valid) {
            invalid = true;
            return true;
        }
        lastExcess = check.excess;
        if (check.flagged <= intervals / 32) {
            bestRlo = rloValue;
            bestIntervals = intervals;
            bestTimesR = timesR;
            bestStart = currentStart;
            return true;
        }
        return false;
    };
    // From each start, phi itself, then r phi (smoother where phi ~ 1/r, as in EAM: exact on
    // the knots of a tabulated r phi), if some pair function is defined; the grid with fewer
    // intervals wins (phi, on a tie).  Both are tried from a start before the next one: a
    // grid of at most SmallTable intervals from the smallest rlo ends the search (trying phi
    // from every start first refined it, start after start, up to MaxIntervals when only r phi
    // could be tabulated: seconds of set-up for some EAM tables).
    bool anyPair = false;
    for (int a = 0; a < expressions.getNumTypes(); a++)
        for (int b = 0; b < expressions.getNumTypes(); b++)
            anyPair |= expressions.hasPair(a, b);
    // Grids through the knots of a tabulated function (spacing / split, ending at the cutoff)
    // from a start, refined until one is accepted or there is no point.
    auto knotGrids = [&](double start, double spacing) {
        for (int split = 1; split <= MaxIntervals;) {
            double dr = spacing / split;
            // Compared as a double before the conversion to int (undefined out of int's range:
            // a table's knots far closer than the cutoff's length).
            double count = std::floor((1.0 - start) * cutoff / dr + 1e-9);
            if (!(count <= MaxIntervals))
                break;
            int intervals = (int) count;
            if (intervals < 1) {
                split *= 2;
                continue;
            }
            if (consider(cutoff - intervals * dr, intervals))
                break;
            split = refine(split, lastExcess, 1);
        }
    };
    // The probe: r phi on the grids through the first knots from the first start, the first
    // r phi grids of the search below.  With EAM's phi = rphi(10 r) / (10 r) those grids
    // hold r phi exactly, while no grid of phi meets the bound (the table's cubics divided by
    // r, of rough tables above all): once the probe has a grid, phi is tried only on grids
    // with at most its intervals, instead of refining up to MaxIntervals in vain (which took
    // nearly all of the set-up time of an EAM potential).
    // (The search skips these grids: it would find them as the probe did.)
    const bool probe = anyPair && !knotSpacings.empty();
    if (probe) {
        timesR = true;
        currentStart = starts[0];
        knotGrids(starts[0], knotSpacings[0]);
    }
    for (double start : starts) {
        currentStart = start;
        for (int pass = 0; pass < (anyPair ? 2 : 1) && !invalid; pass++) {
            timesR = (pass == 1);
            for (double spacing : knotSpacings)
                if (!(probe && timesR && start == starts[0] && spacing == knotSpacings[0]))
                    knotGrids(start, spacing);
            // Uniform grids of 256 or more intervals.
            for (int intervals = 256; intervals <= MaxIntervals; intervals = refine(intervals, lastExcess, 16))
                if (consider(start * cutoff, intervals))
                    break;
        }
        if (invalid || (bestIntervals > 0 && bestIntervals <= SmallTable))
            break;
    }
    if (!invalid && bestIntervals > 0) {
        GridCheck check = tryGrid(expressions, cutoff, bestRlo, bestIntervals, bestTimesR);
        errorRatio = check.worst;
        exactIntervals = check.flagged;
        report << "tabulated on [" << rlo << ", " << cutoff << "] with " << n << " intervals (" << check.flagged
               << " evaluated exactly" << (bestTimesR ? "; phi as r phi" : "") << "); largest error " << check.worst << " of the allowed " << Tolerance << " (relative)";
        description = report.str();
        return true;
    }
    storage.clear();
    storage.shrink_to_fit();
    offsets.clear();
    coefficients = nullptr;
    errorRatio = infinity;
    exactIntervals = 0;
    if (invalid)
        report << "not tabulated (" << invalidWhy << ")";
    else
        report << "not tabulated (no grid of up to " << MaxIntervals << " intervals meets the error bound " << Tolerance
               << " in all but 1/32 of its intervals)";
    report << ": every pair is evaluated exactly";
    description = report.str();
    return false;
}

FourthDerivativeBound& DensityTables::boundOf(const DensityModel& model, int function, int kind) {
    if (&model != boundsModel) {
        bounds.clear();
        boundsModel = &model;
    }
    std::pair<int, int> key(function, kind);
    auto found = bounds.find(key);
    if (found == bounds.end()) {
        found = bounds.emplace(key, FourthDerivativeBound(model, model.getFunction(function).value.getRootNode(), "r", kind == 2)).first;
        found->second.setValues(boundValues);
    }
    return found->second;
}

DensityTableLayout DensityTables::getTables() const {
    DensityTableLayout tables;
    tables.coefficients = coefficients;
    tables.pairOffset = offsets.data();
    tables.numTypes = numTypes;
    tables.stride = stride;
    tables.n = n;
    tables.rlo = rlo;
    tables.invdr = invdr;
    tables.cutoff2 = cutoff2;
    tables.rlo2 = rlo * rlo;
    tables.pairTimesR = (pairTimesR ? 1 : 0);
    tables.pairEnd = pairEnd;
    return tables;
}
