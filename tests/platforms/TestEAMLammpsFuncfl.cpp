/* Parity with LAMMPS (pair_style eam) for funcfl files: Cu_u3.eam on a perturbed FCC
 * crystal, a crystal with a vacancy, a free-surface slab and a free cluster, and a random
 * Cu-Ni alloy of two funcfl files (Cu_u3.eam + Ni_u3.eam, whose grids differ, so LAMMPS
 * re-samples them and forms the cross pair from Z_Cu Z_Ni), and Ni_u3.eam alone (its own
 * grid).  Energies to 1e-10 relative, every force component and per-atom energy to 1e-8
 * eV(/Angstrom).  Also checks that OpenMM's Continuous1DFunction option is close to, but
 * not the same as, LAMMPS. */

#include "EAMLammpsUtilities.h"

using namespace EAMTest;

namespace {

void runTests(const string& platform) {
    EAMPotential cu(potentialPath("Cu_u3.eam"));
    ASSERT_EQUAL(1, cu.getNumElements());
    ASSERT(cu.getElements()[0] == "Cu");
    ASSERT(cu.getFormat() == EAMPotential::Funcfl);
    ASSERT_EQUAL_TOL(63.55, cu.getMass(0), 1e-12);
    ASSERT_EQUAL_TOL(0.495, cu.getCutoff(), 1e-12);
    ASSERT_EQUAL(29, cu.getAtomicNumber(0));
    EAMPotential cuni(vector<string>{potentialPath("Cu_u3.eam"), potentialPath("Ni_u3.eam")});
    ASSERT_EQUAL(2, cuni.getNumElements());
    ASSERT(cuni.getElements()[0] == "Cu" && cuni.getElements()[1] == "Ni");
    ASSERT_EQUAL_TOL(0.495, cuni.getCutoff(), 1e-12);  // the larger of 4.95 and 4.80 Angstrom
    EAMPotential ni(potentialPath("Ni_u3.eam"));

    const string cuCoeff = "1 1 " + potentialPath("Cu_u3.eam");
    vector<LammpsJob> jobs;
    vector<string> names;
    vector<const EAMPotential*> potentials;
    vector<vector<string> > typeElements;
    auto add = [&](const string& name, const Configuration& c, const vector<string>& coeffs, const EAMPotential& p,
                   const vector<string>& elements) {
        jobs.push_back(LammpsJob{c, "eam", coeffs, (int) elements.size()});
        names.push_back(name);
        potentials.push_back(&p);
        typeElements.push_back(elements);
    };

    Configuration perturbed = crystal("fcc", 3.615, 3, 3, 3);
    displace(perturbed, 0.1, 11);
    add("Cu_u3 perturbed FCC", perturbed, {cuCoeff}, cu, {"Cu"});

    Configuration vacancy = crystal("fcc", 3.615, 3, 3, 3);
    removeAtom(vacancy, 40);
    displace(vacancy, 0.1, 12);
    add("Cu_u3 FCC with a vacancy", vacancy, {cuCoeff}, cu, {"Cu"});

    // 3x3x4 cells with 12 Angstrom of vacuum along z (more than twice the cutoff): two
    // free (001) surfaces in a periodic box.
    Configuration slab = crystal("fcc", 3.615, 3, 3, 4);
    slab.box[2] += 12.0;
    for (Vec3& p : slab.positions)
        p[2] += 6.0;
    displace(slab, 0.1, 13);
    add("Cu_u3 free-surface slab", slab, {cuCoeff}, cu, {"Cu"});

    // No periodic boundaries at all (LAMMPS boundary s s s, OpenMM CutoffNonPeriodic).
    Configuration cluster = crystal("fcc", 3.615, 3, 3, 3);
    cluster.periodic = false;
    displace(cluster, 0.1, 14);
    add("Cu_u3 free cluster (non-periodic)", cluster, {cuCoeff}, cu, {"Cu"});

    Configuration alloy = crystal("fcc", 3.57, 3, 3, 3);
    randomAlloy(alloy, 0.4, 21);
    displace(alloy, 0.1, 22);
    int numNi = 0;
    for (int t : alloy.types)
        numNi += t;
    ASSERT(numNi > 20 && numNi < 88);
    add("Cu_u3 + Ni_u3 random alloy (two funcfl files)", alloy, {cuCoeff, "2 2 " + potentialPath("Ni_u3.eam")}, cuni,
        {"Cu", "Ni"});

    // Only Ni: LAMMPS builds the grid from Ni_u3's own spacing.
    Configuration nickel = crystal("fcc", 3.52, 3, 3, 3);
    displace(nickel, 0.1, 23);
    add("Ni_u3 alone", nickel, {"1 1 " + potentialPath("Ni_u3.eam")}, ni, {"Ni"});

    vector<Result> lammps = runLammps(jobs);
    for (int k = 0; k < (int) jobs.size(); k++)
        assertParity(platform, names[k], lammps[k], runOpenMM(platform, jobs[k].configuration, *potentials[k], typeElements[k]));

    // OpenMM's natural splines of the same tables: close, yet not LAMMPS' numbers.
    Result spline = runOpenMM(platform, perturbed, cu, {"Cu"}, false);
    Differences d = compare(lammps[0], spline);
    std::cout << "Continuous1DFunction option vs LAMMPS: |dE|/|E|=" << d.energyRelative << " max|dF|=" << d.force
              << " eV/A" << std::endl;
    ASSERT(d.energyRelative < 1e-6);
    ASSERT(d.force < 1e-2);
    ASSERT(d.force > 1e-9);
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
