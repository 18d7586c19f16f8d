/* openmm-density: the funcfl EAM format (DYNAMO single element, LAMMPS pair_style eam).
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMFileReaders.h"
#include "EAMHeaderLines.h"
#include "ElementSymbols.h"
#include "PotentialFileTokenizer.h"
#include <sstream>

using namespace DensityPlugin;
using std::string;

FuncflFile DensityPlugin::readFuncflFile(const string& path, const string& elementName) {
    PotentialFileTokenizer file(path);
    FuncflFile result;
    file.skipLine("the comment line");
    readElementLine(file, result.element, "the element");
    result.grid = readGridLine(file);
    result.element.name = elementName.empty() ? elementSymbol(result.element.atomicNumber) : elementName;
    file.nextTable(result.F, result.grid.nrho, "the embedding function F(rho)");
    file.nextTable(result.Z, result.grid.nr, "the effective charge Z(r)");
    file.nextTable(result.rho, result.grid.nr, "the density function rho(r)");
    // LAMMPS reads a funcfl file by the counts of its grid line alone, so a count that is too
    // small shifts the following tables without an error.  Here the values must fit exactly.
    long long ignored = file.getNumIgnoredValues(), extra = file.countRemainingWords();
    if (ignored > 0 || extra > 0) {
        std::stringstream s;
        s << "EAM potential file " << PotentialFileTokenizer::quoted(path) << ": its grid line (line 3) gives Nrho = "
          << result.grid.nrho << " and Nr = " << result.grid.nr << ", so " << result.grid.nrho + 2LL * result.grid.nr
          << " table values (F, then Z and rho), but the file holds " << ignored + extra << " more";
        if (ignored > 0)
            s << " (" << ignored << " at the ends of tables' last lines)";
        s << ": the counts disagree with the tables, which would be read shifted";
        throw OpenMM::OpenMMException(s.str());
    }
    return result;
}
