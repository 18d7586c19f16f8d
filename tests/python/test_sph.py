"""openmmdensity.sph: lattices, kernels (checked against the C++ built-ins) and the paper's model."""
import math

import numpy
import pytest

import openmm
from openmm import unit

from openmmdensity import CustomDensityForce, sph

from conftest import energy_of, make_context


@pytest.mark.parametrize("rings, size", [(0, 1), (1, 7), (2, 19), (3, 37), (8, 217), (26, 2107)])
def test_hexagonal_patch_sizes(rings, size):
    assert sph.hexagonalPatchSize(rings) == size
    assert sph.hexagonalPatchRings(size) == rings
    if rings <= 8:
        assert len(sph.hexagonalPatch(rings)) == size


def test_hexagonal_patch_geometry():
    x = sph.hexagonalPatch(4)
    assert numpy.all(x[:, 2] == 0)
    numpy.testing.assert_allclose(x[0], 0, atol=1e-15)                 # centre particle first
    r = numpy.linalg.norm(x[:, None, :2] - x[None, :, :2], axis=2)
    numpy.fill_diagonal(r, numpy.inf)
    numpy.testing.assert_allclose(r.min(axis=1), sph.LATTICE_SPACING, rtol=1e-12)
    # 6 nearest neighbours in the interior
    interior = numpy.linalg.norm(x[:, :2], axis=1) < 2.5 * sph.LATTICE_SPACING
    counts = (numpy.abs(r - sph.LATTICE_SPACING) < 1e-9).sum(axis=1)
    assert numpy.all(counts[interior] == 6)
    # number density 1: the area of a triangular-lattice cell per particle
    assert math.sqrt(3) / 2 * sph.LATTICE_SPACING**2 == pytest.approx(1.0, rel=1e-15)


def test_number_density_of_a_large_patch():
    x = sph.hexagonalPatch(20)
    radius = 8.0
    inside = (numpy.linalg.norm(x[:, :2], axis=1) < radius).sum()
    assert inside / (math.pi * radius**2) == pytest.approx(1.0, rel=0.02)


@pytest.mark.parametrize("name", sph.KERNEL_NAMES)
def test_kernel_normalisation_and_support(name):
    h = 1.7
    r = numpy.linspace(0, h, 200001)
    w = sph.kernel(name, r, h)
    dims = int(name[-2])
    measure = 2 * math.pi * r if dims == 2 else 4 * math.pi * r**2
    trapezoid = getattr(numpy, "trapezoid", None) or numpy.trapz   # numpy 2 renamed it
    integral = trapezoid(w * measure, r)
    assert integral == pytest.approx(1.0, rel=1e-6)
    assert sph.kernel(name, h, h) == 0.0
    assert sph.kernel(name, 2 * h, h) == 0.0
    assert numpy.all(numpy.diff(w) <= 1e-12)                          # non-increasing


@pytest.mark.parametrize("name", sph.KERNEL_NAMES)
def test_python_kernels_match_the_built_in_ones(reference, name):
    """Two particles, density function = kernel, embedding rho, no self term: E = 2 w(r)."""
    h = 1.3
    force = CustomDensityForce()
    force.setEmbeddingFunction("rho")
    force.setDensityFunction("%s(r, %g)" % (name, h))
    force.setIncludeSelfDensity(False)
    system = openmm.System()
    for _ in range(2):
        system.addParticle(1.0)
        force.addParticle()
    system.addForce(force)
    context = make_context(system, reference)
    for r in (0.0001, 0.2, 0.6, 0.64, 0.66, 1.0, 1.29):
        context.setPositions([[0, 0, 0], [r, 0, 0]])
        assert energy_of(context) == pytest.approx(2 * sph.kernel(name, r, h), rel=1e-12, abs=1e-15)


def test_paper_model_energy_matches_numpy(platform):
    system, positions, topology = sph.paperModel(rings=3)
    n = system.getNumParticles()
    assert n == 37 and topology.getNumAtoms() == n
    assert all(system.getParticleMass(i).value_in_unit(unit.dalton) == 1.0 for i in range(n))
    rng = numpy.random.default_rng(4)
    x = numpy.array(positions.value_in_unit(unit.nanometer))
    x[:, :2] += rng.normal(0, 0.05, (n, 2))
    context = make_context(system, platform)
    context.setPositions(x)
    r = numpy.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    rho = sph.kernel("lucy2d", r, 5.0).sum(axis=1)                     # j = i included
    pair = numpy.triu(sph.kernel("lucy2d", r, 1.0), 1).sum()
    expected = pair + ((rho - 1) ** 2 / 2).sum()
    assert energy_of(context) == pytest.approx(expected, rel=1e-10)
    force = CustomDensityForce.cast(system.getForce(0))
    numpy.testing.assert_allclose(force.getDensities(context), rho, rtol=1e-10)
    context.setParameter("eps", 2.0)
    assert energy_of(context) == pytest.approx(expected + pair, rel=1e-10)


def test_paper_model_options():
    system, positions, _ = sph.paperModel(positions=sph.hexagonalPatch(2) * unit.nanometer,
                                          kernel="monaghan2d", h=4.0, epsilon=0.125, includeSelf=False)
    force = CustomDensityForce.cast(system.getForce(0))
    assert force.getDensityFunction() == "monaghan2d(r, 4)"
    assert force.getPairFunction() == "eps*monaghan2d(r, 1)"
    assert force.getGlobalParameterDefaultValue(0) == 0.125
    assert not force.getIncludeSelfDensity()
    assert force.getCutoffDistance() == 4.0 * unit.nanometer
    assert force.getNonbondedMethod() == CustomDensityForce.CutoffNonPeriodic
    assert len(positions) == 19


def test_bulk_density_is_about_one(reference):
    system, positions, _ = sph.paperModel(rings=8)
    context = make_context(system, reference)
    context.setPositions(positions)
    rho = CustomDensityForce.cast(system.getForce(0)).getDensities(context)
    assert rho[0] == pytest.approx(1.0, abs=0.01)                     # the centre particle
    assert rho.min() < 0.6                                            # the surface deficit
