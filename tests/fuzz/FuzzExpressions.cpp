/* Fuzz target: the three expressions of a CustomDensityForce (F, f and phi: the input's first
 * three lines), with a global parameter `a` and tables `tab` (Continuous1DFunction), `disc`
 * (Discrete1DFunction) and `grid` (Continuous2DFunction) available, through the force's
 * validation and one energy evaluation on the Reference and CPU platforms, for a few particles
 * of two types under a cutoff (so the CPU kernel builds its tables).
 *
 * Throughput: a Context costs ~0.1 s to make, and most inputs are invalid.  So every input is
 * first validated (DensityExpressions builds and compiles the model, as each kernel does) and,
 * if valid, evaluated through the model's compiled functions at every pair (the exact terms the
 * host kernels use); only one valid input in 16 goes on to the two Contexts (and one of those
 * in 8 has the CPU kernel build its tables), chosen by a hash of the input. */

#include "FuzzCommon.h"
#include "CustomDensityForce.h"
#include "internal/DensityExpressions.h"
#include "internal/DensityModel.h"
#include "ReferenceTabulatedFunction.h"
#include "internal/ExpressionErrors.h"
#include "openmm/TabulatedFunction.h"
#include <cmath>
#include <memory>
#include <cstddef>
#include <cstdint>

using namespace DensityPlugin;
using namespace OpenMM;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 400)
        return 0;  // long inputs only nest deeper: Lepton's recursion, not ours
    DensityFuzz::loadPlugins();
    std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> lines(3);
    size_t line = 0;
    for (char c : text) {
        if (c == '\n' && line < 2)
            line++;
        else
            lines[line] += c;
    }
    System system;
    std::vector<Vec3> positions = {Vec3(0, 0, 0), Vec3(0.31, 0, 0), Vec3(0, 0.42, 0.1), Vec3(0.2, 0.2, 0.2), Vec3(0.2, 0.2, 0.2)};
    for (size_t i = 0; i < positions.size(); i++)
        system.addParticle(1.0);
    CustomDensityForce* force = new CustomDensityForce();
    system.addForce(force);
    try {
        force->addGlobalParameter("a", 0.7);
        force->addTabulatedFunction("tab", new Continuous1DFunction({1.0, 0.5, 0.2, 0.1, 0.0}, 0.0, 1.0));
        force->addTabulatedFunction("disc", new Discrete1DFunction({1, 2, 3, 4, 5}));
        force->addTabulatedFunction("grid", new Continuous2DFunction(2, 2, {0, 1, 1, 2}, 0, 1, 0, 1));
        force->setEmbeddingFunction(lines[0]);
        force->setDensityFunction(lines[1]);
        force->setPairFunction(lines[2]);
        force->setNonbondedMethod(CustomDensityForce::CutoffNonPeriodic);
        force->setCutoffDistance(0.6);
        for (size_t i = 0; i < positions.size(); i++)
            force->addParticle(i % 2, 1.0 + 0.5 * (i % 3));
    }
    catch (const OpenMMException&) {
        return 0;
    }
    try {
        // OpenMM's Reference evaluators for the tables, as the Reference kernel passes them.
        auto referenceTables = [](const OpenMM::TabulatedFunction& table) -> Lepton::CustomFunction* {
            return OpenMM::createReferenceTabulatedFunction(table);
        };
        DensityExpressions expressions(std::make_shared<DensityModel>(*force), referenceTables);
        // The exact terms at every pair within the cutoff (coincident particles included).
        std::vector<double> rho(positions.size(), 0.0);
        const std::vector<int>& type = expressions.getParticleTypeIndices();
        const std::vector<double>& m = expressions.getParticleWeights();
        double derivative, energy = 0.0;
        for (size_t i = 0; i < positions.size(); i++)
            for (size_t j = i + 1; j < positions.size(); j++) {
                Vec3 d = positions[i] - positions[j];
                double r = std::sqrt(d.dot(d));
                if (r >= 0.6)
                    continue;
                rho[i] += m[j] * expressions.density(type[i], type[j], r, derivative);
                rho[j] += m[i] * expressions.density(type[j], type[i], r, derivative);
                if (expressions.hasPair(type[i], type[j]))
                    energy += expressions.pair(type[i], type[j], r, derivative);
            }
        for (size_t i = 0; i < positions.size(); i++)
            energy += expressions.embedding(type[i], rho[i], m[i], derivative);
        (void) energy;
        clearExpressionError();
    }
    catch (const OpenMMException&) {
        clearExpressionError();
        return 0;  // rejected by validation: the kernels would refuse it the same way
    }
    unsigned hash = 2166136261u;
    for (size_t i = 0; i < size; i++)
        hash = (hash ^ data[i]) * 16777619u;
    if (hash % 16 == 0)
        DensityFuzz::evaluateEverywhere(system, positions, (hash / 16) % 8 == 0);  // tables for one in 8 of these
    return 0;
}
