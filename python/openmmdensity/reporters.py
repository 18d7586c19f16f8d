"""Reporters for ``openmm.app.Simulation``: per-particle densities and the inertia tensor.

Both follow OpenMM's reporter protocol (``describeNextReport(simulation)`` and
``report(simulation, state)``), so they are used like OpenMM's own::

    simulation.reporters.append(DensityReporter("rho.txt", 100))
    simulation.reporters.append(InertiaReporter("inertia.csv", 10))

- :class:`DensityReporter` writes the density rho_i of every particle (from
  ``CustomDensityForce.getDensities``) every N steps, one line per report:
  ``step time rho_0 rho_1 ... rho_{N-1}`` (time in ps), after ``#`` comment lines, so that
  ``numpy.loadtxt`` reads it.
- :class:`InertiaReporter` writes the second moments <x^2>, <y^2>, <xy> of the particle
  positions about their centre of mass (nm^2), every N steps, as CSV with the header
  ``step,time,x2,y2,xy``.  Hoover's Rayleigh drop oscillations are read from it.
"""
import numpy

from openmm import unit

from . import _units
from .openmmdensity import CustomDensityForce, findCustomDensityForces

__all__ = ["DensityReporter", "InertiaReporter", "inertiaMoments"]


class _FileReporter(object):
    """Shared parts: the output file (a path or an open file) and the report interval."""

    def __init__(self, file, reportInterval, append):
        try:
            interval = int(reportInterval)
        except (TypeError, ValueError):
            raise TypeError("reportInterval must be a positive integer, not %r" % (reportInterval,)) from None
        if interval != reportInterval or interval <= 0:
            raise ValueError("reportInterval must be a positive integer, not %r" % (reportInterval,))
        self._reportInterval = interval
        if isinstance(file, str) or hasattr(file, "__fspath__"):
            self._out = open(file, "a" if append else "w")
            self._ownsFile = True
        else:
            self._out = file
            self._ownsFile = False
        self._hasHeader = append

    def describeNextReport(self, simulation):
        steps = self._reportInterval - simulation.currentStep % self._reportInterval
        # (steps, positions, velocities, forces, energy, wrap positions into the box)
        return (steps, self._needsPositions, False, False, False, False)

    def close(self):
        """Close the output file, if the reporter opened it."""
        if self._ownsFile and not self._out.closed:
            self._out.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class DensityReporter(_FileReporter):
    """Write every particle's density rho_i to a file every `reportInterval` steps.

    Parameters
    ----------
    file : str or file
        a path (opened, and closed by close()) or an open text file
    reportInterval : int
        the interval, in steps, between reports
    force : CustomDensityForce or int, optional
        which force's densities to write: the force object (the one in the Simulation's
        System), or its index in the System; by default the System's first
        CustomDensityForce
    append : bool
        append to an existing file instead of overwriting it (no header is written)
    """
    _needsPositions = False

    def __init__(self, file, reportInterval, force=None, append=False):
        if force is not None and not isinstance(force, (int, CustomDensityForce)):
            raise TypeError("force must be a CustomDensityForce or a force index, not %r" % (force,))
        super().__init__(file, reportInterval, append)
        self._force = force
        self._resolved = None

    def _densityForce(self, simulation):
        if self._resolved is None:
            if isinstance(self._force, CustomDensityForce):
                self._resolved = self._force
            elif isinstance(self._force, int):
                self._resolved = CustomDensityForce.cast(simulation.system.getForce(self._force))
            else:
                forces = findCustomDensityForces(simulation.system)
                if not forces:
                    raise ValueError("DensityReporter: the Simulation's System has no CustomDensityForce")
                self._resolved = forces[0]
        return self._resolved

    def report(self, simulation, state):
        """Write one line: step, time (ps) and the N densities."""
        rho = self._densityForce(simulation).getDensities(simulation.context)
        if not self._hasHeader:
            print("# openmmdensity DensityReporter: %d particles" % len(rho), file=self._out)
            print("# columns: step, time (ps), rho_0 ... rho_%d" % (len(rho) - 1), file=self._out)
            self._hasHeader = True
        time = state.getTime().value_in_unit(unit.picosecond)
        fields = ["%d" % simulation.currentStep, "%.10g" % time]
        fields.extend("%.12g" % value for value in rho)
        print(" ".join(fields), file=self._out)
        self._out.flush()


def inertiaMoments(positions, masses=None):
    """The second moments (<x^2>, <y^2>, <xy>) of positions about their centre of mass.

    positions: an (N, 3) array (nm) or a Quantity; masses: N weights (default: equal).
    Averages are mass-weighted: <x^2> = sum_i m_i (x_i - X)^2 / sum_i m_i, X the centre of
    mass."""
    xyz = numpy.asarray(_units.positions_nm(positions), dtype=float)
    if masses is None:
        weights = numpy.ones(len(xyz))
    else:
        weights = numpy.asarray(masses, dtype=float)
    total = weights.sum()
    centre = (weights[:, None] * xyz).sum(axis=0) / total
    d = xyz - centre
    x2 = (weights * d[:, 0] * d[:, 0]).sum() / total
    y2 = (weights * d[:, 1] * d[:, 1]).sum() / total
    xy = (weights * d[:, 0] * d[:, 1]).sum() / total
    return x2, y2, xy


class InertiaReporter(_FileReporter):
    """Write <x^2>, <y^2>, <xy> about the centre of mass (nm^2) to CSV every N steps.

    The averages are mass-weighted over the particles with nonzero mass (see
    :func:`inertiaMoments`); positions are not wrapped into a periodic box.  Columns:
    ``step,time,x2,y2,xy`` (time in ps).

    Parameters
    ----------
    file : str or file
        a path (opened, and closed by close()) or an open text file
    reportInterval : int
        the interval, in steps, between reports
    append : bool
        append to an existing file instead of overwriting it (no header is written)
    """
    _needsPositions = True

    def __init__(self, file, reportInterval, append=False):
        super().__init__(file, reportInterval, append)
        self._masses = None

    def report(self, simulation, state):
        """Write one CSV line."""
        if self._masses is None:
            system = simulation.system
            masses = numpy.array([system.getParticleMass(i).value_in_unit(unit.dalton)
                                  for i in range(system.getNumParticles())])
            self._select = masses > 0
            self._masses = masses[self._select]
        if not self._hasHeader:
            print("step,time,x2,y2,xy", file=self._out)
            self._hasHeader = True
        positions = state.getPositions(asNumpy=True).value_in_unit(unit.nanometer)[self._select]
        x2, y2, xy = inertiaMoments(positions, self._masses)
        time = state.getTime().value_in_unit(unit.picosecond)
        print("%d,%.10g,%.12g,%.12g,%.12g" % (simulation.currentStep, time, x2, y2, xy), file=self._out)
        self._out.flush()
