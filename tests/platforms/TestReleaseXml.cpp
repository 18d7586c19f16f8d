/* XML written by an earlier release still loads and gives that release's energies.
 *
 * tests/data/release-main-75df554.* were written by main at commit 75df554 (before the
 * platform-neutral model): a System with an EAM-style force (LammpsSplineFunction tables, two
 * types, a mixed pair function) and an SPH-style force (lucy3d, monaghan3d, wendland3d and
 * quartic3d kernels, a global parameter h with an energy derivative, a Continuous1DFunction),
 * its State, and the energies (per force group) and dE/dh that release computed on the
 * Reference and CPU platforms.  Here they are read back, evaluated on each platform, and
 * compared with what that release found on the same platform (to 1e-12 relative), and the
 * force is serialized again and reloaded to give the same energies bit for bit. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include "openmm/serialization/XmlSerializer.h"
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static const string DATA = string(OPENMM_DENSITY_TEST_DATA_DIR) + "/release-main-75df554";

static map<string, double> readEnergies() {
    ifstream in(DATA + ".energies");
    if (!in)
        throw OpenMMException("cannot read " + DATA + ".energies");
    map<string, double> energies;
    string platform, what;
    double value;
    while (in >> platform >> what >> value)
        energies[platform + " " + what] = value;
    return energies;
}

static void check(double expected, double found, double tolerance, const string& what) {
    double difference = DensityTest::relativeDifference(expected, found);
    cout.precision(17);
    cout << "  " << what << ": " << found << " (release " << expected << ", relative difference " << difference << ")" << endl;
    if (!(difference <= tolerance))
        throw OpenMMException(what + " differs from the release's value by " + to_string(difference) + " relative");
}

static void evaluate(const System& system, const State& state, const string& platform, double energies[3]) {
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platform));
    Vec3 a, b, c;
    state.getPeriodicBoxVectors(a, b, c);
    context.setPeriodicBoxVectors(a, b, c);
    context.setPositions(state.getPositions());
    energies[0] = context.getState(State::Energy, false, 1 << 1).getPotentialEnergy();
    energies[1] = context.getState(State::Energy, false, 1 << 2).getPotentialEnergy();
    energies[2] = context.getState(State::ParameterDerivatives, false, 1 << 2).getEnergyParameterDerivatives().at("h");
}

static void runTests(const string& platform) {
    ifstream systemFile(DATA + ".system.xml"), stateFile(DATA + ".state.xml");
    if (!systemFile || !stateFile)
        throw OpenMMException("cannot read " + DATA + ".system.xml / .state.xml");
    unique_ptr<System> system(XmlSerializer::deserialize<System>(systemFile));
    unique_ptr<State> state(XmlSerializer::deserialize<State>(stateFile));
    map<string, double> release = readEnergies();
    // The same System written again by this build and read back.
    stringstream rewritten;
    XmlSerializer::serialize<System>(system.get(), "System", rewritten);
    unique_ptr<System> again(XmlSerializer::deserialize<System>(rewritten));
    cout << platform << ":" << endl;
    double found[3], reloaded[3];
    evaluate(*system, *state, platform, found);
    if (release.count(platform + " group1") > 0) {
        // The platform the release ran on: its numbers again, to round-off.
        check(release.at(platform + " group1"), found[0], 1e-12, "EAM-style force energy on " + platform);
        check(release.at(platform + " group2"), found[1], 1e-12, "SPH-style force energy on " + platform);
        check(release.at(platform + " dEdh"), found[2], 1e-11, "SPH-style force dE/dh on " + platform);
    }
    else {
        // A platform the release did not have: the release's Reference numbers, to this platform's tolerance.
        double tol = DensityTest::tolerances(platform).energy;
        check(release.at("Reference group1"), found[0], tol, "EAM-style force energy on " + platform);
        check(release.at("Reference group2"), found[1], tol, "SPH-style force energy on " + platform);
        check(release.at("Reference dEdh"), found[2], tol, "SPH-style force dE/dh on " + platform);
    }
    evaluate(*again, *state, platform, reloaded);
    for (int k = 0; k < 3; k++)
        if (reloaded[k] != found[k])
            throw OpenMMException("the System serialized again by this build gives a different result on " + platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
