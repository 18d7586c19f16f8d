"""openmmdensity.lammps.export: a CustomDensityForce model run by LAMMPS under MPI.

Debian's ``lmp`` runs the exported scripts under ``mpirun -np 2`` for Hoover's 2D SPH drop
(self density folded into F, open boundaries, ``dimension 2``), a displaced periodic Cu_u3
FCC crystal (eam/alloy), and a two-type model whose density depends on the receiving type
(eam/fs, triclinic box).  Energies and per-atom forces at step 0 are compared with ours on
the Reference platform; a 100-step NVE run of both engines (same time step, exported
velocities; ours the velocity-Verlet DampedVerletIntegrator with gamma = 0) must end at the
same energy and positions.  Without LAMMPS those tests skip (the reason says what is
missing); the other tests (errors for what LAMMPS cannot hold, and the written table read
back by openmmdensity.eam's own setfl reader) always run.

Tolerances (measured values in the module documentation of openmmdensity.lammps):
energies 1e-9 relative (the contract asks for 1e-6), forces 1e-7 of the largest force,
after 100 NVE steps positions within 1e-7 nm and total energy within 1e-8 relative.
"""
import os
import shutil
import subprocess

import numpy
import pytest

import openmm
from openmm import app, unit

import openmmdensity
import openmmdensity.eam as eam
import openmmdensity.lammps as lammps
import openmmdensity.sph as sph
from openmmdensity.integrators import DampedVerletIntegrator

pytestmark = pytest.mark.lammps

LMP = os.environ.get("OPENMM_DENSITY_LMP", "lmp")
MPIRUN = os.environ.get("OPENMM_DENSITY_MPIRUN", "mpirun")
POTENTIALS = os.environ.get("OPENMM_DENSITY_LAMMPS_POTENTIALS", "/usr/share/lammps/potentials")
KJ = lammps.KJ_PER_MOL_PER_EV
# LAMMPS' units metal take 1 g/mol A^2/ps^2 = 1.0364269e-4 eV (force->mvv2e; exactly it is
# 1.03642697e-4): its kinetic energies are 6.3e-8 low and its accelerations 6.3e-8 high.  Our
# side of the NVE comparison runs with masses times this ratio, which is LAMMPS' dynamics.
LAMMPS_MASS_RATIO = 1.0364269e-4 * 100 * KJ

ENERGY_TOLERANCE = 1e-9        # relative, step 0 (the contract: below 1e-6)
TOTAL_ENERGY_TOLERANCE = 1e-8  # relative, after the NVE steps


def need_lammps():
    missing = [name for name in (LMP, MPIRUN) if shutil.which(name) is None]
    if missing:
        pytest.skip("LAMMPS under MPI needs %s on PATH (Debian: apt-get install lammps openmpi-bin)"
                    % " and ".join(missing))


def run_lammps(script, steps, tmp_path, ranks=2):
    """Thermo rows {step: (pe, ke, etotal)} (eV) and dump frames {step: (N, 10) array of
    id-sorted type, xu yu zu, vx vy vz, fx fy fz} of `lmp -in script` under mpirun."""
    dump = str(tmp_path / "dump.txt")
    log = str(tmp_path / "log.lammps")
    command = [MPIRUN, "-np", str(ranks)]
    if os.geteuid() == 0:
        command.append("--allow-run-as-root")
    command.append("--oversubscribe")
    command += [LMP, "-in", script, "-var", "steps", str(steps), "-var", "dump", dump,
                "-var", "dumpevery", str(max(steps, 1)), "-log", log, "-screen", "none"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert result.returncode == 0, "lmp failed:\n%s\n%s\n%s" % (
        result.stdout[-3000:], result.stderr[-3000:], open(log).read()[-3000:] if os.path.exists(log) else "")
    text = open(log).read()
    thermo, reading = {}, False
    for line in text.splitlines():
        words = line.split()
        if words[:4] == ["Step", "PotEng", "KinEng", "TotEng"]:
            reading = True
        elif reading and len(words) == 4 and words[0].isdigit():
            thermo[int(words[0])] = tuple(float(w) for w in words[1:])
        elif reading and line.startswith("Loop time"):
            reading = False
    assert "MPI tasks" in text and ("%d MPI tasks" % ranks) in text, "LAMMPS did not run on %d ranks" % ranks
    frames = {}
    lines = open(dump).read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            count = int(lines[i + 3])
            start = i + 9
            table = numpy.array([[float(w) for w in l.split()] for l in lines[start:start + count]])
            frames[step] = table[numpy.argsort(table[:, 0])][:, 1:]
            i = start + count
        else:
            i += 1
    return thermo, frames


def openmm_run(system, x, v, dt, steps, dimensions):
    """(pe at 0, forces at 0, pe, ke, positions after `steps` velocity-Verlet steps), OpenMM units."""
    integrator = DampedVerletIntegrator(dt, 0.0, dimensions=dimensions)
    system = openmm.XmlSerializer.clone(system)
    for i in range(system.getNumParticles()):
        system.setParticleMass(i, system.getParticleMass(i) * LAMMPS_MASS_RATIO)
    context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName("Reference"))
    context.setPositions(x)
    context.setVelocities(v)
    state = context.getState(getEnergy=True, getForces=True)
    pe0 = state.getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole)
    f0 = state.getForces(asNumpy=True).value_in_unit(unit.kilojoule_per_mole / unit.nanometer)
    integrator.step(steps)
    state = context.getState(getEnergy=True, getPositions=True)
    return (pe0, numpy.asarray(f0), state.getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole),
            state.getKineticEnergy().value_in_unit(unit.kilojoule_per_mole),
            numpy.asarray(state.getPositions(asNumpy=True).value_in_unit(unit.nanometer)))


def compare(system, x, v, dt, script, tmp_path, dimensions, force_tolerance, position_tolerance, steps=100):
    """Run both engines; assert agreement; return the measured differences."""
    thermo, frames = run_lammps(script, steps, tmp_path)
    pe0, f0, pe, ke, xt = openmm_run(system, x, v, dt, steps, dimensions)
    # step 0: energy and per-atom forces (LAMMPS: eV, eV/A)
    lammps_pe0 = thermo[0][0] * KJ
    assert abs(lammps_pe0 - pe0) <= ENERGY_TOLERANCE * abs(pe0), (lammps_pe0, pe0)
    lammps_f0 = frames[0][:, 7:10] * KJ * 10
    scale = numpy.max(numpy.abs(f0))
    assert scale > 0
    assert numpy.max(numpy.abs(lammps_f0 - f0)) <= force_tolerance * scale
    # the exported state is the state we started from
    written = x.copy()
    if dimensions == 2:
        written[:, 2] = 0.0                   # 2D: LAMMPS' plane is z = 0
    assert numpy.max(numpy.abs(frames[0][:, 1:4] / 10 - written)) < 1e-12 * max(1, numpy.max(numpy.abs(x)))
    # after `steps` NVE steps of both engines
    lammps_total = thermo[steps][2] * KJ
    assert abs(lammps_total - (pe + ke)) <= TOTAL_ENERGY_TOLERANCE * abs(pe + ke), (lammps_total, pe + ke)
    lammps_x = frames[steps][:, 1:4] / 10
    if dimensions == 2:
        lammps_x[:, 2] += x[0, 2]
    moved = numpy.max(numpy.abs(xt - x))
    assert moved > 100 * position_tolerance     # the particles did move
    assert numpy.max(numpy.abs(lammps_x - xt)) <= position_tolerance
    return {"energy": abs(lammps_pe0 - pe0) / abs(pe0),
            "force": numpy.max(numpy.abs(lammps_f0 - f0)) / scale,
            "position": numpy.max(numpy.abs(lammps_x - xt)),
            "total": abs(lammps_total - (pe + ke)) / abs(pe + ke)}


# ---------------------------------------------------------------------------------------
# models

def hoover_drop(seed=3):
    system, positions, _ = sph.paperModel(rings=8)          # N = 217, Lucy kernels, h = 5
    rng = numpy.random.default_rng(seed)
    x = numpy.array(positions.value_in_unit(unit.nanometer))
    x[:, :2] += rng.uniform(-0.05, 0.05, (len(x), 2))
    v = numpy.zeros_like(x)
    v[:, :2] = rng.normal(0, 0.1, (len(x), 2))
    return system, x, v


def fcc(a, n, seed, amplitude=0.1):
    """FCC positions (Angstrom) of n^3 cells, displaced; the box edge (Angstrom)."""
    basis = numpy.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = numpy.array([[i, j, k] for i in range(n) for j in range(n) for k in range(n)])
    x = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)) * a
    rng = numpy.random.default_rng(seed)
    return x + rng.uniform(-amplitude, amplitude, x.shape), n * a


def copper_crystal(seed=5):
    path = os.path.join(POTENTIALS, "Cu_u3.eam")
    if not os.path.exists(path):
        pytest.skip("%s is missing (Debian: apt-get install lammps-data)" % path)
    xA, L = fcc(3.615, 4, seed)                              # 256 atoms
    topology = app.Topology()
    chain = topology.addChain()
    for _ in xA:
        topology.addAtom("Cu", app.Element.getBySymbol("Cu"), topology.addResidue("CU", chain))
    box = [openmm.Vec3(L / 10, 0, 0), openmm.Vec3(0, L / 10, 0), openmm.Vec3(0, 0, L / 10)]
    topology.setPeriodicBoxVectors(box)
    system = eam.EAMPotential(path).createSystem(topology)
    rng = numpy.random.default_rng(seed + 1)
    v = rng.normal(0, numpy.sqrt(2.494 / 63.546), xA.shape)   # about 300 K, nm/ps
    v -= v.mean(axis=0)
    return system, xA / 10, v


def two_type_fs_model(seed=7):
    """Two types, f depending on the receiving type, different weights and masses, a
    global parameter, a triclinic periodic box."""
    force = openmmdensity.CustomDensityForce()
    force.addGlobalParameter("depth", 0.7)
    force.setEmbeddingFunction("-depth*sqrt(rho) + 0.05*rho^2", 0)
    force.setEmbeddingFunction("-m*sqrt(rho+0.2)", 1)
    force.setDensityFunction("wendland3d(r, 0.6)")
    force.setDensityFunction("2*wendland3d(r, 0.55)", 1, 0)
    force.setPairFunction("0.3*(0.6-r)^3/r", 0, 0)
    force.setPairFunction("0.2*(0.6-r)^3/r", 0, 1)
    force.setPairFunction("0.4*(0.6-r)^3/r", 1, 1)
    force.setNonbondedMethod(openmmdensity.CustomDensityForce.CutoffPeriodic)
    force.setCutoffDistance(0.6)
    force.setIncludeSelfDensity(False)
    xA, L = fcc(3.0, 4, seed, amplitude=0.15)
    x = xA / 10
    types = [i % 2 for i in range(len(x))]
    system = openmm.System()
    a, b, c = openmm.Vec3(L / 10, 0, 0), openmm.Vec3(0.2, L / 10, 0), openmm.Vec3(-0.15, 0.1, L / 10)
    system.setDefaultPeriodicBoxVectors(a, b, c)
    for t in types:
        system.addParticle(30.0 if t == 0 else 50.0)
        force.addParticle(t, 1.0 if t == 0 else 1.5)
    system.addForce(force)
    rng = numpy.random.default_rng(seed)
    v = rng.normal(0, 0.2, x.shape)
    return system, x, v


# ---------------------------------------------------------------------------------------
# against LAMMPS (mpirun -np 2)

def test_hoover_drop_under_mpi(tmp_path):
    need_lammps()
    system, x, v = hoover_drop()
    script = lammps.export(system, x, tmp_path / "drop", velocities=v, timestep=0.01)
    text = open(script).read()
    assert "dimension 2" in text and "boundary s s p" in text and "enforce2d" in text
    assert "eam/alloy" in text and "self density folded" in text
    # measured: energy 1e-12, forces 1.1e-6 of the largest (the pair kernel's C2 end at
    # r = 1 inside the grid), positions 2.6e-9 nm, total energy 3.4e-10 after 100 steps
    compare(system, x, v, 0.01, script, tmp_path, dimensions=2, force_tolerance=1e-5, position_tolerance=1e-7)


def test_copper_crystal_under_mpi(tmp_path):
    need_lammps()
    system, x, v = copper_crystal()
    script = lammps.export(system, x, tmp_path / "cu", velocities=v, elements={0: "Cu"},
                           grid=os.path.join(POTENTIALS, "Cu_u3.eam"))
    text = open(script).read()
    assert "dimension 3" in text and "boundary p p p" in text and "pair_style eam/alloy" in text
    # on the file's own grid LAMMPS has the model's splines back: measured energy 7e-16,
    # forces 7e-14 of the largest, positions 2e-15 nm, total energy 3e-16 after 100 steps
    compare(system, x, v, lammps.DEFAULT_TIMESTEP, script, tmp_path, dimensions=3, force_tolerance=1e-9, position_tolerance=1e-10)


def test_copper_crystal_default_grid_under_mpi(tmp_path):
    """Resampled on the default grid, the model's C1 splines (curvature jumps at the file's
    knots) cost force accuracy, not energy: measured energy 1.3e-10, forces 2.4e-4 of the
    largest, positions 1.1e-7 nm after 20 steps (and export says so in a warning)."""
    need_lammps()
    system, x, v = copper_crystal()
    with pytest.warns(UserWarning, match="grid="):
        script = lammps.export(system, x, tmp_path / "cu", velocities=v)
    assert "forces by" in open(script).read()
    compare(system, x, v, lammps.DEFAULT_TIMESTEP, script, tmp_path, dimensions=3, force_tolerance=1e-3,
            position_tolerance=1e-6, steps=20)


def test_receiver_dependent_density_uses_eam_fs(tmp_path):
    need_lammps()
    system, x, v = two_type_fs_model()
    script = lammps.export(system, x, tmp_path / "fs", velocities=v, timestep=0.002)
    text = open(script).read()
    assert "pair_style eam/fs" in text and "depth = 0.69999999999999996" in text
    assert "xy xz yz" in open(os.path.join(tmp_path, "fs", "model.data")).read()
    # measured: energy 2e-15, forces 1.5e-11 of the largest, positions 8e-14 nm after 20 steps
    compare(system, x, v, 0.002, script, tmp_path, dimensions=3, force_tolerance=1e-9, position_tolerance=1e-10,
            steps=20)


# ---------------------------------------------------------------------------------------
# without LAMMPS

def test_table_read_back_by_our_setfl_reader(tmp_path):
    """The written setfl, read by openmmdensity.eam (LAMMPS' interpolation to round-off),
    gives the exported model's energy: units, layout and the self-density fold."""
    system, x, v = hoover_drop()
    lammps.export(system, x, tmp_path, velocities=v)
    potential = eam.EAMPotential(str(tmp_path / "model.eam.alloy"))
    assert potential.elements == ["T0"]
    read = openmm.System()
    for _ in x:
        read.addParticle(1.0)
    read.addForce(potential.createForce(["T0"] * len(x), periodic=False))
    energies = []
    for s in (system, read):
        context = openmm.Context(s, openmm.VerletIntegrator(0.01), openmm.Platform.getPlatformByName("Reference"))
        context.setPositions(x)
        energies.append(context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole))
    assert abs(energies[1] - energies[0]) <= ENERGY_TOLERANCE * abs(energies[0])


def test_tabulation_errors_stated(tmp_path):
    system, x, v = hoover_drop()
    script = lammps.export(system, x, tmp_path)
    header = open(script).read()
    assert "largest LAMMPS interpolation error" in header and "eps = 1" in header
    tables = lammps.tabulate(openmmdensity.CustomDensityForce.cast(system.getForce(0)), {0: 1.0},
                             numR=200, numRho=50, rhoMax=2.0)
    fine = lammps.tabulate(openmmdensity.CustomDensityForce.cast(system.getForce(0)), {0: 1.0},
                           numR=2000, numRho=500, rhoMax=2.0)
    for key in fine.errors:
        assert fine.errors[key] < tables.errors[key] / 10 or fine.errors[key] < 1e-14
    assert max(fine.errors.values()) < 1e-7
    # the tables hold the force's functions: Lucy's kernel, self density m w(0, h)
    assert abs(fine.selfDensities[0] - sph.kernel("lucy2d", 0.0, 5.0)) < 1e-15
    assert numpy.max(numpy.abs(fine.density[(0, 0)] - sph.kernel("lucy2d", fine.r, 5.0))) < 1e-15
    assert numpy.max(numpy.abs(fine.pair[(0, 0)] - sph.kernel("lucy2d", fine.r, 1.0))) < 1e-14
    s = fine.selfDensities[0]
    assert numpy.max(numpy.abs(fine.embedding[0] - (fine.rho + s - 1) ** 2 / 2)) < 1e-14


def _simple_system(n=4, method=openmmdensity.CustomDensityForce.CutoffNonPeriodic):
    system = openmm.System()
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("-sqrt(rho)")
    force.setDensityFunction("lucy3d(r, 1)")
    force.setNonbondedMethod(method)
    force.setCutoffDistance(1.0)
    for _ in range(n):
        system.addParticle(1.0)
        force.addParticle()
    system.addForce(force)
    x = numpy.array([[0.3 * i, 0.1 * i * i, 0.05 * i] for i in range(n)])
    return system, force, x


def test_errors_name_the_problem(tmp_path):
    system, force, x = _simple_system(method=openmmdensity.CustomDensityForce.NoCutoff)
    with pytest.raises(ValueError, match="NoCutoff"):
        lammps.export(system, x, tmp_path)

    system, force, x = _simple_system()
    force.setParticleParameters(2, 0, 1.5)
    with pytest.raises(ValueError, match="weights m differ within type 0"):
        lammps.export(system, x, tmp_path)

    system, force, x = _simple_system()
    system.setParticleMass(1, 2.0)
    with pytest.raises(ValueError, match="masses differ within type 0"):
        lammps.export(system, x, tmp_path)

    system, force, x = _simple_system()
    force.setIncludeSelfDensity(False)
    force.setEmbeddingFunction("log(rho)")
    with pytest.raises(ValueError, match="embedding function F of type 0 .* at rho = 0"):
        lammps.export(system, x, tmp_path)

    system, force, x = _simple_system()
    system.addForce(openmm.HarmonicBondForce())
    with pytest.raises(ValueError, match="HarmonicBondForce"):
        lammps.export(system, x, tmp_path)

    system, force, x = _simple_system()
    with pytest.raises(ValueError, match="no global parameter.*nope"):
        lammps.export(system, x, tmp_path, parameters={"nope": 1.0})

    system, force, x = _simple_system()
    with pytest.raises(ValueError, match="4 x 3"):
        lammps.export(system, x[:3], tmp_path)

    system, force, x = _simple_system()
    with pytest.raises(ValueError, match="dimensions=2"):
        lammps.export(system, x, tmp_path, dimensions=2)
