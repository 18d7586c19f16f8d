/* openmm-density: the Finnis-Sinclair EAM format (LAMMPS pair_style eam/fs).
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMFileReaders.h"
#include "EAMHeaderLines.h"
#include "PotentialFileTokenizer.h"

using namespace DensityPlugin;
using std::string;
using std::vector;

SetflFile DensityPlugin::readFinnisSinclairFile(const string& path) {
    PotentialFileTokenizer file(path);
    SetflFile result;
    for (int i = 0; i < 3; i++)
        file.skipLine("comment line " + indexText(i + 1));
    result.elements = readElementsLine(file);
    result.grid = readGridLine(file);
    int n = result.elements.size();
    result.F.assign(n, vector<double>());
    // The block of element i holds n density tables: the j-th is what an atom of element i
    // gives one of element j (LAMMPS' reading of eam/fs files).
    result.rho.assign(n, vector<vector<double> >(n));
    for (int i = 0; i < n; i++) {
        EAMElement& e = result.elements[i];
        readElementLine(file, e, e.name);
        file.nextTable(result.F[i], result.grid.nrho, "the embedding function F(rho) of " + e.name);
        for (int j = 0; j < n; j++)
            file.nextTable(result.rho[i][j], result.grid.nr,
                           "the density function rho(r) of " + e.name + " (for " + result.elements[j].name + ")");
    }
    result.rphi.assign(n, vector<vector<double> >(n));
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= i; j++)
            file.nextTable(result.rphi[i][j], result.grid.nr,
                           "the pair function r*phi(r) of " + result.elements[i].name + "-" + result.elements[j].name);
    return result;
}
