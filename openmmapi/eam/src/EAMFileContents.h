#ifndef OPENMM_DENSITY_EAM_FILE_CONTENTS_H_
#define OPENMM_DENSITY_EAM_FILE_CONTENTS_H_

/* openmm-density: what the EAM file readers return, as plain data (eV, Angstrom, the files'
 * own grids), and what an EAMPotential holds.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMPotential.h"
#include <string>
#include <vector>

namespace DensityPlugin {

/** The grid line 'Nrho drho Nr dr cutoff' of every format. */
struct EAMGrid {
    int nrho = 0, nr = 0;
    double drho = 0, dr = 0, cutoff = 0;
};

/** One element's header line 'Z mass [lattice-constant lattice-type]' and its name. */
struct EAMElement {
    std::string name;
    int atomicNumber = 0;
    double mass = 0, latticeConstant = 0;
    std::string latticeType;
};

/** A funcfl file: one element, its own grid, F(rho), the effective charge Z(r) and rho(r). */
struct FuncflFile {
    EAMElement element;
    EAMGrid grid;
    std::vector<double> F, Z, rho;
};

/** A setfl or Finnis-Sinclair file: every element on one grid. */
struct SetflFile {
    std::vector<EAMElement> elements;
    EAMGrid grid;
    std::vector<std::vector<double> > F;                   // [a]
    std::vector<std::vector<std::vector<double> > > rho;   // setfl: [b][0]; fs: [b][a] as in the file (block of b, a-th)
    std::vector<std::vector<std::vector<double> > > rphi;  // [a][b], a >= b
};

/** What an EAMPotential holds: the funcfl files read, or the one setfl / Finnis-Sinclair file. */
struct EAMPotential::Contents {
    EAMPotential::Format format = EAMPotential::Funcfl;
    bool loaded = false;
    std::vector<std::string> files;
    std::vector<EAMElement> elements;      // every element, in file order
    std::vector<std::string> elementNames; // their names (getElements())
    std::vector<FuncflFile> funcfl;        // Funcfl: one per element
    SetflFile setfl;                       // Setfl, FinnisSinclair
};

} // namespace DensityPlugin

#endif
