/* openmm-density: registration of the serialization proxy.
 * Licensed under the MIT licence (see LICENSE).
 *
 * This file is compiled into libOpenMMDensity.  A static object below registers the proxy
 * as soon as the library is loaded (by a program that links it, or as a dependency of one
 * of our kernel plugins loaded with Platform::loadPluginsFromDirectory).  The kernel
 * plugins also call registerCustomDensitySerializationProxies() from
 * registerKernelFactories(): that real symbol reference keeps libOpenMMDensity in their
 * DT_NEEDED even under Debian's --as-needed linking. */

#include "CustomDensityForceProxy.h"
#include "CustomDensityForce.h"
#include "openmm/serialization/SerializationProxy.h"
#include <typeinfo>

using namespace DensityPlugin;

namespace {

bool registerOnce() {
    // The proxy lives as long as the process, like OpenMM's own proxies.
    OpenMM::SerializationProxy::registerProxy(typeid(CustomDensityForce), new CustomDensityForceProxy());
    return true;
}

} // namespace

extern "C" OPENMM_EXPORT_DENSITY void registerCustomDensitySerializationProxies() {
    // A function-local static is initialised exactly once, even with concurrent callers.
    static const bool registered = registerOnce();
    (void) registered;
}

namespace {

struct RegisterAtLoad {
    RegisterAtLoad() {
        registerCustomDensitySerializationProxies();
    }
};

RegisterAtLoad registerAtLoad;

} // namespace
