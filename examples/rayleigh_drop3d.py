#!/usr/bin/env python3
"""Rayleigh's l = 2 oscillation of a 3D SPH / embedded-atom drop, the experiment Hoover's
paper ran in 2D only.

The model is the paper's, in three dimensions (reduced units, m = 1, k_B = 1):

    Phi = sum_{i<j} eps lucy3d(r_ij, 1) + sum_i (rho_i - 1)^2 / 2,   rho_i = sum_j lucy3d(r_ij, h)

(h = 2.5 by default: ~65 neighbours at number density 1, against ~78 for the 2D model's
h = 5), started from a ball cut out of an fcc lattice at number density 1.

Each realisation (its own seed for the initial velocities) does two things:

  1. surface energy: isokinetic fluid runs (KE/N = --temperature) of balls of several sizes N;
     <PE/N> over the second half of each run is fitted as E/N = e0 + c N^(-1/3), i.e.
     E = e0 N + c N^(2/3): for a ball of number density n, E_surface = sigma 4 pi R^2 with
     (4/3) pi R^3 = N/n, so  sigma = c / (4 pi (3 / (4 pi n))^(2/3))  (n = 1);
  2. the drop: N_drop particles equilibrated (isokinetic) in the prolate spheroidal wall
     wall_k max(0, (x^2 + y^2)/b^2 + z^2/a^2 - 1)^2, a = s R0, b = R0/sqrt(s) (the drop's own
     volume), then released: wall off, total momentum and angular momentum removed, plain
     velocity Verlet.  The l = 2 amplitude s(t), the traceless second-moment tensor Q(t)
     projected on the shape at release (drop_modes.period_3d(..., release=True): independent
     of the drop's orientation), gives the period,
     compared with Rayleigh's 3D result

         omega^2 = l (l - 1) (l + 2) sigma / (rho R^3) = 8 sigma / (rho R^3),

     with R = sqrt(5 <r^2> / 3) (uniform-ball equivalent), rho = N / (4/3 pi R^3) and sigma
     from step 1 of the same realisation.
Headline numbers are means over the realisations with the standard error of the mean.

    rayleigh_drop3d.py                 4 realisations, N_drop = 2000, sizes 250 ... 2000
    rayleigh_drop3d.py --quick         a short test run (N_drop = 400, small sizes): NOT the result
    rayleigh_drop3d.py --full          N_drop = 16000, sizes up to 8000, 8 realisations (a GPU run:
                                       --platform CUDA or OpenCL)
    rayleigh_drop3d.py --reanalyse     redo analysis and figures from the saved JSON
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paper_common as pc  # noqa: E402
import drop_modes  # noqa: E402

import openmm as mm  # noqa: E402

FCC_CELL = 4.0 ** (1.0 / 3.0)      # cubic fcc cell at number density 1 (4 particles per cell)


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a short test run: NOT the result")
    parser.add_argument("--full", action="store_true", help="N_drop = 16000, sizes to 8000, 8 realisations")
    parser.add_argument("--realisations", type=int, help="independent realisations (default 4; --full 8)")
    parser.add_argument("--N", type=int, help="particles in the oscillating drop (default 2000)")
    parser.add_argument("--sizes", type=int, nargs="+", help="ball sizes for the surface energy")
    parser.add_argument("--surface-time", type=float, help="length of each surface-energy run (default 300)")
    parser.add_argument("--equilibrate", type=float, help="isokinetic time in the enclosure (default 150)")
    parser.add_argument("--free", type=float, help="free time after release (default 900)")
    parser.add_argument("--dt", type=float, default=0.1, help="time step (default 0.1)")
    parser.add_argument("--h", type=float, default=2.5, help="density kernel support (default 2.5)")
    parser.add_argument("--eps", type=float, default=1.0, help="strength of the pair term lucy3d(r, 1) (1)")
    parser.add_argument("--temperature", type=float, default=0.015,
                        help="KE/N of the isokinetic runs (default 0.015: k_B T = 0.01 per degree of freedom)")
    parser.add_argument("--stretch", type=float, default=1.15,
                        help="a/R0 of the enclosing spheroid (default 1.15: a/b = 1.23, the 2D run's 1.21)")
    parser.add_argument("--wall", type=float, default=100.0, help="wall strength (100)")
    parser.add_argument("--platform", default="auto", help="OpenMM platform: CPU, CUDA, OpenCL, Reference "
                                                            "(default: CPU if it has our kernel)")
    parser.add_argument("--threads", type=int, help="CPU platform threads (default: OpenMM's choice)")
    parser.add_argument("--seed", type=int, default=3, help="realisation k uses seed + k (default 3)")
    parser.add_argument("--output", default=pc.OUTPUT_DIR)
    parser.add_argument("--reanalyse", action="store_true", help="redo analysis and figures from the JSON")
    parser.add_argument("--merge", nargs="+", default=[], metavar="JSON",
                        help="with --reanalyse: add the realisations saved in these JSON files (other seeds)")
    args = parser.parse_args()
    if args.N is None:
        args.N = 400 if args.quick else (16000 if args.full else 2000)
    if args.sizes is None:
        args.sizes = [100, 200, 400] if args.quick else ([500, 1000, 2000, 4000, 8000] if args.full
                                                          else [250, 500, 1000, 2000])
    if args.surface_time is None:
        args.surface_time = 60.0 if args.quick else 300.0
    if args.equilibrate is None:
        args.equilibrate = 40.0 if args.quick else 150.0
    if args.free is None:
        args.free = 200.0 if args.quick else (1500.0 if args.full else 900.0)
    if args.realisations is None:
        args.realisations = 8 if args.full else 4
    if args.realisations < 1 or len(args.sizes) < 2 or min(args.sizes + [args.N]) < 10:
        parser.error("need at least 1 realisation, 2 sizes, and at least 10 particles per drop")
    return args


def fcc_ball(n):
    """The n fcc lattice sites (number density 1) nearest the centre, centred at 0.  The
    lattice is offset from the origin so that shells are broken in a fixed order."""
    cells = int(math.ceil((3 * n / (4 * math.pi) / 4) ** (1 / 3) + 2))
    k = np.arange(-cells, cells + 1)
    corners = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3).astype(float)
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    sites = (corners[:, None, :] + basis[None, :, :]).reshape(-1, 3) * FCC_CELL
    sites += np.array([0.1234, 0.0567, 0.0891]) * FCC_CELL
    r2 = (sites ** 2).sum(1)
    chosen = sites[np.argsort(r2, kind="stable")[:n]]
    return chosen - chosen.mean(0)


def random_velocities_3d(x, kinetic_per_particle, seed):
    """Gaussian velocities, no momentum, no angular momentum, KE/N as given (m = 1)."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=x.shape)
    v = remove_momenta(x, v)
    return v * math.sqrt(kinetic_per_particle * len(x) / (0.5 * (v ** 2).sum()))


def remove_momenta(x, v):
    """v minus the centre-of-mass velocity and the rigid rotation omega x r, omega = I^-1 L."""
    r = x - x.mean(0)
    v = v - v.mean(0)
    angular = np.cross(r, v).sum(0)
    inertia = (r ** 2).sum() * np.eye(3) - r.T @ r
    omega = np.linalg.solve(inertia, angular)
    return v - np.cross(omega, r)


class Drop3D:
    """System (masses 1), the 3D model (group 0), an optional wall (group 1), a Context."""

    def __init__(self, positions, velocities, integrator, platform, args, wall=None):
        n = len(positions)
        self.system = mm.System()
        for _ in range(n):
            self.system.addParticle(1.0)
        self.force = pc.openmmdensity.sph.createDensityForce(kernel="lucy3d", h=args.h, epsilon=args.eps,
                                                             pairRange=1.0, numParticles=n)
        self.force.setForceGroup(0)
        self.system.addForce(self.force)
        if wall is not None:
            wall.setForceGroup(1)
            self.system.addForce(wall)
        self.integrator = integrator
        properties = {"Threads": str(args.threads)} if args.threads and platform.getName() == "CPU" else {}
        self.context = mm.Context(self.system, integrator, platform, properties)
        self.context.setPositions([mm.Vec3(*p) for p in positions])
        self.context.setVelocities([mm.Vec3(*u) for u in velocities])
        self.platform = platform.getName()

    def positions(self):
        return self.context.getState(getPositions=True).getPositions(asNumpy=True)._value.copy()

    def velocities(self):
        return self.context.getState(getVelocities=True).getVelocities(asNumpy=True)._value.copy()

    def energies(self):
        """(potential of the density force, kinetic)."""
        potential = self.context.getState(getEnergy=True, groups={0}).getPotentialEnergy()._value
        kinetic = self.context.getState(getEnergy=True).getKineticEnergy()._value
        return potential, kinetic


def isokinetic(args):
    return pc.openmmdensity.integrators.IsokineticIntegrator(args.dt, args.temperature, dimensions=3)


def surface_run(args, platform, n, seed, progress, label):
    """One fluid ball: <PE/N> over the second half, its block error, the msd over that half."""
    x0 = fcc_ball(n)
    drop = Drop3D(x0, random_velocities_3d(x0, args.temperature, seed), isokinetic(args), platform, args)
    steps = int(round(args.surface_time / args.dt))
    every = max(1, int(round(2.0 / args.dt)))
    energies, half = [], {}
    done = 0
    start = time.time()
    while done < steps:
        k = min(every, steps - done)
        drop.integrator.step(k)
        done += k
        if done * args.dt > 0.5 * args.surface_time:
            energies.append(drop.energies()[0] / n)
            if "x" not in half:
                half["x"] = drop.positions()
        progress.advance(k * n, "%sN=%d surface t=%.0f" % (label, n, done * args.dt))
    x = drop.positions()
    com = lambda y: y - y.mean(0)
    energies = np.array(energies)
    blocks = np.array([b.mean() for b in np.array_split(energies, 5)])
    return dict(N=n, pe=float(energies.mean()), pe_error=float(blocks.std(ddof=1) / math.sqrt(5)),
                msd=float(((com(x) - com(half["x"])) ** 2).sum(1).mean()), seconds=time.time() - start)


def surface_tension_3d(c, number_density=1.0):
    """sigma from E/N = e0 + c N^(-1/3) for a ball: c = 4 pi (3 / (4 pi n))^(2/3) sigma."""
    return c / (4 * math.pi * (3 / (4 * math.pi * number_density)) ** (2.0 / 3.0))


def drop_run(args, platform, seed, progress, label):
    """The released drop: times and traceless moment tensors of the free run, and more."""
    n = args.N
    x0 = fcc_ball(n)
    r0 = (3 * n / (4 * math.pi)) ** (1.0 / 3.0)
    a, b = args.stretch * r0, r0 / math.sqrt(args.stretch)
    wall = mm.CustomExternalForce("wall_k*max(0, (x^2 + y^2)/wall_b^2 + z^2/wall_a^2 - 1)^2")
    wall.addGlobalParameter("wall_k", args.wall)
    wall.addGlobalParameter("wall_a", a)
    wall.addGlobalParameter("wall_b", b)
    for i in range(n):
        wall.addParticle(i, [])
    integrator = mm.CompoundIntegrator()
    integrator.addIntegrator(isokinetic(args))
    integrator.addIntegrator(pc.openmmdensity.integrators.DampedVerletIntegrator(args.dt, 0.0, dimensions=3))
    integrator.setCurrentIntegrator(0)
    drop = Drop3D(x0, random_velocities_3d(x0, args.temperature, seed), integrator, platform, args, wall=wall)
    start = time.time()
    every = max(1, int(round(1.0 / args.dt)))
    steps_eq = int(round(args.equilibrate / args.dt))
    pc.run(drop, steps_eq, every, None, progress, weight=n, note=lambda: label + "drop enclosed")
    x = drop.positions()
    v = drop.velocities()
    angular = float(np.linalg.norm(np.cross(x - x.mean(0), v - v.mean(0)).sum(0)))
    drop.context.setParameter("wall_k", 0.0)
    drop.context.setVelocities([mm.Vec3(*u) for u in remove_momenta(x, v)])
    integrator.setCurrentIntegrator(1)
    t, tensors, energies, r2s = [], [], [], []
    released = drop.context.getState().getTime()._value
    first = {}

    def sample(time_now):
        y = drop.positions()
        t.append(time_now - released)
        tensors.append(drop_modes.traceless_moments(y).tolist())
        r2s.append(float(((y - y.mean(0)) ** 2).sum(1).mean()))
        if len(t) % 20 == 1:
            energies.append(sum(drop.energies()))
        if "x" not in first:
            first["x"] = y

    sample(released)
    pc.run(drop, int(round(args.free / args.dt)), every, sample, progress, weight=n,
           note=lambda: "%sdrop free t=%.0f s=%+.3f" % (label, t[-1], drop_modes.signed_amplitude_3d(
               np.array(tensors[-1:]))[0]))
    y = drop.positions()
    com = lambda z: z - z.mean(0)
    return dict(seed=seed, t=t, tensors=tensors, r2=float(np.mean(r2s)), energies=energies,
                release_angular_momentum=angular, enclosure=[a, b], r0=r0,
                msd=float(((com(y) - com(first["x"])) ** 2).sum(1).mean()),
                seconds=time.time() - start, final_x=y.tolist() if seed == args.seed else None)


def analyse(args, records):
    rows = []
    for record in records:
        sizes = sorted(record["surface"], key=lambda s: s["N"])
        nn = np.array([s["N"] for s in sizes], float)
        e0, c, de0, dc = pc.fit_line(nn ** (-1.0 / 3.0), [s["pe"] for s in sizes])
        sigma = surface_tension_3d(c)
        d = record["drop"]
        tensors = np.array(d["tensors"])
        mode = drop_modes.period_3d(np.array(d["t"]), tensors, release=True)
        pca = drop_modes.period_3d(np.array(d["t"]), tensors)["period"]
        old = drop_modes.fit_damped_cosine(np.array(d["t"]), tensors[:, 2, 2])[0]
        # uniform ball: <r^2> = 3 R^2 / 5 (<r^2> averaged over the free run)
        radius = math.sqrt(5.0 * d["r2"] / 3.0)
        density = args.N / (4.0 / 3.0 * math.pi * radius ** 3)
        predicted = 2 * math.pi * math.sqrt(density * radius ** 3 / (8 * sigma)) if sigma > 0 else float("nan")
        energy = np.array(d["energies"])
        rows.append(dict(seed=d["seed"], e0=e0, c=c, c_error=dc, sigma=sigma, sigma_fit_error=surface_tension_3d(dc),
                         period=mode["period"], period_old_estimator=old, period_principal_component=pca, damping=mode["damping"],
                         radius=radius, density=density, predicted=predicted, ratio=mode["period"] / predicted,
                         drift=float((energy[-1] - energy[0]) / args.N) if len(energy) > 1 else float("nan"),
                         msd_drop=d["msd"], msd_surface=[s["msd"] for s in sizes],
                         release_angular_momentum=d["release_angular_momentum"]))
    summary = dict(realisations=len(rows))
    for key in ("sigma", "e0", "period", "period_old_estimator", "period_principal_component", "radius", "density", "predicted", "ratio",
                "damping", "drift", "msd_drop"):
        summary[key], summary[key + "_sem"] = drop_modes.mean_and_error([r[key] for r in rows])
    summary["ratio_sigmas_from_1"] = (summary["ratio"] - 1) / summary["ratio_sem"] \
        if summary["ratio_sem"] > 0 else float("nan")
    print("\n%3s %5s %8s %8s %8s %8s %7s %7s %9s %7s %9s %8s" % (
        "k", "seed", "sigma", "e0", "period", "old est", "R", "rho", "predicted", "ratio", "drift/N", "msd"))
    for k, r in enumerate(rows):
        print("%3d %5d %8.5f %8.5f %8.1f %8.1f %7.3f %7.4f %9.1f %7.3f %9.1e %8.1f" % (
            k, r["seed"], r["sigma"], r["e0"], r["period"], r["period_old_estimator"], r["radius"], r["density"],
            r["predicted"], r["ratio"], r["drift"], r["msd_drop"]))
    pm = lambda key, f: (f + " +- " + f) % (summary[key], summary[key + "_sem"])
    print("\nOver %d realisations (mean +- standard error of the mean):" % len(rows))
    print("  sigma (3D, E/N = e0 + c N^-1/3)  %s" % pm("sigma", "%.5f"))
    print("  period (l = 2, released shape) %s   [old: lab-frame Q_zz fit %s; principal component %s]"
          % (pm("period", "%.1f"), pm("period_old_estimator", "%.1f"), pm("period_principal_component", "%.1f")))
    print("  R = sqrt(5<r^2>/3)  %s,  rho = N/(4/3 pi R^3)  %s" % (pm("radius", "%.3f"), pm("density", "%.4f")))
    print("  Rayleigh 3D 2 pi sqrt(rho R^3 / (8 sigma))  %s" % pm("predicted", "%.1f"))
    print("  observed / predicted  %s  (%.1f standard errors from 1)" % (pm("ratio", "%.3f"),
                                                                      summary["ratio_sigmas_from_1"]))
    return rows, summary


def figure(args, records, rows, summary, path):
    plt = pc.pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for k, record in enumerate(records):
        sizes = sorted(record["surface"], key=lambda s: s["N"])
        x = np.array([s["N"] for s in sizes], float) ** (-1.0 / 3.0)
        line, = axes[0].plot(x, [s["pe"] for s in sizes], "o", ms=4, mfc="none")
        xx = np.linspace(0, x.max() * 1.05, 20)
        axes[0].plot(xx, rows[k]["e0"] + rows[k]["c"] * xx, "-", lw=0.6, color=line.get_color())
        d = record["drop"]
        t = np.array(d["t"])
        mode = drop_modes.period_3d(t, np.array(d["tensors"]), release=True)
        w, g, c = mode["fit"]
        axes[1].plot(t, mode["signal"], lw=0.8, color=line.get_color(), label="k = %d: %.0f" % (k, rows[k]["period"]))
        axes[1].plot(t, c[0] + c[1] * t + np.exp(-g * t) * (c[2] * np.cos(w * t) + c[3] * np.sin(w * t)), "--",
                     lw=0.6, color=line.get_color())
    axes[0].set_xlabel("N$^{-1/3}$")
    axes[0].set_ylabel("<PE/N> (fluid)")
    axes[0].set_title("3D surface energy: sigma = %.4f +- %.4f" % (summary["sigma"], summary["sigma_sem"]))
    axes[1].set_xlabel("time since release")
    axes[1].set_ylabel("l = 2 amplitude (projection on the released shape)")
    axes[1].set_title("N = %d drop, l = 2 amplitude%s" % (args.N, "  [--quick]" if args.quick else ""))
    axes[1].legend(fontsize=7)
    k = np.arange(len(rows))
    axes[2].plot(k, [r["period"] for r in rows], "o", label="observed")
    axes[2].plot(k, [r["predicted"] for r in rows], "s", mfc="none", label="Rayleigh 3D")
    axes[2].set_xlabel("realisation")
    axes[2].set_ylabel("period")
    axes[2].set_title("observed / predicted = %.3f +- %.3f" % (summary["ratio"], summary["ratio_sem"]))
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    args = parse_arguments()
    os.makedirs(args.output, exist_ok=True)
    tag = "rayleigh_drop3d_quick" if args.quick else "rayleigh_drop3d"
    path = os.path.join(args.output, tag + ".json")
    if args.quick:
        print("*** --quick: a short TEST run (N = %d); its numbers are not the result ***" % args.N)
    if args.reanalyse:
        saved, records = pc.load_realisations(path, args.merge)
        for key in ("N", "sizes", "quick", "free", "temperature", "h"):
            setattr(args, key, saved["arguments"][key])
        wall, platform_name = saved.get("wall_seconds", float("nan")), saved.get("platform", "?")
        for other in args.merge:   # runs merged in: their wall times add (they may have overlapped)
            with open(other) as handle:
                wall += json.load(handle).get("wall_seconds", float("nan"))
    else:
        platform = pc.choose_platform(args.platform)
        platform_name = platform.getName()
        print("3D drop: lucy3d, h = %g, eps = %g, dt = %g, KE/N = %g; N_drop = %d, sizes %s; %d realisations; "
              "platform %s" % (args.h, args.eps, args.dt, args.temperature, args.N,
                               " ".join(map(str, args.sizes)), args.realisations, platform_name))
        print("machine: %s" % pc.machine_description())
        sys.stdout.flush()
        work = sum(args.sizes) * args.surface_time / args.dt + args.N * (args.equilibrate + args.free) / args.dt
        progress = pc.Progress(args.realisations * work, "3D")
        start = time.time()
        records = []
        for k in range(args.realisations):
            seed = args.seed + k
            label = "[%d/%d] " % (k + 1, args.realisations)
            surface = [surface_run(args, platform, n, 1000 * seed + n, progress, label) for n in args.sizes]
            records.append(dict(surface=surface, drop=drop_run(args, platform, seed, progress, label)))
            with open(path, "w") as handle:    # what has finished so far (--reanalyse can use it)
                json.dump(dict(arguments=vars(args), records=records, wall_seconds=time.time() - start,
                               platform=platform_name, partial=True), handle)
        progress.finish()
        wall = time.time() - start
    rows, summary = analyse(args, records)
    summary.update(wall_seconds=wall, platform=platform_name, machine=pc.machine_description())
    print("\nrun time %.0f s wall for %d realisations, platform %s" % (wall, len(records), platform_name))
    figure(args, records, rows, summary, os.path.join(args.output, tag + ".png"))
    with open(path, "w") as handle:
        json.dump(dict(arguments=vars(args), summary=summary, realisations=rows, records=records,
                       wall_seconds=wall, platform=platform_name), handle)
    print("wrote %s.png and %s.json in %s" % (tag, tag, args.output))


if __name__ == "__main__":
    main()
