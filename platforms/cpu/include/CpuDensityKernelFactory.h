#ifndef OPENMM_CPU_DENSITY_KERNEL_FACTORY_H_
#define OPENMM_CPU_DENSITY_KERNEL_FACTORY_H_

/* Creates the CPU platform's kernels of openmm-density. */

#include "openmm/KernelFactory.h"

namespace DensityPlugin {

class CpuDensityKernelFactory : public OpenMM::KernelFactory {
public:
    OpenMM::KernelImpl* createKernelImpl(std::string name, const OpenMM::Platform& platform, OpenMM::ContextImpl& context) const override;
};

} // namespace DensityPlugin

#endif
