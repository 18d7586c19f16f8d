/* openmm-density: how often a force's LammpsSplineFunction tables were read outside their
 * range (counted by the tables themselves).
 * Licensed under the MIT licence (see LICENSE). */

#include "EAMPotential.h"
#include "LammpsSplineFunction.h"

using namespace DensityPlugin;

long long DensityPlugin::getNumTableEvaluationsOutOfRange(const CustomDensityForce& force) {
    long long count = 0;
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        const LammpsSplineFunction* f = dynamic_cast<const LammpsSplineFunction*>(&force.getTabulatedFunction(i));
        if (f != NULL)
            count += f->getNumOutOfRange();
    }
    return count;
}

void DensityPlugin::resetTableEvaluationsOutOfRange(const CustomDensityForce& force) {
    for (int i = 0; i < force.getNumTabulatedFunctions(); i++) {
        const LammpsSplineFunction* f = dynamic_cast<const LammpsSplineFunction*>(&force.getTabulatedFunction(i));
        if (f != NULL)
            f->resetOutOfRangeCount();
    }
}
