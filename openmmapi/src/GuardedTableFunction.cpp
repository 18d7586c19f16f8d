/* Tabulated functions that report their errors instead of throwing through Lepton's code. */

#include "internal/GuardedTableFunction.h"
#include "internal/ExpressionErrors.h"
#include <exception>
#include <limits>
#include <sstream>

using namespace DensityPlugin;

GuardedTableFunction::GuardedTableFunction(const std::string& name, Lepton::CustomFunction* function)
    : name(name), function(function) {
}

GuardedTableFunction::~GuardedTableFunction() {
    delete function;
}

int GuardedTableFunction::getNumArguments() const {
    return function->getNumArguments();
}

double GuardedTableFunction::failed(const char* what, const double* arguments) const {
    std::stringstream message;
    message << "the tabulated function '" << name << "' failed at (";
    for (int i = 0; i < function->getNumArguments(); i++)
        message << (i > 0 ? ", " : "") << arguments[i];
    message << "): " << what;
    recordExpressionError(message.str());
    return std::numeric_limits<double>::quiet_NaN();
}

double GuardedTableFunction::evaluate(const double* arguments) const {
    try {
        return function->evaluate(arguments);
    }
    catch (const std::exception& e) {
        return failed(e.what(), arguments);
    }
    catch (...) {
        return failed("unknown error", arguments);
    }
}

double GuardedTableFunction::evaluateDerivative(const double* arguments, const int* derivOrder) const {
    try {
        return function->evaluateDerivative(arguments, derivOrder);
    }
    catch (const std::exception& e) {
        return failed(e.what(), arguments);
    }
    catch (...) {
        return failed("unknown error", arguments);
    }
}

Lepton::CustomFunction* GuardedTableFunction::clone() const {
    return new GuardedTableFunction(name, function->clone());
}
