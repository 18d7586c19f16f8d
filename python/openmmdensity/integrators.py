"""Integrators for smooth-particle and embedded-atom simulations, as OpenMM CustomIntegrators.

Each class here *is* an ``openmm.CustomIntegrator`` (so it runs on every platform, can be
serialized, and works with ``openmm.app.Simulation``):

- :class:`RK4Integrator` -- the classical fourth-order Runge-Kutta method for
  dx/dt = v, dv/dt = F/m (not symplectic; global error O(dt^4));
- :class:`DampedVerletIntegrator` -- velocity Verlet with a viscous damping force
  -gamma*m*v, i.e. dv/dt = F/m - gamma*v (the damped runs of Hoover's paper use
  gamma = 0.1 with m = 1); it relaxes a system to a minimum of its potential energy;
- :class:`IsokineticIntegrator` -- Gaussian isokinetic dynamics,
  dv/dt = F/m - alpha*v with alpha = sum(F.v) / sum(m v.v), which holds the kinetic energy
  fixed.

**Two-dimensional systems.**  Every integrator takes ``dimensions`` (3 by default).  With
``dimensions=2`` a per-DOF variable ``mask`` = (1, 1, 0) multiplies every update, so z
positions never change and z velocities stay zero: a system whose particles start in the
plane z = 0 stays there exactly.  (``dimensions=1`` moves x only.)

**Units.**  Arguments may be plain numbers in OpenMM's MD units (ps, 1/ps, kJ/mol) or
``openmm.unit`` quantities.  For reduced-unit models (such as the 2D SPH drops of
:mod:`openmmdensity.sph`, with masses 1 amu, lengths in nm and energies in kJ/mol) the
numbers are simply the reduced values.

Limitations: constraints and virtual sites are not handled, and every particle must have a
nonzero mass.
"""

import openmm
from openmm import unit

from . import _units

__all__ = ["RK4Integrator", "DampedVerletIntegrator", "IsokineticIntegrator",
           "temperatureToKineticEnergy"]


def _dimensions(dimensions):
    if dimensions not in (1, 2, 3):
        raise ValueError("dimensions must be 1, 2 or 3, not %r" % (dimensions,))
    return int(dimensions)


def _addMask(integrator, dimensions):
    """Add the per-DOF variable `mask`: 1 for the first `dimensions` components, else 0.

    A per-DOF variable given a single value before the integrator is bound to a Context is
    broadcast to every particle when the Context is created (CustomIntegrator.initialize),
    so this works for any number of particles."""
    integrator.addPerDofVariable("mask", 1.0)
    values = [1.0 if k < dimensions else 0.0 for k in range(3)]
    integrator.setPerDofVariableByName("mask", [openmm.Vec3(*values)])


def temperatureToKineticEnergy(temperature, dimensions):
    """The kinetic energy per particle (kJ/mol, a number) that IsokineticIntegrator holds.

    - a plain number, or a Quantity with molar-energy units, *is* the kinetic energy per
      particle (reduced units: KE/N = T with k_B = 1, the convention of Hoover's paper);
    - a Quantity in kelvin is converted with equipartition: KE/N = (dimensions/2) k_B T,
      k_B T in kJ/mol being openmm.unit.MOLAR_GAS_CONSTANT_R * T.
    """
    if unit.is_quantity(temperature) and temperature.unit.is_compatible(unit.kelvin):
        kT = (unit.MOLAR_GAS_CONSTANT_R * temperature).value_in_unit(unit.kilojoule_per_mole)
        return 0.5 * dimensions * kT
    return _units.value_in(temperature, unit.kilojoule_per_mole, "temperature")


class RK4Integrator(openmm.CustomIntegrator):
    """The classical fourth-order Runge-Kutta integrator.

    Integrates dx/dt = v, dv/dt = F(x)/m with four force evaluations per step; the global
    error after a fixed time falls as dt^4 (halving dt divides it by 16).  RK4 is not
    symplectic: over long runs the energy drifts (slowly, as dt^4), unlike Verlet.

    Parameters
    ----------
    dt : float or Quantity
        the time step (ps)
    dimensions : int
        2 keeps z = 0 (see the module documentation); 3 by default
    """

    def __init__(self, dt, dimensions=3):
        dimensions = _dimensions(dimensions)
        super().__init__(_units.value_in(dt, unit.picosecond, "dt"))
        self.dimensions = dimensions
        _addMask(self, dimensions)
        for name in ("x0", "v0", "xsum", "vsum", "vn", "vt"):
            self.addPerDofVariable(name, 0.0)
        self.addUpdateContextState()
        self.addComputePerDof("x0", "x")
        self.addComputePerDof("v0", "v*mask")
        # stage 1: derivatives at (x0, v0)
        self.addComputePerDof("vsum", "f*mask/m")
        self.addComputePerDof("xsum", "v0")
        self.addComputePerDof("vn", "v0 + 0.5*dt*f*mask/m")
        self.addComputePerDof("x", "x0 + 0.5*dt*v0*mask")
        # stage 2: at (x0 + dt/2 k1x, v0 + dt/2 k1v)
        self.addComputePerDof("vsum", "vsum + 2*f*mask/m")
        self.addComputePerDof("xsum", "xsum + 2*vn")
        self.addComputePerDof("vt", "v0 + 0.5*dt*f*mask/m")
        self.addComputePerDof("x", "x0 + 0.5*dt*vn*mask")
        self.addComputePerDof("vn", "vt")
        # stage 3: at (x0 + dt/2 k2x, v0 + dt/2 k2v)
        self.addComputePerDof("vsum", "vsum + 2*f*mask/m")
        self.addComputePerDof("xsum", "xsum + 2*vn")
        self.addComputePerDof("vt", "v0 + dt*f*mask/m")
        self.addComputePerDof("x", "x0 + dt*vn*mask")
        self.addComputePerDof("vn", "vt")
        # stage 4: at (x0 + dt k3x, v0 + dt k3v)
        self.addComputePerDof("vsum", "vsum + f*mask/m")
        self.addComputePerDof("xsum", "xsum + vn")
        self.addComputePerDof("x", "x0 + dt*xsum*mask/6")
        self.addComputePerDof("v", "v0 + dt*vsum*mask/6")


class DampedVerletIntegrator(openmm.CustomIntegrator):
    """Velocity Verlet with a viscous damping force -gamma*m*v.

    Integrates dv/dt = F/m - gamma*v, dx/dt = v by the symmetric splitting
    damp(dt/2) . kick(dt/2) . drift(dt) . kick(dt/2) . damp(dt/2), where each damping
    half-step multiplies v by exp(-gamma*dt/2) exactly; the scheme is second order and,
    for gamma = 0, is velocity Verlet.  Kinetic energy is removed at the rate 2*gamma*KE,
    so the system settles into a minimum of the potential energy (a local one).  gamma is
    the global variable "gamma" (change it with setGlobalVariableByName).

    Parameters
    ----------
    dt : float or Quantity
        the time step (ps)
    gamma : float or Quantity
        the damping rate (1/ps); Hoover's damped runs use 0.1 with m = 1
    dimensions : int
        2 keeps z = 0 (see the module documentation); 3 by default
    """

    def __init__(self, dt, gamma, dimensions=3):
        dimensions = _dimensions(dimensions)
        super().__init__(_units.value_in(dt, unit.picosecond, "dt"))
        gamma = _units.value_in(gamma, unit.picosecond**-1, "gamma")
        if gamma < 0:
            raise ValueError("the damping rate gamma must be >= 0, not %g" % gamma)
        self.dimensions = dimensions
        _addMask(self, dimensions)
        self.addGlobalVariable("gamma", gamma)
        self.addUpdateContextState()
        self.addComputePerDof("v", "v*mask*exp(-0.5*gamma*dt)")
        self.addComputePerDof("v", "v + 0.5*dt*f*mask/m")
        self.addComputePerDof("x", "x + dt*v*mask")
        self.addComputePerDof("v", "v + 0.5*dt*f*mask/m")
        self.addComputePerDof("v", "v*exp(-0.5*gamma*dt)")


class IsokineticIntegrator(openmm.CustomIntegrator):
    """Gaussian isokinetic dynamics: the kinetic energy is a constant of the motion.

    The equations of motion are m dv/dt = F - alpha*m*v, x' = v, with the Gaussian
    multiplier alpha = sum(F.v) / sum(m v.v) -- the smallest constraint force that keeps
    KE = sum(m v.v)/2 fixed (Hoover; Evans and Morriss).  A step is
    kick(dt/2) . drift(dt) . kick(dt/2), where each kick solves the constrained velocity
    equation *exactly* for the forces held fixed (Zhang, J. Chem. Phys. 106, 6102 (1997)):

        v(t) = (v0 + s(t) F/m) / s'(t),
        s(t) = (a/b)(cosh(sqrt(b) t) - 1) + sinh(sqrt(b) t)/sqrt(b),
        a = sum(F.v0)/sum(m v0.v0),  b = sum(F.F/m)/sum(m v0.v0),

    so the kinetic energy is conserved to round-off at every step, not just on average; the
    trajectory is second order in dt.

    **Temperature convention.**  ``temperature`` is the target kinetic energy *per
    particle*, KE/N, in energy units (kJ/mol): the reduced-unit convention of Hoover's
    paper, where KE/N = T with k_B = 1 in two dimensions.  A Quantity in kelvin is converted
    by equipartition, KE/N = (dimensions/2) k_B T.  (OpenMM's own "temperature", e.g. in
    StateDataReporter, counts 3N - 3 degrees of freedom with k_B = BOLTZ, so it will differ.)

    The velocities of the Context must not all be zero.  Whenever the kinetic energy differs
    from the target by more than 1e-8 relative -- before the first step, or after
    Context.setVelocities or a change of the "temperature" global variable -- the
    velocities are rescaled to the target once; the global variable "rescaleCount" counts
    these rescalings (a run that holds KE by the equations alone leaves it at 1).

    Parameters
    ----------
    dt : float or Quantity
        the time step (ps)
    temperature : float or Quantity
        the kinetic energy per particle to hold (see above)
    dimensions : int
        the dimensionality, which defines KE/N and, with 2, keeps z = 0; 3 by default
    """

    #: relative deviation of KE from the target above which velocities are rescaled
    RESCALE_TOLERANCE = 1e-8

    def __init__(self, dt, temperature, dimensions=3):
        dimensions = _dimensions(dimensions)
        super().__init__(_units.value_in(dt, unit.picosecond, "dt"))
        kineticPerParticle = temperatureToKineticEnergy(temperature, dimensions)
        if not kineticPerParticle > 0:
            raise ValueError("the temperature (kinetic energy per particle) must be > 0, not %g"
                             % kineticPerParticle)
        self.dimensions = dimensions
        _addMask(self, dimensions)
        self.addGlobalVariable("temperature", kineticPerParticle)
        self.addGlobalVariable("dimensions", float(dimensions))
        self.addGlobalVariable("rescaleCount", 0.0)
        for name in ("ndof", "twoKE", "target", "deviation", "fv", "ff", "a", "b", "u",
                     "g1", "g2", "s", "sp"):
            self.addGlobalVariable(name, 0.0)
        self.addUpdateContextState()
        self.addComputePerDof("v", "v*mask")
        # Counting mask components gives dimensions per particle: N = ndof/dimensions.
        self.addComputeSum("ndof", "mask")
        self.addComputeGlobal("target", "2*temperature*ndof/dimensions")
        self.addComputeSum("twoKE", "m*v*v")
        self.addComputeGlobal("deviation", "abs(twoKE/target - 1)")
        self.beginIfBlock("deviation > %.17g" % self.RESCALE_TOLERANCE)
        self.addComputePerDof("v", "v*sqrt(target/twoKE)")
        self.addComputeGlobal("rescaleCount", "rescaleCount + 1")
        self.endBlock()
        self._addIsokineticKick()
        self.addComputePerDof("x", "x + dt*v*mask")
        self._addIsokineticKick()

    def _addIsokineticKick(self):
        """The exact constrained velocity update over dt/2 with the current forces."""
        self.addComputeSum("twoKE", "m*v*v")
        self.addComputeSum("fv", "f*v*mask")
        self.addComputeSum("ff", "f*f*mask/m")
        self.addComputeGlobal("a", "fv/twoKE")
        self.addComputeGlobal("b", "ff/twoKE")
        self.addComputeGlobal("u", "sqrt(b)*0.5*dt")
        # g1 = sinh(u)/sqrt(b), g2 = (cosh(u) - 1)/b = 2 sinh(u/2)^2/b; their Taylor series
        # (tau = dt/2) where u is small, as both forms are 0/0 at b = 0.
        self.addComputeGlobal("g1", "select(step(u - 1e-3), sinh(u)/sqrt(b), "
                                    "0.5*dt*(1 + u^2/6 + u^4/120 + u^6/5040))")
        self.addComputeGlobal("g2", "select(step(u - 1e-3), 2*sinh(0.5*u)^2/b, "
                                    "(0.5*dt)^2*(0.5 + u^2/24 + u^4/720 + u^6/40320))")
        self.addComputeGlobal("s", "a*g2 + g1")
        self.addComputeGlobal("sp", "a*g1 + cosh(u)")
        self.addComputePerDof("v", "(v + s*f*mask/m)/sp")

    def getTemperature(self):
        """The target kinetic energy per particle (kJ/mol), as set (see the class docs)."""
        return self.getGlobalVariableByName("temperature")

    def setTemperature(self, temperature):
        """Change the target kinetic energy per particle (a number in kJ/mol, an energy
        Quantity, or a Quantity in kelvin); velocities are rescaled at the next step."""
        self.setGlobalVariableByName("temperature",
                                     temperatureToKineticEnergy(temperature, self.dimensions))
