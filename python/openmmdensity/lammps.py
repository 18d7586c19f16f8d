"""openmmdensity.lammps: move a CustomDensityForce model to LAMMPS (MPI clusters).

LAMMPS runs the embedded-atom method on thousands of cores.  Every CustomDensityForce
whose weights are constant within each particle type is an EAM model in LAMMPS' sense, so
it can run there unchanged: :func:`export` writes, into one folder,

- ``model.eam.alloy`` (or ``model.eam.fs``): a setfl table of the model's functions, the
  format of LAMMPS' ``pair_style eam/alloy`` (``eam/fs`` when a density function depends
  on the type of the receiving particle);
- ``model.data``: the state (box, masses, positions, velocities), for ``read_data``;
- ``in.model``: an input script in ``units metal`` that reads both and runs NVE,

and returns the input script's path.  On any machine with LAMMPS (the MANYBODY package)::

    lmp -in in.model                          # 0 steps: prints the potential energy (pe)
    mpirun -np 64 lmp -in in.model -var steps 100000 -var dumpevery 1000

Example, Hoover's 2D SPH drop::

    import openmmdensity.sph, openmmdensity.lammps
    system, positions, topology = openmmdensity.sph.paperModel(rings=8)
    script = openmmdensity.lammps.export(system, positions, "drop-lammps", timestep=0.01)

Units (LAMMPS ``metal``): energies in eV (1 eV = 96.485332123310018 kJ/mol exactly),
lengths in Angstrom (0.1 nm), times in ps, masses in g/mol (= amu).  Densities rho keep
the numbers they have in OpenMM (LAMMPS treats them as plain numbers), so the density
tables and the embedding table's rho axis are written unchanged.

How the functions become tables
-------------------------------
F, f and phi are not re-implemented here.  They are evaluated by the CustomDensityForce
itself, in double precision on OpenMM's Reference platform, in small Systems built from a
copy of the force (same expressions, tabulated functions and global parameters; see
:func:`tabulate`): for f and phi, K pairs of particles, pair k a distance r_k apart along z
(so the distance is exactly r_k) and far from every other pair; rho of each particle
(``getDensities``) is then m_b f_ab(r_k), and the pair's two per-particle energies
(``getParticleEnergies``, with F replaced by 0) sum to phi_ab(r_k).  For F the density
function is replaced by ``r`` and the partner is a particle of weight 1 and of a spare type
whose F is 0, so that the particle's density is exactly the wanted rho (the distance:
sqrt(rho^2) is rho in IEEE arithmetic) and its per-particle energy is F(rho, m).  The table
values are therefore exactly the force's own, with no approximation of ours.  Where F' is
infinite at rho = 0 (as for -sqrt(rho)), F(0) is the limit rho -> 0+.

How accurate the tables are
---------------------------
LAMMPS interpolates each table with its own piecewise cubic (5-point derivative estimates,
Hermite cubics).  :func:`export` states the resulting error in two ways, in the headers of
the input script and of the table file:

- the state check (``check=True``, the default): the exported state's energy and forces
  with the written tables, read back by :mod:`openmmdensity.eam` (whose setfl / eam/fs
  reader interpolates exactly as LAMMPS does, tested against ``lmp``), against the force's
  own; a warning when the energy is off by more than 1e-6 (relative) or the forces by more
  than 1e-4 of the largest force;
- per table, the interpolation's largest error at the interval midpoints (where it is
  largest) relative to the table's largest value, leaving out the intervals where LAMMPS'
  end formulas are only second order (the first two of the r tables: pairs closer than
  2 dr; the first and last two of the embedding tables).

The r tables run a few points past the cutoff (LAMMPS still cuts there), so their top end
is interpolated at full order.  Measured against ``lmp`` under ``mpirun -np 2`` by
``tests/python/test_lammps_export.py`` (OpenMM on the Reference platform):

- Hoover's drop (``sph.paperModel(rings=8)``, 217 particles, displaced), default grids
  (``numR = numRho = 10000``, 690 kB): energy 1e-12 relative, forces 1.1e-6 of the largest
  (the pair kernel's C2 end at r = 1 lies inside the grid; 4.3e-6 with 5000 points, 7e-8
  with 20000); after 100 NVE steps positions agree to 3e-9 nm.
- Cu_u3 FCC (``eam.EAMPotential("Cu_u3.eam")``, 256 atoms, displaced) with
  ``grid=".../Cu_u3.eam"`` (the file's own grids, 35 kB): LAMMPS gets the model's splines
  back: energy 7e-16, forces 7e-14 of the largest, positions after 100 steps 2e-15 nm.
  On the default grids instead: energy 1.3e-10, but forces only 2.4e-4 of the largest,
  because the model's functions are C1 splines whose curvature jumps at every knot of the
  file (export warns and suggests ``grid=``).

Both are far below the 1e-6 (relative, in energy) that the tables are made for.
Non-smooth functions (kinks inside the cutoff) converge more slowly: raise ``numR`` /
``numRho`` and read the stated errors.

LAMMPS' own ``units metal`` constant for kinetic energy, 1 g/mol A^2/ps^2 = 1.0364269e-4 eV
(exactly 1.03642697e-4), makes its kinetic energies 6.3e-8 lower and its accelerations
6.3e-8 larger than OpenMM's: masses are written unchanged, so NVE runs of the two engines
differ by that much (the test runs ours with masses scaled to match).

What the translation does
-------------------------
- Particle types present become LAMMPS types 1, 2, ... in increasing order (named by
  ``elements``, default ``T0``, ``T1``, ... after the OpenMM types).
- Weights: LAMMPS has none, so the density tables are m_b f_ab(r) and F is tabulated at
  the type's weight: F_a(rho) = F(rho, m_a).  Weights and masses must therefore be the
  same for all particles of a type (otherwise ValueError).
- Self density (``includeSelfDensity``, the SPH convention) has no LAMMPS counterpart:
  it is folded into the embedding table, F_LAMMPS(x) = F(x + m_a f_aa(0), m_a), where x is
  LAMMPS' density (neighbours only).
- The embedding table covers 0 <= x <= rhoMax (default: twice the largest neighbour density
  of the exported state); beyond it LAMMPS continues F linearly with the end slope.
- Global parameters are tabulated at their default values in the force (or the values given
  in ``parameters``), written into the script's header: a later ``Context.setParameter``
  has no LAMMPS counterpart; export again with the new values.
- ``CutoffNonPeriodic`` gives shrink-wrapped boundaries (``s``), ``CutoffPeriodic``
  periodic ones with the System's box (triclinic boxes as LAMMPS tilt factors).
  ``NoCutoff`` has no LAMMPS counterpart: ValueError.
- 2D models (all particles in one plane z = const, zero z velocities; or ``dimensions=2``)
  get ``dimension 2``, a periodic z and ``fix enforce2d``; their positions are written with
  z = 0.
- Other forces in the System (other than ``CMMotionRemover``), constraints, virtual sites
  or massless particles are not exported: ValueError naming them.
"""
import math
import os
import warnings
import xml.etree.ElementTree as ElementTree

import numpy

import openmm
from openmm import unit

from . import _units
from ._version import __version__
from .openmmdensity import CustomDensityForce

__all__ = ["export", "tabulate", "Tables", "KJ_PER_MOL_PER_EV", "ANGSTROM_PER_NM",
           "DEFAULT_TIMESTEP", "DEFAULT_NUM_R", "DEFAULT_NUM_RHO", "WARN_ENERGY_ERROR", "WARN_FORCE_ERROR",
           "WARN_TABULATION_ERROR"]

#: kJ/mol per eV (e * N_A / 1000 with the exact SI values; one definition, in _units).
KJ_PER_MOL_PER_EV = _units.KJ_PER_EV
#: Angstrom per nm.
ANGSTROM_PER_NM = 10.0
#: The time step of the script when ``timestep`` is not given (ps): LAMMPS' own default for
#: ``units metal`` (1 fs), right for metals; SPH models in reduced units usually want more
#: (``timestep=0.01`` for Hoover's drops).  ``-var dt`` overrides it at run time.
DEFAULT_TIMESTEP = 0.001
#: Points of the r tables (f, r*phi) and of the rho table (F) by default.
DEFAULT_NUM_R = 10000
DEFAULT_NUM_RHO = 10000
#: export warns when the exported state's energy with the tables differs from the force's
#: by more than WARN_ENERGY_ERROR (relative), or its forces by more than WARN_FORCE_ERROR of
#: the largest force; with check=False, when a table's LAMMPS interpolation is off by more
#: than WARN_TABULATION_ERROR of the table's largest value at some interval midpoint.
WARN_ENERGY_ERROR = 1e-6
WARN_FORCE_ERROR = 1e-4
WARN_TABULATION_ERROR = 1e-8

_OTHER_FORCES_ALLOWED = ("CMMotionRemover",)
# Points of the r tables past the cutoff.
_EXTRA_R = 4


# ---------------------------------------------------------------------------------------
# LAMMPS' table interpolation (pair_eam.cpp, PairEAM::interpolate), used to state errors.

def _lammpsSplineAtMidpoints(values):
    """LAMMPS' piecewise cubic through equally spaced `values`, evaluated at the midpoint of
    every interval (len(values) - 1 numbers).  Derivatives (per grid step) are 5-point
    central differences inside, 3- and 2-point ones at the two ends; each interval is the
    Hermite cubic of its end values and derivatives."""
    y = numpy.asarray(values, dtype=float)
    n = len(y)
    d = numpy.empty(n)
    d[0] = y[1] - y[0]
    d[1] = 0.5 * (y[2] - y[0])
    d[n - 2] = 0.5 * (y[n - 1] - y[n - 3])
    d[n - 1] = y[n - 1] - y[n - 2]
    d[2:n - 2] = ((y[0:n - 4] - y[4:n]) + 8.0 * (y[3:n - 1] - y[1:n - 3])) / 12.0
    dy = y[1:] - y[:-1]
    c4 = 3.0 * dy - 2.0 * d[:-1] - d[1:]
    c3 = d[:-1] + d[1:] - 2.0 * dy
    p = 0.5
    return ((c3 * p + c4) * p + d[:-1]) * p + y[:-1]


def _relativeMidpointError(gridValues, midpointValues, skip=0, skipEnd=0):
    """The largest |LAMMPS spline - exact| at the midpoints of the intervals, leaving out
    the first `skip` and the last `skipEnd`, relative to the table's largest value."""
    scale = max(numpy.max(numpy.abs(gridValues)), numpy.max(numpy.abs(midpointValues)))
    if scale == 0:
        return 0.0
    error = numpy.abs(_lammpsSplineAtMidpoints(gridValues) - midpointValues)[skip:len(midpointValues) - skipEnd]
    return float(numpy.max(error) / scale)


# ---------------------------------------------------------------------------------------
# Evaluating the force's own functions in small Reference-platform Systems.

class _ForceCopies(object):
    """Makes modified copies of a CustomDensityForce (through its XML form, so expressions,
    tabulated functions of any class and global parameters come along exactly) holding only
    the particles an evaluation needs."""

    def __init__(self, force, parameters):
        self._xml = ElementTree.fromstring(openmm.XmlSerializer.serialize(force))
        for p in self._xml.find("GlobalParameters"):
            if p.get("name") in parameters:
                p.set("default", repr(float(parameters[p.get("name")])))

    def make(self, particles, cutoff, includeSelf, embedding=None, density=None, pair=None,
             embeddingFor=None):
        """A CustomDensityForce (CutoffNonPeriodic) with `particles` [(type, m)], and F / f /
        phi replaced for every type by the given expressions (None: keep the force's; ""
        for phi: none); embeddingFor {type: F} adds type-specific embedding functions."""
        node = ElementTree.fromstring(ElementTree.tostring(self._xml))
        node.set("method", str(int(CustomDensityForce.CutoffNonPeriodic)))
        node.set("cutoff", repr(float(cutoff)))
        node.set("includeSelfDensity", "1" if includeSelf else "0")
        for tag, attributes, expression in (("EmbeddingFunctions", {"type": "-1"}, embedding),
                                            ("DensityFunctions", {"typeI": "-1", "typeJ": "-1"}, density),
                                            ("PairFunctions", {"typeI": "-1", "typeJ": "-1"}, pair)):
            if expression is None:
                continue
            settings = node.find(tag)
            for child in list(settings):
                settings.remove(child)
            if expression != "":
                ElementTree.SubElement(settings, "Setting", dict(attributes, expression=expression))
        for t, expression in (embeddingFor or {}).items():
            ElementTree.SubElement(node.find("EmbeddingFunctions"), "Setting",
                                   {"type": str(int(t)), "expression": expression})
        # Energy-parameter derivatives are not needed here (and an unused one is harmless).
        listed = node.find("Particles")
        for child in list(listed):
            listed.remove(child)
        listed.text = "@PARTICLES@"
        # the (many) particles as text: ElementTree would take seconds for 10^5 of them
        text = "".join('<Particle type="%d" m="%r"/>' % (int(t), float(m)) for t, m in particles)
        xml = ElementTree.tostring(node, encoding="unicode").replace("@PARTICLES@", text, 1)
        return CustomDensityForce.cast(openmm.XmlSerializer.deserialize(xml))


def _evaluate(force, positions, boxVectors=None):
    """(densities, per-particle energies) of a force alone, on the Reference platform."""
    system = openmm.System()
    for _ in range(len(positions)):
        system.addParticle(1.0)
    if boxVectors is not None:
        system.setDefaultPeriodicBoxVectors(*boxVectors)
    system.addForce(force)
    context = openmm.Context(system, openmm.VerletIntegrator(0.001),
                             openmm.Platform.getPlatformByName("Reference"))
    context.setPositions(positions)
    rho = numpy.array(force.getDensities(context))
    energies = numpy.array(force.getParticleEnergies(context))
    del context
    return rho, energies


def _pairSites(count, spacing):
    """(count, 3) origins on a square grid in the xy plane, `spacing` apart."""
    side = max(1, int(math.ceil(math.sqrt(count))))
    k = numpy.arange(count)
    sites = numpy.zeros((count, 3))
    sites[:, 0] = (k % side) * spacing
    sites[:, 1] = (k // side) * spacing
    return sites


def _pairPositions(distances, spacing):
    """Positions of len(distances) pairs: the second particle of pair k sits distances[k]
    above the first along z, so the separation is exactly distances[k]."""
    sites = _pairSites(len(distances), spacing)
    second = sites.copy()
    second[:, 2] = distances
    x = numpy.empty((2 * len(distances), 3))
    x[0::2] = sites
    x[1::2] = second
    return x


class Tables(object):
    """The tables of a CustomDensityForce in LAMMPS' setfl form (OpenMM units: kJ/mol, nm).

    Attributes
    ----------
    types : list of int
        The OpenMM types, in LAMMPS type order.
    weights, selfDensities : list of float
        m_a, and m_a f_aa(0) (0 without self density), per type.
    r : numpy array
        The r grid (nm): numR points from 0 to the cutoff, and a few more past it (LAMMPS'
        end formulas then act outside the cutoff, which LAMMPS still applies).
    cutoff : float
        The cutoff (nm).
    rho : numpy array
        The grid of LAMMPS' density x (neighbours only), from 0 to rhoMax.
    embedding : list of numpy arrays
        F(x + selfDensity_a, m_a) per type (kJ/mol).
    density : dict
        {(a, b): m_b f_ab(r)} for type indices a (receiving) and b (contributing).
    pair, rphi : dict
        {(a, b): phi_ab(r)} (kJ/mol) and r*phi_ab(r) (kJ/mol nm) for type indices a >= b.
    perReceiverDensity : bool
        True when some f_ab depends on a (then only eam/fs can hold the model).
    errors : dict
        {table name: largest |LAMMPS interpolation - force| / table scale at midpoints}.
    parameters : dict
        The global parameter values the tables were made with.
    """


def tabulate(force, weights, numR=DEFAULT_NUM_R, numRho=DEFAULT_NUM_RHO, rhoMax=1.0,
             parameters=None, rStep=None):
    """The :class:`Tables` of a CustomDensityForce on LAMMPS' grids.

    Parameters
    ----------
    force : CustomDensityForce
    weights : dict
        {OpenMM type: weight m} for every type to tabulate (constant within the type).
    numR, numRho : int
        Grid points of the r tables from 0 to the cutoff (a few more are added past it) and
        of the embedding tables (0 .. rhoMax).
    rhoMax : float
        The end of the embedding tables, in LAMMPS' density (self density excluded).
    rStep : float, optional
        The r grid's spacing (nm) instead of cutoff / (numR - 1); numR is then ignored and
        the grid runs k * rStep up to the last point below the cutoff (and a few more).
    parameters : dict, optional
        Global parameter values to use instead of the force's defaults.

    The values come from the force itself on the Reference platform (see the module
    documentation); the interpolation error LAMMPS will make is measured at every interval
    midpoint and returned in ``errors``.  ValueError if a value is not finite."""
    numR, numRho = int(numR), int(numRho)
    if numR < 5 or numRho < 5:
        raise ValueError("LAMMPS' tables need at least 5 points (numR=%d, numRho=%d)" % (numR, numRho))
    if not (rhoMax > 0 and math.isfinite(rhoMax)):
        raise ValueError("rhoMax must be a positive number, not %r" % (rhoMax,))
    parameters = {} if parameters is None else dict(parameters)
    known = [force.getGlobalParameterName(i) for i in range(force.getNumGlobalParameters())]
    unknown = sorted(set(parameters) - set(known))
    if unknown:
        raise ValueError("parameters: the force has no global parameter(s) %s (it has: %s)"
                         % (", ".join(unknown), ", ".join(known) or "none"))
    values = {name: float(parameters.get(name, force.getGlobalParameterDefaultValue(i)))
              for i, name in enumerate(known)}
    copies = _ForceCopies(force, parameters)
    cutoff = force.getCutoffDistance().value_in_unit(unit.nanometer)
    types = sorted(weights)
    n = len(types)
    tables = Tables()
    tables.types = types
    tables.weights = [float(weights[t]) for t in types]
    tables.parameters = values
    tables.errors = {}

    # Self densities m_a f_aa(0): isolated particles with the self term on.
    if force.getIncludeSelfDensity():
        alone = copies.make([(t, weights[t]) for t in types], cutoff, True, embedding="0", pair="")
        rho, _ = _evaluate(alone, _pairSites(n, 3 * cutoff))
        tables.selfDensities = [float(v) for v in rho]
    else:
        tables.selfDensities = [0.0] * n
    for a, s in enumerate(tables.selfDensities):
        if not math.isfinite(s):
            raise ValueError("the self density m f(0) of type %d is %r: the density function "
                             "is not finite at r = 0" % (types[a], s))

    # f and phi: pairs (a, b), a >= b, at the grid distances and the interval midpoints.  The
    # grid runs _EXTRA_R points past the cutoff (sampled with a longer cutoff), so that LAMMPS'
    # low-order end formulas fall outside the range it uses; LAMMPS still cuts at the cutoff.
    if rStep is None:
        dr = cutoff / (numR - 1)
    else:
        dr = float(rStep)
        if not (dr > 0 and cutoff / dr >= 4):
            raise ValueError("rStep must be > 0 and at most a quarter of the cutoff, not %r" % (rStep,))
        numR = int(math.floor(cutoff / dr * (1 + 1e-12))) + 1
    tables.cutoff = cutoff
    tables.r = dr * numpy.arange(numR + _EXTRA_R)
    if rStep is None:
        tables.r[numR - 1] = cutoff
    midpoints = 0.5 * (tables.r[1:] + tables.r[:-1])
    # r = 0 is sampled at 1e-12 dr: the limit there, also for a pair function ~ 1/r
    # (LAMMPS stores r*phi) or a density function whose derivative is singular at 0.
    distances = numpy.concatenate([[1e-12 * dr], tables.r[1:], midpoints])
    total = len(tables.r)
    reach = 1.001 * tables.r[-1]
    typePairs = [(a, b) for a in range(n) for b in range(a + 1)]
    particles = []
    for a, b in typePairs:
        particles += [(types[a], weights[types[a]]), (types[b], weights[types[b]])] * len(distances)
    pairs = copies.make(particles, reach, False, embedding="0")
    rho, energies = _evaluate(pairs, _pairPositions(numpy.tile(distances, len(typePairs)), 2.5 * reach))
    m = len(distances)
    checked = distances < cutoff      # must be finite: all below the cutoff but r = 0
    checked[0] = False
    tables.density, tables.pair, tables.rphi = {}, {}, {}

    def prepare(values, name):
        """Check a sampled function (grid, then midpoints); patch r = 0 and beyond the cutoff."""
        values = values.copy()
        _checkFinite(values[checked], name, distances[checked])
        if not math.isfinite(values[0]):      # singular at r = 0 (LAMMPS never looks there)
            values[0] = 2 * values[1] - values[2]
        for k in range(numR, total):          # past the cutoff: continue linearly if needed
            if not math.isfinite(values[k]):
                values[k] = 2 * values[k - 1] - values[k - 2]
        bad = ~numpy.isfinite(values)
        values[bad] = numpy.interp(distances[bad], tables.r, values[:total])
        return values

    for k, (a, b) in enumerate(typePairs):
        block = slice(2 * m * k, 2 * m * (k + 1))
        atA, atB = rho[block][0::2], rho[block][1::2]
        phi = energies[block][0::2] + energies[block][1::2]
        for (i, j), values in (((a, b), atA), ((b, a), atB)):
            values = prepare(values, "the density function f(%d, %d)" % (types[i], types[j]))
            tables.density[(i, j)] = values[:total]
            tables.errors["density %d<-%d" % (types[i], types[j])] = _relativeMidpointError(
                values[:total], values[total:], skip=2, skipEnd=_EXTRA_R)
        # setfl holds r*phi; its error is stated for r*phi, the table LAMMPS interpolates.
        with numpy.errstate(invalid="ignore", over="ignore"):
            rphi = prepare(distances * phi, "the pair function phi(%d, %d)" % (types[a], types[b]))
        tables.pair[(a, b)] = phi[:total]
        tables.rphi[(a, b)] = rphi[:total]
        tables.errors["r*phi %d-%d" % (types[a], types[b])] = _relativeMidpointError(
            rphi[:total], rphi[total:], skip=2, skipEnd=_EXTRA_R)
    tables.perReceiverDensity = any(
        not numpy.array_equal(tables.density[(a, b)], tables.density[(0, b)])
        for a in range(n) for b in range(n))

    # F: pairs whose partner (weight 1, a spare type with F = 0) gives the particle the
    # density r exactly (density function "r", no self term, separation r along z).
    tables.rho = numpy.linspace(0.0, float(rhoMax), numRho)
    grid = numpy.concatenate([tables.rho, 0.5 * (tables.rho[1:] + tables.rho[:-1])])
    spare = max(types) + 1
    tables.embedding = []
    for k, t in enumerate(types):
        wanted = grid + tables.selfDensities[k]
        label = "the embedding function F of type %d (m = %r%s)" % (
            t, weights[t], ", self density %r folded in" % tables.selfDensities[k] if tables.selfDensities[k] else "")
        if numpy.min(wanted) < 0:
            raise ValueError("%s would be needed at negative densities (down to %r): the self density is "
                             "negative" % (label, numpy.min(wanted)))
        values = numpy.empty(len(wanted))
        positive = wanted > 0
        values[positive] = _embeddingAt(copies, t, weights[t], spare, wanted[positive], label)
        if not numpy.all(positive):
            values[~positive] = _embeddingAtZero(copies, t, weights[t], spare, label, tables.rho[1],
                                                 float(numpy.max(numpy.abs(values[positive]))))
        _checkFinite(values, label, wanted, what="rho")
        tables.embedding.append(values[:numRho])
        tables.errors["F %d" % t] = _relativeMidpointError(values[:numRho], values[numRho:], skip=2, skipEnd=2)
    return tables


def _embeddingAt(copies, t, m, spare, densities, label):
    """F(rho, m) of type t at each density (> 0), from the force: see :func:`tabulate`."""
    particles = [(t, m), (spare, 1.0)] * len(densities)
    cutoff = max(1.5 * float(numpy.max(densities)), 1.0)
    force = copies.make(particles, cutoff, False, density="r", pair="", embeddingFor={spare: "0"})
    try:
        rho, energies = _evaluate(force, _pairPositions(densities, 3 * cutoff))
    except openmm.OpenMMException as error:
        raise ValueError("%s cannot be tabulated for 0 <= rho_LAMMPS <= rhoMax: %s" % (label, error)) from None
    assert numpy.array_equal(rho[0::2], densities)      # the trick gave the exact densities
    return energies[0::2]


def _embeddingAtZero(copies, t, m, spare, label, step, scale):
    """F(0, m): directly, or (where F' is infinite at 0, as for -sqrt(rho)) as the limit
    rho -> 0+, taken when F(1e-60 step) and F(1e-80 step) agree to 1e-14 of `scale` (the
    table's largest value elsewhere)."""
    try:
        return _embeddingAt(copies, t, m, spare, numpy.array([0.0]), label)[0]
    except ValueError:
        pass
    tiny = numpy.array([1e-60 * step, 1e-80 * step])
    near = _embeddingAt(copies, t, m, spare, tiny, label)
    if not (numpy.all(numpy.isfinite(near)) and abs(near[0] - near[1]) <= 1e-14 * max(scale, 1e-300)):
        raise ValueError("%s has no finite value at rho = 0 (F(%g) = %r, F(%g) = %r): a LAMMPS embedding table "
                         "starts at 0" % (label, tiny[0], near[0], tiny[1], near[1]))
    return near[1]


def _checkFinite(values, name, where, what="r"):
    bad = numpy.flatnonzero(~numpy.isfinite(values))
    if len(bad):
        raise ValueError("%s is %r at %s = %r: a LAMMPS table cannot hold it (LAMMPS needs finite "
                         "values on the whole grid)" % (name, values[bad[0]], what, where[bad[0]]))


# ---------------------------------------------------------------------------------------
# Checking the System and writing the files.

def _densityForce(system):
    found, others = [], []
    for i in range(system.getNumForces()):
        f = system.getForce(i)
        if CustomDensityForce.isinstance(f):
            found.append(CustomDensityForce.cast(f))
        elif type(f).__name__ not in _OTHER_FORCES_ALLOWED:
            others.append(type(f).__name__)
    if not found:
        raise ValueError("the System has no CustomDensityForce: nothing to export")
    if len(found) > 1:
        raise ValueError("the System has %d CustomDensityForces; export handles one (LAMMPS' eam "
                         "styles hold one model)" % len(found))
    if others:
        raise ValueError("the System also has %s, which LAMMPS' eam styles cannot hold; export "
                         "a System with the CustomDensityForce alone" % ", ".join(others))
    if system.getNumConstraints():
        raise ValueError("the System has %d constraints; the exported NVE run has none" % system.getNumConstraints())
    return found[0]


def _asArray(values, what, n, scale=1.0):
    if unit.is_quantity(values):
        values = values.value_in_unit(unit.nanometer if what == "positions" else unit.nanometer / unit.picosecond)
    array = numpy.array([[float(c) for c in v] for v in values], dtype=float)
    if array.shape != (n, 3):
        raise ValueError("%s: expected %d x 3 values (one per particle), got shape %s" % (what, n, array.shape))
    if not numpy.all(numpy.isfinite(array)):
        raise ValueError("%s contain non-finite values" % what)
    return array * scale


def _perTypeConstant(values, types, what):
    result = {}
    for i, (t, v) in enumerate(zip(types, values)):
        if t in result and result[t][0] != v:
            raise ValueError("%s differ within type %d (particle %d has %r, particle %d has %r): LAMMPS "
                             "tables hold one value per type; give such particles their own types"
                             % (what, t, result[t][1], result[t][0], i, v))
        result.setdefault(t, (v, i))
    return {t: v for t, (v, _) in result.items()}


def _formatValues(values, perLine=5):
    lines = []
    for start in range(0, len(values), perLine):
        lines.append(" ".join("%.16e" % v for v in values[start:start + perLine]))
    return "\n".join(lines) + "\n"


def _writeSetfl(path, tables, names, masses, finnisSinclair, header):
    n = len(tables.types)
    rA = tables.r * ANGSTROM_PER_NM
    drA = rA[1] - rA[0]
    drho = tables.rho[1] - tables.rho[0]
    with open(path, "w") as out:
        out.write("openmm-density %s: CustomDensityForce tabulated for LAMMPS pair_style %s (units metal)\n"
                  % (__version__, "eam/fs" if finnisSinclair else "eam/alloy"))
        out.write(header[0] + "\n" + header[1] + "\n")
        out.write("%d %s\n" % (n, " ".join(names)))
        out.write("%d %.17g %d %.17g %.17g\n" % (len(tables.rho), drho, len(rA), drA, tables.cutoff * ANGSTROM_PER_NM))
        for a in range(n):
            out.write("0 %.17g 0.0 none\n" % masses[a])
            out.write(_formatValues(tables.embedding[a] / KJ_PER_MOL_PER_EV))
            if finnisSinclair:
                # eam/fs: element a's block lists the density its atoms give to an atom of
                # each element j, i.e. f_ja (receiver j, contributor a).
                for j in range(n):
                    out.write(_formatValues(tables.density[(j, a)]))
            else:
                out.write(_formatValues(tables.density[(0, a)]))
        for a in range(n):
            for b in range(a + 1):
                out.write(_formatValues(tables.rphi[(a, b)] * ANGSTROM_PER_NM / KJ_PER_MOL_PER_EV))


def _planar(x, v):
    return bool(numpy.ptp(x[:, 2]) == 0 and (v is None or not numpy.any(v[:, 2])))


def _boxAndImages(x, boxVectors):
    """LAMMPS' triclinic box (xlo=ylo=zlo=0) of OpenMM reduced box vectors (nm), positions
    wrapped into it and the image flags that unwrap them to `x`."""
    a, b, c = (numpy.array(v, dtype=float) for v in boxVectors)
    if a[1] != 0 or a[2] != 0 or b[2] != 0:
        raise ValueError("the box vectors are not in OpenMM's reduced form (a along x, b in the xy plane)")
    wrapped = x.copy()
    images = numpy.zeros((len(x), 3), dtype=int)
    for k, vector in ((2, c), (1, b), (0, a)):
        shift = numpy.floor(wrapped[:, k] / vector[k]).astype(int)
        wrapped -= shift[:, None] * vector[None, :]
        images[:, k] = shift
    # round-off can leave a coordinate a hair outside; LAMMPS remaps those itself.
    return (a, b, c), wrapped, images


def _fileGrid(path):
    """(Nrho, drho, Nr, dr in Angstrom) from the header of a LAMMPS EAM file."""
    path = os.fspath(path)
    with open(path) as f:
        lines = [f.readline() for _ in range(5)]
    funcfl = not (path.endswith(".fs") or path.endswith(".alloy") or path.endswith(".setfl"))
    words = lines[2 if funcfl else 4].split()
    try:
        return int(words[0]), float(words[1]), int(words[2]), float(words[3])
    except (IndexError, ValueError):
        raise ValueError("grid: %s line %d is not 'Nrho drho Nr dr cutoff' (is it a LAMMPS EAM file?)"
                         % (path, 3 if funcfl else 5)) from None


def _checkState(force, parameters, tablePath, elements, particleTypes, particleWeights, periodic, x, box):
    """(relative energy error, largest force error / largest force) of the state x when the
    written tables replace the force: the tables are read back by openmmdensity.eam, whose
    setfl / eam/fs reader interpolates exactly as LAMMPS does (tested against lmp)."""
    from .eam import EAMPotential
    exact = _ForceCopies(force, parameters or {}).make(
        list(zip(particleTypes, particleWeights)), force.getCutoffDistance().value_in_unit(unit.nanometer), force.getIncludeSelfDensity())
    tabulated = EAMPotential(tablePath).createForce(elements, periodic=periodic)
    results = []
    for f in (exact, tabulated):
        if periodic:
            f.setNonbondedMethod(CustomDensityForce.CutoffPeriodic)
        system = openmm.System()
        for _ in range(len(x)):
            system.addParticle(1.0)
        if box is not None:
            system.setDefaultPeriodicBoxVectors(*box)
        system.addForce(f)
        context = openmm.Context(system, openmm.VerletIntegrator(0.001),
                                 openmm.Platform.getPlatformByName("Reference"))
        context.setPositions(x)
        state = context.getState(getEnergy=True, getForces=True)
        results.append((state.getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole),
                        numpy.asarray(state.getForces(asNumpy=True).value_in_unit(unit.kilojoule_per_mole / unit.nanometer))))
        del context
    (e0, f0), (e1, f1) = results
    scale = float(numpy.max(numpy.abs(f0))) if len(f0) else 0.0
    return (abs(e1 - e0) / abs(e0) if e0 != 0 else abs(e1),
            float(numpy.max(numpy.abs(f1 - f0))) / scale if scale > 0 else 0.0)


def export(system, positions, directory, velocities=None, timestep=None, numR=DEFAULT_NUM_R,
           numRho=DEFAULT_NUM_RHO, rhoMax=None, elements=None, parameters=None, dimensions=None,
           boxVectors=None, name="model", check=True, grid=None):
    """Write a System with a CustomDensityForce, and a state, as LAMMPS input; return the
    input script's path.

    Parameters
    ----------
    system : openmm.System
        One CustomDensityForce (CutoffNonPeriodic or CutoffPeriodic), optionally a
        CMMotionRemover, no other forces and no constraints.
    positions : (N, 3) nm, or a Quantity / list of Vec3
        The state to write (e.g. ``state.getPositions()``).
    directory : str
        Folder for the three files (created if missing; existing files of the same
        names are overwritten).
    velocities : (N, 3) nm/ps, or a Quantity, optional
        Written into the data file's Velocities section (default: all zero).
    timestep : float or Quantity, optional
        The script's time step (ps); default :data:`DEFAULT_TIMESTEP` (1 fs, LAMMPS'
        metal default).  ``-var dt`` changes it at run time.
    numR, numRho : int
        Table points in r (0 .. cutoff) and in rho (0 .. rhoMax); see the module
        documentation for the errors they give.
    rhoMax : float, optional
        The end of the embedding tables (LAMMPS density, self density excluded); default
        twice the largest such density in the exported state (1 if that is 0).  LAMMPS
        continues F linearly beyond it.
    elements : list or dict, optional
        LAMMPS element names per OpenMM type (``{0: "Cu"}`` or a list indexed by type);
        default ``"T<type>"``.
    parameters : dict, optional
        Global parameter values to tabulate at (default: the force's default values).
    dimensions : 2 or 3, optional
        Default: 2 when all particles lie in one plane z = const with zero z velocities.
    boxVectors : three Vec3, optional
        Periodic box (default: the System's default box); periodic forces only.
    name : str
        Base name of the files (``<name>.data``, ``<name>.eam.alloy`` or ``.eam.fs``,
        ``in.<name>``).
    grid : str, optional
        A LAMMPS EAM file (funcfl ``.eam``, setfl ``.eam.alloy``, ``.eam.fs``) whose r and
        rho grids the tables use instead of numR, numRho and rhoMax.  For a model read from
        that file by :mod:`openmmdensity.eam`, whose functions are LAMMPS splines on those
        grids, LAMMPS then gets the file's own values back and reproduces the model to
        round-off; resampled on another grid, the splines' jumps in curvature at the file's
        knots cost about 1e-4 of the largest force (energies stay within 1e-9).
    check : bool
        True (default): compute the exported state's energy and forces with the written
        tables (read back by :mod:`openmmdensity.eam`, which interpolates as LAMMPS does)
        and with the force, and state the differences in the script's header (a warning
        if the energy differs by more than 1e-6 relative).  Costs two Reference-platform
        evaluations of the state.

    Returns
    -------
    str
        The path of the input script.  ``lmp -in SCRIPT`` runs ``-var steps N`` steps of NVE
        (default 0), printing ``step pe ke etotal`` (eV) every ``-var thermo`` steps (default
        100) and at the end.  Further variables: ``-var dt`` (ps), ``-var dumpevery N`` (a
        custom dump of id, type, unwrapped positions, velocities and forces every N steps
        into ``-var dump FILE``, default dump.lammpstrj; default N = 0: no dump),
        ``-var dir FOLDER`` (where the data and table
        files are; default this export's absolute folder: give ``-var dir .`` after copying
        the folder elsewhere and running from inside it).

    Raises
    ------
    ValueError
        For what LAMMPS' eam styles cannot represent, naming it: NoCutoff, weights or
        masses that differ within a type, values a table cannot hold (not finite),
        other forces, constraints, massless particles, unknown parameters.
    """
    force = _densityForce(system)
    n = system.getNumParticles()
    if force.getNumParticles() != n:
        raise ValueError("the CustomDensityForce has %d particles but the System %d"
                         % (force.getNumParticles(), n))
    method = force.getNonbondedMethod()
    if method == CustomDensityForce.NoCutoff:
        raise ValueError("the CustomDensityForce uses NoCutoff, which LAMMPS cannot mirror (its eam "
                         "tables end at a cutoff): use CutoffNonPeriodic with a cutoff beyond which "
                         "f and phi vanish")
    periodic = method == CustomDensityForce.CutoffPeriodic
    x = _asArray(positions, "positions", n)
    v = None if velocities is None else _asArray(velocities, "velocities", n)
    for i in range(n):
        if system.isVirtualSite(i):
            raise ValueError("particle %d is a virtual site, which LAMMPS' atomic style cannot hold" % i)
    masses = [system.getParticleMass(i).value_in_unit(unit.dalton) for i in range(n)]
    if min(masses) <= 0:
        raise ValueError("particle %d has mass %r: LAMMPS needs positive masses"
                         % (int(numpy.argmin(masses)), min(masses)))
    particleTypes, particleWeights = [], []
    for i in range(n):
        t, m = force.getParticleParameters(i)
        particleTypes.append(int(t))
        particleWeights.append(float(m))
    weights = _perTypeConstant(particleWeights, particleTypes, "the density weights m")
    typeMasses = _perTypeConstant(masses, particleTypes, "the masses")
    types = sorted(weights)
    lammpsType = {t: k + 1 for k, t in enumerate(types)}

    if dimensions is None:
        dimensions = 2 if _planar(x, v) else 3
    if dimensions not in (2, 3):
        raise ValueError("dimensions must be 2 or 3, not %r" % (dimensions,))
    if dimensions == 2 and not _planar(x, v):
        raise ValueError("dimensions=2, but the particles do not all lie in one plane z = const "
                         "with zero z velocities")
    if timestep is None:
        timestep = DEFAULT_TIMESTEP
    elif unit.is_quantity(timestep):
        timestep = timestep.value_in_unit(unit.picosecond)
    timestep = float(timestep)
    if not timestep > 0:
        raise ValueError("timestep must be > 0 ps, not %r" % timestep)
    if isinstance(elements, dict):
        names = [str(elements.get(t, "T%d" % t)) for t in types]
    elif elements is not None:
        names = [str(elements[t]) for t in types]
    else:
        names = ["T%d" % t for t in types]
    if len(set(names)) != len(names) or any(not s or any(ch.isspace() for ch in s) for s in names):
        raise ValueError("element names must be distinct words, not %r" % (names,))

    # The state's neighbour densities set the default end of the embedding tables.
    box = None
    if periodic:
        box = boxVectors if boxVectors is not None else system.getDefaultPeriodicBoxVectors()
        box = [[float(c) for c in (vec.value_in_unit(unit.nanometer) if unit.is_quantity(vec) else vec)]
               for vec in box]
    if rhoMax is None:
        copy = _ForceCopies(force, parameters or {}).make(
            list(zip(particleTypes, particleWeights)), force.getCutoffDistance().value_in_unit(unit.nanometer), False, embedding="0")
        if periodic:
            copy.setNonbondedMethod(CustomDensityForce.CutoffPeriodic)
        rho, _ = _evaluate(copy, x, box)
        top = float(numpy.max(rho)) if n else 0.0
        rhoMax = 2 * top if top > 0 else 1.0

    rStep = None
    if grid is not None:
        numRho, drho, _, drA = _fileGrid(grid)
        rhoMax, rStep = (numRho - 1) * drho, drA / ANGSTROM_PER_NM
    tables = tabulate(force, weights, numR, numRho, rhoMax, parameters, rStep=rStep)
    worst = max(tables.errors.values())
    if worst > WARN_TABULATION_ERROR and not check:   # with the check, the state's errors speak
        table = max(tables.errors, key=tables.errors.get)
        warnings.warn("openmmdensity.lammps.export: LAMMPS' interpolation of the table '%s' is off by "
                      "%.2g of its scale (at interval midpoints); raise numR / numRho" % (table, worst))

    directory = os.path.abspath(os.fspath(directory))
    os.makedirs(directory, exist_ok=True)
    finnisSinclair = tables.perReceiverDensity
    style = "eam/fs" if finnisSinclair else "eam/alloy"
    tableFile = name + (".eam.fs" if finnisSinclair else ".eam.alloy")
    dataFile = name + ".data"
    scriptFile = "in." + name
    errorLine = "largest LAMMPS interpolation error at interval midpoints, relative to each table's scale: %.2g (%s)" % (
        worst, max(tables.errors, key=tables.errors.get))
    parameterLine = ("global parameters tabulated at: " + ", ".join("%s = %.17g" % kv for kv in sorted(tables.parameters.items()))
                     if tables.parameters else "no global parameters")
    _writeSetfl(os.path.join(directory, tableFile), tables, names,
                [typeMasses[t] for t in types], finnisSinclair, [errorLine, parameterLine])
    if check:
        energyError, forceError = _checkState(force, parameters, os.path.join(directory, tableFile),
                                              [names[types.index(t)] for t in particleTypes],
                                              particleTypes, particleWeights, periodic, x, box)
        checkLine = ("this state from the tables (LAMMPS' interpolation, via openmmdensity.eam): energy off by "
                     "%.2g relative, forces by %.2g of the largest force" % (energyError, forceError))
        if energyError > WARN_ENERGY_ERROR or forceError > WARN_FORCE_ERROR:
            warnings.warn("openmmdensity.lammps.export: with the tables this state's energy is off by %.2g "
                          "(relative), its forces by %.2g of the largest; raise numR / numRho%s"
                          % (energyError, forceError, "" if grid else ", or give the grid of the EAM file "
                             "the model came from (grid=...)"))
    else:
        checkLine = "state not checked against the tables (check=False)"

    # ---- data file ----
    xA = x * ANGSTROM_PER_NM
    lines = ["LAMMPS data file from openmmdensity.lammps.export (openmm-density %s), units metal" % __version__, ""]
    lines += ["%d atoms" % n, "%d atom types" % len(types), ""]
    images = None
    if periodic:
        (a, b, c), wrapped, images = _boxAndImages(x, box)
        a, b, c = a * ANGSTROM_PER_NM, b * ANGSTROM_PER_NM, c * ANGSTROM_PER_NM
        xA = wrapped * ANGSTROM_PER_NM
        if dimensions == 2:
            images[:, 2] = 0
            lines += ["0 %.17g xlo xhi" % a[0], "0 %.17g ylo yhi" % b[1], "-0.5 0.5 zlo zhi"]
            tilts = (b[0], 0.0, 0.0)
        else:
            lines += ["0 %.17g xlo xhi" % a[0], "0 %.17g ylo yhi" % b[1], "0 %.17g zlo zhi" % c[2]]
            tilts = (b[0], c[0], c[1])
        if any(tilts):
            lines.append("%.17g %.17g %.17g xy xz yz" % tilts)
        boundary = "p p p"
    else:
        low, high = xA.min(axis=0), xA.max(axis=0)
        margin = 0.01 * max(1.0, float(numpy.max(high - low)))
        axes = ("x", "y") if dimensions == 2 else ("x", "y", "z")
        for k, axis in enumerate(axes):
            lines.append("%.17g %.17g %slo %shi" % (low[k] - margin, high[k] + margin, axis, axis))
        if dimensions == 2:
            lines.append("-0.5 0.5 zlo zhi")
        boundary = "s s p" if dimensions == 2 else "s s s"
    lines += ["", "Masses", ""]
    lines += ["%d %.17g  # %s (OpenMM type %d)" % (lammpsType[t], typeMasses[t], nm, t) for t, nm in zip(types, names)]
    lines += ["", "Atoms # atomic", ""]
    for i in range(n):
        z = 0.0 if dimensions == 2 else xA[i, 2]
        line = "%d %d %.17g %.17g %.17g" % (i + 1, lammpsType[particleTypes[i]], xA[i, 0], xA[i, 1], z)
        if images is not None:
            line += " %d %d %d" % tuple(images[i])
        lines.append(line)
    if v is not None:
        vA = v * ANGSTROM_PER_NM
        lines += ["", "Velocities", ""]
        for i in range(n):
            vz = 0.0 if dimensions == 2 else vA[i, 2]
            lines.append("%d %.17g %.17g %.17g" % (i + 1, vA[i, 0], vA[i, 1], vz))
    with open(os.path.join(directory, dataFile), "w") as out:
        out.write("\n".join(lines) + "\n")

    # ---- input script ----
    selfLine = ("self density folded into F (F_LAMMPS(x) = F(x + m f(0), m)): "
                + ", ".join("%s %.17g" % (nm, s) for nm, s in zip(names, tables.selfDensities))
                if force.getIncludeSelfDensity() else "no self density")
    typeLine = ", ".join("%s = OpenMM type %d (m = %.17g)" % (nm, t, weights[t]) for nm, t in zip(names, types))
    script = """# LAMMPS input from openmmdensity.lammps.export (openmm-density {version}): a CustomDensityForce model
# in units metal (eV, Angstrom, ps, g/mol; 1 eV = {kj!r} kJ/mol).
#   lmp -in {script} [-var steps N] [-var dt PS] [-var thermo N] [-var dump FILE] [-var dumpevery N] [-var dir FOLDER]
# runs N steps (default 0) of NVE (velocity Verlet, fix nve) and prints step pe ke etotal.
# {n} particles, {dim}D, {boundaryText}; LAMMPS types {typeLine}
# tables: {style}, {numRho} rho points (0 .. {rhoMax:.17g}), {numR} r points (cutoff {cutoff:.17g} A)
# {errorLine}
# {checkLine}
# {parameterLine}
# {selfLine}
variable steps index 0
variable dt index {dt!r}
variable thermo index 100
variable dump index dump.lammpstrj
variable dumpevery index 0
variable dir index "{directory}"

units metal
dimension {dim}
boundary {boundary}
atom_style atomic
atom_modify map array
read_data ${{dir}}/{dataFile}
pair_style {style}
pair_coeff * * ${{dir}}/{tableFile} {names}
neighbor 2.0 bin
neigh_modify every 1 delay 0 check yes
timestep ${{dt}}
fix integrate all nve
{enforce}thermo_style custom step pe ke etotal
thermo_modify norm no format float %.17g
thermo ${{thermo}}
if "${{dumpevery}} > 0" then "dump trajectory all custom ${{dumpevery}} ${{dump}} id type xu yu zu vx vy vz fx fy fz" &
  "dump_modify trajectory sort id format float %.17g"
run ${{steps}}
""".format(version=__version__, kj=KJ_PER_MOL_PER_EV, script=scriptFile, n=n, dim=dimensions,
           boundaryText="periodic box" if periodic else "open boundaries (shrink-wrapped)",
           typeLine=typeLine, style=style, numRho=len(tables.rho), rhoMax=tables.rho[-1],
           numR=len(tables.r), cutoff=tables.cutoff * ANGSTROM_PER_NM, errorLine=errorLine, checkLine=checkLine,
           parameterLine=parameterLine, selfLine=selfLine, dt=timestep, directory=directory,
           boundary=boundary, dataFile=dataFile, tableFile=tableFile, names=" ".join(names),
           enforce="fix planar all enforce2d\n" if dimensions == 2 else "")
    path = os.path.join(directory, scriptFile)
    with open(path, "w") as out:
        out.write(script)
    return path
