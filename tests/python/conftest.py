"""Shared fixtures and independent reference computations for the openmmdensity tests.

ctest runs this suite with PYTHONPATH pointing at the build tree's package; run by hand:
    PYTHONPATH=<build>/python /usr/bin/python3 -m pytest -q tests/python
"""
import math

import numpy
import pytest

import openmm
from openmm import unit

import openmmdensity

PLATFORMS = ["Reference", "CPU"]


@pytest.fixture(params=PLATFORMS)
def platform(request):
    """Each platform the tests must pass on (our kernels are registered for both)."""
    return openmm.Platform.getPlatformByName(request.param)


@pytest.fixture
def reference():
    return openmm.Platform.getPlatformByName("Reference")


def make_context(system, platform, integrator=None):
    if integrator is None:
        integrator = openmm.VerletIntegrator(0.001)
    return openmm.Context(system, integrator, platform)


def state_of(context, positions=None):
    if positions is not None:
        context.setPositions(positions)
    return context.getState(getEnergy=True, getForces=True, getPositions=True)


def energy_of(context):
    return context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole)


def forces_of(context):
    return context.getState(getForces=True).getForces(asNumpy=True).value_in_unit(
        unit.kilojoule_per_mole / unit.nanometer)


# ---------------------------------------------------------------------------------------
# An independent model evaluation in numpy: functions are given as Python callables, the
# same maths as the C++ expressions but written separately.

def lucy(r, h, dims):
    q = numpy.minimum(numpy.asarray(r, float) / h, 1.0)
    norm = 5 / (math.pi * h * h) if dims == 2 else 105 / (16 * math.pi * h**3)
    return norm * (1 + 3 * q) * (1 - q) ** 3


def reference_model(x, types, weights, embedding, density, pair, cutoff=None, include_self=True,
                    box=None):
    """(energy, densities, per-particle energies) of E = sum F(rho_i, m_i) + sum_{i<j} phi(r).

    embedding[t](rho, m), density[(ti, tj)](r) (j's contribution at i), pair[(ti, tj)](r)
    (symmetric lookups done by the caller's dicts), box: orthorhombic edge lengths for
    minimum image."""
    x = numpy.asarray(x, float)
    n = len(x)
    rho = numpy.zeros(n)
    pair_energy = numpy.zeros(n)
    for i in range(n):
        if include_self:
            rho[i] += weights[i] * density[(types[i], types[i])](0.0)
        for j in range(n):
            if i == j:
                continue
            d = x[i] - x[j]
            if box is not None:
                d -= numpy.asarray(box) * numpy.round(d / numpy.asarray(box))
            r = math.sqrt(d @ d)
            if cutoff is not None and r >= cutoff:
                continue
            rho[i] += weights[j] * density[(types[i], types[j])](r)
            key = (min(types[i], types[j]), max(types[i], types[j]))
            if key in pair:
                pair_energy[i] += 0.5 * pair[key](r)
    per_particle = numpy.array([embedding[types[i]](rho[i], weights[i]) for i in range(n)]) + pair_energy
    return per_particle.sum(), rho, per_particle


def finite_difference_forces(context, x, step=1e-5):
    """-dE/dx by central differences of the Context's energy."""
    x = numpy.array(x, float)
    forces = numpy.zeros_like(x)
    for i in range(len(x)):
        for k in range(3):
            xp = x.copy()
            xp[i, k] += step
            context.setPositions(xp)
            ep = energy_of(context)
            xp[i, k] -= 2 * step
            context.setPositions(xp)
            em = energy_of(context)
            forces[i, k] = -(ep - em) / (2 * step)
    context.setPositions(x)
    return forces


def smooth_cluster_system(n=12, seed=1):
    """A 2D cluster with smooth (analytic, no cutoff) functions: for integrator accuracy
    tests, whose convergence orders need smooth forces."""
    system = openmm.System()
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("-sqrt(rho)")
    force.setDensityFunction("exp(-r^2)")
    force.setPairFunction("exp(-2*r^2)")
    for _ in range(n):
        system.addParticle(1.0)
        force.addParticle()
    system.addForce(force)
    rng = numpy.random.default_rng(seed)
    grid = numpy.array([[i, j] for i in range(4) for j in range(3)], float)[:n]
    x = numpy.zeros((n, 3))
    x[:, :2] = grid + rng.normal(0, 0.1, (n, 2))
    v = numpy.zeros((n, 3))
    v[:, :2] = rng.normal(0, 0.3, (n, 2))
    return system, x, v
