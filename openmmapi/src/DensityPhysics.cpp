/* The reports of the shared physics (internal/DensityPhysics.h). */

#include "internal/DensityPhysics.h"
#include "openmm/OpenMMException.h"
#include <sstream>

void DensityPlugin::throwNotFinite(const char* what, int particle, double rho) {
    std::stringstream message;
    message << "CustomDensityForce: the " << what << " of particle " << particle << " is not finite (rho = " << rho
            << "); check the embedding and density functions for this density";
    throw OpenMM::OpenMMException(message.str());
}
