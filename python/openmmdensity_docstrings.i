/* Python docstrings of CustomDensityForce's methods (the class docstring comes from the
 * header's Doxygen comment).  Each starts with the Python signature.  Methods that have a
 * Python front end (units, ownership) are documented in openmmdensity.i's %extend block. */

%define DENSITY_DOC(METHOD, TEXT)
%feature("docstring") DensityPlugin::CustomDensityForce::METHOD TEXT;
%enddef

DENSITY_DOC(CustomDensityForce,
"CustomDensityForce()

Create a CustomDensityForce with no particles and no functions.  Add it to a System with
System.addForce (the System then owns it).")

DENSITY_DOC(setEmbeddingFunction,
"setEmbeddingFunction(self, expression, type=-1)

Set the embedding function F(rho, m), an expression in the variables rho (the particle's
density) and m (its own weight), for particles of one type (type=-1: every type without a
setting of its own).  Example: force.setEmbeddingFunction('(rho-1)^2/2').")

DENSITY_DOC(getEmbeddingFunction,
"getEmbeddingFunction(self, type=-1) -> str

The embedding function that applies to a type ('' if none).  With type=-1, the general one.")

DENSITY_DOC(setDensityFunction,
"setDensityFunction(self, expression, typeI=-1, typeJ=-1)

Set the density function f(r), an expression in r (nm): the contribution of a particle of
type typeJ to the density at a particle of type typeI (-1 = any type).  Example:
force.setDensityFunction('lucy2d(r, 5)').")

DENSITY_DOC(getDensityFunction,
"getDensityFunction(self, typeI=-1, typeJ=-1) -> str

The density function that applies to (typeI, typeJ) ('' if none).")

DENSITY_DOC(setPairFunction,
"setPairFunction(self, expression, typeI=-1, typeJ=-1)

Set the pair function phi(r), an expression in r (nm), between particles of types typeI
and typeJ (symmetric; -1 = any type).  A pair function never set is zero.")

DENSITY_DOC(getPairFunction,
"getPairFunction(self, typeI=-1, typeJ=-1) -> str

The pair function that applies to (typeI, typeJ) ('' if none, meaning zero).")

DENSITY_DOC(getEmbeddingFunctionSettings,
"getEmbeddingFunctionSettings(self) -> list of (type, expression)

Every setting of the embedding function, the general one (type -1) included.")

DENSITY_DOC(getDensityFunctionSettings,
"getDensityFunctionSettings(self) -> list of ((typeI, typeJ), expression)

Every setting of the density function (-1 = any type).")

DENSITY_DOC(getPairFunctionSettings,
"getPairFunctionSettings(self) -> list of ((typeI, typeJ), expression)

Every setting of the pair function, with typeI <= typeJ (-1 = any type).")

DENSITY_DOC(getNumGlobalParameters,
"getNumGlobalParameters(self) -> int

The number of global parameters.")

DENSITY_DOC(getGlobalParameterName,
"getGlobalParameterName(self, index) -> str

The name of the global parameter with this index.")

DENSITY_DOC(setGlobalParameterName,
"setGlobalParameterName(self, index, name)

Rename the global parameter with this index.")

DENSITY_DOC(getGlobalParameterDefaultValue,
"getGlobalParameterDefaultValue(self, index) -> float

The default value of the global parameter with this index (a plain number, in OpenMM's MD
unit system).")

DENSITY_DOC(addEnergyParameterDerivative,
"addEnergyParameterDerivative(self, name)

Request the derivative of the energy with respect to the global parameter `name`; read it
with context.getState(getParameterDerivatives=True).getEnergyParameterDerivatives().")

DENSITY_DOC(getNumEnergyParameterDerivatives,
"getNumEnergyParameterDerivatives(self) -> int

The number of global parameters whose energy derivative is requested.")

DENSITY_DOC(getEnergyParameterDerivativeName,
"getEnergyParameterDerivativeName(self, index) -> str

The name of the index-th parameter whose energy derivative is requested.")

DENSITY_DOC(getNumTabulatedFunctions,
"getNumTabulatedFunctions(self) -> int

The number of tabulated functions.")

DENSITY_DOC(getTabulatedFunctionName,
"getTabulatedFunctionName(self, index) -> str

The name of the tabulated function with this index.")

DENSITY_DOC(getNumParticles,
"getNumParticles(self) -> int

The number of particles added with addParticle.")

DENSITY_DOC(getNonbondedMethod,
"getNonbondedMethod(self) -> int

CustomDensityForce.NoCutoff, CustomDensityForce.CutoffNonPeriodic or
CustomDensityForce.CutoffPeriodic.")

DENSITY_DOC(getIncludeSelfDensity,
"getIncludeSelfDensity(self) -> bool

Whether rho_i includes the particle's own term m_i f_{t_i t_i}(0) (default True, the SPH
convention; EAM uses False).")

DENSITY_DOC(setIncludeSelfDensity,
"setIncludeSelfDensity(self, include)

Whether rho_i includes the particle's own term m_i f_{t_i t_i}(0) (default True, the SPH
convention; EAM uses False).")

DENSITY_DOC(getDensities,
"getDensities(self, context) -> numpy.ndarray

The density rho_i of every particle in the Context's current state, as a numpy array of
length N (in whatever units the density function gives).  The Context must have been
created from a System holding this very force object: for a System that came from
XmlSerializer, get it with CustomDensityForce.cast(system.getForce(i)).")

DENSITY_DOC(getParticleVirials,
"getParticleVirials(self, context) -> numpy.ndarray

Each particle's share of this force's virial tensor W = sum over pairs of r_ij (x) F_ij
(kJ/mol), split equally between the two particles of a pair, as an (N, 6) numpy array with
columns xx, yy, zz, xy, xz, yz.  For a non-periodic system the sum over particles equals
sum_i r_i (x) F_i; the pressure of a periodic box is P = (2 KE + trace W) / (d V) in d
dimensions.")

DENSITY_DOC(updateParametersInContext,
"updateParametersInContext(self, context)

Copy the particle parameters (types, weights) into a Context after changing them with
setParticleParameters.")

DENSITY_DOC(usesPeriodicBoundaryConditions,
"usesPeriodicBoundaryConditions(self) -> bool

True with CutoffPeriodic.")

DENSITY_DOC(getKernelDiagnostics,
"getKernelDiagnostics(self, context) -> dict

How the platform's kernel evaluates this force in the Context, as a dict of strings:
always ``platform``; on Reference ``particles``, ``pairs``, ``types``, ``functions``; on CPU
``isa`` (the pair loops' instruction set: avx512, avx2 or generic), ``threads`` (threads used:
small systems run on one), ``tabulated`` (1 when f and phi come from the checked tables),
``tables`` (the grid and its largest error, relative to the bound 1e-10), ``listBuilds``,
``tableBuilds``, ``listEntries`` / ``listPadding`` (listed pairs, padding included),
``exactPairs``, ``memoryBytes``, ``embedding0`` ... (the F tables per type); on every platform
``tableEvaluationsOutOfRange`` (:meth:`getNumTableEvaluationsOutOfRange`) and, when it is not 0,
``firstOutOfRangeArgument`` and ``firstOutOfRangeTable``.  Useful to check that a model is
tabulated, and how much each step rebuilds::

    context.getState(getEnergy=True)
    info = force.getKernelDiagnostics(context)
    print(info['isa'], info['tables'])")

DENSITY_DOC(getNumTableEvaluationsOutOfRange,
"getNumTableEvaluationsOutOfRange(self, context) -> int

How many evaluations of an EAM embedding table (LammpsSplineFunction, Embedding) this
Context made outside the table, at densities below 0 or above rho_max (continued as LAMMPS
does), since the Context was made or the count reset.  The count is the Context's own; each
evaluation of the force (energy or forces, a step, getDensities, getParticleVirials,
getParticleEnergies) counts the particles whose density is outside the table.  The first case
prints one warning.  openmmdensity.eam.numOutOfRange(simulation) calls it.")

DENSITY_DOC(resetTableEvaluationsOutOfRange,
"resetTableEvaluationsOutOfRange(self, context)

Set the Context's count of getNumTableEvaluationsOutOfRange to 0 (and re-arm its warning).")

DENSITY_DOC(getParticleEnergies,
"getParticleEnergies(self, context) -> numpy.ndarray

Each particle's share of this force's energy (kJ/mol), E_i = F(rho_i) + 1/2 sum_j phi_ij
(the per-atom energy of EAM codes such as LAMMPS), as a numpy array of length N.  The
shares sum to the force's energy.")
