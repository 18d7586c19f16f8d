/* How the CPU kernel evaluates f and phi, and that every way agrees with the Reference kernel:
 *  - each instruction set of the pair loops (generic, AVX2, AVX-512 where the processor has
 *    them) and the exact (untabulated) mode, on one- and two-type models;
 *  - a Discrete1DFunction of r (steps: no table meets the bound, or only with flagged intervals);
 *  - a pair function singular at r = 0 (tabulated as r phi, or from rlo > 0, or with its first
 *    intervals flagged for exact evaluation) with a pair very close, for one type and for two;
 *  - a function with a kink (C1 only) and a pair right at the kink (a flagged interval);
 *  - a global parameter used by f: changing it rebuilds the tables; one used only by F does not;
 *  - EAM tables (Cu_u3, LAMMPS' splines and OpenMM's) on grids through their knots, with no
 *    out-of-range table evaluation;
 *  - dense systems whose neighbour lists are longer than one block of the AVX-512 loops;
 *  - 200 types with the same functions: one shared block of coefficients, bounded memory;
 *  - energies within 1e-8 (relative) of the Reference kernel for the 2D Lucy drop (h = 5) and
 *    FCC copper; the drop's short-ranged pair function tabulated to the end of its range. */

#include "TestCpuUtilities.h"
#include "EAMPotential.h"
#include "openmm/TabulatedFunction.h"
#include <fstream>
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const char* CU_POTENTIAL = "/usr/share/lammps/potentials/Cu_u3.eam";

CustomDensityForce* oneTypeForce(int n, const string& pair) {
    CustomDensityForce* force = new CustomDensityForce();
    force->addGlobalParameter("a", 0.7);
    force->addGlobalParameter("hh", 1.3);
    force->setEmbeddingFunction("a*(rho-1.5)^2");
    force->setDensityFunction("lucy3d(r,hh)");
    force->setPairFunction(pair);
    force->addEnergyParameterDerivative("hh");
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    force->setCutoffDistance(1.3);
    for (int i = 0; i < n; i++)
        force->addParticle(0, 1.0);
    return force;
}

CustomDensityForce* twoTypeForce(const vector<int>& type, const vector<double>& m) {
    CustomDensityForce* force = new CustomDensityForce();
    TwoTypeModel().configure(*force, true);
    force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
    for (size_t i = 0; i < type.size(); i++)
        force->addParticle(type[i], m[i]);
    return force;
}

/** CPU against Reference for one force; returns the CPU kernel's diagnostics. */
map<string, string> compareWithReference(function<CustomDensityForce*()> make, const vector<Vec3>& positions, const Vec3* box,
                                         const string& what, double energyTol = -1, double forceTol = -1,
                                         function<void(Run&)> inspect = nullptr) {
    Tolerances tol = tolerances("CPU");
    unique_ptr<Run> reference = makeRun(make, positions, box, "Reference");
    unique_ptr<Run> cpu = makeRun(make, positions, box, "CPU");
    Results expected = results(*reference), got = results(*cpu);
    map<string, string> info = kernelInfo(*cpu);
    compareResults(got, expected, energyTol > 0 ? energyTol : tol.energy, forceTol > 0 ? forceTol : tol.force, what);
    if (inspect)
        inspect(*cpu);
    cout << what << ": energy " << number(got.energy) << " (Reference " << number(expected.energy) << ", relative difference "
         << number(fabs(got.energy - expected.energy) / fabs(expected.energy)) << "); isa " << info["isa"] << ", "
         << info["tables"] << endl;
    return info;
}

void testCodePaths() {
    Random random(5);
    Vec3 box[3] = {Vec3(4.2, 0, 0), Vec3(0.9, 4.0, 0), Vec3(-1.2, 0.7, 3.9)};
    vector<Vec3> positions = randomPoints(random, 330, box, 0, 0.27);
    vector<int> type;
    vector<double> m;
    randomTypesAndWeights(random, positions.size(), type, m);
    for (const string& isa : supportedInstructionSets())
        for (const string& tabulate : {"1", "0"}) {
            ScopedEnvironment setIsa("OPENMM_DENSITY_CPU_ISA", isa), setTables("OPENMM_DENSITY_CPU_TABLES", tabulate);
            string mode = (tabulate == "1" ? "tables" : "exact");
            map<string, string> info = compareWithReference([&]() { return oneTypeForce(positions.size(), "0.3*wendland3d(r,1.2)"); },
                                                            positions, box, "one type, " + isa + ", " + mode);
            if (info["isa"] != isa)
                fail("OPENMM_DENSITY_CPU_ISA=" + isa + " selected " + info["isa"]);
            if (info["tabulated"] != tabulate)
                fail("one type, " + mode + ": tabulated = " + info["tabulated"]);
            info = compareWithReference([&]() { return twoTypeForce(type, m); }, positions, box, "two types, " + isa + ", " + mode);
            if (info["tabulated"] != tabulate)
                fail("two types, " + mode + ": tabulated = " + info["tabulated"]);
        }
}

void testDiscreteFunction() {
    // A density with 40 steps over the cutoff: only exact evaluation is faithful to it.
    Random random(6);
    Vec3 box[3] = {Vec3(4.0, 0, 0), Vec3(0, 4.0, 0), Vec3(0, 0, 4.0)};
    vector<Vec3> positions = randomPoints(random, 250, box, 0, 0.25);
    auto make = [&]() {
        CustomDensityForce* force = oneTypeForce(positions.size(), "0.2*lucy3d(r,1.3)");
        vector<double> steps;
        for (int k = 0; k < 40; k++)
            steps.push_back(1.0 + 0.3 * sin(0.7 * k));
        force->addTabulatedFunction("stairs", new Discrete1DFunction(steps));
        force->setDensityFunction("stairs(floor(r*40/1.3))*lucy3d(r,hh)");
        return force;
    };
    map<string, string> info = compareWithReference(make, positions, box, "Discrete1DFunction of r", 1e-12, 1e-10);
    if (info["tabulated"] == "1" && infoNumber(info, "exactIntervals") < 39)
        fail("a 40-step density was tabulated with only " + info["exactIntervals"] + " exact intervals");
}

void testSingularPair() {
    // phi = 0.05/r: no table from r = 0; one pair placed closer than the table's start.
    Random random(7);
    Vec3 box[3] = {Vec3(4.0, 0, 0), Vec3(0, 4.0, 0), Vec3(0, 0, 4.0)};
    vector<Vec3> positions = randomPoints(random, 250, box, 0, 0.25);
    positions[1] = positions[0] + Vec3(0.004, -0.003, 0.002);
    auto make = [&]() { return oneTypeForce(positions.size(), "0.05*(1-r/1.3)^3/r"); };
    map<string, string> info = compareWithReference(make, positions, box, "pair function singular at r = 0");
    // The table must not use phi itself near r = 0: it starts beyond the close pair, flags the
    // intervals up to it for exact evaluation, or holds r phi (smooth) instead.
    double rlo = infoNumber(info, "rlo"), dr = (1.3 - rlo) / infoNumber(info, "intervals");
    bool timesR = info["tables"].find("phi as r phi") != string::npos;
    if (info["tabulated"] != "1" || !(timesR || rlo > 0.0054 || rlo + dr * infoNumber(info, "exactIntervals") > 0.0054))
        fail("phi = 0.05/r: the close pair (r = 0.0054) would be read from a table of phi, got " + info["tables"]);

    // The same with two types (asymmetric densities, weights, a singular phi for one type
    // pair), the close pair between the types, on every instruction set: the several-type
    // loops' exact evaluation of near pairs.
    vector<int> type;
    vector<double> m;
    randomTypesAndWeights(random, positions.size(), type, m);
    type[0] = 0;
    type[1] = 1;
    auto makeTwo = [&]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("0.7*(rho-1.2)^2", 0);
        force->setEmbeddingFunction("0.4*rho^2-0.3*rho", 1);
        force->setDensityFunction("lucy3d(r,1.3)", 0, 0);
        force->setDensityFunction("0.5*lucy3d(r,1.1)", 0, 1);
        force->setDensityFunction("1.5*wendland3d(r,1.2)", 1, 0);
        force->setDensityFunction("lucy3d(r,1.0)", 1, 1);
        force->setPairFunction("0.05*(1-r/1.3)^3/r", 0, 1);
        force->setPairFunction("0.2*wendland3d(r,0.9)", 0, 0);
        force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        force->setCutoffDistance(1.3);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(type[i], m[i]);
        return force;
    };
    for (const string& isa : supportedInstructionSets()) {
        ScopedEnvironment setIsa("OPENMM_DENSITY_CPU_ISA", isa);
        compareWithReference(makeTwo, positions, box, "two types, pair function singular at r = 0, " + isa);
    }
}

void testKink() {
    // phi with a kink at r = 0.7 (C1), pairs at the kink (in the flagged interval) and near it.
    Random random(8);
    Vec3 box[3] = {Vec3(4.0, 0, 0), Vec3(0, 4.0, 0), Vec3(0, 0, 4.0)};
    vector<Vec3> positions = randomPoints(random, 250, box, 0, 0.3);
    positions[1] = positions[0] + Vec3(0.7 - 1e-7, 0, 0);
    positions[3] = positions[2] + Vec3(0, 0.7 + 3e-5, 0);
    auto make = [&]() { return oneTypeForce(positions.size(), "0.4*step(0.7-r)*(0.7-r)^2 + 0.1*wendland3d(r,1.3)"); };
    map<string, string> info = compareWithReference(make, positions, box, "pair function with a kink at 0.7");
    if (info["tabulated"] != "1" || infoNumber(info, "exactIntervals") < 1)
        fail("kink: expected a table with the interval of the kink evaluated exactly, got " + info["tables"]);
}

void testParameterChanges() {
    Random random(9);
    Vec3 box[3] = {Vec3(4.0, 0, 0), Vec3(0, 4.0, 0), Vec3(0, 0, 4.0)};
    vector<Vec3> positions = randomPoints(random, 250, box, 0, 0.25);
    auto make = [&]() { return oneTypeForce(positions.size(), "0.3*wendland3d(r,1.2)"); };
    unique_ptr<Run> reference = makeRun(make, positions, box, "Reference");
    unique_ptr<Run> cpu = makeRun(make, positions, box, "CPU");
    Tolerances tol = tolerances("CPU");
    compareResults(results(*cpu), results(*reference), tol.energy, tol.force, "parameters: defaults");
    int builds = (int) infoNumber(kernelInfo(*cpu), "tableBuilds");
    for (Run* run : {reference.get(), cpu.get()})
        run->context->setParameter("hh", 1.1);
    compareResults(results(*cpu), results(*reference), tol.energy, tol.force, "parameters: hh = 1.1 (used by f)");
    int afterF = (int) infoNumber(kernelInfo(*cpu), "tableBuilds");
    if (afterF != builds + 1)
        fail("changing hh (used by f) made " + to_string(afterF - builds) + " table builds, expected 1");
    for (Run* run : {reference.get(), cpu.get()})
        run->context->setParameter("a", 2.5);
    compareResults(results(*cpu), results(*reference), tol.energy, tol.force, "parameters: a = 2.5 (used by F only)");
    int afterA = (int) infoNumber(kernelInfo(*cpu), "tableBuilds");
    if (afterA != afterF)
        fail("changing a (used by F only) rebuilt the tables");
    cout << "parameters: a change of hh (in f) rebuilt the tables, one of a (in F) did not; results match the Reference kernel" << endl;
}

bool haveCopper() {
    return std::ifstream(CU_POTENTIAL).good();
}

vector<Vec3> fcc(int cells, double a, Random& random, double jitter) {
    vector<Vec3> positions;
    const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    for (int i = 0; i < cells; i++)
        for (int j = 0; j < cells; j++)
            for (int k = 0; k < cells; k++)
                for (const auto& b : basis)
                    positions.push_back(Vec3((i + b[0]) * a + jitter * random.gaussian(), (j + b[1]) * a + jitter * random.gaussian(),
                                             (k + b[2]) * a + jitter * random.gaussian()));
    return positions;
}

void testCopper() {
    if (!haveCopper()) {
        cout << "copper: " << CU_POTENTIAL << " not found (Debian package lammps-data); skipped" << endl;
        return;
    }
    EAMPotential cu(CU_POTENTIAL);
    Random random(10);
    double a = 0.3615;
    int cells = 6;
    vector<Vec3> positions = fcc(cells, a, random, 0.01);
    Vec3 box[3] = {Vec3(cells * a, 0, 0), Vec3(0, cells * a, 0), Vec3(0, 0, cells * a)};
    vector<string> elements(positions.size(), "Cu");
    for (bool lammps : {true, false}) {
        string what = string("Cu_u3 FCC, ") + (lammps ? "LAMMPS splines" : "OpenMM splines");
        auto make = [&]() { return cu.createForce(elements, lammps); };
        long long outOfRange = 0;
        map<string, string> info = compareWithReference(make, positions, box, what, -1, -1,
                                                        [&](Run& run) { outOfRange = run.force->getNumTableEvaluationsOutOfRange(*run.context); });
        // The tables' knots are every 0.01 Angstrom = 0.001 nm of r (the expressions call them at 10 r).
        int intervals = (int) infoNumber(info, "intervals");
        double rlo = infoNumber(info, "rlo"), spacing = (cu.getCutoff() - rlo) / intervals;
        double split = 0.001 / spacing;
        if (info["tabulated"] != "1" || fabs(split - std::round(split)) > 1e-6)
            fail(what + ": expected a table through the knots (spacing 0.001 nm / integer), got spacing " + number(spacing));
        if (outOfRange != 0)
            fail(what + ": " + to_string(outOfRange) + " table evaluations outside LAMMPS' tables");
    }
}

void testLongSegments() {
    // A dense system: each particle lists ~100 neighbours, more than one block (64 pairs) of the
    // AVX-512 loops' two stages, so that blocks after the first are checked too.
    Random random(17);
    Vec3 box[3] = {Vec3(4.2, 0, 0), Vec3(0, 4.2, 0), Vec3(0, 0, 4.2)};
    vector<Vec3> positions = randomPoints(random, 1200, box, 0, 0.2);
    vector<int> type;
    vector<double> m;
    randomTypesAndWeights(random, positions.size(), type, m);
    for (const string& isa : supportedInstructionSets()) {
        ScopedEnvironment setIsa("OPENMM_DENSITY_CPU_ISA", isa);
        map<string, string> info = compareWithReference([&]() { return oneTypeForce(positions.size(), "0.3*wendland3d(r,1.2)"); },
                                                        positions, box, "long segments, one type, " + isa);
        if (stoi(info["longestSegment"]) <= 2 * 64)
            fail("long segments: the longest segment has only " + info["longestSegment"] + " entries");
        compareWithReference([&]() { return twoTypeForce(type, m); }, positions, box, "long segments, two types, " + isa);
    }
}

void testManyTypes() {
    // 200 types (and 40 with a second pair function on some pairs) with the same functions:
    // type pairs with the same (f_ab, f_ba, phi_ab) share one block of coefficients, so the
    // tables take the memory of a handful of blocks, not of 200^2 (7 GB, std::bad_alloc, before).
    Random random(23);
    Vec3 box[3] = {Vec3(2.0, 0, 0), Vec3(0, 2.0, 0), Vec3(0, 0, 2.0)};
    vector<Vec3> positions = randomPoints(random, 400, box, 0, 0.1);
    for (int types : {200, 40}) {
        auto make = [&]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("-sqrt(rho+0.1)");
            force->setDensityFunction("exp(-3*r)*lucy3d(r,0.9)");
            force->setPairFunction("0.1*lucy3d(r,0.9)/(r+0.05)");
            if (types == 40)
                for (int a = 0; a < types; a += 7)
                    force->setPairFunction("0.2*lucy3d(r,0.9)", a, (a + 1) % types);
            force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
            force->setCutoffDistance(0.9);
            for (size_t i = 0; i < positions.size(); i++)
                force->addParticle(i % types, 1.0);
            return force;
        };
        map<string, string> info = compareWithReference(make, positions, box, to_string(types) + " types with shared functions", 1e-8, 1e-8);
        if (info["tabulated"] != "1")
            fail(to_string(types) + " types: should be tabulated: " + info["tables"]);
        // At most two blocks, (f, f, phi) and (f, f, 0.2 phi), of about 8000 intervals * 12 doubles
        // (0.8 MB each); the lists and the rest are small.
        if (stod(info["memoryBytes"]) > 16e6)
            fail(to_string(types) + " types: the kernel takes " + info["memoryBytes"] + " bytes");
    }
}

void testModelEnergies() {
    // The benchmark models: energies within 1e-8 of the Reference kernel (the contract).
    Random random(11);
    vector<Vec3> drop = hexagonalPatch(26, random, 0.05);  // 2107 particles, density 1
    auto makeDrop = [&]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("(rho-1)^2/2");
        force->setDensityFunction("lucy2d(r,5)");
        force->setPairFunction("lucy2d(r,1)");
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(5.0);
        for (size_t i = 0; i < drop.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    if (drop.size() != 2107)
        fail("the drop has " + to_string(drop.size()) + " particles");
    // Forces to 1e-8 of the largest: the tables hold each pair function to 1e-10 of its own
    // scale (|phi'| up to 2.8 here), and the net forces of this near-equilibrium drop are
    // an order of magnitude smaller than the pair terms they sum.
    map<string, string> info = compareWithReference(makeDrop, drop, NULL, "2D Lucy drop N = 2107, h = 5", 1e-8, 1e-8);
    // phi = lucy2d(r, 1) ends far inside the cutoff: its error scale is its own, so the intervals
    // where it goes smoothly to zero meet the bound; only the one holding r = 1 is exact.
    if (info["tabulated"] != "1" || stoi(info["exactIntervals"]) > 2)
        fail("2D Lucy drop: " + info["exactIntervals"] + " intervals evaluated exactly (at most 2 expected): " + info["tables"]);
    if (haveCopper()) {
        EAMPotential cu(CU_POTENTIAL);
        vector<Vec3> positions = fcc(10, 0.3615, random, 0.008);
        Vec3 box[3] = {Vec3(3.615, 0, 0), Vec3(0, 3.615, 0), Vec3(0, 0, 3.615)};
        vector<string> elements(positions.size(), "Cu");
        compareWithReference([&]() { return cu.createForce(elements, true); }, positions, box, "Cu_u3 FCC 4000 atoms", 1e-8);
    }
}

} // namespace

void runTests() {
    // This test chooses the kernel's code paths itself.
    unsetenv("OPENMM_DENSITY_CPU_TABLES");
    unsetenv("OPENMM_DENSITY_CPU_ISA");
    testCodePaths();
    testDiscreteFunction();
    testSingularPair();
    testKink();
    testParameterChanges();
    testCopper();
    testLongSegments();
    testManyTypes();
    testModelEnergies();
}

DENSITY_TEST_MAIN(runTests)
