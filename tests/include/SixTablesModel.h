#ifndef OPENMM_DENSITY_SIX_TABLES_MODEL_H_
#define OPENMM_DENSITY_SIX_TABLES_MODEL_H_

/* A two-type periodic model that uses each of OpenMM's six tabulated-function classes in F, f
 * and phi: the one model the GPU tests use to cover every table kind (TestOpenCLDensity
 * compares it with Reference; TestCudaSource compiles its device source). */

#include "CustomDensityForce.h"
#include "openmm/TabulatedFunction.h"
#include <cmath>
#include <vector>

namespace DensityTest {

/** The force with its tables and functions, cutoff 1.2 nm (CutoffPeriodic), no particles yet. */
inline DensityPlugin::CustomDensityForce* makeSixTablesForce() {
    using namespace OpenMM;
    DensityPlugin::CustomDensityForce* force = new DensityPlugin::CustomDensityForce();
    std::vector<double> values1, values2, values3;
    for (int i = 0; i <= 40; i++)
        values1.push_back(std::exp(-3.0 * i / 40.0) * (1 - i / 40.0));
    force->addTabulatedFunction("shape", new Continuous1DFunction(values1, 0.0, 1.2));
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 5; j++)
            values2.push_back(0.1 * (i + 1) + 0.05 * j * j);
    force->addTabulatedFunction("surface", new Continuous2DFunction(6, 5, values2, 0.0, 1.2, 0.0, 2.0));
    for (int i = 0; i < 4 * 4 * 4; i++)
        values3.push_back(0.01 * (i % 7) + 0.02 * (i / 16));
    force->addTabulatedFunction("volume", new Continuous3DFunction(4, 4, 4, values3, 0.0, 1.2, 0.0, 1.0, 0.0, 1.0));
    force->addTabulatedFunction("perType", new Discrete1DFunction({0.8, 1.1}));
    force->addTabulatedFunction("perPair", new Discrete2DFunction(2, 2, {1.0, 0.6, 0.6, 1.4}));
    force->addTabulatedFunction("cube", new Discrete3DFunction(1, 1, 2, {0.25, 0.5}));
    force->setEmbeddingFunction("perType(0)*rho^2 - cube(0,0,1)*sqrt(rho+1)", 0);
    force->setEmbeddingFunction("perType(1)*rho^2 - cube(0,0,0)*rho", 1);
    force->setDensityFunction("perPair(0,1)*shape(r)", -1, -1);
    force->setDensityFunction("shape(r)*surface(r, 1.5)", 0, 0);
    force->setPairFunction("0.2*surface(r, 0.3)*(1-r/1.2)^2 + volume(r, 0.5, 0.5)*(1-r/1.2)^3", -1, -1);
    force->setNonbondedMethod(DensityPlugin::CustomDensityForce::CutoffPeriodic);
    force->setCutoffDistance(1.2);
    return force;
}

} // namespace DensityTest

#endif
