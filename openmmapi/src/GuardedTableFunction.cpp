/* Tabulated functions that report their errors instead of throwing through Lepton's code. */

#include "internal/GuardedTableFunction.h"
#include "internal/ExpressionErrors.h"
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

using namespace DensityPlugin;

GuardedTableFunction::GuardedTableFunction(const std::string& name, Lepton::CustomFunction* function)
    : name(name), function(function) {
}

GuardedTableFunction::GuardedTableFunction(const std::string& name, Lepton::CustomFunction* function,
                                           const std::vector<int>& sizes)
    : name(name), sizes(sizes), function(function) {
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

bool GuardedTableFunction::indexOutOfRange(const double* arguments) const {
    for (int k = 0; k < (int) sizes.size(); k++) {
        double index = std::round(arguments[k]);
        if (!(index >= 0 && index < sizes[k]))  // NaN too
            return true;
    }
    return false;
}

double GuardedTableFunction::evaluate(const double* arguments) const {
    if (indexOutOfRange(arguments))
        return failed("index outside the table's values", arguments);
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
    if (indexOutOfRange(arguments))
        return failed("index outside the table's values", arguments);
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
    return new GuardedTableFunction(name, function->clone(), sizes);
}
