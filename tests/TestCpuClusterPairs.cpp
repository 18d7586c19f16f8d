/* The CPU kernel's cluster-pair structure (platforms/cpu/src/CpuClusterPairs.h), forced on with
 * OPENMM_DENSITY_CPU_CLUSTERS=1, on every instruction set this processor runs:
 *  - against the Reference kernel (energy, densities to 1e-8, forces to 1e-8 of the largest,
 *    virials, which mix the cluster pass 1 with the half list's pass 2) and against the half-list
 *    passes of the same kernel (the same pairs from the same tables: energies to 1e-12);
 *  - an FCC crystal (one type, periodic) moved in small steps (the list reused: the fused
 *    evaluation copies positions into the clusters) and large ones (rebuilt: new clusters);
 *  - two types with different weights in a periodic box that then changes size;
 *  - a non-periodic 2D drop whose pair function has a kink (intervals evaluated exactly: the
 *    cluster loops hand their near pairs to the exact fallback), and clusters that are partly
 *    padding (N not a multiple of the cluster width, several threads).
 * The diagnostics must say that the clusters ran (pairStructure=clusters), and the lane counts
 * must be consistent (listed lanes = the half list's pairs). */

#include "TestCpuUtilities.h"
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

CustomDensityForce* metalForce(CustomDensityForce::NonbondedMethod method) {
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("-sqrt(rho+0.1)");
    force->setDensityFunction("(0.5-r)^2*exp(-r)");
    force->setPairFunction("2*(0.5-r)^3/r");
    force->setNonbondedMethod(method);
    force->setCutoffDistance(0.5);
    return force;
}

struct Case {
    string name;
    function<CustomDensityForce*()> make;
    vector<Vec3> positions;
    vector<Vec3> box;  // empty: not periodic
    map<string, string> properties;
};

Results resultsOf(Run& run) {
    return results(run, true);
}

// The CPU kernel with clusters (this ISA) against Reference and against the half list.
void compareAt(Run& clusters, Run& halfList, Run& reference, const vector<Vec3>& positions, const Vec3* box, const string& what) {
    for (Run* run : {&clusters, &halfList, &reference}) {
        if (box != NULL)
            run->context->setPeriodicBoxVectors(box[0], box[1], box[2]);
        run->context->setPositions(positions);
    }
    // Energy and forces first (the fused evaluation), then the rest.
    State state = clusters.context->getState(State::Energy | State::Forces);
    State halfState = halfList.context->getState(State::Energy | State::Forces);
    Results ref = resultsOf(reference);
    checkRelative(state.getPotentialEnergy(), ref.energy, 1e-8, what + ": energy against Reference");
    checkForces(state.getForces(), ref.forces, 1e-8, what + ": forces against Reference");
    checkRelative(state.getPotentialEnergy(), halfState.getPotentialEnergy(), 1e-12, what + ": energy against the half list");
    checkForces(state.getForces(), halfState.getForces(), 1e-11, what + ": forces against the half list");
    compareResults(resultsOf(clusters), ref, 1e-8, 1e-8, what);
    map<string, string> info = kernelInfo(clusters);
    if (info["pairStructure"] != "clusters")
        fail(what + ": the cluster pairs did not run (pairStructure=" + info["pairStructure"] + ")");
    if (kernelInfo(halfList)["pairStructure"] != "halfList")
        fail(what + ": OPENMM_DENSITY_CPU_CLUSTERS=0 did not select the half list");
    double entries = infoNumber(info, "listEntries") - infoNumber(info, "listPadding");
    if (infoNumber(info, "clusterLanesListed") != entries)
        fail(what + ": the cluster masks hold " + info["clusterLanesListed"] + " pairs, the half list " + number(entries));
    if (!(infoNumber(info, "clusterLanesWithinCutoff") <= entries && infoNumber(info, "clusterLanesWithinCutoff") > 0))
        fail(what + ": implausible count of lanes within the cutoff: " + info["clusterLanesWithinCutoff"]);
}

struct Trio {
    unique_ptr<Run> clusters, halfList, reference;
};

Trio makeTrio(const Case& c, const string& isa) {
    const Vec3* box = (c.box.empty() ? NULL : c.box.data());
    Trio trio;
    {
        ScopedEnvironment on("OPENMM_DENSITY_CPU_CLUSTERS", "1");
        ScopedEnvironment choose("OPENMM_DENSITY_CPU_ISA", isa);
        trio.clusters = makeRun(c.make, c.positions, box, "CPU", c.properties);
    }
    {
        ScopedEnvironment off("OPENMM_DENSITY_CPU_CLUSTERS", "0");
        ScopedEnvironment choose("OPENMM_DENSITY_CPU_ISA", isa);
        trio.halfList = makeRun(c.make, c.positions, box, "CPU", c.properties);
    }
    trio.reference = makeRun(c.make, c.positions, box, "Reference");
    return trio;
}

void testCrystalUnderMotion(const string& isa) {
    // FCC, a = 0.36 nm, 4 x 4 x 4 cells (256 atoms), cutoff 0.5 nm: some 40 neighbours each.
    const double a = 0.36;
    const int cells = 4;
    Case c;
    c.name = "FCC crystal";
    const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
    for (int i = 0; i < cells; i++)
        for (int j = 0; j < cells; j++)
            for (int k = 0; k < cells; k++)
                for (const Vec3& b : basis)
                    c.positions.push_back((Vec3(i, j, k) + b) * a);
    c.box = {Vec3(cells * a, 0, 0), Vec3(0, cells * a, 0), Vec3(0, 0, cells * a)};
    const int n = c.positions.size();
    c.make = [n]() {
        CustomDensityForce* force = metalForce(CustomDensityForce::CutoffPeriodic);
        for (int i = 0; i < n; i++)
            force->addParticle(0, 1.0);
        return force;
    };
    Trio trio = makeTrio(c, isa);
    Random random(17);
    vector<Vec3> positions = c.positions;
    int buildsBefore = 0;
    for (int round = 0; round < 4; round++) {
        // Rounds 1, 3: small moves (the list is kept); 0, 2: large ones (rebuilt).
        const double step = (round % 2 == 1 ? 0.004 : 0.08);
        for (Vec3& p : positions)
            p += Vec3(random.uniform() - 0.5, random.uniform() - 0.5, random.uniform() - 0.5) * step;
        compareAt(*trio.clusters, *trio.halfList, *trio.reference, positions, c.box.data(),
                  c.name + " (" + isa + ") round " + to_string(round));
        int builds = (int) infoNumber(kernelInfo(*trio.clusters), "listBuilds");
        if (round > 0 && round % 2 == 0 && builds <= buildsBefore)
            fail(c.name + " (" + isa + "): a large move did not rebuild the list");
        buildsBefore = builds;
    }
    cout << c.name << " (" << isa << "): " << buildsBefore << " list builds; clusters agree" << endl;
}

void testTwoTypesBoxChange(const string& isa) {
    Case c;
    c.name = "two types";
    Random random(5);
    const double side = 1.3;
    for (int i = 0; i < 400; i++)
        c.positions.push_back(Vec3(random.uniform(), random.uniform(), random.uniform()) * side);
    c.box = {Vec3(side, 0, 0), Vec3(0, side, 0), Vec3(0, 0, side)};
    const int n = c.positions.size();
    c.make = [n]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("-sqrt(rho+0.1)", 0);
        force->setEmbeddingFunction("-1.3*sqrt(rho+0.1)", 1);
        force->setDensityFunction("(0.5-r)^2*exp(-r)", 0, 0);
        force->setDensityFunction("1.5*(0.5-r)^2*exp(-r)", 0, 1);  // (b's contribution at a: not symmetric)
        force->setDensityFunction("1.25*(0.5-r)^2*exp(-2*r)", 1, 0);
        force->setDensityFunction("2*(0.5-r)^2", 1, 1);
        force->setPairFunction("(0.5-r)^3", 0, 0);
        force->setPairFunction("2*(0.5-r)^3", 0, 1);
        force->setPairFunction("3*(0.5-r)^3/r", 1, 1);
        force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        force->setCutoffDistance(0.5);
        for (int i = 0; i < n; i++)
            force->addParticle(i % 3 == 0 ? 1 : 0, i % 3 == 0 ? 2.0 : 1.0);
        return force;
    };
    Trio trio = makeTrio(c, isa);
    compareAt(*trio.clusters, *trio.halfList, *trio.reference, c.positions, c.box.data(), c.name + " (" + isa + ")");
    // The box grows by 3% (positions scaled with it): the list is rebuilt.
    vector<Vec3> scaled = c.positions, box = c.box;
    for (Vec3& p : scaled)
        p *= 1.03;
    for (Vec3& v : box)
        v *= 1.03;
    compareAt(*trio.clusters, *trio.halfList, *trio.reference, scaled, box.data(), c.name + " (" + isa + ") larger box");
    cout << c.name << " (" << isa << "): clusters agree before and after the box change" << endl;
}

void testDropWithKink(const string& isa) {
    // A 2D drop of 601 particles (not a multiple of 4 or 8) on two threads, phi with a kink at
    // r = 0.3 (those intervals are evaluated exactly) and a close pair below the table start.
    Case c;
    c.name = "2D drop with a kink";
    Random random(11);
    while (c.positions.size() < 600) {
        Vec3 p(random.uniform() * 2 - 1, random.uniform() * 2 - 1, 0);
        if (p.dot(p) < 1)
            c.positions.push_back(p * 1.2);
    }
    c.positions.push_back(c.positions[0] + Vec3(1e-5, 0, 0));
    const int n = c.positions.size();
    c.make = [n]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("0.5*(rho-1)^2");
        force->setDensityFunction("lucy2d(r,0.25)");
        force->setPairFunction("0.1*abs(r-0.15)*lucy2d(r,0.25)");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(0.25);
        for (int i = 0; i < n; i++)
            force->addParticle(0, 0.01);
        return force;
    };
    c.properties = {{"Threads", "2"}};
    ScopedEnvironment everyThread("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD", "0");
    Trio trio = makeTrio(c, isa);
    compareAt(*trio.clusters, *trio.halfList, *trio.reference, c.positions, NULL, c.name + " (" + isa + ")");
    map<string, string> info = kernelInfo(*trio.clusters);
    if (infoNumber(info, "exactPairs") <= 0)
        fail(c.name + " (" + isa + "): no pair went to the exact evaluation");
    if (infoNumber(info, "threads") != 2)
        fail(c.name + " (" + isa + "): expected two threads, ran " + info["threads"]);
    cout << c.name << " (" << isa << "): " << info["exactPairs"] << " exact pairs, " << info["clusterLanesWithinCutoff"] << " of "
         << info["clusterLanes"] << " lanes within the cutoff (width " << info["clusterWidth"] << ")" << endl;
}

} // namespace

int main() {
    try {
        DensityTest::loadDensityPlugins();
        for (const string& isa : supportedInstructionSets()) {
            testCrystalUnderMotion(isa);
            testTwoTypesBoxChange(isa);
            testDropWithKink(isa);
        }
    }
    catch (const exception& e) {
        cout << "FAIL: " << e.what() << endl;
        return 1;
    }
    cout << "Done" << endl;
    return 0;
}
