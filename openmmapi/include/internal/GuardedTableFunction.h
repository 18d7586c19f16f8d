#ifndef OPENMM_DENSITY_GUARDED_TABLE_FUNCTION_H_
#define OPENMM_DENSITY_GUARDED_TABLE_FUNCTION_H_

/* A tabulated function's Lepton function that never throws (see below). */

#include "lepton/CustomFunction.h"
#include "windowsExportDensity.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/**
 * Wraps the Lepton function of a tabulated function so that it never throws: Lepton may call
 * it from JIT code or from a worker thread, where an exception cannot be caught and ends the
 * process.  An exception from the wrapped function (say a Discrete1DFunction indexed past its
 * end) is recorded with recordExpressionError(), naming the table and the arguments, and the
 * value is NaN; the kernels report it after the pass with throwIfExpressionError().
 *
 * For a Discrete1D/2D/3DFunction the index range is checked here, before the wrapped
 * function is called: OpenMM 7.7's Reference tables throw past their end, OpenMM 8's do not,
 * and a table indexed outside its values is a user error on every OpenMM.
 */
class OPENMM_EXPORT_DENSITY GuardedTableFunction : public Lepton::CustomFunction {
public:
    /** Takes ownership of function. */
    GuardedTableFunction(const std::string& name, Lepton::CustomFunction* function);
    /** The same, for a discrete table with sizes[k] values along argument k (index = round(x)). */
    GuardedTableFunction(const std::string& name, Lepton::CustomFunction* function, const std::vector<int>& sizes);
    ~GuardedTableFunction();
    int getNumArguments() const override;
    double evaluate(const double* arguments) const override;
    double evaluateDerivative(const double* arguments, const int* derivOrder) const override;
    Lepton::CustomFunction* clone() const override;
private:
    double failed(const char* what, const double* arguments) const;
    bool indexOutOfRange(const double* arguments) const;
    std::string name;
    std::vector<int> sizes;  // a discrete table's sizes per argument; empty otherwise
    Lepton::CustomFunction* function;
};

} // namespace DensityPlugin

#endif
