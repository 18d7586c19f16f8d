/* Hard inputs, on the Reference kernel and the CPU kernel (each instruction set where it
 * matters): each gives a correct result (checked against a hand sum or an equivalent input)
 * or an OpenMMException naming the problem, never a crash, a hang or a silent NaN.
 *  - a Discrete1DFunction indexed past its end (NoCutoff, and a cutoff reaching past it),
 *    a Continuous1DFunction queried outside its range (zero there, as in OpenMM);
 *  - all particles at one point; one particle and no particles; a type of 10^6;
 *  - weights 0 and 1e300; types changed through updateParametersInContext;
 *  - a global parameter set to NaN mid-run; infinite positions; a blow-up (time step far too
 *    large) stops with the non-finite error;
 *  - a particle 10^6 box lengths outside a periodic box; a box just over two cutoffs (and
 *    just under: refused); a triclinic box at OpenMM's limits of reduced form. */

#include "TestCpuUtilities.h"
#include "openmm/TabulatedFunction.h"
#include <iostream>
#include <algorithm>
#include <limits>

using namespace CpuTest;
using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

namespace {

const double NaN = numeric_limits<double>::quiet_NaN();

// The platform this run tests (ctest runs the body once per platform).
string testedPlatform;

// The tested platform; on CPU, once per instruction set and once with the tables off.
vector<pair<string, vector<pair<string, string> > > > platformVariants() {
    vector<pair<string, vector<pair<string, string> > > > variants;
    if (testedPlatform != "CPU")
        return {{testedPlatform, {}}};
    for (const string& isa : supportedInstructionSets())
        variants.push_back({"CPU", {{"OPENMM_DENSITY_CPU_ISA", isa}}});
    variants.push_back({"CPU", {{"OPENMM_DENSITY_CPU_TABLES", "0"}}});
    return variants;
}

template <class Body>
void onEveryPlatform(Body body) {
    for (const auto& variant : platformVariants()) {
        vector<unique_ptr<ScopedEnvironment> > settings;
        string name = variant.first;
        for (const auto& setting : variant.second) {
            settings.emplace_back(new ScopedEnvironment(setting.first, setting.second));
            name += " " + setting.first + "=" + setting.second;
        }
        body(variant.first, name);
    }
}

CustomDensityForce* simpleForce(int n, CustomDensityForce::NonbondedMethod method, double cutoff) {
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("0.5*(rho-1)^2");
    force->setDensityFunction("lucy3d(r,1)");
    force->setPairFunction("0.2*lucy3d(r,1)");
    force->setNonbondedMethod(method);
    force->setCutoffDistance(cutoff);
    force->setIncludeSelfDensity(false);
    for (int i = 0; i < n; i++)
        force->addParticle(0, 1.0);
    return force;
}

double energyOf(Run& run) {
    return run.context->getState(State::Energy | State::Forces).getPotentialEnergy();
}

void testDiscretePastEnd() {
    for (CustomDensityForce::NonbondedMethod method : {CustomDensityForce::NoCutoff, CustomDensityForce::CutoffNonPeriodic}) {
        auto make = [&]() {
            CustomDensityForce* force = simpleForce(3, method, 2.5);
            force->setPairFunction("disc(floor(r*4))");
            force->addTabulatedFunction("disc", new Discrete1DFunction({1, 2, 3, 4, 5}));
            return force;
        };
        vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0.3, 0.2, 0)};
        onEveryPlatform([&](const string& platform, const string& name) {
            unique_ptr<Run> run = makeRun(make, positions, NULL, platform);
            DensityTest::assertThrowsWith([&]() { energyOf(*run); }, "'disc'", "Discrete1DFunction past its end on " + name);
            // In range (every pair below r = 1.25), the same Context evaluates.
            run->context->setPositions({Vec3(0, 0, 0), Vec3(1.1, 0, 0), Vec3(0.3, 0.2, 0)});
            double e = energyOf(*run);
            checkFinite(e, "Discrete1DFunction in range on " + name);
        });
    }
    cout << "Discrete1DFunction past its end: OpenMMException naming the table on every platform" << endl;
}

void testContinuousOutsideRange() {
    // tab is defined on [0, 1] and zero outside (OpenMM's convention); a pair at 1.2.
    vector<double> values;
    for (int k = 0; k <= 20; k++)
        values.push_back(1.0 - 0.05 * k * 0.9);
    auto make = [&]() {
        CustomDensityForce* force = simpleForce(3, CustomDensityForce::CutoffNonPeriodic, 1.5);
        force->setDensityFunction("lucy3d(r,1.5)");
        force->setPairFunction("tab(r)");
        force->addTabulatedFunction("tab", new Continuous1DFunction(values, 0.0, 1.0));
        return force;
    };
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(1.2, 0, 0), Vec3(0, 1.45, 0)};
    double expected = 0;
    vector<double> rho(3, 0.0);
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++) {
            Vec3 d = positions[i] - positions[j];
            double r = sqrt(d.dot(d));
            if (r < 1.5) {
                rho[i] += kernelValue("lucy3d", r, 1.5);
                rho[j] += kernelValue("lucy3d", r, 1.5);
            }
        }
    for (double x : rho)
        expected += 0.5 * (x - 1) * (x - 1);  // every pair is beyond tab's range: phi = 0
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> run = makeRun(make, positions, NULL, platform);
        checkRelative(energyOf(*run), expected, DensityTest::tolerances(platform).handEnergy, "Continuous1DFunction outside its range on " + name);
    });
}

void testAllAtOnePoint() {
    const int n = 50;
    vector<Vec3> positions(n, Vec3(0.7, 0.7, 0.7));
    Vec3 box[3] = {Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 3)};
    double w0 = kernelValue("lucy3d", 0.0, 1.0);
    double rho = (n - 1) * w0;
    double expected = n * 0.5 * (rho - 1) * (rho - 1) + 0.5 * n * (n - 1) * 0.2 * w0;
    for (auto method : {CustomDensityForce::CutoffPeriodic, CustomDensityForce::CutoffNonPeriodic, CustomDensityForce::NoCutoff})
        onEveryPlatform([&](const string& platform, const string& name) {
            unique_ptr<Run> run = makeRun([&]() { return simpleForce(n, method, 1.0); }, positions,
                                          method == CustomDensityForce::CutoffPeriodic ? box : NULL, platform);
            State state = run->context->getState(State::Energy | State::Forces);
            checkRelative(state.getPotentialEnergy(), expected, DensityTest::tolerances(platform).handEnergy, "50 particles at one point on " + name);
            if (maxNorm(state.getForces()) != 0.0)
                fail("50 particles at one point: forces should be zero on " + name);
        });
}

void testFewParticles() {
    onEveryPlatform([&](const string& platform, const string& name) {
        // One particle: only F(rho) with its self density.
        auto make = [&]() {
            CustomDensityForce* force = simpleForce(1, CustomDensityForce::CutoffNonPeriodic, 1.0);
            force->setIncludeSelfDensity(true);
            return force;
        };
        unique_ptr<Run> run = makeRun(make, {Vec3(0.1, 0.2, 0.3)}, NULL, platform);
        double rho = kernelValue("lucy3d", 0.0, 1.0);
        checkRelative(energyOf(*run), 0.5 * (rho - 1) * (rho - 1), DensityTest::tolerances(platform).handEnergy, "one particle on " + name);
        // No particles in the force, one in the System: the count mismatch is refused.
        DensityTest::assertThrowsWith([&]() { makeRun([&]() { return simpleForce(0, CustomDensityForce::NoCutoff, 1.0); },
                                                      {Vec3(0, 0, 0)}, NULL, platform); },
                                      "particle", "a force with no particles on " + name);
    });
}

void testLargeTypeAndWeights() {
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.6, 0), Vec3(0.4, 0.4, 0.3)};
    auto make = [&](int bigType, double weight) {
        return [=]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("0.5*(rho-1)^2");
            force->setDensityFunction("lucy3d(r,1)");
            force->setPairFunction("0.2*lucy3d(r,1)");
            force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
            force->setCutoffDistance(1.0);
            force->setIncludeSelfDensity(false);
            force->addParticle(0, 1.0);
            force->addParticle(bigType, weight);
            force->addParticle(0, 1.0);
            force->addParticle(bigType, 1.0);
            return force;
        };
    };
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> small = makeRun(make(1, 1.0), positions, NULL, platform);
        unique_ptr<Run> big = makeRun(make(1000000, 1.0), positions, NULL, platform);
        checkRelative(energyOf(*big), energyOf(*small), DensityTest::tolerances(platform).sameEnergy, "type 10^6 on " + name);
        // Weight 0: particle 1 adds nothing to the others' densities.
        unique_ptr<Run> zero = makeRun(make(1, 0.0), positions, NULL, platform);
        vector<double> rho = zero->force->getDensities(*zero->context);
        double expected0 = 0;
        for (int i : {0, 2, 3})
            for (int j : {0, 2, 3})
                if (i != j) {
                    Vec3 d = positions[i] - positions[j];
                    expected0 += kernelValue("lucy3d", sqrt(d.dot(d)), 1.0);
                }
        checkRelative(rho[0] + rho[2] + rho[3], expected0, DensityTest::tolerances(platform).handEnergy, "weight 0 on " + name);
        // Weight 1e300: F = 0.5 (rho - 1)^2 overflows: the clear non-finite error.
        unique_ptr<Run> huge = makeRun(make(1, 1e300), positions, NULL, platform);
        DensityTest::assertThrowsWith([&]() { energyOf(*huge); }, "not finite", "weight 1e300 on " + name);
    });
}

void testTypesChanged() {
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.6, 0), Vec3(0.4, 0.4, 0.3)};
    auto make = [&](vector<int> types) {
        return [=]() {
            CustomDensityForce* force = new CustomDensityForce();
            force->setEmbeddingFunction("0.5*(rho-1)^2", 0);
            force->setEmbeddingFunction("0.3*(rho-2)^2", 1);
            force->setDensityFunction("lucy3d(r,1)", 0, -1);
            force->setDensityFunction("2*lucy3d(r,1)", 1, -1);
            force->setPairFunction("0.2*lucy3d(r,1)");
            force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
            force->setCutoffDistance(1.0);
            for (int t : types)
                force->addParticle(t, 1.0);
            return force;
        };
    };
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> run = makeRun(make({0, 1, 0, 1}), positions, NULL, platform);
        energyOf(*run);
        run->force->setParticleParameters(0, 1, 1.0);
        run->force->setParticleParameters(1, 0, 1.0);
        run->force->updateParametersInContext(*run->context);
        unique_ptr<Run> fresh = makeRun(make({1, 0, 0, 1}), positions, NULL, platform);
        checkRelative(energyOf(*run), energyOf(*fresh), DensityTest::tolerances(platform).sameEnergy, "types changed through updateParametersInContext on " + name);
        run->force->setParticleParameters(2, 7, 1.0);
        DensityTest::assertThrowsWith([&]() { run->force->updateParametersInContext(*run->context); }, "type",
                                      "a new type through updateParametersInContext on " + name);
    });
}

void testNaNParameterAndPositions() {
    vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.6, 0)};
    for (const string& where : {"F", "f", "phi"}) {
        auto make = [&]() {
            CustomDensityForce* force = simpleForce(3, CustomDensityForce::CutoffNonPeriodic, 1.0);
            force->addGlobalParameter("a", 1.0);
            if (string(where) == "F")
                force->setEmbeddingFunction("0.5*a*(rho-1)^2");
            else if (string(where) == "f")
                force->setDensityFunction("a*lucy3d(r,1)");
            else
                force->setPairFunction("a*0.2*lucy3d(r,1)");
            return force;
        };
        onEveryPlatform([&](const string& platform, const string& name) {
            unique_ptr<Run> run = makeRun(make, positions, NULL, platform);
            run->integrator->step(3);
            run->context->setParameter("a", NaN);
            DensityTest::assertThrowsWith([&]() { run->integrator->step(1); }, "not finite",
                                          "a global parameter in " + string(where) + " set to NaN on " + name);
        });
    }
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> run = makeRun([&]() { return simpleForce(3, CustomDensityForce::CutoffNonPeriodic, 1.0); }, positions,
                                      NULL, platform);
        run->context->setPositions({Vec3(0, 0, 0), Vec3(numeric_limits<double>::infinity(), 0, 0), Vec3(0, 0.6, 0)});
        DensityTest::assertThrowsWith([&]() { energyOf(*run); }, "not finite", "an infinite position on " + name);
    });
}

void testBlowUp() {
    // An attractive embedding F = sqrt(rhoc - rho) (lower where rho is higher) pulls a dense
    // periodic liquid together, and a time step far too large makes it overshoot: densities
    // pass rhoc, where F is NaN.  The run must stop with the non-finite error, never hang
    // or carry on with NaN positions.
    Random random(2);
    Vec3 box[3] = {Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2)};
    vector<Vec3> positions = randomPoints(random, 200, box, 0, 0.08);
    auto make = [&]() {
        CustomDensityForce* force = simpleForce(positions.size(), CustomDensityForce::CutoffPeriodic, 0.6);
        force->addGlobalParameter("rhoc", 60.0);
        force->setEmbeddingFunction("10*sqrt(rhoc-rho)");
        force->setDensityFunction("lucy3d(r,0.6)");
        force->setPairFunction("0");
        return force;
    };
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> run = makeRun(make, positions, box, platform, {}, 1.0, 0.05);
        vector<double> rho = run->force->getDensities(*run->context);
        if (*max_element(rho.begin(), rho.end()) >= 60.0)
            fail("blow-up: the starting densities already exceed rhoc");
        bool stopped = false;
        int steps = 0;
        for (; steps < 2000 && !stopped; steps += 10) {
            try {
                run->integrator->step(10);
            }
            catch (const OpenMMException& e) {
                string message = e.what();
                if (message.find("not finite") == string::npos)
                    fail("blow-up on " + name + ": unexpected message: " + message);
                stopped = true;
            }
        }
        if (!stopped)
            fail("blow-up on " + name + ": 2000 steps ran without the non-finite error");
        cout << "blow-up on " << name << ": stopped with the non-finite error within " << steps << " steps" << endl;
    });
}

void testPeriodicExtremes() {
    Random random(8);
    Vec3 box[3] = {Vec3(2.5, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 2.5)};
    vector<Vec3> positions = randomPoints(random, 60, box, 0, 0.15);
    auto make = [&]() { return simpleForce(positions.size(), CustomDensityForce::CutoffPeriodic, 1.0); };
    onEveryPlatform([&](const string& platform, const string& name) {
        unique_ptr<Run> inside = makeRun(make, positions, box, platform);
        double e = energyOf(*inside);
        // Particle 0 a million box lengths away (its coordinates keep ~1e-9 nm of precision).
        vector<Vec3> far = positions;
        far[0] += box[0] * 1e6 - box[1] * 3e6 + box[2] * 2e6;
        unique_ptr<Run> outside = makeRun(make, far, box, platform);
        // Only where positions are doubles: a GPU platform in single or mixed precision holds
        // them in float (2.5e6 nm to 0.25 nm), which no kernel can wrap back exactly.
        if (DensityTest::precisionOf(platform) == "double")
            checkRelative(energyOf(*outside), e, 1e-7, "a particle 10^6 box lengths outside on " + name);
        // A box just over two cutoffs works (and agrees with Reference); just under is refused.
        Vec3 tight[3] = {Vec3(2.0000001, 0, 0), Vec3(0, 2.0000001, 0), Vec3(0, 0, 2.0000001)};
        unique_ptr<Run> snug = makeRun(make, positions, tight, platform);
        unique_ptr<Run> snugReference = makeRun(make, positions, tight, "Reference");
        checkRelative(energyOf(*snug), energyOf(*snugReference), DensityTest::tolerances(platform).energy, "a box just over two cutoffs on " + name);
        Vec3 under[3] = {Vec3(1.9999999, 0, 0), Vec3(0, 2.5, 0), Vec3(0, 0, 2.5)};
        DensityTest::assertThrowsWith([&]() { energyOf(*makeRun(make, positions, under, platform)); }, "box",
                                      "a box just under two cutoffs on " + name);
        // Triclinic at the limits of OpenMM's reduced form (|b_x| = a_x / 2, |c_x| = a_x / 2,
        // |c_y| = b_y / 2): the same energy as the equivalent lattice translations of the particles.
        Vec3 skew[3] = {Vec3(3.2, 0, 0), Vec3(1.6, 3.0, 0), Vec3(-1.6, 1.5, 3.1)};
        vector<Vec3> inSkew = randomPoints(random, 60, skew, 0, 0.15);
        auto makeSkew = [&]() { return simpleForce(inSkew.size(), CustomDensityForce::CutoffPeriodic, 1.0); };
        unique_ptr<Run> triclinic = makeRun(makeSkew, inSkew, skew, platform);
        unique_ptr<Run> triclinicReference = makeRun(makeSkew, inSkew, skew, "Reference");
        vector<Vec3> shifted = inSkew;
        for (size_t i = 0; i < shifted.size(); i++)
            shifted[i] += skew[i % 3] * (double) ((int) (i % 5) - 2);
        unique_ptr<Run> translated = makeRun(makeSkew, shifted, skew, platform);
        double et = energyOf(*triclinic);
        checkRelative(et, energyOf(*triclinicReference), DensityTest::tolerances(platform).energy, "a triclinic box at the reduced-form limits on " + name);
        checkRelative(energyOf(*translated), et, DensityTest::tolerances(platform).invarianceEnergy, "lattice translations in the triclinic box on " + name);
    });
}

} // namespace

void runTests(const string& platformName) {
    testedPlatform = platformName;
    unsetenv("OPENMM_DENSITY_CPU_TABLES");
    unsetenv("OPENMM_DENSITY_CPU_ISA");
    testDiscretePastEnd();
    testContinuousOutsideRange();
    testAllAtOnePoint();
    testFewParticles();
    testLargeTypeAndWeights();
    testTypesChanged();
    testNaNParameterAndPositions();
    testBlowUp();
    testPeriodicExtremes();
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
