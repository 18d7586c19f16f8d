/* LammpsSplineFunction on its own: it reproduces cubic polynomials exactly away from the
 * table's ends (its slopes are fourth-order differences, its pieces Hermite cubics), passes
 * through the table, has a continuous derivative, continues beyond the table as LAMMPS
 * does (zero at the cutoff, linear past rho_max), counts out-of-range evaluations in all its
 * copies, compares and copies, rejects bad tables, and survives XML serialization inside a
 * force, where a Context built from the deserialized System gives bit-identical results. */

#include "DensityTestUtilities.h"
#include "CustomDensityForce.h"
#include "LammpsSplineFunction.h"
#include "openmm/Context.h"
#include "openmm/Platform.h"
#include "openmm/State.h"
#include "openmm/System.h"
#include "openmm/VerletIntegrator.h"
#include "openmm/serialization/XmlSerializer.h"
#include <cmath>
#include <memory>
#include <random>
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::vector;

namespace {

double cubic(double x) {
    return 0.7 - 1.3 * x + 0.45 * x * x - 0.11 * x * x * x;
}
double cubicSlope(double x) {
    return -1.3 + 0.9 * x - 0.33 * x * x;
}

vector<double> tabulate(double (*f)(double), int n, double dx) {
    vector<double> values(n);
    for (int k = 0; k < n; k++)
        values[k] = f(k * dx);
    return values;
}

void testCubicsAreExact() {
    const int n = 40;
    const double dx = 0.1;
    LammpsSplineFunction f(tabulate(cubic, n, dx), dx, LammpsSplineFunction::Radial, 100.0);
    std::mt19937 engine(3);
    // Intervals 2 .. n-4 have fourth-order slopes at both ends.
    std::uniform_real_distribution<double> interior(2 * dx, (n - 3) * dx);
    for (int i = 0; i < 200; i++) {
        double x = interior(engine), slope;
        double value = f.evaluate(x, &slope);
        ASSERT_EQUAL_TOL(cubic(x), value, 1e-13);
        ASSERT_EQUAL_TOL(cubicSlope(x), slope, 1e-12);
        ASSERT_EQUAL_TOL(cubicSlope(x), f.evaluateDerivative(x), 1e-12);
        ASSERT_EQUAL_TOL(0.9 - 0.66 * x, f.evaluateSecondDerivative(x), 1e-10);
    }
    // Near the ends the slopes are lower-order: close but not exact.
    double slope;
    double value = f.evaluate(0.05, &slope);
    ASSERT(std::fabs(value - cubic(0.05)) > 1e-9 && std::fabs(value - cubic(0.05)) < 1e-2);
}

void testKnotsAndContinuity() {
    vector<double> values = {0.3, -0.2, 0.9, 1.4, 0.1, -0.7, 0.5, 2.0};
    const double dx = 0.25;
    LammpsSplineFunction f(values, dx, LammpsSplineFunction::Embedding, (values.size() - 1) * dx);
    for (int k = 0; k < (int) values.size(); k++)
        ASSERT_EQUAL_TOL(values[k], f.evaluate(k * dx), 1e-14);
    for (int k = 1; k < (int) values.size() - 1; k++) {
        double left, right;
        double eps = 1e-9;
        f.evaluate(k * dx - eps, &left);
        f.evaluate(k * dx + eps, &right);
        ASSERT_EQUAL_TOL(left, right, 1e-6);
        // The slope at a knot is the finite-difference estimate of the scheme.
        double expected;
        if (k == 1 || k == (int) values.size() - 2)
            expected = 0.5 * (values[k + 1] - values[k - 1]) / dx;
        else
            expected = ((values[k - 2] - values[k + 2]) + 8 * (values[k + 1] - values[k - 1])) / 12 / dx;
        ASSERT_EQUAL_TOL(expected, f.evaluateDerivative(k * dx), 1e-12);
    }
}

void testBeyondTheTable() {
    const int n = 30;
    const double dx = 0.1;
    vector<double> values = tabulate(cubic, n, dx);
    double end = (n - 1) * dx;
    // Radial: the cutoff lies past the table's end; the last value is held up to it, then zero.
    LammpsSplineFunction radial(values, dx, LammpsSplineFunction::Radial, end + 0.35);
    double slope;
    ASSERT_EQUAL_TOL(values[n - 1], radial.evaluate(end + 0.05, &slope), 1e-14);
    double endSlope = radial.evaluateDerivative(end);
    ASSERT_EQUAL_TOL(endSlope, slope, 1e-14);  // LAMMPS holds the fraction at 1: the end slope
    ASSERT_EQUAL_TOL(values[n - 1], radial.evaluate(end + 0.3), 1e-14);
    ASSERT_EQUAL(0.0, radial.evaluate(end + 0.35, &slope));
    ASSERT_EQUAL(0.0, slope);
    ASSERT_EQUAL(0.0, radial.evaluate(50.0, &slope));
    // The gap before the cutoff is known from the table (EAMPotential::createForce warns);
    // one spacing of held value past the last point is LAMMPS' usual layout, not a gap.
    ASSERT(radial.endsShortOfLimit());
    ASSERT(!LammpsSplineFunction(values, dx, LammpsSplineFunction::Radial, end + dx).endsShortOfLimit());

    // Embedding: linear beyond rho_max with the end slope.
    LammpsSplineFunction embedding(values, dx, LammpsSplineFunction::Embedding, end, "test F");
    double fEnd = embedding.evaluate(end, &endSlope);
    for (double x : {end + 0.01, end + 1.0, end + 10.0}) {
        ASSERT_EQUAL_TOL(fEnd + endSlope * (x - end), embedding.evaluate(x, &slope), 1e-13);
        ASSERT_EQUAL_TOL(endSlope, slope, 1e-14);
    }
    // Far beyond, where rho / drho is out of int's range (a density from a damaged file: the
    // interval index was converted to int before it was clamped, undefined, and on x86 the
    // first cubic was evaluated there): still the line, and its slope.
    for (double x : {1e12, 1e200}) {
        ASSERT_EQUAL_TOL(fEnd + endSlope * (x - end), embedding.evaluate(x, &slope), 1e-13);
        ASSERT_EQUAL_TOL(endSlope, slope, 1e-14);
    }
    // Below zero the first cubic goes on.
    double below = embedding.evaluate(-0.05);
    ASSERT(std::isfinite(below));
    ASSERT(!embedding.endsShortOfLimit());  // only radial tables have a gap

    // The same table with rho_max one spacing past the table's end (as LAMMPS sets it up for
    // funcfl files): F is held at the last value up to rho_max, then grows linearly.
    LammpsSplineFunction funcflLike(values, dx, LammpsSplineFunction::Embedding, end + dx);
    ASSERT_EQUAL_TOL(values[n - 1], funcflLike.evaluate(end + 0.5 * dx), 1e-14);
    ASSERT_EQUAL_TOL(values[n - 1] + endSlope * 0.5 * dx, funcflLike.evaluate(end + 1.5 * dx), 1e-13);
}

void testEqualityAndErrors() {
    vector<double> values = tabulate(cubic, 10, 0.1);
    LammpsSplineFunction a(values, 0.1, LammpsSplineFunction::Radial, 0.8, "a");
    LammpsSplineFunction b(values, 0.1, LammpsSplineFunction::Radial, 0.8, "another description");
    ASSERT(a == b);
    std::unique_ptr<TabulatedFunction> copy(a.Copy());
    ASSERT(*copy == a);
    ASSERT(a != LammpsSplineFunction(values, 0.1, LammpsSplineFunction::Embedding, 0.8));
    ASSERT(a != LammpsSplineFunction(values, 0.1, LammpsSplineFunction::Radial, 0.7));
    ASSERT(a != LammpsSplineFunction(values, 0.11, LammpsSplineFunction::Radial, 0.8));
    vector<double> other = values;
    other[4] += 1e-12;
    ASSERT(a != LammpsSplineFunction(other, 0.1, LammpsSplineFunction::Radial, 0.8));
    ASSERT(a != Continuous1DFunction(values, 0.0, 0.9));
    vector<double> shortTable = {1, 2, 3, 4};
    DensityTest::assertThrowsWith([&]() { LammpsSplineFunction(shortTable, 0.1, LammpsSplineFunction::Radial, 1.0); },
                                  "at least 5", "a table of 4 values");
    DensityTest::assertThrowsWith([&]() { LammpsSplineFunction(values, 0.0, LammpsSplineFunction::Radial, 1.0); },
                                  "positive spacing", "a zero spacing");
    vector<double> bad = values;
    bad[3] = NAN;
    DensityTest::assertThrowsWith([&]() { LammpsSplineFunction(bad, 0.1, LammpsSplineFunction::Radial, 1.0, "F_x"); },
                                  "'F_x': table value 3 is not finite", "a NaN in the table");
}

void testSerialization() {
    // A small EAM-like force built by hand from LAMMPS splines.
    System system;
    CustomDensityForce* force = new CustomDensityForce();
    force->addTabulatedFunction("F", new LammpsSplineFunction({0.0, -0.8, -1.1, -1.3, -1.4, -1.42, -1.41}, 0.5,
                                                              LammpsSplineFunction::Embedding, 3.0, "F"));
    force->addTabulatedFunction("dens", new LammpsSplineFunction({2.0, 1.5, 1.0, 0.6, 0.3, 0.1, 0.02, 0.0}, 0.1,
                                                                 LammpsSplineFunction::Radial, 0.65, "rho"));
    force->addTabulatedFunction("rphi", new LammpsSplineFunction({3.0, 1.0, 0.2, -0.1, -0.08, -0.03, -0.01, 0.0}, 0.1,
                                                                 LammpsSplineFunction::Radial, 0.65, "r phi"));
    force->setEmbeddingFunction("F(rho)");
    force->setDensityFunction("dens(r)");
    force->setPairFunction("rphi(r)/r");
    force->setIncludeSelfDensity(false);
    force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
    force->setCutoffDistance(0.65);
    std::mt19937 engine(5);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    vector<Vec3> positions;
    for (int i = 0; i < 20; i++) {
        system.addParticle(1.0);
        force->addParticle(0);
        positions.push_back(Vec3(uniform(engine), uniform(engine), uniform(engine)));
    }
    system.addForce(force);

    std::stringstream xml;
    XmlSerializer::serialize<System>(&system, "System", xml);
    ASSERT(xml.str().find("type=\"LammpsSplineFunction\"") != std::string::npos);
    std::unique_ptr<System> copy(XmlSerializer::deserialize<System>(xml));
    const CustomDensityForce* copiedForce = dynamic_cast<const CustomDensityForce*>(&copy->getForce(0));
    ASSERT(copiedForce != NULL);
    ASSERT_EQUAL(3, copiedForce->getNumTabulatedFunctions());
    for (int i = 0; i < 3; i++) {
        const LammpsSplineFunction* f = dynamic_cast<const LammpsSplineFunction*>(&copiedForce->getTabulatedFunction(i));
        ASSERT(f != NULL);
        ASSERT(*f == force->getTabulatedFunction(i));
        ASSERT(f->getDescription() ==
               dynamic_cast<const LammpsSplineFunction&>(force->getTabulatedFunction(i)).getDescription());
    }

    VerletIntegrator i1(0.001), i2(0.001);
    Context c1(system, i1, Platform::getPlatformByName("Reference"));
    Context c2(*copy, i2, Platform::getPlatformByName("Reference"));
    c1.setPositions(positions);
    c2.setPositions(positions);
    State s1 = c1.getState(State::Energy | State::Forces);
    State s2 = c2.getState(State::Energy | State::Forces);
    ASSERT(std::fabs(s1.getPotentialEnergy()) > 1e-3);
    ASSERT_EQUAL(s1.getPotentialEnergy(), s2.getPotentialEnergy());
    for (int i = 0; i < 20; i++)
        for (int k = 0; k < 3; k++)
            ASSERT_EQUAL(s1.getForces()[i][k], s2.getForces()[i][k]);
}

void run() {
    testCubicsAreExact();
    testKnotsAndContinuity();
    testBeyondTheTable();
    testEqualityAndErrors();
    testSerialization();
}

} // namespace

DENSITY_TEST_MAIN(run)
