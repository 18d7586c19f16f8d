#ifndef OPENMM_DENSITY_EXPRESSION_ERRORS_H_
#define OPENMM_DENSITY_EXPRESSION_ERRORS_H_

/* A per-thread error slot for code called from inside expression evaluation (Lepton's JIT
 * code, which C++ exceptions must not cross): it records the problem and returns NaN, and the
 * kernel throws after the pass. */

#include "windowsExportDensity.h"
#include <string>

namespace DensityPlugin {

/** Remember the first error met while evaluating expressions on this thread. */
OPENMM_EXPORT_DENSITY void recordExpressionError(const std::string& message);
/** Forget any recorded error (call before a pass). */
OPENMM_EXPORT_DENSITY void clearExpressionError();
/** Throw an OpenMMException with the recorded error, if any, prefixed by context. */
OPENMM_EXPORT_DENSITY void throwIfExpressionError(const std::string& context);

} // namespace DensityPlugin

#endif
