#!/usr/bin/env python3
"""FCC copper heated through melting at constant pressure, with an EAM potential file.

Cu_u3.eam (Foiles, Baskes and Daw, Phys. Rev. B 33, 7983 (1986); the DYNAMO funcfl file
LAMMPS ships) is read by openmmdensity.eam, which builds the OpenMM System (masses from the
file, periodic box, a CustomDensityForce that gives LAMMPS' energies and forces).  A perfect
10x10x10-cell crystal (4000 atoms, a = 3.615 Angstrom) is heated in steps of temperature
with a LangevinMiddleIntegrator and a MonteCarloBarostat at 1 bar.  A StateDataReporter
writes every sample; at each temperature the second half of the stage is averaged, and the
script plots the volume per atom and the potential energy per atom against temperature and
reports the temperature where both jump: melting.

A defect-free periodic crystal heated this fast has no surface to start melting from, so it
superheats: the jump comes above the potential's equilibrium melting point (which needs a
solid-liquid coexistence run to pin down; the experimental melting point of copper is
1358 K).  The latent heat and volume change of melting are read off the jump.

    copper.py                     300 K .. 2000 K in 100 K stages of 2000 steps (2 fs, 72 ps);
                                  18 minutes on the CPU platform of a busy 2-core machine
    copper.py --analyse output/copper_melting.txt      re-analyse and re-plot a finished run

Measured (4000 atoms, defaults): the volume and energy jump between the 1600 K and the
1800 K stage (the 1700 K stage melts while it is averaged); lines fitted to the solid and
liquid branches give, at 1700 K, a latent heat of 0.124 eV/atom = 12.0 kJ/mol (copper:
13.1 kJ/mol) and a volume change of 5.5 % (copper: about 4 %).  The solid's thermal
expansion, 11.99 -> 12.75 A^3/atom from 300 K to 1300 K, and E = -3.50 eV/atom at 300 K
(cohesive energy 3.54 eV at 0 K plus 3/2 k_B T of potential energy) are those of this
potential.
    copper.py --cells 6 --stage-steps 500      a quick look (864 atoms)
"""
import argparse
import os
import sys
import time

import numpy as np
import openmm
from openmm import app, unit

import openmmdensity.eam as eam


def fcc_topology(cells, a):
    """Topology and positions (nm) of a cubic FCC crystal of cells^3 conventional cells."""
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)])
    positions = ((grid[:, None, :] + basis[None, :, :]).reshape(-1, 3)) * a
    topology = app.Topology()
    chain = topology.addChain()
    copper = app.Element.getBySymbol("Cu")
    for _ in range(len(positions)):
        topology.addAtom("CU", copper, topology.addResidue("CU", chain))
    L = cells * a
    topology.setPeriodicBoxVectors([openmm.Vec3(L, 0, 0), openmm.Vec3(0, L, 0), openmm.Vec3(0, 0, L)])
    return topology, positions


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--potential", default="/usr/share/lammps/potentials/Cu_u3.eam")
    parser.add_argument("--cells", type=int, default=10, help="FCC cells per edge (4 atoms each)")
    parser.add_argument("--tmin", type=float, default=300.0)
    parser.add_argument("--tmax", type=float, default=2000.0)
    parser.add_argument("--tstep", type=float, default=100.0)
    parser.add_argument("--stage-steps", type=int, default=2000, help="steps per temperature")
    parser.add_argument("--dt", type=float, default=2.0, help="time step (fs)")
    parser.add_argument("--platform", default="CPU")
    parser.add_argument("--continuous", action="store_true",
                        help="OpenMM's natural splines instead of LAMMPS' interpolation (faster tables)")
    parser.add_argument("--analyse", metavar="FILE",
                        help="only analyse and plot a copper_melting.txt of an earlier run")
    parser.add_argument("--output", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "output"))
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    if args.analyse:
        rows = np.loadtxt(args.analyse)
        analyse(rows)
        plot(rows, args, None, args.analyse)
        return

    potential = eam.EAMPotential(args.potential)
    a0 = potential.latticeConstant("Cu").value_in_unit(unit.nanometer)
    topology, positions = fcc_topology(args.cells, a0)
    n = topology.getNumAtoms()
    system = potential.createSystem(topology, lammpsInterpolation=not args.continuous)
    system.addForce(openmm.MonteCarloBarostat(1 * unit.bar, args.tmin * unit.kelvin, 25))
    integrator = openmm.LangevinMiddleIntegrator(args.tmin * unit.kelvin, 2 / unit.picosecond,
                                                 args.dt * unit.femtosecond)
    simulation = app.Simulation(topology, system, integrator, openmm.Platform.getPlatformByName(args.platform))
    simulation.context.setPositions(positions)
    simulation.context.setVelocitiesToTemperature(args.tmin * unit.kelvin, 1)

    log_path = os.path.join(args.output, "copper_heating.csv")
    interval = max(1, args.stage_steps // 20)
    simulation.reporters.append(app.StateDataReporter(log_path, interval, step=True, time=True,
                                                      potentialEnergy=True, temperature=True,
                                                      volume=True, density=True, speed=True))
    simulation.reporters.append(app.StateDataReporter(sys.stdout, args.stage_steps, step=True,
                                                      temperature=True, volume=True, speed=True))
    temperatures = np.arange(args.tmin, args.tmax + 0.5 * args.tstep, args.tstep)
    rows = []
    start = time.time()
    print("%d Cu atoms, %s, stages %g..%g K by %g K, %d steps each" % (
        n, potential, temperatures[0], temperatures[-1], args.tstep, args.stage_steps))
    for T in temperatures:
        integrator.setTemperature(T * unit.kelvin)
        simulation.context.setParameter(openmm.MonteCarloBarostat.Temperature(), T * unit.kelvin)
        simulation.step(args.stage_steps // 2)      # settle at the new temperature
        samples = []
        for _ in range(10):                         # then average over the second half
            simulation.step(max(1, args.stage_steps // 20))
            state = simulation.context.getState(getEnergy=True)
            volume = state.getPeriodicBoxVolume().value_in_unit(unit.angstrom ** 3) / n
            energy = state.getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole) / eam.KJ_PER_EV / n
            kinetic = state.getKineticEnergy().value_in_unit(unit.kilojoule_per_mole)
            samples.append((volume, energy, 2 * kinetic / (3 * n * unit.MOLAR_GAS_CONSTANT_R.value_in_unit(
                unit.kilojoule_per_mole / unit.kelvin))))
        v, e, t = np.mean(samples, axis=0)
        rows.append((T, t, v, e))
        print("  T = %6.0f K (measured %6.0f K): volume %.4f A^3/atom, potential energy %.4f eV/atom  [%.0f s]"
              % (T, t, v, e, time.time() - start), flush=True)
    rows = np.array(rows)
    np.savetxt(os.path.join(args.output, "copper_melting.txt"), rows,
               header="T_set(K) T_measured(K) volume(A^3/atom) potential_energy(eV/atom)")
    print("out-of-table density evaluations (LAMMPS-style extrapolation): %d" % eam.numOutOfRange(simulation))

    analyse(rows)
    plot(rows, args, n, log_path)


def analyse(rows):
    """Find the melting jump in the stage averages (T_set, T, V, E) and size it.

    The jump is the run of stages whose potential-energy rise exceeds three times the
    median rise (the solid's and the liquid's heat capacity); straight lines fitted to the
    solid branch below it and the liquid branch above it, evaluated at its middle, give the
    latent heat and the volume change of melting."""
    T, V, E = rows[:, 1], rows[:, 2], rows[:, 3]
    de = np.diff(E)
    typical = np.median(de)
    big = np.nonzero(de > 3 * typical)[0]
    if len(big) == 0:
        print("no melting jump in %.0f..%.0f K (largest energy step %.3f eV/atom, typical %.3f)"
              % (T[0], T[-1], de.max(), typical))
        return None
    first = last = big[0]
    while last + 1 < len(de) and de[last + 1] > 3 * typical:
        last += 1
    solid, liquid = slice(0, first + 1), slice(last + 1, len(T))
    print("melting jump: from %.0f K (last solid stage) to %.0f K (first liquid stage)" % (T[first], T[last + 1]))
    if first + 1 < 2 or len(T) - (last + 1) < 2:
        print("  (too few stages on one side of the jump to size it)")
        return T[first], T[last + 1]
    Tm = 0.5 * (T[first] + T[last + 1])
    es, el = np.polyfit(T[solid], E[solid], 1), np.polyfit(T[liquid], E[liquid], 1)
    vs, vl = np.polyfit(T[solid], V[solid], 1), np.polyfit(T[liquid], V[liquid], 1)
    latent = np.polyval(el, Tm) - np.polyval(es, Tm)
    dv = np.polyval(vl, Tm) - np.polyval(vs, Tm)
    print("  at %.0f K: latent heat %.3f eV/atom = %.1f kJ/mol (copper, experiment: 13.1 kJ/mol), "
          "volume change %.2f A^3/atom = %.1f %% of the solid's (experiment: about 4 %%)"
          % (Tm, latent, latent * eam.KJ_PER_EV, dv, 100 * dv / np.polyval(vs, Tm)))
    print("  a defect-free crystal heated this fast superheats: the jump lies above the potential's "
          "equilibrium melting point (find that from solid-liquid coexistence)")
    return T[first], T[last + 1]


def plot(rows, args, n, log_path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plot")
        return
    fig, axes = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    axes[0].plot(rows[:, 1], rows[:, 2], "o-")
    axes[0].set_ylabel("volume per atom (A$^3$)")
    axes[1].plot(rows[:, 1], rows[:, 3], "o-", color="C3")
    axes[1].set_ylabel("potential energy per atom (eV)")
    axes[1].set_xlabel("temperature (K)")
    for ax in axes:
        ax.axvline(1358, color="gray", ls=":", label="Cu melting point, experiment (1358 K)")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title("FCC Cu (%s%s) heated at 1 bar" % (os.path.basename(args.potential),
                                                         ", %d atoms" % n if n else ""))
    fig.tight_layout()
    path = os.path.join(args.output, "copper_melting.png")
    fig.savefig(path, dpi=120)
    print("plot: %s; samples: %s" % (path, log_path))


if __name__ == "__main__":
    main()
