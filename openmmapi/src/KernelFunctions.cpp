/* Lepton wrappers of the built-in smoothing kernels, and the per-thread error slot that
 * lets expression evaluation report bad arguments without throwing through JIT code. */

#include "internal/KernelFunctions.h"
#include "openmm/OpenMMException.h"
#include <cmath>
#include <limits>
#include <sstream>

using namespace DensityPlugin;

namespace {
thread_local std::string expressionError;
}

void DensityPlugin::recordExpressionError(const std::string& message) {
    if (expressionError.empty())
        expressionError = message;
}

void DensityPlugin::clearExpressionError() {
    expressionError.clear();
}

void DensityPlugin::throwIfExpressionError(const std::string& context) {
    if (!expressionError.empty()) {
        std::string message = context + ": " + expressionError;
        expressionError.clear();
        throw OpenMM::OpenMMException(message);
    }
}

bool KernelFunction::checkSupport(double h) const {
    if (h > 0 && std::isfinite(h))
        return true;
    std::stringstream message;
    message << kernel.name() << "(r, h): the support radius h must be positive and finite, got h = " << h;
    recordExpressionError(message.str());
    return false;
}

double KernelFunction::evaluate(const double* arguments) const {
    if (!checkSupport(arguments[1]))
        return std::numeric_limits<double>::quiet_NaN();
    return kernel.value(arguments[0], arguments[1]);
}

double KernelFunction::evaluateDerivative(const double* arguments, const int* derivOrder) const {
    if (!checkSupport(arguments[1]))
        return std::numeric_limits<double>::quiet_NaN();
    int order = derivOrder[0] + derivOrder[1];
    if (order == 0)
        return kernel.value(arguments[0], arguments[1]);
    if (order == 1)
        return derivOrder[0] == 1 ? kernel.derivativeR(arguments[0], arguments[1]) : kernel.derivativeH(arguments[0], arguments[1]);
    recordExpressionError(kernel.name() + "(r, h): only first derivatives are available");
    return std::numeric_limits<double>::quiet_NaN();
}

std::map<std::string, Lepton::CustomFunction*> DensityPlugin::createKernelFunctions() {
    std::map<std::string, Lepton::CustomFunction*> functions;
    for (const std::string& name : SmoothingKernel::names())
        functions[name] = new KernelFunction(SmoothingKernel::byName(name));
    return functions;
}
