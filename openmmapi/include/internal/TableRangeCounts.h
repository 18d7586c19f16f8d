#ifndef OPENMM_DENSITY_TABLE_RANGE_COUNTS_H_
#define OPENMM_DENSITY_TABLE_RANGE_COUNTS_H_

/* One Context's count of table evaluations outside their range (EAM densities above
 * rho_max), held by its kernel. */

#include "internal/PiecewiseCubicFunction.h"
#include "windowsExportDensity.h"
#include <atomic>
#include <map>
#include <mutex>
#include <string>

namespace DensityPlugin {

/**
 * How many evaluations of a watched table's value (a PiecewiseCubicFunction with a watched
 * range: the EAM embedding tables, whose range is [0, rho_max]) one kernel made outside the
 * range, the first such argument and its table.  Every kernel has one
 * (CalcCustomDensityForceKernel::getTableRangeCounts()), so the counts are those of one
 * Context: two Contexts on the same force count apart.  The first case since the Context was
 * made or the counts were reset prints one warning on stderr.  record() and add() may be
 * called from several threads at once.
 */
class OPENMM_EXPORT_DENSITY TableRangeCounts {
public:
    /** Count one evaluation of table at x if x is outside its watched range. */
    void record(const PiecewiseCubicFunction& table, double x) {
        if (table.isWatchedOutside(x))
            add(table, 1, x);
    }
    /** Count `count` evaluations of table outside its range, one of them at x (device kernels
     * hand over their counts so). */
    void add(const PiecewiseCubicFunction& table, long long count, double x);
    /** The evaluations counted since the Context was made or reset. */
    long long getCount() const {
        return count.load();
    }
    /** The argument of the first one counted (0 if none) and its table's description. */
    double getFirstArgument() const;
    std::string getFirstTable() const;
    /** Start counting again from 0 (and re-arm the warning). */
    void reset();
    /** Adds "tableEvaluationsOutOfRange" and, when it is not 0, "firstOutOfRangeArgument" and
     * "firstOutOfRangeTable" (see CustomDensityForce::getKernelDiagnostics). */
    void addDiagnostics(std::map<std::string, std::string>& diagnostics) const;

private:
    std::atomic<long long> count{0};
    mutable std::mutex mutex;  // guards what follows, written once per count from 0
    double firstArgument = 0.0;
    std::string firstTable;
};

} // namespace DensityPlugin

#endif
