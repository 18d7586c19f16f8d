/* No data lost, no state hidden: on the Reference and CPU platforms, for an EAM crystal
 * (Cu_u3, 256 atoms at 300 K) and a 2D Lucy drop (SPH),
 *  - Context.createCheckpoint / loadCheckpoint and reinitialize(preserveState = true)
 *    continue a run bitwise, on Reference and on CPU (whose neighbour list after a restore is
 *    built from other positions than the original run's was: the same positions must still
 *    give the same forces);
 *  - an XML State (XmlSerializer) restores to the same energy;
 *  - 1, 2, 3, 7 and 16 threads give the same energy (1e-13 relative) and forces (1e-11 of
 *    the largest);
 *  - two Contexts driven from two threads at once give the results of one at a time, bitwise;
 *  - 200 Contexts created and destroyed leave the resident memory where it was (within 20 MB). */

#include "TestCpuUtilities.h"
#include "EAMPotential.h"
#include "openmm/serialization/XmlSerializer.h"
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const char* CU_POTENTIAL = "/usr/share/lammps/potentials/Cu_u3.eam";

struct Model {
    string name;
    function<CustomDensityForce*()> make;
    vector<Vec3> positions;
    bool periodic;
    Vec3 box[3];
    double mass, step;
};

vector<Vec3> fcc(int cells, double a, Random& random, double jitter) {
    const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
    vector<Vec3> positions;
    for (int i = 0; i < cells; i++)
        for (int j = 0; j < cells; j++)
            for (int k = 0; k < cells; k++)
                for (const Vec3& b : basis)
                    positions.push_back((Vec3(i, j, k) + b) * a +
                                        Vec3(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)) * jitter);
    return positions;
}

vector<Model> models() {
    vector<Model> list;
    Random random(17);
    if (ifstream(CU_POTENTIAL).good()) {
        static EAMPotential cu(CU_POTENTIAL);
        Model m;
        m.name = "Cu_u3 crystal";
        m.positions = fcc(4, 0.3615, random, 0.005);
        size_t n = m.positions.size();
        m.make = [n]() { return cu.createForce(vector<string>(n, "Cu"), true); };
        m.periodic = true;
        for (int k = 0; k < 3; k++)
            m.box[k] = Vec3(k == 0 ? 1.446 : 0, k == 1 ? 1.446 : 0, k == 2 ? 1.446 : 0);
        m.mass = 63.546;
        m.step = 0.002;
        list.push_back(m);
    }
    Model drop;
    drop.name = "2D Lucy drop";
    drop.positions = hexagonalPatch(9, random, 0.05);
    size_t n = drop.positions.size();
    drop.make = [n]() {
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
    drop.periodic = false;
    drop.mass = 1.0;
    drop.step = 0.002;
    list.push_back(drop);
    return list;
}

unique_ptr<Run> start(const Model& m, const string& platform, const map<string, string>& properties = {}) {
    unique_ptr<Run> run = makeRun(m.make, m.positions, m.periodic ? m.box : NULL, platform, properties, m.mass, m.step);
    run->context->setVelocitiesToTemperature(300, 5);
    if (!m.periodic) {
        vector<Vec3> v = run->context->getState(State::Velocities).getVelocities();
        for (Vec3& x : v)
            x[2] = 0;  // the drop stays in its plane
        run->context->setVelocities(v);
    }
    return run;
}

// Largest coordinate difference of positions and velocities.
double difference(const State& a, const State& b) {
    double worst = 0;
    for (size_t i = 0; i < a.getPositions().size(); i++)
        for (int k = 0; k < 3; k++) {
            worst = max(worst, fabs(a.getPositions()[i][k] - b.getPositions()[i][k]));
            worst = max(worst, fabs(a.getVelocities()[i][k] - b.getVelocities()[i][k]));
        }
    return worst;
}

void testCheckpoints() {
    for (const Model& m : models())
        for (const string& platform : {"Reference", "CPU"}) {
            const string what = m.name + " on " + platform;
            // Bitwise on both: the CPU kernel's list after a restore is built from other
            // positions than the original run's was, but its sums do not depend on that (the
            // canonical list, CpuDensityNeighborList.h; with OPENMM_DENSITY_CPU_DETERMINISTIC=0
            // the EAM crystal departs by about 1e-13 nm in these 100 steps).
            const double allowed = 0.0;
            unique_ptr<Run> run = start(m, platform);
            run->integrator->step(20);
            stringstream checkpoint;
            run->context->createCheckpoint(checkpoint);
            run->integrator->step(100);
            State original = run->context->getState(State::Positions | State::Velocities | State::Energy);
            // loadCheckpoint into the same Context.
            run->context->loadCheckpoint(checkpoint);
            run->integrator->step(100);
            State again = run->context->getState(State::Positions | State::Velocities | State::Energy);
            double d = difference(original, again);
            cout << what << ": loadCheckpoint, 100 steps: largest difference " << number(d) << endl;
            if (d > allowed)
                fail(what + ": loadCheckpoint departs by " + number(d) + " (allowed " + number(allowed) + ")");
            // A new Context from the same checkpoint.
            unique_ptr<Run> other = makeRun(m.make, m.positions, m.periodic ? m.box : NULL, platform, {}, m.mass, m.step);
            checkpoint.clear();
            checkpoint.seekg(0);
            other->context->loadCheckpoint(checkpoint);
            other->integrator->step(100);
            State fresh = other->context->getState(State::Positions | State::Velocities | State::Energy);
            d = difference(original, fresh);
            cout << what << ": checkpoint into a new Context, 100 steps: largest difference " << number(d) << endl;
            if (d > allowed)
                fail(what + ": a new Context from the checkpoint departs by " + number(d));
            // reinitialize(preserveState = true) at the checkpoint's state.
            checkpoint.clear();
            checkpoint.seekg(0);
            run->context->loadCheckpoint(checkpoint);
            run->context->reinitialize(true);
            run->integrator->step(100);
            State reinitialized = run->context->getState(State::Positions | State::Velocities | State::Energy);
            d = difference(original, reinitialized);
            cout << what << ": reinitialize(true), 100 steps: largest difference " << number(d) << endl;
            if (d > allowed)
                fail(what + ": reinitialize(preserveState=true) departs by " + number(d));
            // An XML State restores to the same energy.
            stringstream xml;
            XmlSerializer::serialize<State>(&original, "State", xml);
            unique_ptr<State> read(XmlSerializer::deserialize<State>(xml));
            unique_ptr<Run> restored = makeRun(m.make, m.positions, m.periodic ? m.box : NULL, platform, {}, m.mass, m.step);
            restored->context->setState(*read);
            double e = restored->context->getState(State::Energy).getPotentialEnergy();
            double e0 = original.getPotentialEnergy();
            if (platform == string("Reference") ? e != e0 : !(fabs(e - e0) <= 1e-12 * fabs(e0)))
                fail(what + ": the XML State restores energy " + number(e) + ", saved " + number(e0));
        }
}

void testThreadCounts() {
    for (const Model& m : models()) {
        unique_ptr<Run> one = makeRun(m.make, m.positions, m.periodic ? m.box : NULL, "CPU", {{"Threads", "1"}}, m.mass);
        State expected = one->context->getState(State::Energy | State::Forces);
        double scale = maxNorm(expected.getForces());
        ScopedEnvironment everyThread("OPENMM_DENSITY_CPU_MIN_PAIRS_PER_THREAD", "0");
        for (int threads : {2, 3, 7, 16}) {
            unique_ptr<Run> run = makeRun(m.make, m.positions, m.periodic ? m.box : NULL, "CPU", {{"Threads", to_string(threads)}}, m.mass);
            State got = run->context->getState(State::Energy | State::Forces);
            map<string, string> info = kernelInfo(*run);
            if (info["threads"] != to_string(threads))
                fail(m.name + ": asked for " + to_string(threads) + " threads, the kernel ran " + info["threads"]);
            checkRelative(got.getPotentialEnergy(), expected.getPotentialEnergy(), 1e-13, m.name + ": energy with " + to_string(threads) + " threads");
            checkForces(got.getForces(), expected.getForces(), 1e-11, m.name + ": forces with " + to_string(threads) + " threads");
        }
        cout << m.name << ": 1, 2, 3, 7, 16 threads agree (max |F| " << number(scale) << ")" << endl;
    }
}

void testTwoContextsAtOnce() {
    for (const Model& m : models())
        for (const string& platform : {"Reference", "CPU"}) {
            // One at a time.
            vector<State> alone;
            for (int k = 0; k < 2; k++) {
                unique_ptr<Run> run = start(m, platform);
                run->integrator->step(30 + 10 * k);
                alone.push_back(run->context->getState(State::Positions | State::Velocities | State::Forces));
            }
            // Both at once, from two threads.
            vector<unique_ptr<Run> > runs;
            for (int k = 0; k < 2; k++)
                runs.push_back(start(m, platform));
            vector<string> errors(2);
            vector<thread> workers;
            for (int k = 0; k < 2; k++)
                workers.emplace_back([&, k]() {
                    try {
                        runs[k]->integrator->step(30 + 10 * k);
                    }
                    catch (const exception& e) {
                        errors[k] = e.what();
                    }
                });
            for (thread& t : workers)
                t.join();
            for (int k = 0; k < 2; k++) {
                if (!errors[k].empty())
                    fail(m.name + " on " + platform + ": a Context driven from a second thread failed: " + errors[k]);
                State together = runs[k]->context->getState(State::Positions | State::Velocities | State::Forces);
                if (difference(together, alone[k]) != 0.0)
                    fail(m.name + " on " + platform + ": two Contexts at once differ from one at a time by " +
                         number(difference(together, alone[k])));
            }
        }
}

long residentKilobytes() {
    ifstream status("/proc/self/status");
    string line;
    while (getline(status, line))
        if (line.compare(0, 6, "VmRSS:") == 0)
            return atol(line.c_str() + 6);
    return -1;
}

void testManyContexts() {
    // A small liquid (the Contexts' own costs dominate: plugin kernels, tables, thread pools).
    Random random(9);
    Vec3 box[3] = {Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2)};
    vector<Vec3> positions = randomPoints(random, 64, box, 0, 0.15);
    auto make = [&]() {
        CustomDensityForce* force = new CustomDensityForce();
        force->addGlobalParameter("a", 0.5);
        force->setEmbeddingFunction("a*(rho-1)^2");
        force->setDensityFunction("lucy3d(r,0.9)");
        force->setPairFunction("0.1*lucy3d(r,0.9)");
        force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        force->setCutoffDistance(0.9);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(0, 1.0);
        return force;
    };
    for (const string& platform : {"Reference", "CPU"}) {
        auto once = [&]() {
            unique_ptr<Run> run = makeRun(make, positions, box, platform);
            run->integrator->step(2);
            run->force->getDensities(*run->context);
        };
        for (int k = 0; k < 20; k++)
            once();  // warm up (allocator pools, JIT caches)
        long before = residentKilobytes();
        auto begin = chrono::steady_clock::now();
        for (int k = 0; k < 200; k++)
            once();
        long after = residentKilobytes();
        cout << "64-particle liquid on " << platform << ": 200 Contexts created and destroyed in "
             << chrono::duration<double>(chrono::steady_clock::now() - begin).count() << " s, resident memory " << before
             << " kB -> " << after << " kB" << endl;
        if (before > 0 && after - before > 20000)
            fail(platform + ": 200 Contexts grew the resident memory by " + to_string(after - before) + " kB");
    }
}

} // namespace

void runTests() {
    testCheckpoints();
    testThreadCounts();
    testTwoContextsAtOnce();
    testManyContexts();
}

DENSITY_TEST_MAIN(runTests)
