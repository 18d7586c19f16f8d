"""Every method of CustomDensityForce through Python, with physics checked against numpy."""
import copy
import math
import pickle

import numpy
import pytest

import openmm
from openmm import unit

import openmmdensity
from openmmdensity import CustomDensityForce

from conftest import (energy_of, finite_difference_forces, forces_of, lucy, make_context,
                      reference_model)


def test_nonbonded_method_constants():
    assert (CustomDensityForce.NoCutoff, CustomDensityForce.CutoffNonPeriodic,
            CustomDensityForce.CutoffPeriodic) == (0, 1, 2)
    force = CustomDensityForce()
    assert force.getNonbondedMethod() == CustomDensityForce.NoCutoff
    assert not force.usesPeriodicBoundaryConditions()
    force.setNonbondedMethod(CustomDensityForce.CutoffNonPeriodic)
    assert force.getNonbondedMethod() == CustomDensityForce.CutoffNonPeriodic
    assert not force.usesPeriodicBoundaryConditions()
    force.setNonbondedMethod(CustomDensityForce.CutoffPeriodic)
    assert force.getNonbondedMethod() == CustomDensityForce.CutoffPeriodic
    assert force.usesPeriodicBoundaryConditions()


def test_function_settings_and_lookup():
    force = CustomDensityForce()
    assert force.getEmbeddingFunction() == ""
    force.setEmbeddingFunction("rho^2")
    force.setEmbeddingFunction("-sqrt(rho)", 1)
    assert force.getEmbeddingFunction() == "rho^2"
    assert force.getEmbeddingFunction(0) == "rho^2"            # falls back to the general one
    assert force.getEmbeddingFunction(1) == "-sqrt(rho)"
    assert sorted(force.getEmbeddingFunctionSettings()) == [(-1, "rho^2"), (1, "-sqrt(rho)")]

    force.setDensityFunction("exp(-r)")
    force.setDensityFunction("2*exp(-r)", 0, 1)
    assert force.getDensityFunction() == "exp(-r)"
    assert force.getDensityFunction(0, 1) == "2*exp(-r)"
    assert force.getDensityFunction(1, 0) == "exp(-r)"         # not symmetric
    assert sorted(force.getDensityFunctionSettings()) == [((-1, -1), "exp(-r)"), ((0, 1), "2*exp(-r)")]

    assert force.getPairFunction(0, 0) == ""
    force.setPairFunction("1/r^12", 1, 0)
    assert force.getPairFunction(0, 1) == "1/r^12"              # symmetric
    assert force.getPairFunction(1, 0) == "1/r^12"
    settings = force.getPairFunctionSettings()
    assert settings == [((0, 1), "1/r^12")]
    for (ti, tj), _ in settings:
        assert ti <= tj


def test_global_parameters_with_and_without_units():
    force = CustomDensityForce()
    assert force.getNumGlobalParameters() == 0
    assert force.addGlobalParameter("a", 1.5) == 0
    assert force.addGlobalParameter("b", 2.0 * unit.kilojoule_per_mole) == 1
    assert force.addGlobalParameter("c", 1000.0 * unit.joule / unit.mole) == 2
    assert force.addGlobalParameter("d", 5 * unit.angstrom) == 3
    assert force.getNumGlobalParameters() == 4
    assert [force.getGlobalParameterName(i) for i in range(4)] == ["a", "b", "c", "d"]
    assert force.getGlobalParameterDefaultValue(0) == 1.5
    assert force.getGlobalParameterDefaultValue(1) == 2.0
    assert force.getGlobalParameterDefaultValue(2) == pytest.approx(1.0, rel=1e-14)
    assert force.getGlobalParameterDefaultValue(3) == pytest.approx(0.5, rel=1e-14)
    force.setGlobalParameterDefaultValue(0, 3 * unit.kilocalorie_per_mole)
    assert force.getGlobalParameterDefaultValue(0) == pytest.approx(3 * 4.184, rel=1e-14)
    force.setGlobalParameterName(3, "width")
    assert force.getGlobalParameterName(3) == "width"


def _two_type_cluster(method=CustomDensityForce.CutoffNonPeriodic, box=None, seed=7):
    """A 3D cluster of two species with different functions, and the numpy description."""
    rng = numpy.random.default_rng(seed)
    n = 14
    types = [i % 2 for i in range(n)]
    weights = [1.0 + 0.25 * (i % 3) for i in range(n)]
    if box is None:
        x = rng.uniform(0, 2.2, (n, 3))
    else:
        x = rng.uniform(0, box, (n, 3))
    force = CustomDensityForce()
    force.setEmbeddingFunction("A*(rho-1)^2")
    force.setEmbeddingFunction("-m*sqrt(rho)", 1)
    force.setDensityFunction("lucy3d(r, 1.8)")
    force.setDensityFunction("wendland3d(r, 1.8)*1.5", 0, 1)
    force.setPairFunction("eps*(1.8-r)^3")
    force.setPairFunction("0.5*(1.8-r)^2", 1, 1)
    force.addGlobalParameter("A", 0.7)
    force.addGlobalParameter("eps", 0.3)
    force.setNonbondedMethod(method)
    force.setCutoffDistance(1.8)
    for t, m in zip(types, weights):
        force.addParticle(t, m)
    system = openmm.System()
    for _ in range(n):
        system.addParticle(1.0)
    if box is not None:
        system.setDefaultPeriodicBoxVectors(openmm.Vec3(box, 0, 0), openmm.Vec3(0, box, 0), openmm.Vec3(0, 0, box))
    system.addForce(force)

    def wendland3d(r, h):
        q = min(r / h, 1.0)
        return 21 / (2 * math.pi * h**3) * (1 - q) ** 4 * (1 + 4 * q)

    def describe(A=0.7, eps=0.3):
        embedding = {0: lambda rho, m: A * (rho - 1) ** 2, 1: lambda rho, m: -m * math.sqrt(rho)}
        density = {(0, 0): lambda r: lucy(r, 1.8, 3), (1, 0): lambda r: lucy(r, 1.8, 3),
                   (1, 1): lambda r: lucy(r, 1.8, 3), (0, 1): lambda r: 1.5 * wendland3d(r, 1.8)}
        pair = {(0, 0): lambda r: eps * (1.8 - r) ** 3, (0, 1): lambda r: eps * (1.8 - r) ** 3,
                (1, 1): lambda r: 0.5 * (1.8 - r) ** 2}
        return embedding, density, pair
    return system, force, x, types, weights, describe


def test_energy_densities_and_forces_match_numpy(platform):
    system, force, x, types, weights, describe = _two_type_cluster()
    context = make_context(system, platform)
    context.setPositions(x)
    embedding, density, pair = describe()
    energy, rho, _ = reference_model(x, types, weights, embedding, density, pair, cutoff=1.8)
    assert energy_of(context) == pytest.approx(energy, rel=1e-9)
    densities = force.getDensities(context)
    assert isinstance(densities, numpy.ndarray) and densities.shape == (len(x),)
    numpy.testing.assert_allclose(densities, rho, rtol=1e-9)
    reference_context = make_context(system, openmm.Platform.getPlatformByName("Reference"))
    reference_context.setPositions(x)
    numpy.testing.assert_allclose(forces_of(context), finite_difference_forces(reference_context, x),
                                  atol=1e-5)


def test_particle_energies(platform):
    system, force, x, types, weights, describe = _two_type_cluster()
    context = make_context(system, platform)
    context.setPositions(x)
    _, _, per_particle = reference_model(x, types, weights, *describe(), cutoff=1.8)
    energies = force.getParticleEnergies(context)
    assert isinstance(energies, numpy.ndarray) and energies.shape == (len(x),)
    numpy.testing.assert_allclose(energies, per_particle, rtol=1e-9, atol=1e-12)
    assert energies.sum() == pytest.approx(energy_of(context), rel=1e-9)


def test_without_self_density(reference):
    system, force, x, types, weights, describe = _two_type_cluster()
    force.setIncludeSelfDensity(False)
    assert not force.getIncludeSelfDensity()
    context = make_context(system, reference)
    context.setPositions(x)
    embedding, density, pair = describe()
    _, rho, _ = reference_model(x, types, weights, embedding, density, pair, cutoff=1.8, include_self=False)
    numpy.testing.assert_allclose(force.getDensities(context), rho, rtol=1e-9)
    force.setIncludeSelfDensity(True)
    assert force.getIncludeSelfDensity()


def test_periodic_minimum_image(platform):
    box = 4.0
    system, force, x, types, weights, describe = _two_type_cluster(CustomDensityForce.CutoffPeriodic, box=box)
    context = make_context(system, platform)
    context.setPositions(x)
    embedding, density, pair = describe()
    energy, rho, _ = reference_model(x, types, weights, embedding, density, pair, cutoff=1.8, box=[box] * 3)
    assert energy_of(context) == pytest.approx(energy, rel=1e-9)
    numpy.testing.assert_allclose(force.getDensities(context), rho, rtol=1e-9)


def test_cutoff_distance_with_units():
    force = CustomDensityForce()
    force.setCutoffDistance(1.25)
    assert force.getCutoffDistance() == 1.25 * unit.nanometer     # a Quantity, as OpenMM's getters
    force.setCutoffDistance(1.2 * unit.nanometer)
    assert force.getCutoffDistance() == 1.2 * unit.nanometer
    force.setCutoffDistance(9 * unit.angstrom)
    assert force.getCutoffDistance().value_in_unit(unit.nanometer) == pytest.approx(0.9, rel=1e-14)


def test_global_parameters_in_a_context_and_energy_derivative(platform):
    system, force, x, types, weights, describe = _two_type_cluster()
    force.addEnergyParameterDerivative("eps")
    force.addEnergyParameterDerivative("A")
    assert force.getNumEnergyParameterDerivatives() == 2
    assert [force.getEnergyParameterDerivativeName(i) for i in range(2)] == ["eps", "A"]
    context = make_context(system, platform)
    context.setPositions(x)
    context.setParameter("eps", 0.9)
    context.setParameter("A", 0.2)
    embedding, density, pair = describe(A=0.2, eps=0.9)
    energy, _, _ = reference_model(x, types, weights, embedding, density, pair, cutoff=1.8)
    assert energy_of(context) == pytest.approx(energy, rel=1e-9)
    state = context.getState(getParameterDerivatives=True)
    derivatives = state.getEnergyParameterDerivatives()
    for name, value in (("eps", 0.9), ("A", 0.2)):
        h = 1e-5
        values = {"eps": 0.9, "A": 0.2}
        values[name] = value + h
        ep = reference_model(x, types, weights, *describe(**values), cutoff=1.8)[0]
        values[name] = value - h
        em = reference_model(x, types, weights, *describe(**values), cutoff=1.8)[0]
        assert derivatives[name] == pytest.approx((ep - em) / (2 * h), rel=1e-6)


def test_tabulated_function_ownership_and_use(platform):
    # A linear table is reproduced exactly by the natural spline: f(r) = 3 - r on [0, 3].
    grid = numpy.linspace(0, 3, 31)
    table = openmm.Continuous1DFunction(list(3 - grid), 0.0, 3.0)
    force = CustomDensityForce()
    force.setEmbeddingFunction("rho^2")
    force.setDensityFunction("g(r)")
    assert table.thisown
    assert force.addTabulatedFunction("g", table) == 0
    assert not table.thisown                       # the force owns it now
    assert force.getNumTabulatedFunctions() == 1
    assert force.getTabulatedFunctionName(0) == "g"
    back = force.getTabulatedFunction(0)
    assert isinstance(back, openmm.Continuous1DFunction)
    values, low, high = back.getFunctionParameters()
    assert (low, high) == (0.0, 3.0)
    numpy.testing.assert_allclose(values, 3 - grid, atol=1e-15)
    with pytest.raises(ValueError, match="own"):
        CustomDensityForce().addTabulatedFunction("g", table)     # already owned
    force.setNonbondedMethod(CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(3.0)
    x = numpy.array([[0, 0, 0], [1.0, 0, 0], [0, 2.0, 0]])
    system = openmm.System()
    for _ in range(3):
        system.addParticle(1.0)
        force.addParticle()
    system.addForce(force)
    context = make_context(system, platform)
    context.setPositions(x)
    g = lambda r: 3 - r
    energy, rho, _ = reference_model(x, [0, 0, 0], [1, 1, 1], {0: lambda rho, m: rho**2},
                                     {(0, 0): g}, {}, cutoff=3.0)
    numpy.testing.assert_allclose(force.getDensities(context), rho, rtol=1e-12)
    assert energy_of(context) == pytest.approx(energy, rel=1e-12)


def test_particles():
    force = CustomDensityForce()
    assert force.getNumParticles() == 0
    assert force.addParticle() == 0
    assert force.addParticle(2) == 1
    assert force.addParticle(1, 2.5) == 2
    assert force.addParticle(type=3, m=4 * unit.dalton) == 3
    assert force.getNumParticles() == 4
    assert force.getParticleParameters(0) == (0, 1.0)
    assert force.getParticleParameters(1) == (2, 1.0)
    assert force.getParticleParameters(2) == (1, 2.5)
    assert force.getParticleParameters(3) == (3, 4.0)
    type_, m = force.getParticleParameters(2)
    assert isinstance(type_, int) and isinstance(m, float)
    force.setParticleParameters(1, 5, 0.5)
    assert force.getParticleParameters(1) == (5, 0.5)


def test_update_parameters_in_context(platform):
    system, force, x, types, weights, describe = _two_type_cluster()
    context = make_context(system, platform)
    context.setPositions(x)
    before = energy_of(context)
    types = list(types)
    weights = list(weights)
    types[0], weights[0] = 1, 2.0
    types[3], weights[3] = 0, 0.5
    force.setParticleParameters(0, 1, 2.0)
    force.setParticleParameters(3, 0, 0.5)
    assert energy_of(context) == before          # not copied yet
    force.updateParametersInContext(context)
    energy, rho, _ = reference_model(x, types, weights, *describe(), cutoff=1.8)
    assert energy_of(context) == pytest.approx(energy, rel=1e-9)
    numpy.testing.assert_allclose(force.getDensities(context), rho, rtol=1e-9)


def test_particle_virials_sum_to_r_cross_f(platform):
    system, force, x, types, weights, describe = _two_type_cluster()
    context = make_context(system, platform)
    context.setPositions(x)
    virials = force.getParticleVirials(context)
    assert isinstance(virials, numpy.ndarray) and virials.shape == (len(x), 6)
    f = forces_of(context)
    expected = [(x[:, a] * f[:, b]).sum() for a, b in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]
    numpy.testing.assert_allclose(virials.sum(axis=0), expected, rtol=1e-8, atol=1e-10)
    assert abs(virials.sum(axis=0)).max() > 1e-3        # not trivially zero


def test_periodic_virial_trace_is_minus_the_volume_derivative(reference):
    box = 4.0
    system, force, x, types, weights, describe = _two_type_cluster(CustomDensityForce.CutoffPeriodic, box=box)
    context = make_context(system, reference)
    context.setPositions(x)
    trace = force.getParticleVirials(context)[:, :3].sum()
    # Scale positions and box by (1 + d): dE/dd = -trace(W).
    energies = []
    for d in (1e-5, -1e-5):
        s = 1 + d
        context.setPeriodicBoxVectors(openmm.Vec3(box * s, 0, 0), openmm.Vec3(0, box * s, 0), openmm.Vec3(0, 0, box * s))
        context.setPositions(x * s)
        energies.append(energy_of(context))
    assert -(energies[0] - energies[1]) / 2e-5 == pytest.approx(trace, rel=1e-6)


def _system_with_forces():
    """A one-particle System holding an openmm.NonbondedForce (force 0) and a
    CustomDensityForce (force 1, F = rho), and that CustomDensityForce."""
    system = openmm.System()
    system.addParticle(1.0)
    system.addForce(openmm.NonbondedForce())
    force = CustomDensityForce()
    force.addParticle(0, 1.0)
    force.setEmbeddingFunction("rho")
    system.addForce(force)
    return system, force


def test_cast_and_isinstance():
    system, force = _system_with_forces()
    plain = system.getForce(1)
    assert not isinstance(plain, CustomDensityForce)     # what openmm returns
    assert CustomDensityForce.isinstance(plain)
    assert not CustomDensityForce.isinstance(system.getForce(0))
    assert not CustomDensityForce.isinstance("not a force")
    cast = CustomDensityForce.cast(plain)
    assert isinstance(cast, CustomDensityForce)
    assert cast.getEmbeddingFunction() == "rho"
    cast.setEmbeddingFunction("2*rho")                   # the same C++ object
    assert force.getEmbeddingFunction() == "2*rho"
    assert CustomDensityForce.cast(force) is force
    found = openmmdensity.findCustomDensityForces(system)
    assert len(found) == 1 and found[0].getEmbeddingFunction() == "2*rho"
    with pytest.raises(TypeError, match="NonbondedForce"):
        CustomDensityForce.cast(system.getForce(0))
    with pytest.raises(TypeError):
        CustomDensityForce.cast(42)


def test_old_cast_functions_are_deprecated():
    # CustomDensityForce.cast / .isinstance are the one way; the old names still work but warn.
    system, _ = _system_with_forces()
    with pytest.warns(DeprecationWarning, match=r"CustomDensityForce\.cast\(force\)"):
        assert openmmdensity.asCustomDensityForce(system.getForce(1)).getNumParticles() == 1
    with pytest.warns(DeprecationWarning, match=r"CustomDensityForce\.isinstance\(force\)"):
        assert openmmdensity.isCustomDensityForce(system.getForce(1))
    assert "asCustomDensityForce" not in openmmdensity.__all__


def test_openmm_forces_come_back_from_get_force_untouched():
    # The keep-alive that makes cast(deserialize(xml).getForce(0)) safe applies to our force
    # only: OpenMM's own forces come back from System.getForce exactly as OpenMM returns them.
    system, _ = _system_with_forces()
    assert not hasattr(system.getForce(0), "_openmmdensity_owner")
    assert system.getForce(1)._openmmdensity_owner is system


def test_copy_deepcopy_and_pickle_are_independent():
    force = CustomDensityForce()
    force.setEmbeddingFunction("rho^2")
    force.setDensityFunction("exp(-r)")
    force.addGlobalParameter("k", 2.0)
    force.addParticle(1, 3.0)
    for duplicate in (copy.copy(force), copy.deepcopy(force), pickle.loads(pickle.dumps(force))):
        assert isinstance(duplicate, CustomDensityForce)
        assert duplicate.thisown
        assert duplicate.getEmbeddingFunction() == "rho^2"
        assert duplicate.getParticleParameters(0) == (1, 3.0)
        assert duplicate.getGlobalParameterDefaultValue(0) == 2.0
        duplicate.setEmbeddingFunction("rho")
        assert force.getEmbeddingFunction() == "rho^2"


def test_repr():
    force = CustomDensityForce()
    force.addParticle()
    force.setNonbondedMethod(CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(2.0)
    assert repr(force) == "<openmmdensity.CustomDensityForce: 1 particles, CutoffNonPeriodic, cutoff 2 nm>"
