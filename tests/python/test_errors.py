"""Bad input gives a clear Python exception (never a crash): C++ errors arrive as
openmm.OpenMMException with the C++ message; argument errors as TypeError / ValueError."""
import pytest

import openmm
from openmm import unit

from openmmdensity import CustomDensityForce, integrators, reporters, sph

from conftest import make_context


def _system(n, force):
    system = openmm.System()
    for _ in range(n):
        system.addParticle(1.0)
    system.addForce(force)
    return system


def _simple_force(n):
    force = CustomDensityForce()
    force.setEmbeddingFunction("(rho-1)^2")
    force.setDensityFunction("exp(-r)")
    for _ in range(n):
        force.addParticle()
    return force


def test_openmm_exception_is_openmms_class():
    with pytest.raises(openmm.OpenMMException) as info:
        CustomDensityForce().getParticleParameters(0)
    assert isinstance(info.value, Exception)
    assert "out of range" in str(info.value)


def test_unknown_variable_in_an_expression(reference):
    force = _simple_force(2)
    force.setEmbeddingFunction("(rho-1)^2 + bogus*rho")
    system = _system(2, force)
    with pytest.raises(openmm.OpenMMException, match="bogus"):
        make_context(system, reference)


def test_unparsable_expression(reference):
    force = _simple_force(2)
    force.setDensityFunction("exp(-r")
    system = _system(2, force)
    with pytest.raises(openmm.OpenMMException) as info:
        make_context(system, reference)
    assert "exp(-r" in str(info.value)


def test_cutoff_given_in_energy_units():
    force = CustomDensityForce()
    with pytest.raises(TypeError, match="length"):
        force.setCutoffDistance(1.0 * unit.kilojoule_per_mole)
    with pytest.raises(TypeError):
        force.setCutoffDistance("far")
    with pytest.raises(openmm.OpenMMException, match="positive"):
        force.setCutoffDistance(-1.0 * unit.nanometer)
    assert force.getCutoffDistance() == 1.0 * unit.nanometer   # unchanged by the failures


def test_wrong_particle_count(reference):
    force = _simple_force(2)
    system = _system(3, force)
    with pytest.raises(openmm.OpenMMException, match="2 particles but the System has 3"):
        make_context(system, reference)


def test_bad_particle_parameters():
    force = CustomDensityForce()
    with pytest.raises(openmm.OpenMMException, match=">= 0"):
        force.addParticle(-2)
    assert force.getNumParticles() == 0
    with pytest.raises(TypeError, match="integer"):
        force.addParticle(1.5)
    with pytest.raises(TypeError):
        force.addParticle(0, "heavy")
    force.addParticle()
    with pytest.raises(openmm.OpenMMException, match="out of range"):
        force.setParticleParameters(4, 0, 1.0)


def test_bad_nonbonded_method():
    force = CustomDensityForce()
    with pytest.raises(ValueError, match="unknown nonbonded method"):
        force.setNonbondedMethod(7)
    with pytest.raises(TypeError):
        force.setNonbondedMethod("periodic")
    assert force.getNonbondedMethod() == CustomDensityForce.NoCutoff


def test_duplicate_names():
    force = CustomDensityForce()
    force.addGlobalParameter("k", 1.0)
    with pytest.raises(openmm.OpenMMException, match="already defined"):
        force.addGlobalParameter("k", 2.0)
    force.addTabulatedFunction("g", openmm.Discrete1DFunction([1.0, 2.0]))
    with pytest.raises(openmm.OpenMMException, match="already defined"):
        force.addTabulatedFunction("g", openmm.Discrete1DFunction([1.0, 2.0]))
    with pytest.raises(TypeError, match="TabulatedFunction"):
        force.addTabulatedFunction("h", [1.0, 2.0])


def test_missing_density_function(reference):
    force = CustomDensityForce()
    force.setEmbeddingFunction("rho")
    force.addParticle()
    force.addParticle()
    system = _system(2, force)
    with pytest.raises(openmm.OpenMMException, match="density function"):
        make_context(system, reference)


def test_cutoff_larger_than_half_the_box(reference):
    force = _simple_force(2)
    force.setNonbondedMethod(CustomDensityForce.CutoffPeriodic)
    force.setCutoffDistance(3.0)
    system = _system(2, force)
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(4, 0, 0), openmm.Vec3(0, 4, 0), openmm.Vec3(0, 0, 4))
    with pytest.raises(openmm.OpenMMException, match="half"):
        make_context(system, reference)


def test_getdensities_with_a_context_without_the_force(reference):
    force = _simple_force(2)
    other = _system(2, _simple_force(2))
    context = make_context(other, reference)
    with pytest.raises(openmm.OpenMMException):
        force.getDensities(context)
    with pytest.raises(TypeError):
        force.getDensities("not a context")


def test_cast_errors():
    with pytest.raises(TypeError, match="not a CustomDensityForce"):
        CustomDensityForce.cast(openmm.HarmonicBondForce())
    with pytest.raises(TypeError, match="not an openmm.Force"):
        CustomDensityForce.cast(None)


def test_helper_argument_errors():
    with pytest.raises(ValueError, match="dimensions"):
        integrators.RK4Integrator(0.01, dimensions=4)
    with pytest.raises(ValueError, match="gamma"):
        integrators.DampedVerletIntegrator(0.01, -1.0)
    with pytest.raises(TypeError):
        integrators.DampedVerletIntegrator(0.01, 1.0 * unit.nanometer)
    with pytest.raises(ValueError, match="temperature"):
        integrators.IsokineticIntegrator(0.01, 0.0)
    with pytest.raises(TypeError):
        integrators.IsokineticIntegrator(0.01 * unit.nanometer, 1.0)
    with pytest.raises(ValueError, match="reportInterval"):
        reporters.InertiaReporter("unused.csv", 0)
    with pytest.raises(ValueError, match="not a hexagonal patch size"):
        sph.hexagonalPatchRings(20)
    with pytest.raises(ValueError, match="unknown kernel"):
        sph.paperModel(rings=1, kernel="gauss2d")
    with pytest.raises(ValueError, match="exactly one"):
        sph.paperModel()
