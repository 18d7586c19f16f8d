"""XmlSerializer round trips from Python, and loading a serialized System in a fresh process."""
import subprocess
import sys

import numpy
import pytest

import openmm
from openmm import unit

from openmmdensity import CustomDensityForce, sph

from conftest import energy_of, forces_of, make_context


def _system():
    system, positions, _ = sph.paperModel(rings=2)
    force = CustomDensityForce.cast(system.getForce(0))
    force.setEmbeddingFunction("(rho-1)^2/2 + k*g(rho)", 1)
    force.setDensityFunction("monaghan2d(r, 4)", 0, 1)
    force.addGlobalParameter("k", 0.25)
    force.addEnergyParameterDerivative("k")
    force.addTabulatedFunction("g", openmm.Continuous1DFunction([0.0, 0.5, 2.0, 4.5], 0.0, 3.0))
    for i in range(0, system.getNumParticles(), 3):
        force.setParticleParameters(i, 1, 1.5)
    return system, positions.value_in_unit(unit.nanometer)


def _same_settings(a, b):
    assert a.getEmbeddingFunctionSettings() == b.getEmbeddingFunctionSettings()
    assert a.getDensityFunctionSettings() == b.getDensityFunctionSettings()
    assert a.getPairFunctionSettings() == b.getPairFunctionSettings()
    assert a.getNonbondedMethod() == b.getNonbondedMethod()
    assert a.getCutoffDistance() == b.getCutoffDistance()
    assert a.getIncludeSelfDensity() == b.getIncludeSelfDensity()
    assert [a.getGlobalParameterName(i) for i in range(a.getNumGlobalParameters())] == \
           [b.getGlobalParameterName(i) for i in range(b.getNumGlobalParameters())]
    assert [a.getGlobalParameterDefaultValue(i) for i in range(a.getNumGlobalParameters())] == \
           [b.getGlobalParameterDefaultValue(i) for i in range(b.getNumGlobalParameters())]
    assert a.getNumEnergyParameterDerivatives() == b.getNumEnergyParameterDerivatives()
    assert a.getNumTabulatedFunctions() == b.getNumTabulatedFunctions()
    assert [a.getParticleParameters(i) for i in range(a.getNumParticles())] == \
           [b.getParticleParameters(i) for i in range(b.getNumParticles())]


def test_system_round_trip(platform):
    system, x = _system()
    xml = openmm.XmlSerializer.serialize(system)
    assert 'type="CustomDensityForce"' in xml
    copy = openmm.XmlSerializer.deserialize(xml)
    assert isinstance(copy, openmm.System)
    restored = CustomDensityForce.cast(copy.getForce(0))
    _same_settings(CustomDensityForce.cast(system.getForce(0)), restored)
    assert isinstance(restored.getTabulatedFunction(0), openmm.Continuous1DFunction)
    a = make_context(system, platform)
    b = make_context(copy, platform)
    a.setPositions(x)
    b.setPositions(x)
    assert energy_of(b) == energy_of(a)
    numpy.testing.assert_array_equal(forces_of(b), forces_of(a))
    numpy.testing.assert_array_equal(restored.getDensities(b), CustomDensityForce.cast(system.getForce(0)).getDensities(a))
    assert openmm.XmlSerializer.serialize(copy) == xml


def _periodic_table_system(periodic):
    import math
    force = CustomDensityForce()
    values = [math.sin(2 * math.pi * i / 20) for i in range(21)]
    force.addTabulatedFunction("wave", openmm.Continuous1DFunction(values, 0.0, 1.0, periodic))
    force.setEmbeddingFunction("rho^2")
    force.setDensityFunction("1 + 0.5*wave(0.7*r)")
    force.setPairFunction("wave(1.3*r)")
    system = openmm.System()
    for _ in range(3):
        system.addParticle(1.0)
        force.addParticle(0, 1.0)
    system.addForce(force)
    return system


def test_periodic_table_round_trip(platform):
    """A periodic Continuous1DFunction keeps its flag through XML (OpenMM 7.7's Copy() drops
    it, which DensityModel works around); the flag changes the energy, so a lost flag shows."""
    x = [openmm.Vec3(0, 0, 0), openmm.Vec3(0.9, 0, 0), openmm.Vec3(0.3, 0.8, 0)]
    system = _periodic_table_system(True)
    copy = openmm.XmlSerializer.deserialize(openmm.XmlSerializer.serialize(system))
    assert CustomDensityForce.cast(copy.getForce(0)).getTabulatedFunction(0).getPeriodic()
    energies = []
    for s in (system, copy, _periodic_table_system(False)):
        context = make_context(s, platform)
        context.setPositions(x)
        energies.append(energy_of(context))
    assert energies[1] == pytest.approx(energies[0], rel=1e-12)
    assert abs(energies[2] - energies[0]) > 1e-3 * abs(energies[0])   # periodicity matters here


def test_force_round_trip():
    system, _ = _system()
    force = CustomDensityForce.cast(system.getForce(0))
    xml = openmm.XmlSerializer.serialize(force)
    plain = openmm.XmlSerializer.deserialize(xml)
    restored = CustomDensityForce.cast(plain)
    assert restored.thisown and not plain.thisown          # ownership moved to the cast
    _same_settings(force, restored)
    other = openmm.System()
    for _ in range(force.getNumParticles()):
        other.addParticle(1.0)
    other.addForce(restored)                                # accepted: it owns its object


def test_fresh_process_loads_and_runs_a_serialized_system(tmp_path):
    system, x = _system()
    context = make_context(system, openmm.Platform.getPlatformByName("Reference"))
    context.setPositions(x)
    expected = energy_of(context)
    (tmp_path / "system.xml").write_text(openmm.XmlSerializer.serialize(system))
    numpy.savetxt(tmp_path / "x.txt", x)
    script = """
import numpy, openmm, openmmdensity
from openmm import unit
system = openmm.XmlSerializer.deserialize(open('system.xml').read())
integrator = openmmdensity.integrators.IsokineticIntegrator(0.05, 0.01, dimensions=2)
context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName('Reference'))
context.setPositions(numpy.loadtxt('x.txt'))
print(repr(context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole)))
context.setVelocitiesToTemperature(1.0)
integrator.step(20)
state = context.getState(getEnergy=True)
print(repr(state.getKineticEnergy().value_in_unit(unit.kilojoule_per_mole)))
"""
    out = subprocess.run([sys.executable, "-c", script], cwd=str(tmp_path), capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    energy, kinetic = [float(v) for v in out.stdout.split()]
    assert energy == expected
    assert kinetic == pytest.approx(0.01 * system.getNumParticles(), rel=1e-12)
