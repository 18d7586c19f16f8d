#ifndef OPENMM_REFERENCE_DENSITY_KERNEL_FACTORY_H_
#define OPENMM_REFERENCE_DENSITY_KERNEL_FACTORY_H_

/* Creates the reference kernels of openmm-density. */

#include "openmm/KernelFactory.h"

namespace DensityPlugin {

class ReferenceDensityKernelFactory : public OpenMM::KernelFactory {
public:
    OpenMM::KernelImpl* createKernelImpl(std::string name, const OpenMM::Platform& platform, OpenMM::ContextImpl& context) const override;
};

} // namespace DensityPlugin

#endif
