#ifndef OPENMM_DENSITY_EAM_HEADER_LINES_H_
#define OPENMM_DENSITY_EAM_HEADER_LINES_H_

/* openmm-density: the header lines that the three EAM formats share.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMFileContents.h"
#include "PotentialFileTokenizer.h"
#include <string>

namespace DensityPlugin {

/** The grid line 'Nrho drho Nr dr cutoff', checked (at least 5 points, positive spacings and cutoff). */
EAMGrid readGridLine(PotentialFileTokenizer& file);

/** The element line 'Z mass [lattice-constant lattice-type]' into element (its name is left as it is). */
void readElementLine(PotentialFileTokenizer& file, EAMElement& element, const std::string& whose);

/** setfl and Finnis-Sinclair: the line 'N element1 ... elementN', checked (N >= 1, N names, no repeats). */
std::vector<EAMElement> readElementsLine(PotentialFileTokenizer& file);

/** The decimal text of an integer, for messages. */
std::string indexText(long long i);

} // namespace DensityPlugin

#endif
