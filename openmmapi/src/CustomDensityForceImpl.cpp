/* CustomDensityForceImpl: checks a force against its Context and drives the platform kernel. */

#include "internal/CustomDensityForceImpl.h"
#include "CustomDensityKernels.h"
#include "internal/DensityKernelRegistry.h"
#include "internal/DensityModel.h"
#include "internal/NeighborSearch.h"
#include "openmm/OpenMMException.h"
#include "openmm/internal/ContextImpl.h"
#include <sstream>

using namespace DensityPlugin;
using namespace OpenMM;
using std::map;
using std::string;
using std::vector;

CustomDensityForceImpl::CustomDensityForceImpl(const CustomDensityForce& owner) : owner(owner) {
}

CustomDensityForceImpl::~CustomDensityForceImpl() {
}

void CustomDensityForceImpl::initialize(ContextImpl& context) {
    const System& system = context.getSystem();
    if (owner.getNumParticles() != system.getNumParticles()) {
        std::stringstream message;
        message << "CustomDensityForce has " << owner.getNumParticles() << " particles but the System has "
                << system.getNumParticles() << " (call addParticle once per particle of the System)";
        throw OpenMMException(message.str());
    }
    if (owner.getNonbondedMethod() == CustomDensityForce::CutoffPeriodic) {
        Vec3 box[3];
        system.getDefaultPeriodicBoxVectors(box[0], box[1], box[2]);
        checkCutoffAgainstBox(owner.getCutoffDistance(), box);
    }
    // Parse and check every expression here, so that errors surface at Context creation
    // whatever the platform.
    DensityModel check(owner);
    check.checkParameters(check.getParameterDefaults());
    kernel = context.getPlatform().createKernel(CalcCustomDensityForceKernel::Name(), context);
    kernel.getAs<CalcCustomDensityForceKernel>().initialize(system, owner);
}

double CustomDensityForceImpl::calcForcesAndEnergy(ContextImpl& context, bool includeForces, bool includeEnergy, int groups) {
    if ((groups & (1 << owner.getForceGroup())) != 0)
        return kernel.getAs<CalcCustomDensityForceKernel>().execute(context, includeForces, includeEnergy);
    return 0.0;
}

map<string, double> CustomDensityForceImpl::getDefaultParameters() {
    map<string, double> parameters;
    for (int i = 0; i < owner.getNumGlobalParameters(); i++)
        parameters[owner.getGlobalParameterName(i)] = owner.getGlobalParameterDefaultValue(i);
    return parameters;
}

vector<string> CustomDensityForceImpl::getKernelNames() {
    // OpenMM asks for the kernel names while creating the Context, before it picks or checks
    // the platform: the moment to give platforms registered after our plugins loaded the same
    // kernel as the others (internal/DensityKernelRegistry.h).
    attachDensityKernelFactories();
    return vector<string>(1, CalcCustomDensityForceKernel::Name());
}

vector<double> CustomDensityForceImpl::getDensities(ContextImpl& context) {
    vector<double> densities;
    kernel.getAs<CalcCustomDensityForceKernel>().getDensities(context, densities);
    return densities;
}

vector<vector<double> > CustomDensityForceImpl::getParticleVirials(ContextImpl& context) {
    vector<vector<double> > virials;
    kernel.getAs<CalcCustomDensityForceKernel>().getParticleVirials(context, virials);
    return virials;
}

vector<double> CustomDensityForceImpl::getParticleEnergies(ContextImpl& context) {
    vector<double> energies;
    kernel.getAs<CalcCustomDensityForceKernel>().getParticleEnergies(context, energies);
    return energies;
}

map<string, string> CustomDensityForceImpl::getKernelDiagnostics(ContextImpl& context) {
    map<string, string> diagnostics;
    CalcCustomDensityForceKernel& k = kernel.getAs<CalcCustomDensityForceKernel>();
    k.getDiagnostics(context, diagnostics);
    k.getTableRangeCounts().addDiagnostics(diagnostics);
    diagnostics["platform"] = context.getPlatform().getName();
    return diagnostics;
}

long long CustomDensityForceImpl::getNumTableEvaluationsOutOfRange() {
    return kernel.getAs<CalcCustomDensityForceKernel>().getTableRangeCounts().getCount();
}

void CustomDensityForceImpl::resetTableEvaluationsOutOfRange() {
    kernel.getAs<CalcCustomDensityForceKernel>().getTableRangeCounts().reset();
}

void CustomDensityForceImpl::updateParametersInContext(ContextImpl& context) {
    if (owner.getNumParticles() != context.getSystem().getNumParticles())
        throw OpenMMException("CustomDensityForce::updateParametersInContext: the number of particles has changed");
    kernel.getAs<CalcCustomDensityForceKernel>().copyParametersToContext(context, owner);
    context.systemChanged();
}
