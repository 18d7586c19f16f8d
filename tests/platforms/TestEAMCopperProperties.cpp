/* Physical checks of Cu_u3.eam (Foiles, Baskes and Daw, Phys. Rev. B 33, 7983 (1986)) through
 * EAMPotential + OpenMM: the FCC lattice constant at the energy minimum (3.615 Angstrom),
 * the cohesive energy there (3.54 eV/atom), and the vacancy formation energy, unrelaxed
 * and relaxed, equal to LAMMPS' for the same crystals (unrelaxed to 1e-10 eV; relaxed,
 * where the two minimizers stop at slightly different points, to 1e-8 eV). */

#include "EAMLammpsUtilities.h"
#include "openmm/LocalEnergyMinimizer.h"

using namespace EAMTest;

namespace {

const double kj = EAMPotential::KJPerEV;

/** A Context of perfect FCC copper whose lattice constant can be changed. */
struct CopperCrystal {
    System system;
    VerletIntegrator integrator;
    std::unique_ptr<Context> context;
    Configuration unit;
    CopperCrystal(const string& platform, const EAMPotential& cu, int cells, int vacancy = -1) : integrator(0.001) {
        unit = crystal("fcc", 1.0, cells, cells, cells);
        if (vacancy >= 0)
            removeAtom(unit, vacancy);
        for (size_t i = 0; i < unit.positions.size(); i++)
            system.addParticle(cu.getMass(0));
        system.setDefaultPeriodicBoxVectors(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
        system.addForce(cu.createForce(vector<string>(unit.positions.size(), "Cu")));
        context.reset(new Context(system, integrator, Platform::getPlatformByName(platform)));
    }
    int size() const {
        return unit.positions.size();
    }
    /** Set lattice constant a (Angstrom); return the energy (eV). */
    double energy(double a) {
        double L = unit.box[0] * a / 10;
        context->setPeriodicBoxVectors(Vec3(L, 0, 0), Vec3(0, L, 0), Vec3(0, 0, L));
        vector<Vec3> positions;
        for (const Vec3& p : unit.positions)
            positions.push_back(p * (a / 10));
        context->setPositions(positions);
        return context->getState(State::Energy).getPotentialEnergy() / kj;
    }
    double relaxedEnergy() {
        // (OpenMM's line search may try overlapping atoms, whose densities pass the
        // table's end: the one-time warning on stderr is expected.)
        LocalEnergyMinimizer::minimize(*context, 1e-7, 0);
        return context->getState(State::Energy).getPotentialEnergy() / kj;
    }
};

void runTests(const string& platform) {
    EAMPotential cu(potentialPath("Cu_u3.eam"));
    CopperCrystal perfect(platform, cu, 3);

    // Golden-section search for the minimum of E(a)/N.
    const double g = (std::sqrt(5.0) - 1) / 2;
    double lo = 3.5, hi = 3.7;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = perfect.energy(x1), f2 = perfect.energy(x2);
    while (hi - lo > 1e-7) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = perfect.energy(x1);
        }
        else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = perfect.energy(x2);
        }
    }
    double a0 = 0.5 * (lo + hi);
    double cohesive = -perfect.energy(a0) / perfect.size();
    std::cout << "Cu_u3: lattice constant at the energy minimum " << a0 << " Angstrom (file: 3.615), cohesive energy "
              << format17(cohesive) << " eV/atom (Foiles et al.: 3.54)" << std::endl;
    ASSERT_EQUAL_TOL(3.615, a0, 2e-4);
    ASSERT(std::fabs(cohesive - 3.54) < 1e-3);
    // The minimum is a minimum: both sides are higher.
    ASSERT(perfect.energy(a0 - 0.01) > perfect.energy(a0) && perfect.energy(a0 + 0.01) > perfect.energy(a0));

    // Vacancy formation energy E_v = E(N-1 atoms) - (N-1)/N E(N atoms), 4x4x4 cells at 3.615.
    const double a = 3.615;
    const int cells = 4;
    CopperCrystal bulk(platform, cu, cells);
    CopperCrystal defect(platform, cu, cells, 0);
    int n = bulk.size();
    double eBulk = bulk.energy(a);
    double eDefect = defect.energy(a);
    double unrelaxed = eDefect - (n - 1.0) / n * eBulk;
    double relaxed = defect.relaxedEnergy() - (n - 1.0) / n * eBulk;

    string file = potentialPath("Cu_u3.eam");
    Configuration bulkConfig = crystal("fcc", a, cells, cells, cells);
    Configuration defectConfig = bulkConfig;
    removeAtom(defectConfig, 0);
    vector<LammpsJob> jobs;
    jobs.push_back(LammpsJob{bulkConfig, "eam", {"1 1 " + file}, 1});
    jobs.push_back(LammpsJob{defectConfig, "eam", {"1 1 " + file}, 1});
    jobs.push_back(LammpsJob{defectConfig, "eam", {"1 1 " + file}, 1, "min_style cg\nminimize 0 1e-12 10000 100000"});
    vector<Result> lammps = runLammps(jobs);
    double lammpsUnrelaxed = lammps[1].energy - (n - 1.0) / n * lammps[0].energy;
    double lammpsRelaxed = lammps[2].energy - (n - 1.0) / n * lammps[0].energy;
    std::cout << "vacancy formation energy, unrelaxed: OpenMM " << format17(unrelaxed) << " eV, LAMMPS "
              << format17(lammpsUnrelaxed) << " eV; relaxed: OpenMM " << format17(relaxed) << " eV, LAMMPS "
              << format17(lammpsRelaxed) << " eV" << std::endl;
    // Each total within the platform's round-off of LAMMPS' (formationEnergy, relative to the
    // totals); after relaxation also the two minimizers' different stopping points (1e-8 eV
    // on Reference).
    double bound = DensityTest::tolerances(platform).formationEnergy * (std::fabs(eDefect) + std::fabs(eBulk));
    ASSERT(std::fabs(unrelaxed - lammpsUnrelaxed) < bound);
    ASSERT(std::fabs(relaxed - lammpsRelaxed) < bound + 1e-8);
    // Relaxation lowers it, by a little (Cu_u3: about 1.29 eV relaxed).
    ASSERT(relaxed < unrelaxed && relaxed > unrelaxed - 0.1);
    ASSERT(relaxed > 1.0 && relaxed < 1.5);
}

} // namespace

DENSITY_PLATFORM_TEST_MAIN(runTests)
