"""openmm.app.Simulation with the force: OpenMM's reporters and ours."""
import csv
import io
import os

import numpy
import pytest

from openmm import app, unit

from openmmdensity import CustomDensityForce, integrators, reporters, sph


def _simulation(platform, rings=2):
    system, positions, topology = sph.paperModel(rings=rings)
    integrator = integrators.IsokineticIntegrator(0.05, 0.01, dimensions=2)
    simulation = app.Simulation(topology, system, integrator, platform)
    simulation.context.setPositions(positions)
    rng = numpy.random.default_rng(5)
    v = numpy.zeros((system.getNumParticles(), 3))
    v[:, :2] = rng.normal(0, 0.1, (len(v), 2))
    simulation.context.setVelocities(v)
    return simulation


def test_simulation_with_openmm_reporters(platform, tmp_path):
    simulation = _simulation(platform)
    n = simulation.system.getNumParticles()
    data = io.StringIO()
    simulation.reporters.append(app.StateDataReporter(data, 10, step=True, time=True, potentialEnergy=True,
                                                      kineticEnergy=True, totalEnergy=True))
    simulation.reporters.append(app.DCDReporter(str(tmp_path / "run.dcd"), 10))
    simulation.reporters.append(app.PDBReporter(str(tmp_path / "run.pdb"), 25))
    simulation.step(50)
    final = simulation.context.getState(getPositions=True, getEnergy=True)

    rows = list(csv.reader(io.StringIO(data.getvalue())))
    assert len(rows) == 6                                   # header + steps 10..50
    assert [int(r[0]) for r in rows[1:]] == [10, 20, 30, 40, 50]
    last = [float(c) for c in rows[-1]]
    assert last[2] == pytest.approx(final.getPotentialEnergy()._value, rel=1e-5)
    assert last[3] == pytest.approx(n * 0.01, rel=1e-5)     # isokinetic KE

    for reporter in simulation.reporters:
        if hasattr(reporter, "_out"):
            reporter._out.flush()
    with open(tmp_path / "run.dcd", "rb") as dcd:
        header = dcd.read(8)
    assert header[4:8] == b"CORD"
    # header + 5 frames of 3 coordinate blocks (4N bytes + two 4-byte markers each)
    size = os.path.getsize(tmp_path / "run.dcd")
    frame = 3 * (4 * n + 8)
    assert (size - 5 * frame) > 0 and (size - 5 * frame) < 400

    del simulation.reporters[:]                              # closes the PDB file
    pdb = app.PDBFile(str(tmp_path / "run.pdb"))
    assert pdb.getNumFrames() == 2
    assert pdb.topology.getNumAtoms() == n
    numpy.testing.assert_allclose(pdb.getPositions(asNumpy=True, frame=1).value_in_unit(unit.nanometer),
                                  final.getPositions(asNumpy=True).value_in_unit(unit.nanometer), atol=2e-4)


def test_density_and_inertia_reporters(platform, tmp_path):
    simulation = _simulation(platform)
    density = reporters.DensityReporter(str(tmp_path / "rho.txt"), 20)
    inertia = reporters.InertiaReporter(str(tmp_path / "inertia.csv"), 10)
    simulation.reporters.extend([density, inertia])
    simulation.step(60)
    density.close()
    inertia.close()
    force = CustomDensityForce.cast(simulation.system.getForce(0))
    state = simulation.context.getState(getPositions=True)

    table = numpy.loadtxt(tmp_path / "rho.txt")
    assert table.shape == (3, 2 + simulation.system.getNumParticles())
    numpy.testing.assert_array_equal(table[:, 0], [20, 40, 60])
    numpy.testing.assert_allclose(table[:, 1], [1.0, 2.0, 3.0], rtol=1e-9)
    numpy.testing.assert_allclose(table[-1, 2:], force.getDensities(simulation.context), rtol=1e-11)

    with open(tmp_path / "inertia.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["step"]) for r in rows] == [10, 20, 30, 40, 50, 60]
    x = state.getPositions(asNumpy=True).value_in_unit(unit.nanometer)
    d = x - x.mean(axis=0)                                 # equal masses
    assert float(rows[-1]["x2"]) == pytest.approx((d[:, 0] ** 2).mean(), rel=1e-10)
    assert float(rows[-1]["y2"]) == pytest.approx((d[:, 1] ** 2).mean(), rel=1e-10)
    assert float(rows[-1]["xy"]) == pytest.approx((d[:, 0] * d[:, 1]).mean(), rel=1e-8, abs=1e-14)


def test_density_reporter_chooses_its_force(reference, tmp_path):
    system, positions, topology = sph.paperModel(rings=1)
    second = sph.createDensityForce(h=2.0, epsilon=0.0, numParticles=system.getNumParticles())
    second.setForceGroup(1)
    system.addForce(second)
    simulation = app.Simulation(topology, system, integrators.RK4Integrator(0.01, 2), reference)
    simulation.context.setPositions(positions)
    by_index = io.StringIO()
    by_object = io.StringIO()
    simulation.reporters.append(reporters.DensityReporter(by_index, 5, force=1))
    simulation.reporters.append(reporters.DensityReporter(by_object, 5, force=CustomDensityForce.cast(system.getForce(0))))
    simulation.step(5)
    rho_second = numpy.loadtxt(io.StringIO(by_index.getvalue()))[2:]
    rho_first = numpy.loadtxt(io.StringIO(by_object.getvalue()))[2:]
    # densities at the positions after the 5 steps, computed here in numpy
    state = simulation.context.getState(getPositions=True)
    x = state.getPositions(asNumpy=True).value_in_unit(unit.nanometer)
    r = numpy.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    numpy.testing.assert_allclose(rho_second, sph.kernel("lucy2d", r, 2.0).sum(axis=1), rtol=1e-10)
    numpy.testing.assert_allclose(rho_first, sph.kernel("lucy2d", r, 5.0).sum(axis=1), rtol=1e-10)


def test_inertia_moments_of_a_hexagonal_patch_are_isotropic():
    x2, y2, xy = reporters.inertiaMoments(sph.hexagonalPatch(6))
    assert x2 == pytest.approx(y2, rel=1e-12)
    assert abs(xy) < 1e-12 * x2
    # a patch stretched by 1.1 along x
    stretched = sph.hexagonalPatch(6) * numpy.array([1.1, 1.0, 1.0])
    x2s, y2s, _ = reporters.inertiaMoments(stretched)
    assert x2s / y2s == pytest.approx(1.21, rel=1e-12)
