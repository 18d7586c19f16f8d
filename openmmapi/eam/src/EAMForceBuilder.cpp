/* openmm-density: a CustomDensityForce from EAM tables in LAMMPS' form.
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMForceBuilder.h"
#include "EAMHeaderLines.h"
#include "LammpsSplineFunction.h"
#include "openmm/TabulatedFunction.h"
#include <cstdio>
#include <iostream>
#include <memory>

using namespace DensityPlugin;
using namespace OpenMM;
using std::string;
using std::vector;

namespace {

/** Warn about an r table (values at k spacing) that ends more than a spacing short of the
 * cutoff: LAMMPS holds its last value up to the cutoff, and so does LammpsSplineFunction
 * (parity); OpenMM's spline is zero past its end.  Known here, once, rather than counted at
 * every evaluation. */
void warnIfShortOfCutoff(const std::vector<double>& values, double spacing, double cutoff, bool lammpsInterpolation,
                         const std::string& description) {
    LammpsSplineFunction table(values, spacing, LammpsSplineFunction::Radial, cutoff, description);
    if (!table.endsShortOfLimit())
        return;
    std::cerr << "openmm-density warning: the EAM table '" << description << "' ends at r = " << (values.size() - 1) * spacing
              << " Angstrom, more than a spacing short of the cutoff " << cutoff << " Angstrom; "
              << (lammpsInterpolation ? "its last value is used up to the cutoff, as LAMMPS does"
                                      : "OpenMM's spline (lammpsInterpolation = false) is zero beyond it, LAMMPS uses the last value")
              << "." << std::endl;
}

/** A number as expression text, to the last bit. */
string numberText(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof(buffer), "%.17g", x);
    return buffer;
}

} // namespace

CustomDensityForce* DensityPlugin::buildEAMForce(const EAMPotential::Tables& t, const EAMForceRequest& request) {
    const string kj = numberText(EAMPotential::KJPerEV);
    const string toAngstrom = "(10*r)";
    const vector<string>& names = request.elementNames;

    std::unique_ptr<CustomDensityForce> force(new CustomDensityForce());
    force->setName("EAM");
    force->setNonbondedMethod(request.method);
    force->setCutoffDistance(t.cutoff / EAMPotential::AngstromPerNm);
    force->setIncludeSelfDensity(false);

    // A table as a tabulated function of the force: LAMMPS' spline or OpenMM's.
    auto addTable = [&](const string& name, const vector<double>& values, double spacing, bool embedding,
                        const string& description) {
        if (!embedding)
            warnIfShortOfCutoff(values, spacing, t.cutoff, request.lammpsInterpolation, description);
        TabulatedFunction* function;
        if (request.lammpsInterpolation)
            function = new LammpsSplineFunction(values, spacing,
                                                embedding ? LammpsSplineFunction::Embedding : LammpsSplineFunction::Radial,
                                                embedding ? t.rhomax : t.cutoff, description);
        else
            function = new Continuous1DFunction(values, 0.0, (values.size() - 1) * spacing);
        force->addTabulatedFunction(name, function);
    };

    for (int a : request.elementsInUse) {
        const string& A = names[a];
        string name = "eamF_" + indexText(a);
        addTable(name, t.embedding[a], t.drho, true, A + ": embedding energy F(rho) (eV)");
        if (request.lammpsInterpolation)
            force->setEmbeddingFunction(kj + "*" + name + "(rho)", a);
        else {
            // OpenMM's spline is zero outside its table: continue F linearly past its end.
            const vector<double>& f = t.embedding[a];
            int last = f.size() - 1;
            double end = last * t.drho;
            double slope = (f[last] - f[last - 1]) / t.drho;
            force->setEmbeddingFunction(kj + "*select(step(rho-" + numberText(end) + "), " + numberText(f[last]) + "+" +
                                            numberText(slope) + "*(rho-" + numberText(end) + "), " + name + "(rho))",
                                        a);
        }
        if (!request.perPairDensity) {
            string densityName = "eamRho_" + indexText(a);
            addTable(densityName, t.density[a][a], t.dr, false, A + ": density rho(r)");
        }
    }
    for (int a : request.elementsInUse)
        for (int b : request.elementsInUse) {
            string densityName;
            if (request.perPairDensity) {
                densityName = "eamRho_" + indexText(a) + "_" + indexText(b);
                addTable(densityName, t.density[a][b], t.dr, false, names[b] + " at " + names[a] + ": density rho(r)");
            }
            else
                densityName = "eamRho_" + indexText(b);
            force->setDensityFunction(densityName + toAngstrom, a, b);
            if (b < a)
                continue;
            string pairName = "eamRPhi_" + indexText(a) + "_" + indexText(b);
            addTable(pairName, t.rphi[a][b], t.dr, false, names[a] + "-" + names[b] + ": r*phi(r) (eV Angstrom)");
            force->setPairFunction(kj + "*" + pairName + toAngstrom + "/" + toAngstrom, a, b);
        }
    for (int a : request.elementOfEachAtom)
        force->addParticle(a, 1.0);
    return force.release();
}
