/* One Context's count of table evaluations outside their range, and its one warning. */

#include "internal/TableRangeCounts.h"
#include <iostream>
#include <limits>
#include <sstream>

using namespace DensityPlugin;
using std::string;

void TableRangeCounts::add(const PiecewiseCubicFunction& table, long long n, double x) {
    if (n <= 0 || count.fetch_add(n) != 0)
        return;
    // The first case since the Context was made or reset: exactly one caller gets here.
    std::lock_guard<std::mutex> lock(mutex);
    firstArgument = x;
    firstTable = table.getWatchDescription();
    std::stringstream message;
    message.precision(std::numeric_limits<double>::max_digits10);
    message << "openmm-density warning: the table '" << firstTable << "' was evaluated at " << x << ", outside its range ["
            << table.getWatchedLow() << ", " << table.getWatchedHigh()
            << "]; it is continued as LAMMPS does (EAM embedding: the first cubic below 0, linearly with the end slope "
               "above rho_max).  Further cases in this Context are only counted: "
               "CustomDensityForce::getNumTableEvaluationsOutOfRange(context), in Python "
               "openmmdensity.eam.numOutOfRange(context, force).";
    std::cerr << message.str() << std::endl;
}

double TableRangeCounts::getFirstArgument() const {
    std::lock_guard<std::mutex> lock(mutex);
    return firstArgument;
}

string TableRangeCounts::getFirstTable() const {
    std::lock_guard<std::mutex> lock(mutex);
    return firstTable;
}

void TableRangeCounts::reset() {
    std::lock_guard<std::mutex> lock(mutex);
    count.store(0);
    firstArgument = 0.0;
    firstTable.clear();
}

void TableRangeCounts::addDiagnostics(std::map<string, string>& diagnostics) const {
    long long n = getCount();
    diagnostics["tableEvaluationsOutOfRange"] = std::to_string(n);
    if (n != 0) {
        std::stringstream x;
        x.precision(std::numeric_limits<double>::max_digits10);
        x << getFirstArgument();
        diagnostics["firstOutOfRangeArgument"] = x.str();
        diagnostics["firstOutOfRangeTable"] = getFirstTable();
    }
}
