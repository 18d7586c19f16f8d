/* The platform-neutral model (internal/DensityModel.h): built-in kernels expanded into plain
 * Lepton expressions with the values and derivatives of SmoothingKernel, EAM tables as generic
 * piecewise cubics with LammpsSplineFunction's values, shared work for shared expressions, and
 * the inputs Lepton cannot take (constants that fold to NaN or infinity, which make its
 * optimizer loop; nesting deep enough to overflow its recursive parser) refused with a clear
 * error on every platform; a periodic Continuous1DFunction kept periodic. */

#include "CustomDensityForce.h"
#include "DensityTestUtilities.h"
#include "LammpsSplineFunction.h"
#include "internal/DensityModel.h"
#include "internal/PiecewiseCubicFunction.h"
#include "internal/SmoothingKernel.h"
#include "lepton/Operation.h"
#include "openmm/Context.h"
#include "openmm/CustomNonbondedForce.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

using namespace DensityPlugin;
using namespace OpenMM;
using namespace std;

static bool callsCustomFunction(const Lepton::ExpressionTreeNode& node) {
    if (node.getOperation().getId() == Lepton::Operation::CUSTOM)
        return true;
    for (const Lepton::ExpressionTreeNode& child : node.getChildren())
        if (callsCustomFunction(child))
            return true;
    return false;
}

static void require(bool condition, const string& what) {
    if (!condition)
        throw OpenMMException("failed: " + what);
}

static void testKernelsExpanded() {
    // Each kernel as the density function, with h a global parameter (derivative requested).
    for (const string& name : SmoothingKernel::names()) {
        CustomDensityForce force;
        force.addGlobalParameter("h", 0.7);
        force.addEnergyParameterDerivative("h");
        force.setEmbeddingFunction("rho^2");
        force.setDensityFunction(name + "(r,h)");
        force.addParticle(0, 1.0);
        DensityModel model(force);
        const DensityFunction& f = model.getDensity(0, 0);
        require(!callsCustomFunction(f.value.getRootNode()) && !callsCustomFunction(f.derivative.getRootNode()) &&
                    !callsCustomFunction(f.parameterDerivatives[0].getRootNode()),
                name + " is expanded into plain operations");
        require(f.parameters == vector<string>{"h"} && f.supportChecks.size() == 1, name + ": h found in the tree and checked");
        SmoothingKernel kernel = SmoothingKernel::byName(name);
        double worst = 0;
        for (double h : {0.3, 0.7, 1.9})
            for (int k = 0; k <= 120; k++) {
                double r = 1.1 * h * k / 120.0;
                map<string, double> at = {{"r", r}, {"h", h}};
                double w0 = kernel.value(0.0, h), slope = w0 / h;
                worst = max(worst, fabs(f.value.evaluate(at) - kernel.value(r, h)) / w0);
                worst = max(worst, fabs(f.derivative.evaluate(at) - kernel.derivativeR(r, h)) / slope);
                worst = max(worst, fabs(f.parameterDerivatives[0].evaluate(at) - kernel.derivativeH(r, h)) / slope);
            }
        cout << "  " << name << ": largest difference from SmoothingKernel (value, d/dr, d/dh) " << worst << " of its scale" << endl;
        require(worst <= 1e-14, name + " expanded equals SmoothingKernel to round-off");
    }
}

static void testPiecewiseCubic() {
    // A LammpsSplineFunction and the generic cubic the model makes of it agree everywhere,
    // inside the table, between the last knot and the cutoff, beyond both, and below 0.
    vector<double> values;
    for (int k = 0; k < 40; k++)
        values.push_back(exp(-0.1 * k) * cos(0.3 * k));
    for (LammpsSplineFunction::Extrapolation kind : {LammpsSplineFunction::Radial, LammpsSplineFunction::Embedding}) {
        LammpsSplineFunction spline(values, 0.05, kind, kind == LammpsSplineFunction::Radial ? 2.1 : 1.9);
        unique_ptr<PiecewiseCubicFunction> cubic(spline.createPiecewiseCubic());
        require(cubic->getNumIntervals() == 39 && cubic->getSpacing() == 0.05 && cubic->getOrigin() == 0.0, "the cubic's grid");
        for (int k = -20; k <= 2400; k++) {
            double x = 0.001 * k, d1, d2;
            double v1 = spline.evaluate(x, &d1), v2 = cubic->evaluate(x, d2);
            require(v1 == v2, "value at " + to_string(x));
            require(fabs(d1 - d2) <= 1e-13 * (1 + fabs(d1)), "derivative at " + to_string(x));
            require(fabs(spline.evaluateSecondDerivative(x) - cubic->evaluateSecondDerivative(x)) <= 1e-12, "second derivative");
        }
        // An embedding table's cubic watches [0, rho_max] (kernels count densities outside it,
        // per Context); a radial one watches nothing (its gap is known when the force is built).
        bool embedding = (kind == LammpsSplineFunction::Embedding);
        require(cubic->isWatched() == embedding, "only embedding tables are watched");
        require(cubic->isWatchedOutside(1.95) == embedding && cubic->isWatchedOutside(-0.01) == embedding &&
                    !cubic->isWatchedOutside(1.0) && !cubic->isWatchedOutside(0.0) && !cubic->isWatchedOutside(1.9),
                "the watched range of the cubic is [0, rho_max]");
    }
}

static void testSharedFunctions() {
    // Twenty types with the same expressions: one embedding, one density, one pair function.
    CustomDensityForce force;
    force.setEmbeddingFunction("sqrt(rho)");
    force.setDensityFunction("exp(-r)");
    force.setPairFunction("1/r");
    force.setPairFunction("2/r", 3, 5);
    for (int i = 0; i < 20; i++)
        force.addParticle(i, 1.0);
    DensityModel model(force);
    require(model.getNumFunctions() == 4, "20 types sharing expressions share 4 functions, found " + to_string(model.getNumFunctions()));
    require(model.getPairIndex(3, 5) == model.getPairIndex(5, 3) && model.getPairIndex(3, 5) != model.getPairIndex(3, 4),
            "pair functions are symmetric and specific settings kept");
}

/** A two-particle System with the given functions; evaluates it on platform. */
static double evaluate(const string& F, const string& f, const string& phi, const string& platform) {
    System system;
    system.addParticle(1.0);
    system.addParticle(1.0);
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction(F);
    force->setDensityFunction(f);
    if (!phi.empty())
        force->setPairFunction(phi);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(1.0);
    force->addParticle(0, 1.0);
    force->addParticle(0, 1.0);
    system.addForce(force);
    VerletIntegrator integrator(0.001);
    Context context(system, integrator, Platform::getPlatformByName(platform));
    context.setPositions({Vec3(0, 0, 0), Vec3(0.5, 0, 0)});
    return context.getState(State::Energy | State::Forces).getPotentialEnergy();
}

static void testNotFiniteConstants(const string& platform) {
    // Each would make Lepton's optimizer loop forever; each must be refused at once.
    const char* bad[] = {"log(-2.3)", "0/0", "sqrt(-1)", "log(0)*0", "1/0", "exp(1000)"};
    for (const char* constant : bad) {
        string c = constant;
        const vector<vector<string> > cases = {{"0.5*(rho-1)^2", c, ""},
                                               {"0.5*(rho-1)^2+" + c, "exp(-r)", ""},
                                               {"0.5*(rho-1)^2", "exp(-r)", "r*(" + c + ")"},
                                               {"0.5*(rho-1)^2", "a*exp(-r); a=" + c, ""},
                                               {"0.5*(rho-1)^2", "exp(-r)*select(step(r-2), " + c + ", 1)", ""}};
        for (const vector<string>& functions : cases)
            DensityTest::assertThrowsWith([&]() { evaluate(functions[0], functions[1], functions[2], platform); }, "not finite",
                                          "F = " + functions[0] + ", f = " + functions[1] + ", phi = " + functions[2] + " on " + platform);
    }
    // A finite constant that only looks odd is fine.
    double folded = 4 * (1 + exp(-0.5));
    require(fabs(evaluate("rho", "exp(-r)*log(exp(2))", "", platform) - folded) < DensityTest::tolerances(platform).handEnergy * folded,
            "log(exp(2)) folds to 2");
}

static void testNesting(const string& platform) {
    string deep(100000, '(');
    deep += "r" + string(100000, ')');
    DensityTest::assertThrowsWith([&]() { evaluate("rho", deep, "", platform); }, "nests parentheses 100000 deep",
                                  "10^5 parentheses on " + platform);
    string sum = "r";
    for (int k = 0; k < 20000; k++)
        sum += "+r";
    DensityTest::assertThrowsWith([&]() { evaluate("rho", sum, "", platform); }, "20000 operators", "a sum of 20001 terms on " + platform);
    // Nesting within the limits works and means what it says.
    string fine = string(DensityModel::MaxNesting - 1, '(') + "exp(-r)" + string(DensityModel::MaxNesting - 1, ')');
    double expected = 2 * (1 + exp(-0.5));
    require(fabs(evaluate("rho", fine, "", platform) - expected) < DensityTest::tolerances(platform).handEnergy * expected,
            "200-deep parentheses evaluate");
}

static void testSharedTablesOnCpu() {
    // Eight types sharing most expressions: the CPU kernel tabulates each distinct function once
    // and copies it to the type pairs that share it; energy and forces must still be those of
    // the Reference kernel, the specific settings included.
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->setEmbeddingFunction("sqrt(rho)");
    force->setEmbeddingFunction("0.5*rho^2", 3);
    force->setDensityFunction("exp(-3*r)*(1-r/0.9)^2");
    force->setDensityFunction("2*exp(-2*r)*(1-r/0.9)^2", 2, 5);
    force->setPairFunction("0.1*(1-r/0.9)^4");
    force->setPairFunction("0.3*(1-r/0.9)^3", 1, 6);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(0.9);
    vector<Vec3> positions;
    for (int i = 0; i < 240; i++) {
        system.addParticle(1.0);
        force->addParticle(i % 8, 1.0);
        positions.push_back(Vec3(0.37 * (i % 7) + 0.01 * (i % 3), 0.41 * ((i / 7) % 6) + 0.013 * (i % 5), 0.39 * (i / 42)));
    }
    system.addForce(force);
    State results[2];
    for (int k = 0; k < 2; k++) {
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(k == 0 ? "Reference" : "CPU"));
        context.setPositions(positions);
        results[k] = context.getState(State::Energy | State::Forces);
        if (k == 1)
            require(force->getKernelDiagnostics(context).at("tabulated") == "1", "the shared-expression model is tabulated on CPU");
    }
    double energyError = DensityTest::relativeDifference(results[0].getPotentialEnergy(), results[1].getPotentialEnergy());
    double scale = 0, forceError = 0;
    for (int i = 0; i < (int) positions.size(); i++) {
        Vec3 a = results[0].getForces()[i], d = results[1].getForces()[i] - a;
        scale = max(scale, sqrt(a.dot(a)));
        forceError = max(forceError, sqrt(d.dot(d)));
    }
    cout << "  8 types sharing expressions: CPU against Reference, energy " << energyError << ", forces " << forceError / scale
         << " (relative)" << endl;
    require(energyError <= 1e-9 && forceError <= 1e-7 * scale, "CPU tables shared between type pairs give the Reference result");
}

static void testPeriodicTable(const string& platform) {
    // A periodic Continuous1DFunction stays periodic (OpenMM 7.7's Copy() drops the flag): phi
    // = ptab(r) near the end of its range, where the periodic and the natural spline differ,
    // against OpenMM's own CustomNonbondedForce with the same table.
    vector<double> values;
    for (int k = 0; k <= 12; k++)
        values.push_back(cos(2 * M_PI * k / 12) + 0.3 * sin(4 * M_PI * k / 12));
    const double r = 0.975;  // in the last of 12 segments of [0, 1]
    auto energyOf = [&](Force* force, const string& platform) {
        System system;
        system.addParticle(1.0);
        system.addParticle(1.0);
        system.addForce(force);
        VerletIntegrator integrator(0.001);
        Context context(system, integrator, Platform::getPlatformByName(platform));
        context.setPositions({Vec3(0, 0, 0), Vec3(r, 0, 0)});
        return context.getState(State::Energy).getPotentialEnergy();
    };
    CustomNonbondedForce* openmm = new CustomNonbondedForce("ptab(r)");
    openmm->addTabulatedFunction("ptab", new Continuous1DFunction(values, 0.0, 1.0, true));
    openmm->addParticle({});
    openmm->addParticle({});
    CustomDensityForce* ours = new CustomDensityForce();
    ours->setEmbeddingFunction("0");
    ours->setDensityFunction("0");
    ours->setPairFunction("ptab(r)");
    ours->addTabulatedFunction("ptab", new Continuous1DFunction(values, 0.0, 1.0, true));
    ours->addParticle(0, 1.0);
    ours->addParticle(0, 1.0);
    // OpenMM's on its Reference platform (its CPU platform sums nonbonded forces in single precision).
    double expected = energyOf(openmm, "Reference"), got = energyOf(ours, platform);
    // The natural spline of these values is 1.5% off here; 1e-6 (relative) leaves room for a
    // GPU's tables, which hold their spline coefficients in float.
    double difference = fabs(got - expected) / fabs(expected);
    require(difference <= 1e-6, "a periodic Continuous1DFunction on " + platform + ": relative difference " + to_string(difference * 1e6) + "e-6");
    cout << "periodic Continuous1DFunction on " << platform << ": " << got << " (OpenMM's CustomNonbondedForce " << expected
         << ", relative difference " << difference << ")" << endl;
}

static void runTests(const string& platform) {
    alarm(300);  // a hang (Lepton's optimizer looping) fails the test instead of stalling ctest
    testKernelsExpanded();
    testPiecewiseCubic();
    testSharedFunctions();
    if (platform == "CPU")
        testSharedTablesOnCpu();  // CPU against Reference
    testNotFiniteConstants(platform);
    testNesting(platform);
    testPeriodicTable(platform);
}

DENSITY_PLATFORM_TEST_MAIN(runTests)
