"""Smooth-particle models: kernels, 2D hexagonal patches and Hoover's drop model in one call.

W. G. Hoover, "Isomorphism linking smooth particles and embedded atoms", Physica A 260
(1998) 244, shows that inviscid SPH with specific energy e(rho) and the embedded-atom method
with embedding energy m*e(rho) are the same dynamics.  His 2D drops use (reduced units,
m = 1, number density 1)

    Phi = sum_{i<j} eps*w(r_ij, 1) + sum_i (rho_i - 1)^2 / 2,
    rho_i = sum_j w(r_ij, h)  (j = i included),  h = 5,

with w Lucy's (or Monaghan's) 2D kernel, starting from a regular hexagonal patch of
N = 1 + 3n(n+1) particles.  :func:`paperModel` builds that System in one call::

    system, positions, topology = openmmdensity.sph.paperModel(rings=8)   # N = 217

Reduced units map onto OpenMM's: lengths in nm, masses in amu, energies in kJ/mol, times
in ps (1 amu nm^2/ps^2 = 1 kJ/mol, so the reduced numbers carry over unchanged).  The
temperature convention of the paper, KE/N = T (k_B = 1), is the one of
:class:`openmmdensity.integrators.IsokineticIntegrator`.
"""
import math

import numpy

import openmm
from openmm import app, unit

from . import _units
from .openmmdensity import CustomDensityForce

__all__ = ["KERNEL_NAMES", "LATTICE_SPACING", "kernel", "hexagonalPatchSize",
           "hexagonalPatchRings", "hexagonalPatch", "createDensityForce", "createTopology",
           "paperModel"]

#: The smoothing kernels built into CustomDensityForce's expressions, as f(r, h).
KERNEL_NAMES = ("lucy2d", "lucy3d", "monaghan2d", "monaghan3d", "quartic2d", "quartic3d",
                "wendland2d", "wendland3d")

#: Nearest-neighbour spacing of a triangular lattice with one particle per unit area:
#: the area per particle is (sqrt(3)/2) a^2 = 1.
LATTICE_SPACING = math.sqrt(2.0 / math.sqrt(3.0))


def kernel(name, r, h):
    """The value of a built-in kernel w(r, h) (numpy; r may be an array).

    Each kernel is zero for r >= h and normalised to unit integral over the plane (2d) or
    space (3d), with q = r/h:

    - lucy: (1 + 3q)(1 - q)^3, times 5/(pi h^2) (2d) or 105/(16 pi h^3) (3d)
    - monaghan: the cubic B-spline, 1 - 6q^2 + 6q^3 for q < 1/2 and 2(1 - q)^3 beyond,
      times 40/(7 pi h^2) (2d) or 8/(pi h^3) (3d)
    - quartic: (1 - q^2)^2, times 3/(pi h^2) (2d) or 105/(32 pi h^3) (3d)
    - wendland: Wendland's C2 (1 - q)^4 (1 + 4q), times 7/(pi h^2) (2d) or 21/(2 pi h^3) (3d)

    The same functions are available inside CustomDensityForce expressions by name, e.g.
    ``"lucy2d(r, 5)"``; this Python version is for analysis and checks."""
    if name not in KERNEL_NAMES:
        raise ValueError("unknown kernel %r; the built-in kernels are %s" % (name, ", ".join(KERNEL_NAMES)))
    if not h > 0:
        raise ValueError("the kernel width h must be > 0, not %r" % (h,))
    shape, dims = name[:-2], int(name[-2])
    q = numpy.asarray(r, dtype=float) / h
    inside = q < 1
    qc = numpy.where(inside, q, 1.0)
    if shape == "lucy":
        profile = (1 + 3 * qc) * (1 - qc) ** 3
        norm = 5 / (math.pi * h**2) if dims == 2 else 105 / (16 * math.pi * h**3)
    elif shape == "monaghan":
        profile = numpy.where(qc < 0.5, 1 - 6 * qc**2 + 6 * qc**3, 2 * (1 - qc) ** 3)
        norm = 40 / (7 * math.pi * h**2) if dims == 2 else 8 / (math.pi * h**3)
    elif shape == "quartic":
        profile = (1 - qc**2) ** 2
        norm = 3 / (math.pi * h**2) if dims == 2 else 105 / (32 * math.pi * h**3)
    else:
        profile = (1 - qc) ** 4 * (1 + 4 * qc)
        norm = 7 / (math.pi * h**2) if dims == 2 else 21 / (2 * math.pi * h**3)
    value = numpy.where(inside, norm * profile, 0.0)
    return float(value) if value.ndim == 0 else value


def hexagonalPatchSize(rings):
    """The number of particles in a hexagonal patch with `rings` rings: 1 + 3n(n+1)."""
    rings = int(rings)
    if rings < 0:
        raise ValueError("the number of rings must be >= 0")
    return 1 + 3 * rings * (rings + 1)


def hexagonalPatchRings(numParticles):
    """The n with 1 + 3n(n+1) = numParticles (7, 19, 37, ..., 217, 331, ..., 2107);
    ValueError for other sizes."""
    n = int(round((-3 + math.sqrt(9 + 12 * (numParticles - 1))) / 6)) if numParticles >= 1 else -1
    if n < 0 or hexagonalPatchSize(n) != numParticles:
        raise ValueError("%r is not a hexagonal patch size 1 + 3n(n+1) (1, 7, 19, 37, 61, ...)"
                         % (numParticles,))
    return n


def hexagonalPatch(rings, spacing=LATTICE_SPACING):
    """Positions (an (N, 3) numpy array, z = 0) of a regular hexagonal patch.

    The particles sit on a triangular lattice of nearest-neighbour distance `spacing`
    (default: number density 1), within `rings` rings of the centre particle, which is at
    the origin; N = 1 + 3n(n+1)."""
    n = int(rings)
    hexagonalPatchSize(n)
    points = []
    for a in range(-n, n + 1):
        for b in range(max(-n, -a - n), min(n, -a + n) + 1):
            points.append((spacing * (a + 0.5 * b), spacing * (math.sqrt(3.0) / 2) * b, 0.0))
    points.sort(key=lambda p: (p[0]**2 + p[1]**2, math.atan2(p[1], p[0])))
    return numpy.array(points)


def createDensityForce(kernel="lucy2d", h=5.0, epsilon=1.0, pairRange=1.0, pairKernel=None,
                       embedding="(rho-1)^2/2", includeSelf=True, numParticles=0, mass=1.0,
                       periodic=False):
    """The CustomDensityForce of Hoover's model (see the module documentation).

    E = sum_{i<j} eps*pairKernel(r_ij, pairRange) + sum_i F(rho_i),
    rho_i = sum_j m_j kernel(r_ij, h) (the j = i term only if includeSelf).

    `epsilon` becomes the global parameter "eps" (change it in a Context with
    context.setParameter("eps", value)); epsilon = 0 leaves the pair term (and the
    parameter) out.  `embedding` is F as an expression in rho (and m); `pairKernel`
    defaults to `kernel`.  The cutoff
    is max(h, pairRange), non-periodic unless `periodic`.  `numParticles` particles of type 0
    and weight `mass` are added."""
    pairKernel = kernel if pairKernel is None else pairKernel
    for name in (kernel, pairKernel):
        if name not in KERNEL_NAMES:
            raise ValueError("unknown kernel %r; the built-in kernels are %s" % (name, ", ".join(KERNEL_NAMES)))
    if not h > 0 or not pairRange > 0:
        raise ValueError("the kernel widths h and pairRange must be > 0")
    force = CustomDensityForce()
    force.setEmbeddingFunction(embedding)
    force.setDensityFunction("%s(r, %.17g)" % (kernel, h))
    if epsilon != 0:
        force.addGlobalParameter("eps", epsilon)
        force.setPairFunction("eps*%s(r, %.17g)" % (pairKernel, pairRange))
    force.setIncludeSelfDensity(bool(includeSelf))
    force.setNonbondedMethod(CustomDensityForce.CutoffPeriodic if periodic
                             else CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(max(h, pairRange))
    for _ in range(int(numParticles)):
        force.addParticle(0, mass)
    return force


def createTopology(numParticles, residueName="SPH", atomName="P"):
    """An OpenMM Topology of `numParticles` element-less particles, one residue each (so
    DCD and PDB reporters can write the trajectory)."""
    topology = app.Topology()
    chain = topology.addChain()
    for i in range(int(numParticles)):
        residue = topology.addResidue(residueName, chain)
        topology.addAtom(atomName, None, residue)
    return topology


def paperModel(rings=None, positions=None, kernel="lucy2d", h=5.0, epsilon=1.0, pairRange=1.0,
               pairKernel=None, includeSelf=True, mass=1.0, embedding="(rho-1)^2/2"):
    """Hoover's 2D SPH / embedded-atom drop, ready to simulate: (system, positions, topology).

    Give either `rings` (a hexagonal patch of 1 + 3n(n+1) particles at number density 1,
    see :func:`hexagonalPatch`) or `positions` (N x 3, nm, or a Quantity).  The System has
    N particles of mass `mass` (amu) and the force of :func:`createDensityForce` (the
    paper: kernel "lucy2d" or "monaghan2d", h = 5, pairRange = 1, epsilon = 1, self term
    included).  positions is a list of openmm.Vec3 with units (nm), for
    Context.setPositions; topology is from :func:`createTopology`.  Integrate with
    dimensions=2 integrators (:mod:`openmmdensity.integrators`) to stay in the plane."""
    if (rings is None) == (positions is None):
        raise ValueError("give exactly one of rings and positions")
    if positions is None:
        xyz = hexagonalPatch(rings)
    else:
        xyz = numpy.array([[float(c) for c in p] for p in _units.positions_nm(positions)], dtype=float)
        if xyz.ndim != 2 or xyz.shape[1] != 3:
            raise ValueError("positions must be N x 3")
    system = openmm.System()
    for _ in range(len(xyz)):
        system.addParticle(mass)
    system.addForce(createDensityForce(kernel=kernel, h=h, epsilon=epsilon, pairRange=pairRange,
                                       pairKernel=pairKernel, embedding=embedding,
                                       includeSelf=includeSelf, numParticles=len(xyz), mass=mass))
    vectors = [openmm.Vec3(*p) for p in xyz] * unit.nanometer
    return system, vectors, createTopology(len(xyz))
