/* Inputs chosen to break the CPU kernel's shortcuts (tables, padding, vector loops), on every
 * instruction set this processor runs, each against the Reference kernel and a hand sum:
 *  - coincident particles (r = 0 inside the cutoff): phi(0) and f(0) count;
 *  - a particle at 1e30 nm (non-periodic): the list's padding particle must not be its neighbour;
 *  - a step in f 1e-4 nm wide with a pair inside it: narrower than the tables' check points;
 *  - a steep pair function, r^-12 with a pair at 0.003 nm: the 1e-8 contract holds there too;
 *  - smooth features narrower than the check points, which only the tables' bound of the fourth
 *    derivative sees (each shown to fail with OPENMM_DENSITY_CPU_TABLE_BOUND=0): Gaussians
 *    1e-5 nm wide in f and in phi, a bump 1e-5 wide in F's table, a rounded cusp in f;
 *  - a kinked function whose switching argument is not linear in r: no table is used;
 *  - a derivative that is NaN where the value is finite: the clear non-finite error;
 *  - the same positions after other evaluations give the same forces, bitwise, whether the list
 *    is rebuilt there or a list built nearby is reused (cubic and triclinic boxes, no box; the
 *    cluster pairs, TestCpuClusterAdversarial, to round-off in the second case). */

#include "TestCpuUtilities.h"
#include <iostream>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

struct Outcome {
    double energy;
    vector<Vec3> forces;
    map<string, string> info;  // the CPU kernel's diagnostics
};

Outcome evaluateOn(const string& platform, function<CustomDensityForce*()> make, const vector<Vec3>& positions) {
    unique_ptr<Run> run = makeRun(make, positions, NULL, platform);
    State state = run->context->getState(State::Energy | State::Forces);
    return Outcome{state.getPotentialEnergy(), state.getForces(), platform == "CPU" ? kernelInfo(*run) : map<string, string>()};
}

// Reference and CPU (each instruction set) agree to tol, and Reference with the hand sum.
void checkAll(function<CustomDensityForce*()> make, const vector<Vec3>& positions, double expected, double tol, const string& what) {
    Outcome reference = evaluateOn("Reference", make, positions);
    checkRelative(reference.energy, expected, 1e-12, what + ": Reference against the hand sum");
    for (const string& isa : supportedInstructionSets()) {
        ScopedEnvironment choose("OPENMM_DENSITY_CPU_ISA", isa);
        Outcome cpu = evaluateOn("CPU", make, positions);
        map<string, string>& info = cpu.info;
        if (info["isa"] != isa)
            fail(what + ": asked for " + isa + ", ran " + info["isa"]);
        checkRelative(cpu.energy, reference.energy, tol, what + " (" + isa + "): energy");
        if (maxNorm(reference.forces) > 0)
            checkForces(cpu.forces, reference.forces, 1e-8, what + " (" + isa + "): forces");
        else if (maxNorm(cpu.forces) != 0)
            fail(what + " (" + isa + "): forces should be zero");
        cout << what << " (" << isa << "): energy " << number(cpu.energy) << ", Reference " << number(reference.energy) << "; "
             << info["tables"] << endl;
    }
}

CustomDensityForce* baseForce(const string& f, const string& phi, CustomDensityForce::NonbondedMethod method, double cutoff) {
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.5*rho+0.1*rho^2");
    force->setDensityFunction(f);
    force->setPairFunction(phi);
    force->setNonbondedMethod(method);
    force->setCutoffDistance(cutoff);
    force->setIncludeSelfDensity(false);
    return force;
}

double embedding(double rho) {
    return 0.5 * rho + 0.1 * rho * rho;
}

void testCoincident() {
    // Two particles at one point, plus a dense cluster with several coincident pairs (segments
    // longer than one vector of every instruction set).
    vector<Vec3> positions = {Vec3(0.2, 0.3, 0.1), Vec3(0.2, 0.3, 0.1)};
    auto make = [&]() {
        CustomDensityForce* force = baseForce("lucy2d(r,0.5)", "lucy2d(r,0.5)", CustomDensityForce::CutoffNonPeriodic, 0.5);
        for (size_t i = 0; i < 2; i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double w0 = kernelValue("lucy2d", 0.0, 0.5);
    checkAll(make, positions, 2 * embedding(w0) + w0, 1e-12, "two coincident particles");
    Random random(3);
    vector<Vec3> cluster;
    for (int i = 0; i < 40; i++) {
        Vec3 p(random.uniform() * 0.6, random.uniform() * 0.6, random.uniform() * 0.6);
        cluster.push_back(p);
        if (i % 3 == 0)
            cluster.push_back(p);
    }
    auto makeCluster = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,0.5)", "0.3*lucy3d(r,0.5)", CustomDensityForce::CutoffNonPeriodic, 0.5);
        for (size_t i = 0; i < cluster.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double e = 0;
    vector<double> rho(cluster.size(), 0.0);
    for (size_t i = 0; i < cluster.size(); i++)
        for (size_t j = i + 1; j < cluster.size(); j++) {
            Vec3 d = cluster[i] - cluster[j];
            double r = sqrt(d.dot(d));
            if (r < 0.5) {
                double w = kernelValue("lucy3d", r, 0.5);
                rho[i] += w;
                rho[j] += w;
                e += 0.3 * w;
            }
        }
    for (double x : rho)
        e += embedding(x);
    checkAll(makeCluster, cluster, e, 1e-10, "cluster with coincident pairs");
}

void testFarParticle() {
    // Two coincident particles at 1e30 nm (where a fixed padding particle would sit), a pair
    // near the origin.
    vector<Vec3> positions = {Vec3(1e30, 1e30, 1e30), Vec3(1e30, 1e30, 1e30), Vec3(0, 0, 0), Vec3(0.3, 0, 0)};
    auto make = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,1)", "lucy3d(r,1)", CustomDensityForce::CutoffNonPeriodic, 1.0);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double w0 = kernelValue("lucy3d", 0.0, 1.0), w = kernelValue("lucy3d", 0.3, 1.0);
    checkAll(make, positions, 2 * embedding(w0) + w0 + 2 * embedding(w) + w, 1e-12, "particles at 1e30 nm");
}

vector<Vec3> line(const vector<double>& x) {
    vector<Vec3> positions;
    for (double v : x)
        positions.push_back(Vec3(v, 0.01 * positions.size(), 0));
    return positions;
}

double pairSum(const vector<Vec3>& positions, double cutoff, function<double(double)> f, function<double(double)> phi) {
    double e = 0;
    vector<double> rho(positions.size(), 0.0);
    for (size_t i = 0; i < positions.size(); i++)
        for (size_t j = i + 1; j < positions.size(); j++) {
            Vec3 d = positions[i] - positions[j];
            double r = sqrt(d.dot(d));
            if (r < cutoff) {
                rho[i] += f(r);
                rho[j] += f(r);
                e += phi(r);
            }
        }
    for (double x : rho)
        e += embedding(x);
    return e;
}

void testNarrowStep() {
    // f has a plateau 1e-4 nm wide at 0.3 nm, 1e6 high; one pair sits on it.
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.30005, 0, 0), Vec3(0.9, 0, 0), Vec3(0.5, 0.6, 0), Vec3(1.2, 0.4, 0.3)};
    const string f = "lucy3d(r,1.2)+1e6*step(r-0.3)*step(0.3001-r)";
    auto make = [&]() {
        CustomDensityForce* force = baseForce(f, "0.2*lucy3d(r,1.2)", CustomDensityForce::CutoffNonPeriodic, 1.2);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    auto fr = [](double r) { return kernelValue("lucy3d", r, 1.2) + (r >= 0.3 && r <= 0.3001 ? 1e6 : 0.0); };
    auto phir = [](double r) { return 0.2 * kernelValue("lucy3d", r, 1.2); };
    double expected = pairSum(positions, 1.2, fr, phir);
    double smooth = pairSum(positions, 1.2, [](double r) { return kernelValue("lucy3d", r, 1.2); }, phir);
    if (!(expected - smooth > 1e5))
        fail("narrow step: the plateau should change the energy by about 1e6");
    checkAll(make, positions, expected, 1e-8, "a step in f 1e-4 nm wide");
    // The same plateau where its edges are not linear in r (r^2): its place is not proved, so
    // no table is used (every pair exact).
    const string f2 = "lucy3d(r,1.2)+1e6*step(r^2-0.09)*step(0.09006-r^2)";
    auto make2 = [&]() {
        CustomDensityForce* force = baseForce(f2, "0.2*lucy3d(r,1.2)", CustomDensityForce::CutoffNonPeriodic, 1.2);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    auto fr2 = [](double r) { return kernelValue("lucy3d", r, 1.2) + (r * r >= 0.09 && r * r <= 0.09006 ? 1e6 : 0.0); };
    checkAll(make2, positions, pairSum(positions, 1.2, fr2, phir), 1e-8, "a step in f at r^2 = 0.09");
    map<string, string> info = evaluateOn("CPU", make2, positions).info;
    if (info["tabulated"] != "0")
        fail("a step at a point not linear in r should not be tabulated: " + info["tables"]);
}

void testSteepPair() {
    // r^-12 with one pair at 0.003 nm: the energy is that pair's, held to the 1e-8 contract.
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.003, 0, 0), Vec3(0.5, 0.1, 0), Vec3(0.2, 0.6, 0.1), Vec3(0.8, 0.7, 0.2),
                              Vec3(0.35, 0.35, 0.4)};
    auto make = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,1)", "1e-20*r^-12", CustomDensityForce::CutoffNonPeriodic, 1.0);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double expected = pairSum(positions, 1.0, [](double r) { return kernelValue("lucy3d", r, 1.0); },
                              [](double r) { return 1e-20 * pow(r, -12.0); });
    checkAll(make, positions, expected, 1e-10, "r^-12 with a pair at 0.003 nm");
    // ... and with many ordinary pairs around it (so that tables are worth building).
    Random random(11);
    Vec3 box[3] = {Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 3)};
    vector<Vec3> many = randomPoints(random, 300, box, 0, 0.05);
    many.push_back(many[0] + Vec3(0.003, 0, 0));
    many.push_back(many[1] + Vec3(0, 0.0071, 0));
    auto makeMany = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,1)", "1e-20*r^-12", CustomDensityForce::CutoffNonPeriodic, 1.0);
        for (size_t i = 0; i < many.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double manyExpected = pairSum(many, 1.0, [](double r) { return kernelValue("lucy3d", r, 1.0); },
                                  [](double r) { return 1e-20 * pow(r, -12.0); });
    checkAll(makeMany, many, manyExpected, 1e-10, "r^-12, 302 particles, pairs at 0.003 and 0.0071 nm");
}

// Features narrower than the tables' check points, which only the bound of the fourth
// derivative (FourthDerivativeBound) sees: each fails with OPENMM_DENSITY_CPU_TABLE_BOUND=0.
// A Gaussian of width w, 1e-5 nm, at c, in f or phi, with a pair on it.
double gaussian(double r, double c, double w) {
    double x = (r - c) / w;
    return exp(-x * x);
}

// The test has teeth: with the bound switched off the CPU kernel's answer (default
// instruction set) is wrong by more than the contract's 1e-8, so the check points miss the
// feature.  If this fails, the tables' grid has changed: move the feature between check points.
void checkNeedsBound(function<CustomDensityForce*()> make, const vector<Vec3>& positions, const string& what, int evaluations = 1) {
    Outcome reference = evaluateOn("Reference", make, positions);
    ScopedEnvironment off("OPENMM_DENSITY_CPU_TABLE_BOUND", "0");
    unique_ptr<Run> run = makeRun(make, positions, NULL, "CPU");
    for (int k = 1; k < evaluations; k++)
        run->context->getState(State::Energy);
    State state = run->context->getState(State::Energy | State::Forces);
    double energyError = fabs(state.getPotentialEnergy() - reference.energy) / fabs(reference.energy), forceError = 0;
    for (size_t i = 0; i < positions.size(); i++)
        forceError = max(forceError, sqrt((state.getForces()[i] - reference.forces[i]).dot(state.getForces()[i] - reference.forces[i])));
    forceError /= maxNorm(reference.forces);
    cout << what << " without the bound: relative error " << number(energyError) << " (energy), " << number(forceError) << " (forces)" << endl;
    if (!(energyError > 1e-8 || forceError > 1e-8))
        fail(what + ": correct without the bound too, so the test does not test it (see checkNeedsBound)");
}

void testNarrowGaussians() {
    // Centred at t = 0.1055 of an interval of the grid the kernel picks (1648 intervals on
    // [0, 1.2]): 7.7e-5 nm (7.7 widths) from a node and from the check point t = 0.211.
    const double c = (412 + 0.1055) * 1.2 / 1648, w = 1e-5;
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(c, 0, 0), Vec3(0.9, 0, 0), Vec3(0.5, 0.6, 0), Vec3(1.2, 0.4, 0.3)};
    const string bump = "exp(-((r-c)/w)^2)";
    auto lucy = [](double r) { return kernelValue("lucy3d", r, 1.2); };
    for (int inPair = 0; inPair < 2; inPair++) {
        const string f = "lucy3d(r,1.2)" + string(inPair ? "" : "+1e3*" + bump);
        const string phi = "0.2*lucy3d(r,1.2)" + string(inPair ? "+1e3*" + bump : "");
        auto make = [&]() {
            CustomDensityForce* force = baseForce(f, phi, CustomDensityForce::CutoffNonPeriodic, 1.2);
            force->addGlobalParameter("c", c);
            force->addGlobalParameter("w", w);
            for (size_t i = 0; i < positions.size(); i++)
                force->addParticle(0, 1.0);
            return force;
        };
        auto fr = [&](double r) { return lucy(r) + (inPair ? 0.0 : 1e3 * gaussian(r, c, w)); };
        auto phir = [&](double r) { return 0.2 * lucy(r) + (inPair ? 1e3 * gaussian(r, c, w) : 0.0); };
        const string what = string("a Gaussian 1e-5 nm wide in ") + (inPair ? "phi" : "f");
        checkAll(make, positions, pairSum(positions, 1.2, fr, phir), 1e-8, what);
        checkNeedsBound(make, positions, what);
    }
}

void testNarrowEmbeddingBump() {
    // F's table (OPENMM_DENSITY_CPU_EMBEDDING_TABLES=1) with a bump 1e-5 wide in rho, one
    // particle's density on its flank.  f is a cubic (tabulated exactly, so the densities are
    // exact to round-off: F' changes by 1e-3 / 1e-5^2 per unit of density there).
    ScopedEnvironment tabulate("OPENMM_DENSITY_CPU_EMBEDDING_TABLES", "1");
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.62, 0.1, 0), Vec3(0.5, 0.6, 0), Vec3(1.0, 0.4, 0.3)};
    auto f = [](double r) { return r < 1.2 ? (1.2 - r) * (1.2 - r) * (1.2 - r) : 0.0; };
    vector<double> rho(positions.size(), 0.0);
    for (size_t i = 0; i < positions.size(); i++)
        for (size_t j = 0; j < positions.size(); j++) {
            Vec3 d = positions[i] - positions[j];
            if (i != j)
                rho[i] += f(sqrt(d.dot(d)));
        }
    const double width = 1e-5, centre = rho[0] - 0.7 * width;
    auto F = [&](double x) { return 0.5 * x + 0.1 * x * x + 1e-3 * gaussian(x, centre, width); };
    auto make = [&]() {
        CustomDensityForce* force = baseForce("(1.2-r)^3", "0.2*(1.2-r)^3", CustomDensityForce::CutoffNonPeriodic, 1.2);
        force->setEmbeddingFunction("0.5*rho+0.1*rho^2+1e-3*exp(-((rho-c)/w)^2)");
        force->addGlobalParameter("c", centre);
        force->addGlobalParameter("w", width);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    double expected = 0;
    for (size_t i = 0; i < positions.size(); i++) {
        expected += F(rho[i]);
        for (size_t j = i + 1; j < positions.size(); j++) {
            Vec3 d = positions[i] - positions[j];
            expected += 0.2 * f(sqrt(d.dot(d)));
        }
    }
    Outcome reference = evaluateOn("Reference", make, positions);
    checkRelative(reference.energy, expected, 1e-12, "a bump in F: Reference against the hand sum");
    for (const string& isa : supportedInstructionSets()) {
        // The table is built at the first evaluation (for these densities), used at the second.
        ScopedEnvironment choose("OPENMM_DENSITY_CPU_ISA", isa);
        unique_ptr<Run> run = makeRun(make, positions, NULL, "CPU");
        run->context->getState(State::Energy);
        State state = run->context->getState(State::Energy | State::Forces);
        string table = kernelInfo(*run)["embedding0"];
        if (table.find("tabulated") == string::npos)
            fail("a bump in F's table (" + isa + "): F should be tabulated: " + table);
        checkRelative(state.getPotentialEnergy(), reference.energy, 1e-8, "a bump 1e-5 wide in F's table (" + isa + "): energy");
        checkForces(state.getForces(), reference.forces, 1e-8, "a bump 1e-5 wide in F's table (" + isa + "): forces");
        cout << "a bump in F's table (" << isa << "): " << table << endl;
    }
    checkNeedsBound(make, positions, "a bump 1e-5 wide in F's table", 2);
}

void testRoundedCusp() {
    // A cusp exp(-|r-c|/w), w = 1e-6 nm, its kink at c rounded over 1e-8 nm (|x| as
    // sqrt(x^2+e^2)): smooth to the breakpoint search, narrower than the check points (placed as
    // in testNarrowGaussians).  (A kink alone needs no bound: its error spans its interval.)
    const double c = (412 + 0.1055) * 1.2 / 1648, w = 1e-6, e = 1e-8;
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(c + 0.5 * w, 0, 0), Vec3(0.9, 0, 0), Vec3(0.5, 0.6, 0), Vec3(1.2, 0.4, 0.3)};
    auto lucy = [](double r) { return kernelValue("lucy3d", r, 1.2); };
    auto make = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,1.2)+1e3*exp(-sqrt((r-c)^2+e^2)/w)", "0.2*lucy3d(r,1.2)",
                                              CustomDensityForce::CutoffNonPeriodic, 1.2);
        force->addGlobalParameter("c", c);
        force->addGlobalParameter("w", w);
        force->addGlobalParameter("e", e);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    auto fr = [&](double r) { return lucy(r) + 1e3 * exp(-sqrt((r - c) * (r - c) + e * e) / w); };
    const string what = "a rounded cusp 1e-6 nm wide in f";
    checkAll(make, positions, pairSum(positions, 1.2, fr, [&](double r) { return 0.2 * lucy(r); }), 1e-8, what);
    checkNeedsBound(make, positions, what);
}

void testNaNDerivative() {
    // sqrt(max(0, 0.5-r)) is 0 past r = 0.5, but its derivative there is NaN (inf * 0).
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.7, 0, 0), Vec3(0.2, 0.2, 0)};
    auto make = [&]() {
        CustomDensityForce* force = baseForce("lucy3d(r,1)", "sqrt(max(0,0.5-r))", CustomDensityForce::CutoffNonPeriodic, 1.0);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    vector<string> platforms = {"Reference"};
    for (const string& isa : supportedInstructionSets())
        platforms.push_back("CPU:" + isa);
    for (const string& tabulate : {"1", "0"})
        for (const string& name : platforms) {
            ScopedEnvironment tables("OPENMM_DENSITY_CPU_TABLES", tabulate);
            ScopedEnvironment isa("OPENMM_DENSITY_CPU_ISA", name == "Reference" ? "" : name.substr(4));
            unique_ptr<Run> run = makeRun(make, positions, NULL, name == "Reference" ? "Reference" : "CPU");
            DensityTest::assertThrowsWith([&]() { run->context->getState(State::Forces); }, "is not finite", "NaN derivative on " + name);
            DensityTest::assertThrowsWith([&]() { run->context->getState(State::Forces); }, "particles 0 and 1", "NaN derivative on " + name);
            // A run stops with the error instead of moving particles to NaN.
            DensityTest::assertThrowsWith([&]() { run->integrator->step(1); }, "is not finite", "step with a NaN derivative on " + name);
        }
}

void testSameForcesAfterHistory() {
    // EAM-like models (F nonlinear, f and phi tabulated): evaluate at P, then elsewhere (other
    // densities, other lists), then at P again: the same bits, whether the list is rebuilt at P
    // or a list built at nearby positions is still valid there (the canonical list,
    // CpuDensityNeighborList.h; with OPENMM_DENSITY_CPU_DETERMINISTIC=0 the second differs in
    // the last bits).  A cubic box with one type, a triclinic one with two types of different
    // weights, and no periodicity.
    struct Case {
        string name;
        CustomDensityForce::NonbondedMethod method;
        Vec3 box[3];
        int types;
    };
    const Case cases[] = {
        {"cubic box, one type", CustomDensityForce::CutoffPeriodic, {Vec3(2.5, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 2.5)}, 1},
        {"triclinic box, two types", CustomDensityForce::CutoffPeriodic, {Vec3(2.5, 0, 0), Vec3(0.7, 2.4, 0), Vec3(-0.6, 0.8, 2.3)}, 2},
        {"no periodicity, two types", CustomDensityForce::CutoffNonPeriodic, {Vec3(2.5, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 2.5)}, 2}};
    const char* clusterSetting = getenv("OPENMM_DENSITY_CPU_CLUSTERS");
    const bool clusters = (clusterSetting != NULL && string(clusterSetting) == "1");
    for (const Case& c : cases) {
        Random random(21);
        Vec3 cube[3] = {Vec3(2.5, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 2.5)};
        vector<Vec3> positions = randomPoints(random, 400, cube, 0, 0.12);
        const bool periodic = (c.method == CustomDensityForce::CutoffPeriodic);
        auto make = [&]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("-sqrt(rho+0.1)+0.01*rho^2");
            force->setDensityFunction("exp(-3*r)*lucy3d(r,0.9)");
            force->setPairFunction("0.1*lucy3d(r,0.9)/(r+0.05)");
            if (c.types == 2) {  // f_01 != f_10 and phi_11 of its own: the loops' two-type path
                force->setDensityFunction("exp(-2*r)*lucy3d(r,0.9)", 0, 1);
                force->setPairFunction("0.2*lucy3d(r,0.9)/(r+0.05)", 1, 1);
            }
            force->setNonbondedMethod(c.method);
            force->setCutoffDistance(0.9);
            for (size_t i = 0; i < positions.size(); i++)
                force->addParticle(i % c.types, 1.0 + 0.5 * (i % c.types));
            return force;
        };
        for (const string& isa : supportedInstructionSets()) {
            const string what = isa + ", " + c.name;
            ScopedEnvironment choose("OPENMM_DENSITY_CPU_ISA", isa);
            unique_ptr<Run> run = makeRun(make, positions, periodic ? c.box : NULL, "CPU");
            State first = run->context->getState(State::Forces | State::Energy);
            vector<Vec3> squeezed = positions;
            for (Vec3& p : squeezed)
                p *= 0.97;  // every density changes; the list is rebuilt
            vector<Vec3> nudged = positions;
            for (Vec3& p : nudged)
                p += Vec3(1e-3, -2e-3, 5e-4);
            // Rebuilt at P (moved back by more than the skin), then reused at P (built at nudged).
            const vector<vector<Vec3> > histories[2] = {{squeezed, positions}, {squeezed, nudged, positions}};
            for (const vector<vector<Vec3> >& history : histories) {
                for (const vector<Vec3>& step : history) {
                    run->context->setPositions(step);
                    run->context->getState(State::Energy);
                }
                const string when = what + (history.size() == 2 ? ", list rebuilt at P" : ", list built nearby, reused at P");
                State again = run->context->getState(State::Forces | State::Energy);
                if (clusters && history.size() == 3) {
                    // The cluster pairs are built from the fast list (CpuClusterPairs.h): a list
                    // built nearby sums in another order, so round-off only.
                    checkRelative(again.getPotentialEnergy(), first.getPotentialEnergy(), 1e-14, when + " (cluster pairs): energy");
                    checkForces(again.getForces(), first.getForces(), 1e-13, when + " (cluster pairs): forces");
                    continue;
                }
                if (again.getPotentialEnergy() != first.getPotentialEnergy())
                    fail(when + ": the energy at the same positions changed after other evaluations: " +
                         number(first.getPotentialEnergy()) + " then " + number(again.getPotentialEnergy()));
                for (size_t i = 0; i < positions.size(); i++)
                    if (!(again.getForces()[i] == first.getForces()[i]))
                        fail(when + ": the force on particle " + to_string(i) + " at the same positions changed after other evaluations");
            }
            cout << what << ": the same positions gave the same bits after other evaluations" << endl;
        }
    }
}

} // namespace

void runTests() {
    unsetenv("OPENMM_DENSITY_CPU_TABLES");
    unsetenv("OPENMM_DENSITY_CPU_ISA");
    testCoincident();
    testFarParticle();
    testNarrowStep();
    testSteepPair();
    testNarrowGaussians();
    testNarrowEmbeddingBump();
    testRoundedCusp();
    testNaNDerivative();
    testSameForcesAfterHistory();
}

DENSITY_TEST_MAIN(runTests)
