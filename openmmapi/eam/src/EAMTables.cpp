/* openmm-density: EAMPotential::getTables, the tables LAMMPS uses for a set of elements:
 * which file table serves which ordered pair (setfl, Finnis-Sinclair), and the common grid
 * of several funcfl files with their pair term from the effective charges.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMFileContents.h"
#include "EAMHeaderLines.h"
#include "FuncflResampling.h"
#include "openmm/OpenMMException.h"
#include <algorithm>

using namespace DensityPlugin;
using OpenMM::OpenMMException;
using std::vector;

namespace {

/** Hartree (eV) times Bohr (Angstrom), the values of LAMMPS' pair_style eam: r phi_ij = 27.2 * 0.529 Z_i Z_j. */
const double HartreeBohr = 27.2 * 0.529;

void tablesOfSetfl(const SetflFile& file, bool finnisSinclair, const vector<bool>& used, EAMPotential::Tables& t) {
    int n = used.size();
    t.nrho = file.grid.nrho;
    t.nr = file.grid.nr;
    t.drho = file.grid.drho;
    t.dr = file.grid.dr;
    t.rhomax = (file.grid.nrho - 1) * file.grid.drho;
    for (int a = 0; a < n; a++) {
        if (!used[a])
            continue;
        t.embedding[a] = file.F[a];
        for (int b = 0; b < n; b++) {
            if (!used[b])
                continue;
            // LAMMPS: the density at an atom of element a from one of element b is
            // the table of b (setfl), or the a-th table in the block of b (eam/fs).
            t.density[a][b] = finnisSinclair ? file.rho[b][a] : file.rho[b][0];
            t.rphi[a][b] = a >= b ? file.rphi[a][b] : file.rphi[b][a];
        }
    }
}

void tablesOfFuncfl(const vector<FuncflFile>& files, const vector<bool>& used, EAMPotential::Tables& t) {
    int n = used.size();
    // LAMMPS puts every file in use onto one grid, the largest spacings and ranges.
    double rmax = 0, rhomaxAll = 0;
    t.dr = t.drho = 0;
    for (int a = 0; a < n; a++) {
        if (!used[a])
            continue;
        const EAMGrid& g = files[a].grid;
        t.dr = std::max(t.dr, g.dr);
        t.drho = std::max(t.drho, g.drho);
        rmax = std::max(rmax, (g.nr - 1) * g.dr);
        rhomaxAll = std::max(rhomaxAll, (g.nrho - 1) * g.drho);
    }
    if (t.dr == 0)
        throw OpenMMException("EAMPotential: no elements in use");
    // LAMMPS' grid has this many points (note: one fewer than a single file's own table).
    t.nr = static_cast<int>(rmax / t.dr + 0.5);
    t.nrho = static_cast<int>(rhomaxAll / t.drho + 0.5);
    t.rhomax = rhomaxAll;
    if (t.nr < 5 || t.nrho < 5)
        throw OpenMMException("EAMPotential: the funcfl tables are too short to interpolate");
    vector<vector<double> > Z(n);
    for (int a = 0; a < n; a++) {
        if (!used[a])
            continue;
        const FuncflFile& f = files[a];
        t.embedding[a] = resampleFuncflTable(f.F, f.grid.drho, t.drho, t.nrho);
        vector<double> density = resampleFuncflTable(f.rho, f.grid.dr, t.dr, t.nr);
        for (int b = 0; b < n; b++)
            if (used[b])
                t.density[b][a] = density;
        Z[a] = resampleFuncflTable(f.Z, f.grid.dr, t.dr, t.nr);
    }
    for (int a = 0; a < n; a++)
        for (int b = 0; b <= a; b++) {
            if (!used[a] || !used[b])
                continue;
            vector<double> table(t.nr);
            for (int m = 0; m < t.nr; m++)
                table[m] = HartreeBohr * Z[a][m] * Z[b][m];
            t.rphi[a][b] = table;
            t.rphi[b][a] = table;
        }
}

} // namespace

EAMPotential::Tables EAMPotential::getTables(const vector<int>& elementsInUse) const {
    if (!contents->loaded)
        throw OpenMMException("EAMPotential: no potential file has been read");
    int n = contents->elements.size();
    vector<bool> used(n, false);
    for (int a : elementsInUse) {
        if (a < 0 || a >= n)
            throw OpenMMException("EAMPotential: element index " + indexText(a) + " out of range (the potential has " +
                                  indexText(n) + " elements)");
        used[a] = true;
    }
    Tables t;
    t.embedding.assign(n, vector<double>());
    t.density.assign(n, vector<vector<double> >(n));
    t.rphi.assign(n, vector<vector<double> >(n));
    t.cutoff = getCutoff() * AngstromPerNm;
    if (contents->format == Funcfl)
        tablesOfFuncfl(contents->funcfl, used, t);
    else
        tablesOfSetfl(contents->setfl, contents->format == FinnisSinclair, used, t);
    return t;
}
