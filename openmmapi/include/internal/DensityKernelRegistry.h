#ifndef OPENMM_DENSITY_KERNEL_REGISTRY_H_
#define OPENMM_DENSITY_KERNEL_REGISTRY_H_

/* Which of our kernels serves which OpenMM platform, independent of plugin load order.
 *
 * OpenMM only lets a plugin add a kernel factory to platforms that exist when the plugin's
 * registerKernelFactories() runs.  A platform registered later (OpenMM's own plugins loaded
 * after ours, so a second "CPU" or the first "OpenCL" appears) would lack our kernel, and
 * which kernel a platform got would depend on the order plugins were loaded in.  So each of
 * our plugins only records here which platform name its kernel serves; attachDensityKernelFactories()
 * gives every platform of that name the best recorded kernel.  It runs when a plugin registers
 * and again whenever a Context holding a CustomDensityForce is created (before OpenMM picks or
 * checks the platform), so every platform present at that moment has the same kernel whatever
 * the order in which the plugins and platforms arrived. */

#include "windowsExportDensity.h"
#include <string>

namespace OpenMM {
class KernelFactory;
}

namespace DensityPlugin {

/** How well a kernel suits a platform: a platform gets the highest-ranked kernel recorded for it. */
enum DensityKernelRank {
    /** A kernel that can run on the platform but is not written for it (the Reference kernel on the CPU platform). */
    DensityKernelFallback = 0,
    /** The platform's own kernel. */
    DensityKernelNative = 1
};

/** Makes a new factory for one platform (each Platform owns and deletes the factories it is given). */
typedef OpenMM::KernelFactory* (*DensityKernelFactoryMaker)();

/**
 * Record that makeFactory's kernel serves every platform called platformName, with the given
 * rank, and attach it where it is now the best (see attachDensityKernelFactories).  Called by
 * our plugins' registerKernelFactories().
 */
OPENMM_EXPORT_DENSITY void registerDensityKernelFactory(const std::string& platformName, DensityKernelRank rank,
                                                        DensityKernelFactoryMaker makeFactory);

/**
 * Give every registered OpenMM platform the best kernel recorded for its name, unless it
 * already has that one from us.  Thread-safe against itself; cheap when nothing changed.
 */
OPENMM_EXPORT_DENSITY void attachDensityKernelFactories();

} // namespace DensityPlugin

#endif
