/* The per-thread error slot of expression evaluation. */

#include "internal/ExpressionErrors.h"
#include "openmm/OpenMMException.h"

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
