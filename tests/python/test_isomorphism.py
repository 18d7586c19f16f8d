"""Hoover's isomorphism (Physica A 260 (1998) 244): inviscid SPH and the embedded-atom method.

An SPH integration written here in numpy, in the SPH form

    rho_i = sum_j m_j w(r_ij)                      (self term included)
    dv_i/dt = - sum_j m_j [P_i/rho_i^2 + P_j/rho_j^2] grad_i w(r_ij)

which sees only the pressure P(rho), is compared with the same particles moved by OpenMM's
VerletIntegrator under a CustomDensityForce with embedding energy F = m e(rho), density
function w and weights m, which sees only the specific energy e(rho), where
P = rho^2 de/drho.  Both use the same leap-frog scheme (v += a dt; x += v dt), so the two
trajectories agree to round-off if and only if the accelerations agree at every step.

Two equations of state:
  - polytropic, P = rho^2/2   <->  e = rho/2        (an expanding gas, equal masses)
  - P = rho^2 (rho - 1)       <->  e = (rho - 1)^2/2 (a cohesive drop, unequal masses)
"""
import math

import numpy as np
import openmm as mm
import pytest

import openmmdensity

H = 3.0       # smoothing length (support radius of Lucy's kernel)
DT = 0.02
STEPS = 300


def lucy2d(r, h):
    """Lucy's 2D kernel (1 + 3q)(1 - q)^3 5/(pi h^2) and its derivative dw/dr."""
    q = np.minimum(r / h, 1.0)
    c = 5.0 / (math.pi * h * h)
    return c * (1 + 3 * q) * (1 - q) ** 3, c * (-12.0 * q * (1 - q) ** 2) / h


def sph_accelerations(x, m, pressure):
    d = x[:, None, :] - x[None, :, :]            # r_i - r_j
    r = np.sqrt((d ** 2).sum(-1))
    w, dw = lucy2d(r, H)
    rho = (m[None, :] * w).sum(1)                # includes j = i: w(0)
    p_over_rho2 = pressure(rho) / rho ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = np.where(r[..., None] > 0, dw[..., None] * d / r[..., None], 0.0)   # grad_i w_ij
    coefficient = m[None, :] * (p_over_rho2[:, None] + p_over_rho2[None, :])
    return -(coefficient[..., None] * grad).sum(1), rho


def sph_leapfrog(x, v, m, pressure, steps):
    x, v = x.copy(), v.copy()
    trajectory = [x.copy()]
    for _ in range(steps):
        a, _ = sph_accelerations(x, m, pressure)
        v = v + DT * a
        x = x + DT * v
        trajectory.append(x.copy())
    return np.array(trajectory)


def openmm_leapfrog(x, v, m, specific_energy, steps):
    system = mm.System()
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("m*(%s)" % specific_energy)
    force.setDensityFunction("lucy2d(r, %r)" % H)
    force.setNonbondedMethod(openmmdensity.CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(H)
    for mi in m:
        system.addParticle(float(mi))
        force.addParticle(0, float(mi))
    system.addForce(force)
    integrator = mm.VerletIntegrator(DT)
    context = mm.Context(system, integrator, mm.Platform.getPlatformByName("Reference"))
    to3 = lambda a: [mm.Vec3(float(p[0]), float(p[1]), 0.0) for p in a]
    context.setPositions(to3(x))
    # OpenMM's leap-frog velocities are those at t - dt/2, as in sph_leapfrog
    context.setVelocities(to3(v))
    trajectory = []
    for step in range(steps + 1):
        state = context.getState(getPositions=True)
        trajectory.append(state.getPositions(asNumpy=True)._value[:, :2].copy())
        if step < steps:
            integrator.step(1)
    final = context.getState(getPositions=True).getPositions(asNumpy=True)._value
    assert np.all(final[:, 2] == 0.0), "motion left the plane"
    densities = np.array(force.getDensities(context))
    return np.array(trajectory), densities


def hexagonal_patch(shells, spacing):
    points = [((i + 0.5 * j) * spacing, j * 0.5 * math.sqrt(3) * spacing)
              for j in range(-shells, shells + 1) for i in range(-shells, shells + 1) if abs(i + j) <= shells]
    return np.array(points)


CASES = {
    # name: (P(rho) for numpy, e(rho) for OpenMM, shells, equal masses?)
    "polytropic P = rho^2/2": (lambda rho: 0.5 * rho ** 2, "rho/2", 4, True),
    "P = rho^2 (rho - 1)": (lambda rho: rho ** 2 * (rho - 1), "(rho-1)^2/2", 4, False),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_sph_equals_embedded_atom(name):
    pressure, energy, shells, equal = CASES[name]
    rng = np.random.default_rng(1998)
    x = hexagonal_patch(shells, 1.0746) + rng.normal(scale=0.05, size=(1 + 3 * shells * (shells + 1), 2))
    n = len(x)
    assert n == 61
    m = np.full(n, 0.8) if equal else rng.uniform(0.6, 1.4, n)
    v = rng.normal(scale=0.05, size=(n, 2)) + 0.03 * np.stack([-x[:, 1], x[:, 0]], 1)   # noise + rotation
    reference = sph_leapfrog(x, v, m, pressure, STEPS)
    omm, rho_omm = openmm_leapfrog(x, v, m, energy, STEPS)
    difference = np.abs(reference - omm).max()
    moved = np.abs(reference[-1] - reference[0]).max()
    # the run is not trivial: particles moved by a good fraction of the spacing, the forces are
    # not negligible against the initial velocities
    assert moved > 0.3, moved
    a0, rho0 = sph_accelerations(x, m, pressure)
    assert np.abs(a0).max() > 0.05
    assert difference < 1e-10, "%s: trajectories differ by %g after %d steps" % (name, difference, STEPS)
    # and the densities agree too at the end
    _, rho_end = sph_accelerations(reference[-1], m, pressure)
    assert np.abs(rho_end - rho_omm).max() < 1e-10


def test_a_different_equation_of_state_is_detected():
    """The comparison has teeth: e = rho/2 against P = rho^2 (rho - 1) differ at once."""
    rng = np.random.default_rng(7)
    x = hexagonal_patch(4, 1.0746) + rng.normal(scale=0.05, size=(61, 2))
    v = np.zeros_like(x)
    m = np.full(61, 1.0)
    reference = sph_leapfrog(x, v, m, lambda rho: rho ** 2 * (rho - 1), 20)
    omm, _ = openmm_leapfrog(x, v, m, "rho/2", 20)
    assert np.abs(reference - omm).max() > 1e-4
