/* Parity with LAMMPS (pair_style eam/fs) for Finnis-Sinclair files, whose density
 * functions differ for every ordered pair of elements: AlFe_mm.eam.fs on a random Al-Fe
 * BCC alloy (and with the elements mapped Fe Al), and Fe_mm.eam.fs on a perturbed BCC
 * crystal, with a vacancy and as a free-surface slab, and NiAlH_jea.eam.fs (whose cross
 * densities are not symmetric) on a Ni-Al alloy with hydrogen.  Energies to 1e-10 relative, forces
 * and per-atom energies to 1e-8. */

#include "EAMLammpsUtilities.h"

using namespace EAMTest;

namespace {

void runTests(const string& platform) {
    const string alfeFile = potentialPath("AlFe_mm.eam.fs");
    const string feFile = potentialPath("Fe_mm.eam.fs");
    EAMPotential alfe(alfeFile);
    EAMPotential fe(feFile);
    ASSERT(alfe.getFormat() == EAMPotential::FinnisSinclair);
    ASSERT(alfe.getElements().size() == 2 && alfe.getElements()[0] == "Al" && alfe.getElements()[1] == "Fe");
    ASSERT_EQUAL_TOL(0.65, alfe.getCutoff(), 1e-12);
    ASSERT_EQUAL_TOL(55.845, fe.getMass(0), 1e-12);
    ASSERT(fe.getLatticeType(0) == "bcc");

    // Mendelev's files have equal cross densities (rho_AlFe = rho_FeAl); NiAlH_jea's do
    // not, so it checks which of the two LAMMPS uses at which atom.
    const string nialhFile = potentialPath("NiAlH_jea.eam.fs");
    EAMPotential nialh(nialhFile);
    ASSERT(nialh.getElements().size() == 3 && nialh.getElements()[2] == "H");
    EAMPotential::Tables t = nialh.getTables({0, 1, 2});
    double largest = 0, difference = 0;
    for (int k = 0; k < t.nr; k++) {
        largest = std::max(largest, std::fabs(t.density[0][1][k]));
        difference = std::max(difference, std::fabs(t.density[0][1][k] - t.density[1][0][k]));
    }
    ASSERT(difference > 0.1 * largest);

    vector<LammpsJob> jobs;
    vector<string> names;
    vector<const EAMPotential*> potentials;
    vector<vector<string> > typeElements;
    auto add = [&](const string& name, const Configuration& c, const string& file, const EAMPotential& p,
                   const vector<string>& elements) {
        string coeff = "* * " + file;
        for (const string& e : elements)
            coeff += " " + e;
        jobs.push_back(LammpsJob{c, "eam/fs", {coeff}, (int) elements.size()});
        names.push_back(name);
        potentials.push_back(&p);
        typeElements.push_back(elements);
    };

    // Cutoff 6.5 Angstrom: 5x5x5 BCC cells of 2.87 Angstrom (14.35) exceed twice it.
    Configuration alloy = crystal("bcc", 2.87, 5, 5, 5);
    randomAlloy(alloy, 0.3, 41);
    displace(alloy, 0.1, 42);
    add("AlFe_mm random BCC alloy (types Al Fe)", alloy, alfeFile, alfe, {"Al", "Fe"});
    Configuration swapped = alloy;
    for (int& t : swapped.types)
        t = 1 - t;
    add("AlFe_mm random BCC alloy (types Fe Al)", swapped, alfeFile, alfe, {"Fe", "Al"});

    // Fe_mm: cutoff 5.3 Angstrom, 4x4x4 cells of 2.855 (11.42).
    Configuration iron = crystal("bcc", 2.855324, 4, 4, 4);
    displace(iron, 0.1, 43);
    add("Fe_mm perturbed BCC", iron, feFile, fe, {"Fe"});
    Configuration vacancy = crystal("bcc", 2.855324, 4, 4, 4);
    removeAtom(vacancy, 21);
    displace(vacancy, 0.1, 44);
    add("Fe_mm BCC with a vacancy", vacancy, feFile, fe, {"Fe"});
    Configuration slab = crystal("bcc", 2.855324, 4, 4, 4);
    slab.box[2] += 12.0;
    for (Vec3& p : slab.positions)
        p[2] += 6.0;
    displace(slab, 0.1, 45);
    add("Fe_mm free-surface slab", slab, feFile, fe, {"Fe"});

    // Ni-Al FCC alloy with hydrogen in octahedral sites (cutoff 5.65: 4x4x4 cells of 3.52).
    Configuration hydride = crystal("fcc", 3.52, 4, 4, 4);
    randomAlloy(hydride, 0.25, 46);
    for (int k = 0; k < 6; k++) {
        hydride.positions.push_back(Vec3((0.5 + k % 4) * 3.52, (0.5 + (k * 3) % 4) * 3.52, (0.5 + (k * 2) % 4) * 3.52));
        hydride.types.push_back(2);
    }
    displace(hydride, 0.1, 47);
    add("NiAlH_jea Ni-Al alloy with H (asymmetric cross densities)", hydride, nialhFile, nialh, {"Ni", "Al", "H"});

    vector<Result> lammps = runLammps(jobs);
    for (int k = 0; k < (int) jobs.size(); k++)
        assertParity(platform, names[k], lammps[k], runOpenMM(platform, jobs[k].configuration, *potentials[k], typeElements[k]));
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
