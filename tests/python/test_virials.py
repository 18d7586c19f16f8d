"""CustomDensityForce.getParticleVirials from Python, on Hoover's 2D drop model.

The per-particle virials W_i (xx, yy, zz, xy, xz, yz), W = sum over pairs r_ij (x) F_ij split
half/half, are checked against quantities computed here from positions, forces and energies:

  - an isolated (non-periodic) drop: sum_i W_i = sum_i r_i (x) F_i, and no z components;
  - a periodic 2D box: W_xx + W_yy = -dE/ds for positions and the two in-plane box vectors
    scaled by s (the 2D pressure is P = (2 KE + W_xx + W_yy) / (2 A)), and W_xy = -dE/de for
    the shear x -> x + e y, by central finite differences.
"""
import math

import numpy as np
import openmm as mm

import openmmdensity

H = 2.5


def lattice(shells, spacing, rng, jitter):
    points = [((i + 0.5 * j) * spacing, j * 0.5 * math.sqrt(3) * spacing)
              for j in range(-shells, shells + 1) for i in range(-shells, shells + 1) if abs(i + j) <= shells]
    return np.array(points) + rng.normal(scale=jitter, size=(len(points), 2))


def make_context(xy, periodic_box=None):
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("(rho-1)^2/2")
    force.setDensityFunction("lucy2d(r, %r)" % H)
    force.setPairFunction("lucy2d(r, 1)")
    force.setCutoffDistance(H)
    system = mm.System()
    for _ in xy:
        system.addParticle(1.0)
        force.addParticle()
    if periodic_box is None:
        force.setNonbondedMethod(openmmdensity.CustomDensityForce.CutoffNonPeriodic)
    else:
        force.setNonbondedMethod(openmmdensity.CustomDensityForce.CutoffPeriodic)
        system.setDefaultPeriodicBoxVectors(*[mm.Vec3(*v) for v in periodic_box])
    system.addForce(force)
    context = mm.Context(system, mm.VerletIntegrator(0.01), mm.Platform.getPlatformByName("Reference"))
    context.setPositions([mm.Vec3(p[0], p[1], 0.0) for p in xy])
    return force, context


def test_cluster_sum_equals_position_force_moment():
    rng = np.random.default_rng(3)
    xy = lattice(4, 1.07, rng, 0.15) + np.array([12.0, -7.0])   # away from the origin
    force, context = make_context(xy)
    w = np.asarray(force.getParticleVirials(context))
    assert w.shape == (len(xy), 6)
    f = context.getState(getForces=True).getForces(asNumpy=True)._value
    r = context.getState(getPositions=True).getPositions(asNumpy=True)._value
    moment = np.einsum("ia,ib->ab", r, f)
    expected = np.array([moment[0, 0], moment[1, 1], moment[2, 2], moment[0, 1], moment[0, 2], moment[1, 2]])
    total = w.sum(0)
    scale = np.abs(expected).max()
    assert scale > 0.1
    assert np.abs(total - expected).max() < 1e-10 * scale, (total, expected)
    assert abs(moment[0, 1] - moment[1, 0]) < 1e-10 * scale          # central forces
    assert np.all(w[:, 2] == 0) and np.all(w[:, 4] == 0) and np.all(w[:, 5] == 0)  # planar
    # per particle, not lumped: the shares differ from particle to particle
    assert np.ptp(w[:, 0] + w[:, 1]) > 1e-3 * np.abs(w[:, 0] + w[:, 1]).max()


def _energy(context, xy, box, deform):
    p = np.array([deform(np.array([x, y, 0.0])) for x, y in xy])
    vectors = [mm.Vec3(*deform(np.array(v, float))) for v in box]
    context.setPeriodicBoxVectors(*vectors)
    context.setPositions([mm.Vec3(*q) for q in p])
    return context.getState(getEnergy=True).getPotentialEnergy()._value


def _derivative(energy, step=1e-4):
    return (energy(-2 * step) - 8 * energy(-step) + 8 * energy(step) - energy(2 * step)) / (12 * step)


def test_periodic_trace_is_minus_scaling_derivative():
    rng = np.random.default_rng(11)
    lx, ly = 11.0, 10.0
    box = [(lx, 0.0, 0.0), (0.0, ly, 0.0), (0.0, 0.0, 2 * H + 1)]
    n = 120
    xy = np.c_[rng.uniform(0, lx, n), rng.uniform(0, ly, n)]
    force, context = make_context(xy, box)
    w = np.asarray(force.getParticleVirials(context)).sum(0)
    trace2d = w[0] + w[1]
    dEds = _derivative(lambda e: _energy(context, xy, box, lambda v: np.array([v[0] * (1 + e), v[1] * (1 + e), v[2]])))
    dEde = _derivative(lambda e: _energy(context, xy, box, lambda v: np.array([v[0] + e * v[1], v[1], v[2]])))
    scale = max(abs(trace2d), abs(w[3]), 1.0)
    assert abs(dEds) > 1.0
    assert abs(trace2d + dEds) < 1e-7 * scale, (trace2d, -dEds)
    assert abs(w[3] + dEde) < 1e-7 * scale, (w[3], -dEde)
