/* Long NVE runs (label "slow"): energy drift per atom per ns, with its bound, for
 *  - Cu_u3 EAM, 4000 atoms (FCC, 10^3 cells) at 300 K, 10 ps of velocity Verlet at 1 fs, CPU;
 *  - a 2D Lucy drop (SPH, 817 particles), 20000 steps, CPU;
 * the drift is the slope of a least-squares line through the total energy sampled every 100
 * steps; the bound is stated in each check (a few times what was measured when the test was
 * written, far below what a force inconsistent with the energy or a table error gives). */

#include "TestCpuUtilities.h"
#include "EAMPotential.h"
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const char* CU_POTENTIAL = "/usr/share/lammps/potentials/Cu_u3.eam";

// The CPU kernel is the one long runs use (the Reference kernel would take hours here).
string platformName() {
    return "CPU";
}

// Slope (energy per ps) of the least-squares line through (t, e), and the largest deviation.
double slope(const vector<double>& t, const vector<double>& e, double& spread) {
    double n = t.size(), st = 0, se = 0, stt = 0, ste = 0;
    for (size_t i = 0; i < t.size(); i++) {
        st += t[i];
        se += e[i];
        stt += t[i] * t[i];
        ste += t[i] * e[i];
    }
    double b = (n * ste - st * se) / (n * stt - st * st), a = (se - b * st) / n;
    spread = 0;
    for (size_t i = 0; i < t.size(); i++)
        spread = max(spread, fabs(e[i] - a - b * t[i]));
    return b;
}

// Run steps (sampling every 100) and return the drift in kJ/mol per atom per ns.
double drift(Run& run, int steps, int atoms, double dt, const string& what) {
    vector<double> t, e;
    auto begin = chrono::steady_clock::now();
    for (int s = 0; s <= steps; s += 100) {
        State state = run.context->getState(State::Energy);
        double total = state.getPotentialEnergy() + state.getKineticEnergy();
        checkFinite(total, what + ": total energy");
        t.push_back(s * dt);
        e.push_back(total);
        if (s < steps)
            run.integrator->step(100);
    }
    double seconds = chrono::duration<double>(chrono::steady_clock::now() - begin).count();
    double spread;
    double perPs = slope(t, e, spread);
    double perAtomPerNs = perPs * 1000.0 / atoms;
    cout << what << ": " << steps << " steps (" << steps * dt << " ps) in " << seconds << " s; drift " << number(perAtomPerNs)
         << " kJ/mol per atom per ns; fluctuation about the line " << number(spread / atoms) << " kJ/mol per atom" << endl;
    return perAtomPerNs;
}

void testCopper() {
    if (!ifstream(CU_POTENTIAL).good()) {
        cout << "Cu_u3 soak skipped: " << CU_POTENTIAL << " is missing" << endl;
        return;
    }
    EAMPotential cu(CU_POTENTIAL);
    const int cells = 10;
    const double a = 0.3615, dt = 0.001;
    const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
    vector<Vec3> positions;
    for (int i = 0; i < cells; i++)
        for (int j = 0; j < cells; j++)
            for (int k = 0; k < cells; k++)
                for (const Vec3& b : basis)
                    positions.push_back((Vec3(i, j, k) + b) * a);
    Vec3 box[3] = {Vec3(cells * a, 0, 0), Vec3(0, cells * a, 0), Vec3(0, 0, cells * a)};
    const size_t n = positions.size();
    unique_ptr<Run> run = makeRun([&]() { return cu.createForce(vector<string>(n, "Cu"), true); }, positions, box, platformName(),
                                  {}, 63.546, dt);
    run->context->setVelocitiesToTemperature(600, 3);  // equipartition brings it to about 300 K
    run->integrator->step(1000);
    double d = drift(*run, 10000, n, dt, "Cu_u3 4000 atoms, 300 K, NVE at 1 fs");
    const double bound = 0.05;  // measured 0.0048 kJ/mol per atom per ns (fluctuation 5e-5 kJ/mol)
    if (!(fabs(d) < bound))
        fail("Cu_u3 NVE drift " + number(d) + " kJ/mol per atom per ns, bound " + number(bound));
}

void testDrop() {
    Random random(4);
    vector<Vec3> positions = hexagonalPatch(16, random, 0.05);
    const size_t n = positions.size();
    const double dt = 0.002;
    auto make = [n]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("m*5*(rho-0.8)^2/rho");
        force->setDensityFunction("lucy2d(r,2.2)");
        force->setPairFunction("0.05*lucy2d(r,1.2)");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(2.2);
        for (size_t i = 0; i < n; i++)
            force->addParticle(0, 1.0);
        return force;
    };
    unique_ptr<Run> run = makeRun(make, positions, NULL, platformName(), {}, 1.0, dt);
    vector<Vec3> v(n);
    for (Vec3& x : v)
        x = Vec3(random.gaussian(), random.gaussian(), 0) * 0.3;
    run->context->setVelocities(v);
    run->integrator->step(1000);
    double d = drift(*run, 20000, n, dt, "2D Lucy drop, " + to_string(n) + " particles, NVE");
    const double bound = 2e-6;  // measured -1.9e-7 (fluctuation about the line 3e-8)
    if (!(fabs(d) < bound))
        fail("2D drop NVE drift " + number(d) + " energy units per particle per ns, bound " + number(bound));
}

} // namespace

void runTests() {
    testCopper();
    testDrop();
}

DENSITY_TEST_MAIN(runTests)
