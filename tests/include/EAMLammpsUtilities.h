#ifndef OPENMM_DENSITY_EAM_LAMMPS_UTILITIES_H_
#define OPENMM_DENSITY_EAM_LAMMPS_UTILITIES_H_

/* Shared by the EAM parity tests: crystals, running LAMMPS (Debian's lmp) on the same
 * coordinates, and running the same configuration through EAMPotential + OpenMM.
 *
 * A missing lmp is a failure, not a skip: the parity tests exist to compare with it.  The
 * binary is `lmp` on PATH, or the one named by OPENMM_DENSITY_LMP; potentials come from
 * /usr/share/lammps/potentials (Debian's lammps-data) or OPENMM_DENSITY_LAMMPS_POTENTIALS. */

#include "DensityTestTolerances.h"
#include "DensityTestUtilities.h"
#include "CustomDensityForce.h"
#include "EAMPotential.h"
#include "openmm/Context.h"
#include "openmm/OpenMMException.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace EAMTest {

// The EAM tests work with these names (a using-directive of EAMTest brings them along).
using namespace OpenMM;
using namespace DensityPlugin;
using std::string;
using std::vector;

/** An orthorhombic configuration in LAMMPS units (Angstrom); periodic or free. */
struct Configuration {
    std::vector<Vec3> positions;   // Angstrom
    std::vector<int> types;        // 0-based index into the element names of the run
    Vec3 box;                      // edge lengths (Angstrom)
    bool periodic = true;
};

/** A cubic lattice of nx*ny*nz conventional cells: "fcc" or "bcc", lattice constant a. */
inline Configuration crystal(const std::string& lattice, double a, int nx, int ny, int nz) {
    std::vector<Vec3> basis;
    if (lattice == "fcc")
        basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
    else if (lattice == "bcc")
        basis = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0.5)};
    else
        throw OpenMM::OpenMMException("unknown lattice " + lattice);
    Configuration c;
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            for (int k = 0; k < nz; k++)
                for (const Vec3& b : basis) {
                    c.positions.push_back(Vec3((i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a));
                    c.types.push_back(0);
                }
    c.box = Vec3(nx * a, ny * a, nz * a);
    return c;
}

/** Move every atom by a random vector with components uniform in [-amplitude, amplitude]
 * (Angstrom), then wrap periodic coordinates into the box. */
inline void displace(Configuration& c, double amplitude, unsigned seed) {
    std::mt19937 engine(seed);
    std::uniform_real_distribution<double> uniform(-amplitude, amplitude);
    for (Vec3& p : c.positions) {
        for (int d = 0; d < 3; d++) {
            p[d] += uniform(engine);
            if (c.periodic)
                p[d] -= c.box[d] * std::floor(p[d] / c.box[d]);
        }
    }
}

/** Give each atom type 0 or 1 at random, a fraction `fraction` of them 1. */
inline void randomAlloy(Configuration& c, double fraction, unsigned seed) {
    std::mt19937 engine(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (int& t : c.types)
        t = uniform(engine) < fraction ? 1 : 0;
}

inline void removeAtom(Configuration& c, int index) {
    c.positions.erase(c.positions.begin() + index);
    c.types.erase(c.types.begin() + index);
}

/** What LAMMPS (or OpenMM, converted) reports: eV and Angstrom. */
struct Result {
    double energy = 0;
    std::vector<Vec3> forces;
    std::vector<double> atomEnergies;
    // OpenMM only: the densities, and how many table evaluations fell outside the tables in
    // the Context's one evaluation of energy and forces (the Context's own count).
    std::vector<double> densities;
    long long outOfRange = 0;
};

inline std::string potentialsDirectory() {
    const char* dir = std::getenv("OPENMM_DENSITY_LAMMPS_POTENTIALS");
    return dir != NULL ? std::string(dir) : std::string("/usr/share/lammps/potentials");
}

inline std::string potentialPath(const std::string& name) {
    std::string path = potentialsDirectory() + "/" + name;
    std::ifstream in(path.c_str());
    if (!in)
        throw OpenMM::OpenMMException("the LAMMPS potential file " + path +
                                      " is missing (install Debian's lammps-data, or set OPENMM_DENSITY_LAMMPS_POTENTIALS)");
    return path;
}

/** The lmp binary; a missing one fails the test. */
inline std::string lammpsBinary() {
    const char* named = std::getenv("OPENMM_DENSITY_LMP");
    std::string lmp = named != NULL ? named : "lmp";
    std::string probe = "command -v '" + lmp + "' > /dev/null 2>&1";
    if (std::system(probe.c_str()) != 0)
        throw OpenMM::OpenMMException("FAILURE: the LAMMPS binary '" + lmp +
                                      "' was not found; these parity tests need it (Debian: apt-get install lammps "
                                      "lammps-data), or set OPENMM_DENSITY_LMP");
    return lmp;
}

inline std::string format17(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof(buffer), "%.17g", x);
    return buffer;
}

/** A private scratch directory, removed when the object goes. */
struct ScratchDirectory {
    std::string path;
    ScratchDirectory() {
        char name[] = "/tmp/openmm-density-eam-XXXXXX";
        if (mkdtemp(name) == NULL)
            throw OpenMM::OpenMMException("cannot create a scratch directory");
        path = name;
    }
    ~ScratchDirectory() {
        if (std::getenv("OPENMM_DENSITY_KEEP_LAMMPS") == NULL)
            std::system(("rm -rf '" + path + "'").c_str());
        else
            std::cout << "LAMMPS files kept in " << path << std::endl;
    }
};

/** One LAMMPS calculation: a configuration, its pair style and pair_coeff lines. */
struct LammpsJob {
    Configuration configuration;
    std::string pairStyle;                 // eam, eam/alloy or eam/fs
    std::vector<std::string> pairCoeffs;   // the pair_coeff lines
    int numTypes;
    std::string before;                    // commands run before the final `run 0` (e.g. minimize)
    LammpsJob(const Configuration& configuration, const std::string& pairStyle, const std::vector<std::string>& pairCoeffs,
              int numTypes, const std::string& before = "")
        : configuration(configuration), pairStyle(pairStyle), pairCoeffs(pairCoeffs), numTypes(numTypes), before(before) {
    }
};

inline void writeLammpsData(const std::string& path, const Configuration& c, int numTypes) {
    std::ofstream data(path.c_str());
    data << "openmm-density EAM parity test\n\n" << c.positions.size() << " atoms\n" << numTypes << " atom types\n\n";
    // A free cluster sits in a box with room around it (LAMMPS shrink-wraps it anyway).
    Vec3 lo(0, 0, 0), hi = c.box;
    if (!c.periodic) {
        for (int d = 0; d < 3; d++) {
            lo[d] = 1e300;
            hi[d] = -1e300;
            for (const Vec3& p : c.positions) {
                lo[d] = std::min(lo[d], p[d] - 1.0);
                hi[d] = std::max(hi[d], p[d] + 1.0);
            }
        }
    }
    const char* axis[] = {"x", "y", "z"};
    for (int d = 0; d < 3; d++)
        data << format17(lo[d]) << " " << format17(hi[d]) << " " << axis[d] << "lo " << axis[d] << "hi\n";
    // Placeholder masses: the pair styles set the files' masses.
    data << "\nMasses\n\n";
    for (int t = 0; t < numTypes; t++)
        data << t + 1 << " 1.0\n";
    data << "\nAtoms # atomic\n\n";
    for (int i = 0; i < (int) c.positions.size(); i++)
        data << i + 1 << " " << c.types[i] + 1 << " " << format17(c.positions[i][0]) << " " << format17(c.positions[i][1])
             << " " << format17(c.positions[i][2]) << "\n";
}

/**
 * Run LAMMPS on several jobs in one process (lmp starts slowly on a busy machine; the
 * jobs are separated by `clear`): `run 0` on each, with per-atom energies from
 * `compute pe/atom` and forces dumped at 17 significant digits, the total energy printed
 * at 17 digits.  Returns one Result per job.
 */
inline std::vector<Result> runLammps(const std::vector<LammpsJob>& jobs) {
    std::string lmp = lammpsBinary();
    ScratchDirectory dir;
    {
        std::ofstream in((dir.path + "/in.lmp").c_str());
        for (int k = 0; k < (int) jobs.size(); k++) {
            const LammpsJob& job = jobs[k];
            std::string tag = std::to_string(k);
            writeLammpsData(dir.path + "/data" + tag + ".lmp", job.configuration, job.numTypes);
            if (k > 0)
                in << "clear\n";
            in << "units metal\natom_style atomic\natom_modify map array\n";
            in << (job.configuration.periodic ? "boundary p p p\n" : "boundary s s s\n");
            in << "read_data data" << tag << ".lmp\n";
            in << "pair_style " << job.pairStyle << "\n";
            for (const std::string& line : job.pairCoeffs)
                in << "pair_coeff " << line << "\n";
            in << job.before << "\n";
            in << "compute peatom all pe/atom\n";
            in << "dump out all custom 1 dump" << tag << ".txt id fx fy fz c_peatom\n";
            in << "dump_modify out format float %.17g sort id\n";
            in << "thermo_style custom step pe\nthermo_modify format float %20.15g\n";
            in << "run 0\n";
            in << "print \"OMMD_ENERGY " << tag << " $(pe:%.17g)\"\n";
            in << "undump out\n";
        }
    }
    std::string command = "cd '" + dir.path + "' && OMP_NUM_THREADS=1 '" + lmp +
                          "' -in in.lmp -log log.lammps -screen none > lmp.out 2>&1";
    if (std::system(command.c_str()) != 0) {
        std::ifstream log((dir.path + "/log.lammps").c_str());
        std::stringstream text;
        text << log.rdbuf();
        std::string tail = text.str();
        if (tail.size() > 2000)
            tail = tail.substr(tail.size() - 2000);
        throw OpenMM::OpenMMException("LAMMPS failed; end of its log:\n" + tail);
    }
    std::vector<Result> results(jobs.size());
    std::vector<bool> found(jobs.size(), false);
    {
        std::ifstream log((dir.path + "/log.lammps").c_str());
        std::string line;
        while (std::getline(log, line))
            if (line.compare(0, 12, "OMMD_ENERGY ") == 0) {
                std::istringstream words(line.substr(12));
                int k;
                double energy;
                if (words >> k >> energy && k >= 0 && k < (int) jobs.size()) {
                    results[k].energy = energy;
                    found[k] = true;
                }
            }
    }
    for (int k = 0; k < (int) jobs.size(); k++) {
        if (!found[k])
            throw OpenMM::OpenMMException("LAMMPS' log has no energy for job " + std::to_string(k));
        std::ifstream dump((dir.path + "/dump" + std::to_string(k) + ".txt").c_str());
        std::string line;
        while (std::getline(dump, line))
            if (line.compare(0, 11, "ITEM: ATOMS") == 0)
                break;
        int n = jobs[k].configuration.positions.size();
        results[k].forces.assign(n, Vec3());
        results[k].atomEnergies.assign(n, 0.0);
        for (int i = 0; i < n; i++) {
            int id;
            double fx, fy, fz, e;
            if (!(dump >> id >> fx >> fy >> fz >> e) || id < 1 || id > n)
                throw OpenMM::OpenMMException("cannot read LAMMPS' dump file of job " + std::to_string(k));
            results[k].forces[id - 1] = Vec3(fx, fy, fz);
            results[k].atomEnergies[id - 1] = e;
        }
    }
    return results;
}

/** The same configuration through EAMPotential and OpenMM on a platform, in eV and Angstrom. */
inline Result runOpenMM(const std::string& platformName, const Configuration& c, const DensityPlugin::EAMPotential& potential,
                        const std::vector<std::string>& typeElements, bool lammpsInterpolation = true) {
    using namespace OpenMM;
    std::vector<std::string> elementOfAtom;
    for (int t : c.types)
        elementOfAtom.push_back(typeElements[t]);
    System system;
    for (const std::string& e : elementOfAtom)
        system.addParticle(potential.getMass(potential.getElementIndex(e)));
    const double nm = DensityPlugin::EAMPotential::AngstromPerNm;
    if (c.periodic)
        system.setDefaultPeriodicBoxVectors(Vec3(c.box[0] / nm, 0, 0), Vec3(0, c.box[1] / nm, 0), Vec3(0, 0, c.box[2] / nm));
    DensityPlugin::CustomDensityForce* force = potential.createForce(
        elementOfAtom, lammpsInterpolation,
        c.periodic ? DensityPlugin::CustomDensityForce::CutoffPeriodic : DensityPlugin::CustomDensityForce::CutoffNonPeriodic);
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platformName));
    std::vector<Vec3> positions;
    for (const Vec3& p : c.positions)
        positions.push_back(p / nm);
    context.setPositions(positions);
    State state = context.getState(State::Energy | State::Forces);
    long long outOfRange = force->getNumTableEvaluationsOutOfRange(context);
    const double kj = DensityPlugin::EAMPotential::KJPerEV;
    Result result;
    result.energy = state.getPotentialEnergy() / kj;
    for (const Vec3& f : state.getForces())
        result.forces.push_back(f / (kj * nm));
    for (double e : force->getParticleEnergies(context))
        result.atomEnergies.push_back(e / kj);
    result.densities = force->getDensities(context);
    result.outOfRange = outOfRange;
    return result;
}

/** Largest differences between two results. */
struct Differences {
    double energyRelative = 0, force = 0, atomEnergy = 0, largestForce = 0;
};

inline Differences compare(const Result& a, const Result& b) {
    Differences d;
    d.energyRelative = std::fabs(a.energy - b.energy) / std::max(std::fabs(a.energy), std::fabs(b.energy));
    for (int i = 0; i < (int) a.forces.size(); i++)
        for (int k = 0; k < 3; k++) {
            d.force = std::max(d.force, std::fabs(a.forces[i][k] - b.forces[i][k]));
            d.largestForce = std::max(d.largestForce, std::fabs(a.forces[i][k]));
        }
    for (int i = 0; i < (int) a.atomEnergies.size(); i++)
        d.atomEnergy = std::max(d.atomEnergy, std::fabs(a.atomEnergies[i] - b.atomEnergies[i]));
    return d;
}

/** Compare, print and assert LAMMPS parity to the platform's tolerances (DensityTestTolerances.h:
 * Reference and CPU energy 1e-10 relative, forces and per-atom energies 1e-8 eV/Angstrom, eV). */
inline Differences assertParity(const std::string& platformName, const std::string& what, const Result& lammps,
                                const Result& openmm) {
    const DensityTest::Tolerances tol = DensityTest::tolerances(platformName);
    if (lammps.forces.size() != openmm.forces.size())
        throw OpenMM::OpenMMException(what + ": different numbers of atoms");
    Differences d = compare(lammps, openmm);
    std::cout << what << ": N=" << lammps.forces.size() << "  E_lammps=" << format17(lammps.energy)
              << " eV  E_openmm=" << format17(openmm.energy) << " eV  |dE|/|E|=" << d.energyRelative
              << "  max|dF|=" << d.force << " eV/A (largest |F| " << d.largestForce << ")  max|dE_i|=" << d.atomEnergy
              << " eV" << std::endl;
    if (!(d.energyRelative <= tol.lammpsEnergy))
        throw OpenMM::OpenMMException(what + ": total energy differs from LAMMPS' by " + format17(d.energyRelative) +
                                      " relative (tolerance " + format17(tol.lammpsEnergy) + ")");
    if (!(d.force <= tol.lammpsForce))
        throw OpenMM::OpenMMException(what + ": a force component differs from LAMMPS' by " + format17(d.force) +
                                      " eV/Angstrom (tolerance " + format17(tol.lammpsForce) + ")");
    if (!(d.atomEnergy <= tol.lammpsForce))
        throw OpenMM::OpenMMException(what + ": a per-atom energy differs from LAMMPS' by " + format17(d.atomEnergy) +
                                      " eV (tolerance " + format17(tol.lammpsForce) + ")");
    // The comparison must be able to fail: forces of a perturbed crystal are far from zero.
    if (!(d.largestForce > 0.1))
        throw OpenMM::OpenMMException(what + ": the configuration has no appreciable forces; the test would not see errors");
    return d;
}

} // namespace EAMTest

#endif
