#ifndef OPENMM_DENSITY_ELEMENT_SYMBOLS_H_
#define OPENMM_DENSITY_ELEMENT_SYMBOLS_H_

/* openmm-density: chemical symbols by atomic number (funcfl files give only the number).
 * Licensed under the MIT licence (see LICENSE). */

#include <string>

namespace DensityPlugin {

/** The chemical symbol of an atomic number 1..118 ("Cu" for 29), else "Z" and the number. */
std::string elementSymbol(int atomicNumber);

} // namespace DensityPlugin

#endif
