#ifndef OPENMM_CUSTOM_DENSITY_FORCE_PROXY_H_
#define OPENMM_CUSTOM_DENSITY_FORCE_PROXY_H_

/* openmm-density: XML serialization of CustomDensityForce.
 * Licensed under the MIT licence (see LICENSE). */

#include "internal/windowsExportDensity.h"
#include "openmm/serialization/SerializationProxy.h"

namespace DensityPlugin {

/**
 * The SerializationProxy of CustomDensityForce (type name "CustomDensityForce").
 * It records every setting of the force: force group, name, nonbonded method, cutoff,
 * self density, the embedding / density / pair function settings (general and
 * per-type), global parameters with their defaults, energy parameter derivatives,
 * tabulated functions and particles.
 *
 * Format version 1.  deserialize() refuses any other version with an OpenMMException.
 */
class OPENMM_EXPORT_DENSITY CustomDensityForceProxy : public OpenMM::SerializationProxy {
public:
    /** The format version written by serialize(). */
    static const int Version = 1;
    CustomDensityForceProxy();
    void serialize(const void* object, OpenMM::SerializationNode& node) const override;
    void* deserialize(const OpenMM::SerializationNode& node) const override;
};

} // namespace DensityPlugin

/**
 * Register the CustomDensityForce serialization proxy with OpenMM.  Safe to call any
 * number of times (it registers once).  libOpenMMDensity calls it itself when it is
 * loaded; the kernel plugins call it too, so loading our plugin directory is enough
 * for XmlSerializer to read and write CustomDensityForce.
 */
extern "C" OPENMM_EXPORT_DENSITY void registerCustomDensitySerializationProxies();

#endif
