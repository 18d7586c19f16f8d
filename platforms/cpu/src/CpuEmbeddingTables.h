#ifndef OPENMM_CPU_EMBEDDING_TABLES_H_
#define OPENMM_CPU_EMBEDDING_TABLES_H_

/* Cubic Hermite tables of the embedding functions F_t(rho) over the densities in use. */

#include "internal/DensityTables.h"
#include "internal/DensityExpressions.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * F_t(rho, m_t) and F'_t tabulated in rho for each type t whose particles all have the same
 * weight m_t, with the error bound of DensityTables (checked against exact values at three
 * points of every interval; intervals above the bound are evaluated exactly).  A table covers
 * the densities met so far plus a margin (a quarter of their spread); when a density falls
 * outside it (or a global parameter F uses changes) the kernel evaluates F exactly for that
 * step and asks for a new table.  A table never reaches outside the range of a tabulated
 * function that F calls (so no evaluation there is added to what the exact evaluation does).
 */
class CpuEmbeddingTables {
public:
    /** The knots and ranges of tabulated functions of rho in the embedding functions. */
    void setKnots(const std::vector<KnotGrid>& knots) {
        this->knots = knots;
    }
    /** Per type: the common weight of its particles, or NaN if they differ (no table). */
    void setWeights(const std::vector<double>& typeWeights);
    /** Forget all tables (a parameter used by F changed). */
    void invalidate();
    /** F_t and F'_t at rho from the table: false if no table covers rho there. */
    bool evaluate(int type, double rho, double& F, double& dFdrho) const {
        const Table& table = tables[type];
        double u = (rho - table.lo) * table.invdx;
        if (!(u >= 0.0 && u < table.n))
            return false;
        int k = (int) u;
        double t = u - k;
        const double* c = &table.coefficients[4 * k];
        dFdrho = (c[1] + t * (2.0 * c[2] + 3.0 * t * c[3])) * table.invdx;
        F = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
        return dFdrho == dFdrho;  // NaN in flagged intervals
    }
    /** Whether type t may have a table and rho is outside the range last asked for. */
    bool wantsTable(int type, double rhoMin, double rhoMax) const {
        const Table& table = tables[type];
        return table.allowed && !(rhoMin >= table.askedLo && rhoMax <= table.askedHi);
    }
    /** Tabulate F_t for densities in [rhoMin, rhoMax] (plus the margin). */
    void build(DensityExpressions& expressions, int type, double rhoMin, double rhoMax);
    std::string describe(int type) const;
    size_t getMemoryBytes() const;
private:
    struct Table {
        bool allowed = false;
        double weight = 0;
        double lo = 0, invdx = 0, askedLo = 1, askedHi = 0;
        int n = 0, flagged = 0;
        std::vector<double> coefficients;
    };
    std::vector<KnotGrid> knots;
    std::vector<Table> tables;
};

} // namespace DensityPlugin

#endif
