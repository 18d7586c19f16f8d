#ifndef OPENMM_DENSITY_EAM_FILE_READERS_H_
#define OPENMM_DENSITY_EAM_FILE_READERS_H_

/* openmm-density: one reader per EAM file format (FuncflReader.cpp, SetflReader.cpp,
 * FinnisSinclairReader.cpp).  Each returns the file's contents as they are (eV, Angstrom,
 * the file's grid) or throws an OpenMMException naming the file, the line and the problem.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMFileContents.h"
#include <string>

namespace DensityPlugin {

/** A funcfl file (DYNAMO, LAMMPS pair_style eam): comment, element line, grid line, then
 * F(rho) (Nrho values), Z(r) and rho(r) (Nr values each).  The element is named elementName,
 * or by default the chemical symbol of its atomic number.  A file holding more or fewer
 * values than the grid line's counts say is refused. */
FuncflFile readFuncflFile(const std::string& path, const std::string& elementName);

/** A setfl file (LAMMPS pair_style eam/alloy): three comment lines, the elements line, the
 * grid line, per element its element line, F(rho) and rho(r), then r*phi(r) for each pair
 * a >= b in the order (0,0), (1,0), (1,1), (2,0) ... */
SetflFile readSetflFile(const std::string& path);

/** A Finnis-Sinclair file (LAMMPS pair_style eam/fs): as setfl, but per element a density
 * table for each element (the density an atom of this element gives one of that element). */
SetflFile readFinnisSinclairFile(const std::string& path);

} // namespace DensityPlugin

#endif
