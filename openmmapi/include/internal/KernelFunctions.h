#ifndef OPENMM_DENSITY_KERNEL_FUNCTIONS_H_
#define OPENMM_DENSITY_KERNEL_FUNCTIONS_H_

/* The built-in smoothing kernels as Lepton custom functions of (r, h), so that every
 * expression of the force (and of every platform) can call lucy2d(r,h) and friends. */

#include "SmoothingKernel.h"
#include "lepton/CustomFunction.h"
#include <map>
#include <string>

namespace DensityPlugin {

/**
 * lucy2d(r, h) etc. with exact first derivatives in r and h.  A non-positive or non-finite h
 * cannot be reported by throwing (the call may come from Lepton's JIT code, which C++
 * exceptions must not cross), so it is recorded with recordExpressionError() and the
 * function returns NaN; kernels call throwIfExpressionError() after evaluating.
 */
class KernelFunction : public Lepton::CustomFunction {
public:
    explicit KernelFunction(const SmoothingKernel& kernel) : kernel(kernel) {
    }
    int getNumArguments() const override {
        return 2;
    }
    double evaluate(const double* arguments) const override;
    double evaluateDerivative(const double* arguments, const int* derivOrder) const override;
    Lepton::CustomFunction* clone() const override {
        return new KernelFunction(kernel);
    }
private:
    bool checkSupport(double h) const;
    SmoothingKernel kernel;
};

/** A new KernelFunction for each built-in kernel, by name; the caller owns them. */
OPENMM_EXPORT_DENSITY std::map<std::string, Lepton::CustomFunction*> createKernelFunctions();

/** Remember the first error met while evaluating expressions on this thread. */
OPENMM_EXPORT_DENSITY void recordExpressionError(const std::string& message);
/** Forget any recorded error (call before a pass). */
OPENMM_EXPORT_DENSITY void clearExpressionError();
/** Throw an OpenMMException with the recorded error, if any, prefixed by context. */
OPENMM_EXPORT_DENSITY void throwIfExpressionError(const std::string& context);

} // namespace DensityPlugin

#endif
