/* Tables of the embedding functions: grids through knots first, then uniform ones. */

#include "CpuEmbeddingTables.h"
#include "internal/ExpressionErrors.h"
#include "openmm/OpenMMException.h"
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

using namespace DensityPlugin;
using std::string;
using std::vector;

void CpuEmbeddingTables::setWeights(const vector<double>& typeWeights) {
    tables.assign(typeWeights.size(), Table());
    for (size_t t = 0; t < typeWeights.size(); t++) {
        tables[t].allowed = std::isfinite(typeWeights[t]);
        tables[t].weight = typeWeights[t];
    }
}

void CpuEmbeddingTables::invalidate() {
    for (Table& table : tables) {
        table.n = 0;
        table.askedLo = 1;
        table.askedHi = 0;
        table.coefficients.clear();
    }
}

void CpuEmbeddingTables::build(DensityExpressions& expressions, int type, double rhoMin, double rhoMax) {
    Table& table = tables[type];
    double margin = std::max(0.25 * (rhoMax - rhoMin), 1e-3 * std::max(std::fabs(rhoMin), std::fabs(rhoMax)) + 1e-12);
    table.askedLo = rhoMin - margin;
    table.askedHi = rhoMax + margin;
    table.n = 0;
    table.coefficients.clear();
    double lo = table.askedLo, hi = table.askedHi;
    for (const KnotGrid& k : knots) {
        lo = std::max(lo, k.lo);
        hi = std::min(hi, k.hi);
    }
    if (!(hi > lo))
        return;
    const int MaxIntervals = DensityTables::MaxIntervals;
    auto F = [&](double rho, double& slope) { return expressions.embedding(type, rho, table.weight, slope); };
    // The provable part of the error bound: the largest |d4F/drho4| over intervals of rho (m fixed).
    const DensityModel& model = expressions.getModel();
    FourthDerivativeBound fourth(model, model.getEmbedding(type).value.getRootNode(), "rho", false);
    std::map<string, double> values = expressions.getParameterValueMap();
    values["m"] = table.weight;
    fourth.setValues(values);
    vector<double> coefficients, ratio;
    vector<string> place;
    // Tabulate on [start, start + n dx]; true if at most n/32 intervals miss the bound (set
    // excess to the error ratio that refining must cure otherwise).
    double excess = 0.0;
    auto attempt = [&](double start, double dx, int n) {
        coefficients.assign(4 * n, 0.0);
        ratio.assign(n, 0.0);
        place.assign(n, string());
        clearExpressionError();
        hermiteTable(F, start, dx, n, start + n * dx, start, coefficients.data(), 4, 0, ratio, place, "F", &fourth);
        try {
            throwIfExpressionError("");
        }
        catch (const OpenMM::OpenMMException&) {
            clearExpressionError();
            excess = INFINITY;
            return false;
        }
        // Accept when at most n / 32 intervals miss the bound (they are flagged: NaN in c1).
        vector<double> sorted(ratio);
        std::sort(sorted.begin(), sorted.end(), std::greater<double>());
        int allowed = n / 32;
        excess = sorted[std::min(allowed, n - 1)];
        if (!(excess <= 1.0))
            return false;
        int flagged = 0;
        for (int k = 0; k < n; k++)
            if (!(ratio[k] <= 1.0)) {
                coefficients[4 * k + 1] = NAN;
                flagged++;
            }
        table.lo = start;
        table.invdx = 1.0 / dx;
        table.n = n;
        table.flagged = flagged;
        table.coefficients.swap(coefficients);
        return true;
    };
    auto factor = [&]() { return std::isfinite(excess) ? std::min(16.0, std::max(1.15, std::pow(excess, 0.25) * 1.05)) : 16.0; };
    // Through the knots of a tabulated function of rho: exact for a cubic spline.
    for (const KnotGrid& k : knots) {
        double start = k.origin + std::floor((lo - k.origin) / k.spacing + 1e-9) * k.spacing;
        double end = k.origin + std::ceil((hi - k.origin) / k.spacing - 1e-9) * k.spacing;
        if (end > k.hi * (1 + 1e-12) + 1e-300)
            end -= k.spacing;
        // Checked as a double before the conversion to int (out of int's range for knots far
        // closer than the range of rho; none of them is tried then, as for more than MaxIntervals).
        double cellCount = std::round((end - start) / k.spacing);
        int cells = (cellCount >= 1 && cellCount <= MaxIntervals ? (int) cellCount : 0);
        for (int split = 1; cells > 0 && (long long) cells * split <= MaxIntervals; split = (int) std::ceil(split * factor()))
            if (attempt(start, k.spacing / split, cells * split))
                return;
    }
    for (int n = 32; n <= MaxIntervals; n = (int) std::ceil(n * factor()))
        if (attempt(lo, (hi - lo) / n, n))
            return;
}

string CpuEmbeddingTables::describe(int type) const {
    const Table& table = tables[type];
    std::stringstream s;
    s.precision(4);
    if (!table.allowed)
        s << "F exact (weights of the type differ)";
    else if (table.n == 0)
        s << "F exact (no table for the densities met)";
    else
        s << "F tabulated on [" << table.lo << ", " << table.lo + table.n / table.invdx << "] with " << table.n << " intervals ("
          << table.flagged << " evaluated exactly)";
    return s.str();
}

size_t CpuEmbeddingTables::getMemoryBytes() const {
    size_t bytes = 0;
    for (const Table& table : tables)
        bytes += table.coefficients.capacity() * sizeof(double);
    return bytes;
}
