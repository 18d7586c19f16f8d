/* Densities beyond the embedding table: crystals compressed until some atoms' densities
 * pass rho_max, where LAMMPS continues F linearly with its end slope.  Parity with LAMMPS
 * there for a funcfl file (Cu_u3.eam, whose LAMMPS grid ends one spacing below rho_max, so
 * F is also held constant over that last spacing) and a setfl file (CuNi.eam.alloy), and
 * the Context counts one out-of-range evaluation per density above rho_max in an evaluation
 * of energy and forces (getNumTableEvaluationsOutOfRange) while an uncompressed crystal
 * counts none. */

#include "EAMLammpsUtilities.h"

using namespace EAMTest;

namespace {

/** Some densities above rho_max and some below, the overflows counted, and LAMMPS' numbers. */
void checkPastRhoMax(const string& platform, const string& name, const Result& lammps, const Result& ours, double rhomax) {
    int above = 0;
    for (double rho : ours.densities)
        above += rho > rhomax;
    std::cout << name << ": " << above << " of " << ours.densities.size() << " densities above rho_max " << rhomax
              << "; out-of-range evaluations counted: " << ours.outOfRange << std::endl;
    ASSERT(above > 10 && above < (int) ours.densities.size() - 10);
    ASSERT_EQUAL(above, (int) ours.outOfRange);
    assertParity(platform, name + " compressed past rho_max", lammps, ours);
}

void runTests(const string& platform) {
    EAMPotential cu(potentialPath("Cu_u3.eam"));
    EAMPotential cuni(potentialPath("CuNi.eam.alloy"));
    double rhomaxCu = cu.getTables({0}).rhomax;
    double rhomaxCuNi = cuni.getTables({0, 1}).rhomax;

    vector<LammpsJob> jobs;
    // Cu_u3 at a = 2.44 Angstrom (equilibrium 3.615): densities scatter around rho_max = 0.25.
    Configuration squeezed = crystal("fcc", 2.44, 5, 5, 5);
    displace(squeezed, 0.1, 51);
    jobs.push_back(LammpsJob{squeezed, "eam", {"1 1 " + potentialPath("Cu_u3.eam")}, 1});
    // CuNi at a = 2.74: densities around rho_max = 2.97.
    Configuration alloy = crystal("fcc", 2.74, 5, 5, 5);
    randomAlloy(alloy, 0.5, 52);
    displace(alloy, 0.1, 53);
    jobs.push_back(LammpsJob{alloy, "eam/alloy", {"* * " + potentialPath("CuNi.eam.alloy") + " Ni Cu"}, 2});
    vector<Result> lammps = runLammps(jobs);

    checkPastRhoMax(platform, "Cu_u3", lammps[0], runOpenMM(platform, squeezed, cu, {"Cu"}), rhomaxCu);
    checkPastRhoMax(platform, "CuNi", lammps[1], runOpenMM(platform, alloy, cuni, {"Ni", "Cu"}), rhomaxCuNi);

    // An ordinary crystal stays inside every table.
    Configuration normal = crystal("fcc", 3.615, 3, 3, 3);
    displace(normal, 0.1, 54);
    ASSERT_EQUAL(0, (int) runOpenMM(platform, normal, cu, {"Cu"}).outOfRange);
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
