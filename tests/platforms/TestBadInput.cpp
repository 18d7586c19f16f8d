/* Bad input gets an OpenMMException whose message names the problem: never a crash,
 * never a silent NaN.  Each check prints the message it saw. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "openmm/Context.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static string lower(string s) {
    transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return (char) tolower(c); });
    return s;
}

/**
 * Assert that body throws an OpenMMException whose message, for every group of strings in
 * groups, contains at least one string of that group (case-insensitive): a looser
 * DensityTest::assertThrowsWith that also prints the message and fails on any other exception.
 */
static void expectError(function<void()> body, const vector<vector<string> >& groups, const string& what) {
    string message;
    bool thrown = false;
    try {
        body();
    }
    catch (const OpenMMException& e) {
        message = e.what();
        thrown = true;
    }
    catch (const exception& e) {
        throw OpenMMException("for " + what + " expected an OpenMMException, got another exception: " + e.what());
    }
    if (!thrown)
        throw OpenMMException("for " + what + " expected an OpenMMException, none was thrown");
    cout << "[" << what << "] " << message << endl;
    string low = lower(message);
    for (const vector<string>& group : groups) {
        bool found = false;
        for (const string& s : group)
            found = found || low.find(lower(s)) != string::npos;
        if (!found) {
            string list;
            for (const string& s : group)
                list += " '" + s + "'";
            throw OpenMMException("for " + what + " expected a message containing one of" + list + ", got: " + message);
        }
    }
}

/** A small valid system: n particles on a line, one type, with a density force. */
struct Setup {
    System system;
    CustomDensityForce* force;
    vector<Vec3> positions;
    explicit Setup(int n = 4) {
        force = new CustomDensityForce();
        force->setEmbeddingFunction("(rho-1)^2");
        force->setDensityFunction("lucy3d(r,1.5)");
        for (int i = 0; i < n; i++) {
            system.addParticle(1.0);
            positions.push_back(Vec3(0.4 * i, 0.1 * i * i, 0));
        }
        system.addForce(force);
    }
    void addParticles() {
        for (int i = 0; i < system.getNumParticles(); i++)
            force->addParticle(0, 1.0);
    }
};

/** Create a Context on a platform and evaluate energy and forces. */
static double evaluate(Setup& setup, const string& platformName) {
    VerletIntegrator integrator(0.001);
    Context context(setup.system, integrator, Platform::getPlatformByName(platformName));
    context.setPositions(setup.positions);
    State state = context.getState(State::Energy | State::Forces);
    return state.getPotentialEnergy();
}

/** expectError for one change to the valid Setup (its particles added after the change): a
 * Context on the platform is made and evaluated. */
static void expectSetupError(const string& platformName, function<void(Setup&)> change, const vector<vector<string> >& groups,
                             const string& what) {
    expectError([&]() {
        Setup setup;
        change(setup);
        setup.addParticles();
        evaluate(setup, platformName);
    }, groups, what + " (" + platformName + ")");
}

/** The words a message about a bad support radius h of a built-in kernel must contain. */
static const vector<vector<string> > BadSupportRadius = {
    {"h =", "h=", " h ", "support radius", "h must", "(r, h)", "(r,h)"},
    {"positive", "> 0", ">0", "non-positive", "nonpositive", "negative", "zero", "invalid"}};

/** The words a message about an unknown variable must contain (and the variable, in one of its quotings). */
static vector<vector<string> > unknownVariable(const string& name) {
    return {{"unknown", "undefined", "unrecognized", "not defined"}, {"'" + name + "'", "\"" + name + "\"", " " + name + " ", "variable " + name}};
}

static void testExpressions(const string& platformName) {
    // A valid setup works (so that the failures below are caused by what each changes).
    {
        Setup setup;
        setup.addParticles();
        double e = evaluate(setup, platformName);
        ASSERT(std::isfinite(e));
    }
    expectSetupError(platformName, [](Setup& s) { s.force->setEmbeddingFunction("(rho-1"); },
                     {{"parse", "syntax", "parenthes"}, {"(rho-1", "embedding"}}, "syntax error in the embedding function");
    expectSetupError(platformName, [](Setup& s) { s.force->setDensityFunction("lucy3d(r,1.5)*"); },
                     {{"parse", "syntax", "unexpected"}, {"lucy3d(r,1.5)*", "density"}}, "syntax error in the density function");
    expectSetupError(platformName, [](Setup& s) { s.force->setEmbeddingFunction("rho*q"); }, unknownVariable("q"),
                     "unknown variable q in the embedding function");
    // rho is the embedding function's variable only.
    vector<vector<string> > rhoInDensity = unknownVariable("rho");
    rhoInDensity.push_back({"density"});
    expectSetupError(platformName, [](Setup& s) { s.force->setDensityFunction("lucy3d(r,1.5)*rho"); }, rhoInDensity,
                     "rho in the density function");
    expectSetupError(platformName, [](Setup& s) { s.force->setPairFunction("exp(-r/sigma)"); },
                     {{"unknown", "undefined", "unrecognized", "not defined"}, {"sigma"}}, "unknown variable sigma in the pair function");
    expectSetupError(platformName, [](Setup& s) { s.force->setDensityFunction("nosuchfunction(r)"); }, {{"nosuchfunction"}},
                     "unknown function");
}

static void testTypes(const string& platformName) {
    string where = " (" + platformName + ")";
    // Functions only for type 0; a particle of type 1.
    expectError([&]() {
        System system;
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("rho^2", 0);
        force->setDensityFunction("lucy3d(r,1.5)", 0, 0);
        for (int i = 0; i < 3; i++)
            system.addParticle(1.0);
        force->addParticle(0);
        force->addParticle(1);
        force->addParticle(0);
        system.addForce(force);
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(platformName));
        context.setPositions({Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0)});
        context.getState(State::Energy);
    }, {{"type 1"}}, "a type without functions" + where);
    // An embedding function for type 1 but no density function for the (0,1) pair.
    expectError([&]() {
        System system;
        CustomDensityForce* force = new CustomDensityForce();
        force->setEmbeddingFunction("rho^2");
        force->setDensityFunction("lucy3d(r,1.5)", 0, 0);
        force->setDensityFunction("lucy3d(r,1.5)", 1, 1);
        for (int i = 0; i < 2; i++)
            system.addParticle(1.0);
        force->addParticle(0);
        force->addParticle(1);
        system.addForce(force);
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(platformName));
        context.setPositions({Vec3(0, 0, 0), Vec3(0.5, 0, 0)});
        context.getState(State::Energy);
    }, {{"density"}, {"(0, 1)", "(0,1)", "0 and 1"}}, "a pair of types without a density function" + where);
}

static void testGeometry(const string& platformName) {
    string where = " (" + platformName + ")";
    expectSetupError(platformName, [](Setup& s) {
        s.system.setDefaultPeriodicBoxVectors(Vec3(4, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 4));
        s.force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        s.force->setCutoffDistance(2.5);
    }, {{"cutoff"}, {"box"}}, "cutoff 2.5 above half the box 4");
    // The box made too small in a running Context.
    expectError([&]() {
        Setup setup;
        setup.addParticles();
        setup.system.setDefaultPeriodicBoxVectors(Vec3(6, 0, 0), Vec3(0, 6, 0), Vec3(0, 0, 6));
        setup.force->setNonbondedMethod(CustomDensityForce::CutoffPeriodic);
        setup.force->setCutoffDistance(2.5);
        VerletIntegrator integrator(0.001);
        Context context(setup.system, integrator, Platform::getPlatformByName(platformName));
        context.setPositions(setup.positions);
        context.getState(State::Energy);
        context.setPeriodicBoxVectors(Vec3(4, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 4));
        context.getState(State::Energy);
    }, {{"cutoff"}, {"box"}}, "box shrunk below twice the cutoff in a Context" + where);
    expectError([&]() {
        Setup setup(3);
        setup.force->addParticle(0);
        setup.force->addParticle(0);
        evaluate(setup, platformName);
    }, {{"particle"}, {"2"}, {"3"}}, "force with 2 particles, System with 3" + where);
    expectError([&]() {
        Setup setup(3);
        for (int i = 0; i < 4; i++)
            setup.force->addParticle(0);
        evaluate(setup, platformName);
    }, {{"particle"}, {"4"}, {"3"}}, "force with 4 particles, System with 3" + where);
    // NaN coordinates: the energy and forces must not come back as NaN.
    for (int method = 0; method < 3; method++) {
        for (int what = 0; what < 2; what++) {
            expectError([&]() {
                Setup setup;
                setup.addParticles();
                if (method == 2)
                    setup.system.setDefaultPeriodicBoxVectors(Vec3(4, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 4));
                setup.force->setNonbondedMethod((CustomDensityForce::NonbondedMethod) method);
                setup.force->setCutoffDistance(1.5);
                VerletIntegrator integrator(0.001);
                Context context(setup.system, integrator, Platform::getPlatformByName(platformName));
                setup.positions[2][1] = numeric_limits<double>::quiet_NaN();
                context.setPositions(setup.positions);
                State state = context.getState(what == 0 ? State::Energy : State::Forces);
                cout << "  (no exception; energy " << state.getPotentialEnergy() << ")" << endl;
            }, {{"nan", "not finite", "non-finite", "infinite"}},
            string("NaN coordinate, ") + (what == 0 ? "energy" : "forces") + ", method " + to_string(method) + where);
        }
    }
}

static void testKernelArguments(const string& platformName) {
    string where = " (" + platformName + ")";
    const double badValues[] = {0.0, -1.0};
    for (double hh : badValues)
        expectSetupError(platformName, [hh](Setup& s) {
            s.force->addGlobalParameter("hh", hh);
            s.force->setDensityFunction("lucy2d(r,hh)");
        }, BadSupportRadius, "lucy2d(r,hh) with hh = " + to_string(hh));
    // Set to a bad value in a running Context.
    expectError([&]() {
        Setup setup;
        setup.force->addGlobalParameter("hh", 1.5);
        setup.force->setDensityFunction("wendland3d(r,hh)");
        setup.addParticles();
        VerletIntegrator integrator(0.001);
        Context context(setup.system, integrator, Platform::getPlatformByName(platformName));
        context.setPositions(setup.positions);
        context.getState(State::Energy);
        context.setParameter("hh", -0.5);
        context.getState(State::Energy | State::Forces);
    }, BadSupportRadius, "wendland3d(r,hh) after setParameter(hh, -0.5)" + where);
    // A literal non-positive h.
    expectSetupError(platformName, [](Setup& s) { s.force->setPairFunction("monaghan3d(r,0)"); }, BadSupportRadius,
                     "monaghan3d(r,0) in the pair function");
}

static void testArguments(const string& platformName) {
    // The force rejects these itself (now or when a Context is made).
    auto contextOf = [&](System& system) {
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(platformName));
    };
    // One particle, F = rho, f = lucy3d(r,1), changed by change (which adds the particle),
    // then a Context made.
    auto expectForceError = [&](function<void(CustomDensityForce&)> change, const vector<vector<string> >& groups,
                                const string& what) {
        expectError([&]() {
            System system;
            system.addParticle(1.0);
            CustomDensityForce* force = new CustomDensityForce();
            system.addForce(force);
            force->setEmbeddingFunction("rho");
            force->setDensityFunction("lucy3d(r,1)");
            change(*force);
            contextOf(system);
        }, groups, what);
    };
    expectForceError([](CustomDensityForce& f) { f.addParticle(-1, 1.0); }, {{"type"}, {"-1"}}, "addParticle with type -1");
    expectForceError([](CustomDensityForce& f) {
        f.addParticle(0, 1.0);
        f.setParticleParameters(0, -2, 1.0);
    }, {{"type"}, {"-2"}}, "setParticleParameters with type -2");
    expectForceError([](CustomDensityForce& f) {
        f.addParticle(0, 1.0);
        f.setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        f.setCutoffDistance(-1.0);
    }, {{"cutoff"}, {"positive", "negative", "-1"}}, "negative cutoff");
    expectError([]() {
        CustomDensityForce force;
        force.addParticle(0, 1.0);
        int type;
        double m;
        force.getParticleParameters(5, type, m);
    }, {{"index", "range"}, {"5"}}, "particle index out of range");
}

static void runTests(const string& platform) {
    testArguments(platform);
    testExpressions(platform);
    testTypes(platform);
    testGeometry(platform);
    testKernelArguments(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
