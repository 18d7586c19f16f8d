/* Parity with LAMMPS (pair_style eam/alloy) for a setfl file, CuNi.eam.alloy (elements
 * listed Ni, Cu): a random binary alloy on a perturbed FCC lattice, the alloy with a
 * vacancy, a free-surface slab, the elements mapped in the other order than the file's
 * (pair_coeff * * CuNi.eam.alloy Cu Ni) and a single-element subset (pure Cu from the
 * alloy file).  Energies to 1e-10 relative, forces and per-atom energies to 1e-8. */

#include "EAMLammpsUtilities.h"

using namespace EAMTest;

namespace {

void runTests(const string& platform) {
    const string file = potentialPath("CuNi.eam.alloy");
    EAMPotential cuni(file);
    ASSERT(cuni.getFormat() == EAMPotential::Setfl);
    ASSERT_EQUAL(2, cuni.getNumElements());
    ASSERT(cuni.getElements()[0] == "Ni" && cuni.getElements()[1] == "Cu");
    ASSERT_EQUAL_TOL(58.689, cuni.getMass(0), 1e-12);
    ASSERT_EQUAL_TOL(0.6394332378, cuni.getCutoff(), 1e-12);
    // The file's cutoff is 6.39 Angstrom: 4x4x4 cells (14.2 Angstrom) keep it below half the box.
    const double a = 3.56;

    vector<LammpsJob> jobs;
    vector<string> names;
    vector<vector<string> > typeElements;
    auto add = [&](const string& name, const Configuration& c, const vector<string>& elements) {
        string coeff = "* * " + file;
        for (const string& e : elements)
            coeff += " " + e;
        jobs.push_back(LammpsJob{c, "eam/alloy", {coeff}, (int) elements.size()});
        names.push_back(name);
        typeElements.push_back(elements);
    };

    Configuration alloy = crystal("fcc", a, 4, 4, 4);
    randomAlloy(alloy, 0.5, 31);
    displace(alloy, 0.1, 32);
    add("CuNi random alloy (types Ni Cu)", alloy, {"Ni", "Cu"});
    // The same atoms with LAMMPS type 1 = Cu: types swapped, elements listed Cu Ni.
    Configuration swapped = alloy;
    for (int& t : swapped.types)
        t = 1 - t;
    add("CuNi random alloy (types Cu Ni)", swapped, {"Cu", "Ni"});

    Configuration vacancy = alloy;
    removeAtom(vacancy, 77);
    displace(vacancy, 0.05, 33);
    add("CuNi alloy with a vacancy", vacancy, {"Ni", "Cu"});

    Configuration slab = crystal("fcc", a, 4, 4, 4);
    randomAlloy(slab, 0.3, 34);
    slab.box[2] += 14.0;
    for (Vec3& p : slab.positions)
        p[2] += 7.0;
    displace(slab, 0.1, 35);
    add("CuNi free-surface alloy slab", slab, {"Ni", "Cu"});

    Configuration copper = crystal("fcc", 3.615, 4, 4, 4);
    displace(copper, 0.1, 36);
    add("Cu only, from CuNi.eam.alloy", copper, {"Cu"});

    vector<Result> lammps = runLammps(jobs);
    vector<Result> ours;
    for (int k = 0; k < (int) jobs.size(); k++) {
        ours.push_back(runOpenMM(platform, jobs[k].configuration, cuni, typeElements[k]));
        assertParity(platform, names[k], lammps[k], ours.back());
    }
    // Swapping type labels changes nothing physical.
    ASSERT_EQUAL_TOL(ours[0].energy, ours[1].energy, 1e-13);
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
