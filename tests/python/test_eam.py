"""openmmdensity.eam: EAM potential files from Python, against LAMMPS.

From a Topology (built here, and read back from a PDB file) to a System whose energy,
forces, per-atom energies and per-atom stresses equal LAMMPS' (Debian's lmp; a missing lmp
fails) for Cu_u3.eam and CuNi.eam.alloy; element lookup (symbols, PDB names, elementMap,
subsets in any order); masses and box; the table-overflow counter.
"""
import os
import shutil
import subprocess
import tempfile

import numpy
import pytest

import openmm
from openmm import app, unit

import openmmdensity
import openmmdensity.eam as eam

POTENTIALS = os.environ.get("OPENMM_DENSITY_LAMMPS_POTENTIALS", "/usr/share/lammps/potentials")
LMP = os.environ.get("OPENMM_DENSITY_LMP", "lmp")


def potential_path(name):
    path = os.path.join(POTENTIALS, name)
    assert os.path.exists(path), "LAMMPS potential %s missing (install lammps-data)" % path
    return path


def fcc(a, n, seed, amplitude=0.1):
    """FCC positions (Angstrom) of n^3 cells, randomly displaced and wrapped; box edge."""
    basis = numpy.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = numpy.array([[i, j, k] for i in range(n) for j in range(n) for k in range(n)])
    x = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)) * a
    rng = numpy.random.default_rng(seed)
    x += rng.uniform(-amplitude, amplitude, x.shape)
    L = n * a
    return x % L, L


def topology_of(symbols, box_angstrom):
    topology = app.Topology()
    chain = topology.addChain()
    for s in symbols:
        residue = topology.addResidue(s.upper(), chain)
        topology.addAtom(s.upper(), app.Element.getBySymbol(s), residue)
    L = box_angstrom / 10
    topology.setPeriodicBoxVectors([openmm.Vec3(L, 0, 0), openmm.Vec3(0, L, 0), openmm.Vec3(0, 0, L)])
    return topology


def run_lammps(x, types, L, pair_style, pair_coeffs, ntypes):
    """Energy (eV), forces (eV/A), per-atom energies (eV) and stress/atom (bar A^3) from lmp."""
    assert shutil.which(LMP) is not None, "FAILURE: LAMMPS (%s) not found; install lammps" % LMP
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "data.lmp"), "w") as f:
            f.write("python EAM test\n\n%d atoms\n%d atom types\n\n" % (len(x), ntypes))
            for axis in "xyz":
                f.write("0 %.17g %slo %shi\n" % (L, axis, axis))
            f.write("\nMasses\n\n" + "".join("%d 1.0\n" % (t + 1) for t in range(ntypes)))
            f.write("\nAtoms # atomic\n\n")
            for i, (p, t) in enumerate(zip(x, types)):
                f.write("%d %d %.17g %.17g %.17g\n" % (i + 1, t + 1, p[0], p[1], p[2]))
        with open(os.path.join(d, "in.lmp"), "w") as f:
            f.write("units metal\natom_style atomic\natom_modify map array\nboundary p p p\n"
                    "read_data data.lmp\npair_style %s\n" % pair_style)
            for line in pair_coeffs:
                f.write("pair_coeff %s\n" % line)
            f.write("compute pe all pe/atom\ncompute s all stress/atom NULL virial\n"
                    "dump d all custom 1 dump.txt id fx fy fz c_pe c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]\n"
                    "dump_modify d format float %.17g sort id\n"
                    "thermo_style custom step pe\nrun 0\nprint \"OMMD_ENERGY $(pe:%.17g)\"\n")
        subprocess.run([LMP, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"], cwd=d,
                       check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        energy = None
        for line in open(os.path.join(d, "log.lammps")):
            if line.startswith("OMMD_ENERGY "):
                energy = float(line.split()[1])
        lines = open(os.path.join(d, "dump.txt")).read().splitlines()
        start = [i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")][0] + 1
        table = numpy.array([[float(v) for v in l.split()] for l in lines[start:start + len(x)]])
    table = table[numpy.argsort(table[:, 0])]
    return energy, table[:, 1:4], table[:, 4], table[:, 5:11]


def openmm_state(system, x):
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), openmm.Platform.getPlatformByName("Reference"))
    context.setPositions(x / 10)
    state = context.getState(getEnergy=True, getForces=True)
    energy = state.getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole) / eam.KJ_PER_EV
    forces = state.getForces(asNumpy=True).value_in_unit(unit.kilojoule_per_mole / unit.nanometer) / (eam.KJ_PER_EV * 10)
    return context, energy, forces


def assert_parity(lammps, system, x):
    energy, forces, atom_energies, stresses = lammps
    context, our_energy, our_forces = openmm_state(system, x)
    assert abs(our_energy - energy) <= 1e-10 * abs(energy)
    assert numpy.max(numpy.abs(our_forces - forces)) <= 1e-8
    assert numpy.max(numpy.abs(forces)) > 0.1   # a perturbed crystal: errors would show
    ours = eam.atomEnergies(context, system, eV=True)
    assert numpy.max(numpy.abs(ours - atom_energies)) <= 1e-8
    assert abs(ours.sum() - our_energy) <= 1e-9 * abs(our_energy)
    our_stresses = eam.atomStresses(context, system, lammpsUnits=True)
    scale = numpy.max(numpy.abs(stresses))
    assert scale > 1.0
    assert numpy.max(numpy.abs(our_stresses - stresses)) <= 1e-10 * scale
    return context


def test_properties():
    cu = eam.EAMPotential(potential_path("Cu_u3.eam"))
    assert cu.elements == ["Cu"]
    assert cu.format == "funcfl"
    assert abs(cu.cutoff.value_in_unit(unit.nanometer) - 0.495) < 1e-12
    assert abs(cu.masses["Cu"].value_in_unit(unit.dalton) - 63.55) < 1e-12
    assert abs(cu.latticeConstant("Cu").value_in_unit(unit.angstrom) - 3.615) < 1e-12
    assert cu.latticeType("Cu") == "FCC"
    cuni = eam.EAMPotential(potential_path("CuNi.eam.alloy"))
    assert cuni.elements == ["Ni", "Cu"] and cuni.format == "setfl"
    two = eam.EAMPotential([potential_path("Cu_u3.eam"), potential_path("Ni_u3.eam")])
    assert two.elements == ["Cu", "Ni"]
    fs = eam.EAMPotential(potential_path("Fe_mm.eam.fs"))
    assert fs.format == "fs" and fs.elements == ["Fe"]
    assert "funcfl" in repr(cu)


def test_copper_topology_matches_lammps():
    cu = eam.EAMPotential(potential_path("Cu_u3.eam"))
    x, L = fcc(3.615, 3, seed=1)
    topology = topology_of(["Cu"] * len(x), L)
    system = cu.createSystem(topology)
    assert system.getNumParticles() == len(x)
    assert abs(system.getParticleMass(0).value_in_unit(unit.dalton) - 63.55) < 1e-12
    box = system.getDefaultPeriodicBoxVectors()
    assert abs(box[0][0].value_in_unit(unit.nanometer) - L / 10) < 1e-12
    force = openmmdensity.CustomDensityForce.cast(system.getForce(0))
    assert force.getNonbondedMethod() == openmmdensity.CustomDensityForce.CutoffPeriodic
    lammps = run_lammps(x, [0] * len(x), L, "eam", ["1 1 " + potential_path("Cu_u3.eam")], 1)
    context = assert_parity(lammps, system, x)
    assert eam.numOutOfRange(context) == 0


def test_alloy_from_pdb_matches_lammps(tmp_path):
    cuni = eam.EAMPotential(potential_path("CuNi.eam.alloy"))
    x, L = fcc(3.56, 4, seed=2)
    rng = numpy.random.default_rng(3)
    symbols = ["Cu" if u < 0.5 else "Ni" for u in rng.uniform(size=len(x))]
    topology = topology_of(symbols, L)
    pdb_path = str(tmp_path / "cuni.pdb")
    with open(pdb_path, "w") as f:
        app.PDBFile.writeFile(topology, x / 10 * unit.nanometer, f)
    pdb = app.PDBFile(pdb_path)
    # The PDB's coordinates are rounded to 1e-3 Angstrom: compare LAMMPS on those.
    xp = pdb.getPositions(asNumpy=True).value_in_unit(unit.angstrom)
    system = cuni.createSystem(pdb.topology)
    masses = [system.getParticleMass(i).value_in_unit(unit.dalton) for i in range(len(x))]
    assert masses == [63.546 if s == "Cu" else 58.689 for s in symbols]
    # LAMMPS types in the other order than the file's (pair_coeff * * file Cu Ni).
    types = [0 if s == "Cu" else 1 for s in symbols]
    lammps = run_lammps(xp, types, L, "eam/alloy", ["* * %s Cu Ni" % potential_path("CuNi.eam.alloy")], 2)
    assert_parity(lammps, system, xp)


def test_element_lookup():
    cuni = eam.EAMPotential(potential_path("CuNi.eam.alloy"))
    assert cuni.elementsOf(["Cu", "NI", "cu"]) == ["Cu", "Ni", "Cu"]
    assert cuni.elementsOf(["Ag", "Ni"], elementMap={"Ag": "Cu"}) == ["Cu", "Ni"]
    with pytest.raises(ValueError, match="Zr"):
        cuni.elementsOf(["Cu", "Zr"])
    # A topology atom without an element is looked up by name.
    topology = app.Topology()
    residue = topology.addResidue("X", topology.addChain())
    topology.addAtom("Ni", None, residue)
    assert cuni.elementsOf(topology) == ["Ni"]
    # Only the elements present get functions; any subset works (here pure Cu from CuNi).
    force = cuni.createForce(["Cu", "Cu"], periodic=False)
    assert force.getNonbondedMethod() == openmmdensity.CustomDensityForce.CutoffNonPeriodic
    assert force.getParticleParameters(0)[0] == 1   # type = the file's element index
    assert force.getNumTabulatedFunctions() == 3    # F_Cu, rho_Cu, r*phi_CuCu
    spline = eam.LammpsSplineFunction.cast(force.getTabulatedFunction(0))
    assert spline is not None and "Cu" in spline.getDescription()
    with pytest.raises(openmm.OpenMMException, match="line 2"):
        bad = tempfile.NamedTemporaryFile("w", suffix=".eam", delete=False)
        bad.write("comment\n29 x\n")
        bad.close()
        try:
            eam.EAMPotential(bad.name)
        finally:
            os.unlink(bad.name)


def test_overflow_counter():
    # Counts of densities above rho_max belong to a Context: one per atom above it per evaluation.
    cu = eam.EAMPotential(potential_path("Cu_u3.eam"))
    x, L = fcc(2.44, 5, seed=4)   # compressed: some densities past rho_max = 0.25
    topology = topology_of(["Cu"] * len(x), L)
    system = cu.createSystem(topology)
    force = openmmdensity.CustomDensityForce.cast(system.getForce(0))
    context, _, _ = openmm_state(system, x)
    other = openmm.Context(system, openmm.VerletIntegrator(0.001), openmm.Platform.getPlatformByName("Reference"))
    other.setPositions(x / 10)
    rho = force.getDensities(other)           # one evaluation in the other Context
    above = int(numpy.sum(rho > 0.25))
    assert 10 < above < len(x) - 10
    assert eam.numOutOfRange(context) == above     # its one energy-and-forces evaluation
    assert eam.numOutOfRange(other, force) == above
    assert force.getNumTableEvaluationsOutOfRange(context) == above
    assert force.getKernelDiagnostics(context)["tableEvaluationsOutOfRange"] == str(above)
    other.getState(getForces=True)
    assert eam.numOutOfRange(other, system) == 2 * above
    eam.resetOutOfRange(context)
    assert eam.numOutOfRange(context) == 0
    assert eam.numOutOfRange(other) == 2 * above  # reset one Context, not the other
    # A Simulation stands for its Context.
    simulation = app.Simulation(topology, system, openmm.VerletIntegrator(1e-6),
                                openmm.Platform.getPlatformByName("Reference"))
    simulation.context.setPositions(x / 10)
    simulation.step(3)
    assert eam.numOutOfRange(simulation) == 3 * above
    # The force-level form of the first release needed counts shared by every Context: gone.
    with pytest.raises(TypeError, match="belong to a Context"):
        eam.numOutOfRange(system)
    with pytest.raises(TypeError, match="belong to a Context"):
        eam.resetOutOfRange(force)


def test_continuous_option_close():
    cu = eam.EAMPotential(potential_path("Cu_u3.eam"))
    x, L = fcc(3.615, 3, seed=5)
    topology = topology_of(["Cu"] * len(x), L)
    _, e1, f1 = openmm_state(cu.createSystem(topology), x)
    _, e2, f2 = openmm_state(cu.createSystem(topology, lammpsInterpolation=False), x)
    assert abs(e1 - e2) < 1e-6 * abs(e1)
    assert 1e-9 < numpy.max(numpy.abs(f1 - f2)) < 1e-2


def test_xml_round_trip():
    """A System with LAMMPS-spline tables survives XmlSerializer: same numbers, bit for bit."""
    fs = eam.EAMPotential(potential_path("AlFe_mm.eam.fs"))
    x, L = fcc(2.87 * 2 ** (1 / 3.0), 4, seed=6)    # FCC with the BCC crystal's volume per atom
    symbols = ["Al" if i % 3 == 0 else "Fe" for i in range(len(x))]
    system = fs.createSystem(topology_of(symbols, L))
    copy = openmm.XmlSerializer.deserialize(openmm.XmlSerializer.serialize(system))
    force = openmmdensity.CustomDensityForce.cast(copy.getForce(0))
    assert eam.LammpsSplineFunction.cast(force.getTabulatedFunction(0)) is not None
    _, e1, f1 = openmm_state(system, x)
    _, e2, f2 = openmm_state(copy, x)
    assert e1 == e2 and numpy.array_equal(f1, f2)


def test_simulation_checkpoint_continues_bitwise(platform, tmp_path):
    """An EAM crystal in openmm.app.Simulation at 300 K: saveCheckpoint at step 20, 60 more steps,
    then loadCheckpoint (into the same Simulation and into a new one) and the same 60 steps give
    the same positions and velocities to the last bit.  On CPU the restored run's neighbour list
    is built from the positions at the checkpoint, the original's some steps earlier: the kernel's
    sums must not depend on that (its canonical list)."""
    cu = eam.EAMPotential(potential_path("Cu_u3.eam"))
    x, L = fcc(3.615, 4, seed=7, amplitude=0.05)
    topology = topology_of(["Cu"] * len(x), L)

    def simulation():
        system = cu.createSystem(topology)
        integrator = openmm.VerletIntegrator(0.002 * unit.picoseconds)
        sim = app.Simulation(topology, system, integrator, platform)
        sim.context.setPositions(x * 0.1)
        return sim

    def state(sim):
        s = sim.context.getState(getPositions=True, getVelocities=True)
        return (s.getPositions(asNumpy=True).value_in_unit(unit.nanometer),
                s.getVelocities(asNumpy=True).value_in_unit(unit.nanometer / unit.picosecond))

    sim = simulation()
    sim.context.setVelocitiesToTemperature(300 * unit.kelvin, 3)
    sim.step(20)
    path = str(tmp_path / "cu.chk")
    sim.saveCheckpoint(path)
    sim.step(60)
    original = state(sim)
    sim.loadCheckpoint(path)
    sim.step(60)
    again = state(sim)
    other = simulation()
    other.loadCheckpoint(path)
    other.step(60)
    restored = state(other)
    for what, got in (("the same Simulation", again), ("a new Simulation", restored)):
        for name, a, b in zip(("positions", "velocities"), original, got):
            assert numpy.array_equal(a, b), "%s after loadCheckpoint into %s: %s differ by up to %g" % (
                platform.getName(), what, name, numpy.abs(a - b).max())
