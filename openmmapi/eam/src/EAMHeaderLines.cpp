/* openmm-density: the header lines that the three EAM formats share.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMHeaderLines.h"
#include <cstdlib>
#include <sstream>

using namespace DensityPlugin;
using std::string;
using std::vector;
typedef PotentialFileTokenizer::Word Word;

string DensityPlugin::indexText(long long i) {
    return std::to_string(i);
}

EAMGrid DensityPlugin::readGridLine(PotentialFileTokenizer& file) {
    const string what = "the grid line 'Nrho drho Nr dr cutoff'";
    vector<Word> w = file.nextWords(5, what);
    EAMGrid grid;
    grid.nrho = file.toInt(w[0], "Nrho in " + what);
    grid.drho = file.toDouble(w[1], "drho in " + what);
    grid.nr = file.toInt(w[2], "Nr in " + what);
    grid.dr = file.toDouble(w[3], "dr in " + what);
    grid.cutoff = file.toDouble(w[4], "the cutoff in " + what);
    std::stringstream problem;
    if (grid.nrho < 5)
        problem << "Nrho must be at least 5, found " << grid.nrho;
    else if (grid.nr < 5)
        problem << "Nr must be at least 5, found " << grid.nr;
    else if (!(grid.drho > 0))
        problem << "drho must be positive, found " << grid.drho;
    else if (!(grid.dr > 0))
        problem << "dr must be positive, found " << grid.dr;
    else if (!(grid.cutoff > 0))
        problem << "the cutoff must be positive, found " << grid.cutoff;
    if (!problem.str().empty())
        file.fail(w[0].line, problem.str());
    return grid;
}

void DensityPlugin::readElementLine(PotentialFileTokenizer& file, EAMElement& element, const string& whose) {
    const string what = "the element line 'Z mass lattice-constant lattice-type' of " + whose;
    vector<Word> w = file.nextWords(2, what);
    element.atomicNumber = file.toInt(w[0], "the atomic number in " + what);
    element.mass = file.toDouble(w[1], "the mass in " + what);
    element.latticeConstant = 0;
    element.latticeType = "";
    // The lattice entries are informative only: LAMMPS does not read them either.
    if (w.size() > 2) {
        char* end;
        double a = std::strtod(w[2].text.c_str(), &end);
        if (*end == '\0')
            element.latticeConstant = a;
    }
    if (w.size() > 3)
        element.latticeType = w[3].text;
    if (!(element.mass > 0))
        file.fail(w[1].line, "the mass in " + what + " must be positive");
}

vector<EAMElement> DensityPlugin::readElementsLine(PotentialFileTokenizer& file) {
    const string what = "the elements line 'N element1 ... elementN'";
    vector<Word> w = file.nextWords(1, what);
    int n = file.toInt(w[0], "the number of elements in " + what);
    if (n < 1)
        file.fail(w[0].line, "the number of elements must be at least 1, found " + w[0].text);
    if ((int) w.size() != n + 1)
        file.fail(w[0].line, "the elements line names " + indexText(w.size() - 1) + " elements but says there are " + indexText(n));
    vector<EAMElement> elements(n);
    for (int i = 0; i < n; i++) {
        elements[i].name = w[i + 1].text;
        for (int j = 0; j < i; j++)
            if (elements[j].name == elements[i].name)
                file.fail(w[0].line, "element " + PotentialFileTokenizer::quoted(elements[i].name) + " is named twice");
    }
    return elements;
}
