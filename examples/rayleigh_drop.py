#!/usr/bin/env python3
"""Rayleigh oscillations and Laplace pressure of Hoover's 2D SPH / embedded-atom drop, over
independent realisations.

W. G. Hoover, Physica A 260 (1998) 244: a 2107-particle drop (radius ~27) of the 2D model

    Phi = sum_{i<j} eps lucy2d(r_ij, 1) + sum_i (rho_i - 1)^2 / 2,   rho_i = sum_j lucy2d(r_ij, 5),

equilibrated at T = KE/N = 0.01 inside an elliptical enclosure of width:height = 1.1^2 and
then released, oscillates with the period of Rayleigh's n = 2 mode of a 2D drop,

    omega^2 = n (n^2 - 1) sigma / (rho R^3) = 6 sigma / (rho R^3),

(paper: observed period ~1400 against ~1260 predicted), and its interior pressure is the
Laplace pressure Delta P = sigma / R.

Each realisation (its own seed for the initial velocities):
  1. starts from the hexagonal patch (number density 1) with random velocities, inside the
     smooth wall  wall_k max(0, (x/a)^2 + (y/b)^2 - 1)^2  (a CustomExternalForce, global
     parameter wall_k), a = 1.1 R0, b = R0/1.1, pi a b = pi R0^2 = N (the drop's own area);
  2. runs Gaussian isokinetic dynamics (KE/N = 0.01) for --equilibrate time units;
  3. releases the drop: wall_k = 0, the total momentum and angular momentum removed from the
     velocities, and the integrator switched (CompoundIntegrator) to plain velocity Verlet;
     it runs freely for --free time units;
  4. records the second moments <x^2>, <y^2>, <xy> about the centre of mass and measures the
     period of the l = 2 mode with drop_modes.period_2d: both components of
     Q = <x^2> - <y^2> + 2i<xy>, in the frame of the drop's matter (not turning: no angular
     momentum), fitted with one frequency, which makes it independent of the drop's
     orientation and of whether the mode stands or travels; the old estimator (a damped
     cosine fitted to <x^2> - <y^2> alone) is printed beside it;
  5. measures the pressure near the centre from the per-particle virials (getParticleVirials):
     for the ~100 particles S nearest the centre of mass,
         P = sum_{i in S} (KE_i + (W_i,xx + W_i,yy)/2) / sum_{i in S} (1/rho_i);
  6. measures the drop's radius R = sqrt(2 <r^2>) (uniform-disc equivalent) and mean density
     rho = N / (pi R^2) (m = 1), and Rayleigh's period 2 pi sqrt(rho R^3 / (6 sigma)) with
     sigma from surface_tension.py (examples/output/surface_tension.json: the mean over its
     realisations) and with the Laplace sigma = P R of the same drop.
The headline numbers are means over the realisations with the standard error of the mean
(their spread / sqrt(K)); each realisation's numbers are in the JSON file.

    rayleigh_drop.py                  4 realisations of the paper's experiment (N = 2107,
                                      t = 500 + 3000; ~2.5 CPU-minutes each on the CPU kernel)
    rayleigh_drop.py --full           16 realisations, t = 1000 + 6000
    rayleigh_drop.py --quick          a short test run (N = 217, t = 50 + 500): NOT the paper's numbers
    rayleigh_drop.py --reanalyse      redo analysis and figures from the saved JSON (no simulation)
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

PAPER = dict(N=2107, radius=27.0, period_observed=1400.0, period_predicted=1260.0, sigma=0.075)


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a short test run (N = 217, t = 50 + 500)")
    parser.add_argument("--full", action="store_true", help="publication-grade: 16 realisations, t = 1000 + 6000")
    parser.add_argument("--realisations", type=int, help="independent realisations (default 4; --full 16)")
    parser.add_argument("--threads", type=int, help="CPU platform threads (default: OpenMM's choice)")
    parser.add_argument("--N", type=int, help="particles (1 + 3n(n+1); default 2107)")
    parser.add_argument("--equilibrate", type=float, help="isokinetic time in the enclosure (default 500; --full 1000)")
    parser.add_argument("--free", type=float, help="free time after release (default 3000; --full 6000)")
    parser.add_argument("--dt", type=float, default=0.1, help="time step (default 0.1, see surface_tension.py)")
    parser.add_argument("--temperature", type=float, default=0.01, help="KE/N while enclosed (0.01)")
    parser.add_argument("--aspect", type=float, default=1.1, help="a/R0 = R0/b (default 1.1: width:height 1.21)")
    parser.add_argument("--wall", type=float, default=100.0, help="wall strength k (default 100)")
    parser.add_argument("--eps", type=float, default=1.0, help="strength of the pair term (1)")
    parser.add_argument("--centre", type=int, default=100, help="particles used for the central pressure (100)")
    parser.add_argument("--sigma", type=float, help="surface tension for the prediction (default: from "
                                                    "surface_tension.json, else the paper's 0.075)")
    parser.add_argument("--platform", default="auto")
    parser.add_argument("--seed", type=int, default=27, help="realisation k uses seed + k (default 27)")
    parser.add_argument("--output", default=pc.OUTPUT_DIR)
    parser.add_argument("--reanalyse", action="store_true",
                        help="redo the analysis and figures of the run saved in the output folder's JSON")
    parser.add_argument("--merge", nargs="+", default=[], metavar="JSON",
                        help="with --reanalyse: add the realisations saved in these JSON files (other seeds)")
    args = parser.parse_args()
    if args.N is None:
        args.N = 217 if args.quick else 2107
    if args.equilibrate is None:
        args.equilibrate = 50.0 if args.quick else (1000.0 if args.full else 500.0)
    if args.free is None:
        args.free = 500.0 if args.quick else (6000.0 if args.full else 3000.0)
    if args.realisations is None:
        args.realisations = 16 if args.full else 4
    if args.realisations < 1:
        parser.error("--realisations must be at least 1")
    return args


def central_pressure(drop, count):
    """Virial pressure of the `count` particles nearest the centre of mass (2D, m = 1)."""
    x = drop.positions()
    v = drop.velocities()
    r = np.sqrt(((x - x.mean(0)) ** 2).sum(1))
    chosen = np.argsort(r)[:count]
    w = drop.virials()[chosen]
    rho = drop.densities()[chosen]
    kinetic = 0.5 * (v[chosen] ** 2).sum()
    virial = 0.5 * (w[:, 0] + w[:, 1]).sum()
    area = (1.0 / rho).sum()
    return (kinetic + virial) / area, kinetic / area, virial / area, float(rho.mean())


def simulate(args, seed, progress, label=""):
    """Run one realisation; return its raw record (also what the JSON file holds)."""
    n = args.N
    platform = pc.choose_platform(args.platform)
    x0 = pc.hexagonal_patch(n)
    r0 = math.sqrt(n / math.pi)
    a, b = args.aspect * r0, r0 / args.aspect
    wall = mm.CustomExternalForce("wall_k*max(0, (x/wall_a)^2 + (y/wall_b)^2 - 1)^2")
    wall.addGlobalParameter("wall_k", args.wall)
    wall.addGlobalParameter("wall_a", a)
    wall.addGlobalParameter("wall_b", b)
    for i in range(n):
        wall.addParticle(i, [])
    integrator = mm.CompoundIntegrator()
    integrator.addIntegrator(pc.isokinetic_integrator(args.dt, args.temperature))
    integrator.addIntegrator(pc.damped_integrator(args.dt, 0.0))   # gamma = 0: velocity Verlet
    integrator.setCurrentIntegrator(0)
    v0 = pc.random_velocities(x0, args.temperature, seed)
    properties = {"Threads": str(args.threads)} if args.threads and platform.getName() == "CPU" else None
    drop = pc.Drop(x0, integrator, platform, velocities=v0, wall=wall, eps=args.eps, properties=properties)

    every_moment = max(1, int(round(2.0 / args.dt)))       # moments every 2 time units
    pressure_every = 5                                     # pressure every 5th moment sample
    steps_eq = int(round(args.equilibrate / args.dt))
    steps_free = int(round(args.free / args.dt))
    record = dict(t=[], x2=[], y2=[], xy=[], released=[], pressures=[], energies=[])
    released = [False]

    def sample(t):
        x = drop.positions()
        x2, y2, xy = pc.openmmdensity.reporters.inertiaMoments(np.c_[x, np.zeros(len(x))])
        record["t"].append(t)
        record["x2"].append(x2)
        record["y2"].append(y2)
        record["xy"].append(xy)
        record["released"].append(released[0])
        if released[0] and len(record["t"]) % pressure_every == 0:
            record["pressures"].append((t,) + central_pressure(drop, args.centre))

    start = time.time()
    cpu_start = time.process_time()
    sample(0.0)
    pc.run(drop, steps_eq, every_moment, sample, progress, weight=n,
           note=lambda: label + "enclosed t=%.0f <x2>=%.2f <y2>=%.2f" % (record["t"][-1], record["x2"][-1], record["y2"][-1]))
    potential, pair, many_body, kinetic = drop.energies()
    wall_energy = drop.context.getState(getEnergy=True, groups={1}).getPotentialEnergy()._value
    xr, vr = drop.positions(), drop.velocities()
    xr = xr - xr.mean(0)
    angular = float((xr[:, 0] * vr[:, 1] - xr[:, 1] * vr[:, 0]).sum())   # m = 1
    record.update(release_angular_momentum=angular, release_rotation_rate=angular / float((xr ** 2).sum()))
    keep_snapshots = seed == args.seed     # the first realisation's snapshots, for the figure
    record.update(release_time=drop.time(), release_x=drop.positions().tolist() if keep_snapshots else None,
                  release_rho=drop.densities().tolist() if keep_snapshots else None, release_energy=potential + kinetic,
                  release_kinetic=kinetic, release_potential=potential, release_wall_energy=wall_energy,
                  enclosure=[a, b], r0=r0)
    # release: wall_k = 0 (no wall), no momentum, no angular momentum, velocity Verlet (no thermostat)
    drop.context.setParameter("wall_k", 0.0)
    vr = vr - vr.mean(0)
    rotation = angular / float((xr ** 2).sum())
    vr = vr - rotation * np.stack([-xr[:, 1], xr[:, 0]], 1)
    drop.context.setVelocities(pc.to_vec3(vr))
    record["release_kinetic_after_removal"] = 0.5 * float((vr ** 2).sum())
    integrator.setCurrentIntegrator(1)
    released[0] = True

    def sample_free(t):
        sample(t)
        if len(record["t"]) % 25 == 0:
            p, _, _, ke = drop.energies()
            record["energies"].append((t, p + ke, ke))

    pc.run(drop, steps_free, every_moment, sample_free, progress, weight=n,
           note=lambda: label + "free t=%.0f <x2>-<y2>=%+.3f" % (record["t"][-1], record["x2"][-1] - record["y2"][-1]))
    record.update(seed=seed, seconds=time.time() - start, cpu_seconds=time.process_time() - cpu_start,
                  final_x=drop.positions().tolist() if keep_snapshots else None,
                  final_rho=drop.densities().tolist() if keep_snapshots else None,
                  platform=drop.platform, machine=pc.machine_description())
    return record


def rayleigh_period_2d(sigma, radius, density):
    """Rayleigh's n = 2 period of a 2D drop: omega^2 = 6 sigma / (rho R^3)."""
    return 2 * math.pi * math.sqrt(density * radius ** 3 / (6 * sigma)) if sigma > 0 else float("nan")


def surface_tension_from_file(args):
    """(sigma, its standard error, where from): --sigma, else surface_tension.json's fluid
    mean over realisations, else the paper's 0.075 (error 0)."""
    if args.sigma is not None:
        return args.sigma, 0.0, "--sigma"
    path = os.path.join(args.output, "surface_tension_quick.json" if args.quick else "surface_tension.json")
    try:
        with open(path) as handle:
            fluid = json.load(handle)["fits"]["fluid"]
        error = fluid.get("sigma_sem", fluid.get("sigma_error", 0.0))
        return fluid["sigma"], error, "surface_tension.json (fluid, %s realisations)" % fluid.get("realisations", 1)
    except (OSError, KeyError, ValueError):
        return PAPER["sigma"], 0.0, "the paper's value (no surface_tension.json)"


def analyse_one(args, record, sigma):
    """One realisation's numbers (a flat dict of floats)."""
    n = args.N
    t = np.array(record["t"])
    free = np.array(record["released"], bool)
    tf = t[free]
    x2, y2, xy = (np.array(record[k])[free] for k in ("x2", "y2", "xy"))
    # the drop's angular momentum is removed at release and Verlet conserves it: its matter
    # does not turn (rate 0); the axes may still appear to turn (a travelling part of the mode)
    mode = drop_modes.period_2d(tf, x2, y2, xy, rate=0.0)
    apparent_turn = drop_modes.principal_frame_amplitude(tf, drop_modes.quadrupole_2d(x2, y2, xy))[2]
    old = drop_modes.fit_damped_cosine(tf, x2 - y2)[0]
    radius = math.sqrt(2 * float((x2 + y2).mean()))       # uniform disc: <r^2> = R^2/2
    density = n / (math.pi * radius ** 2)                  # m = 1
    p = np.array(record["pressures"])
    blocks = np.array([b.mean() for b in np.array_split(p[:, 1], 10)])
    pressure, pressure_error = float(p[:, 1].mean()), float(blocks.std(ddof=1) / math.sqrt(len(blocks)))
    sigma_laplace = pressure * radius
    energy = np.array(record["energies"])
    predicted = rayleigh_period_2d(sigma, radius, density)
    predicted_laplace = rayleigh_period_2d(sigma_laplace, radius, density)
    return dict(seed=record["seed"], period=mode["period"], damping=mode["damping"], rotation_rate=apparent_turn,
                period_old_estimator=old, radius=radius, density=density, rho_centre=float(p[:, 4].mean()),
                pressure=pressure, pressure_error=pressure_error, sigma_laplace=sigma_laplace,
                predicted=predicted, ratio=mode["period"] / predicted,
                predicted_laplace=predicted_laplace, ratio_laplace=mode["period"] / predicted_laplace,
                release_angular_momentum=record["release_angular_momentum"],
                energy_drift=float((energy[-1, 1] - energy[0, 1]) / n) if len(energy) > 1 else float("nan"),
                seconds=record["seconds"], cpu_seconds=record["cpu_seconds"])


def summarise(args, rows, sigma, sigma_error, sigma_source):
    """Means and standard errors over the realisations, printed; returns the summary dict."""
    summary = dict(realisations=len(rows), sigma_surface=sigma, sigma_surface_error=sigma_error,
                   sigma_source=sigma_source)
    for key in ("period", "period_old_estimator", "radius", "density", "pressure", "sigma_laplace",
                "predicted", "ratio", "ratio_laplace", "rotation_rate", "damping", "energy_drift"):
        mean, error = drop_modes.mean_and_error([r[key] for r in rows])
        summary[key], summary[key + "_sem"] = mean, error
    # ratio = period / predicted with predicted ~ sigma^-1/2: sigma's own error adds
    # (1/2) d sigma / sigma in quadrature to the spread over the drops
    relative = 0.5 * sigma_error / sigma if sigma > 0 else 0.0
    summary["ratio_error"] = math.hypot(summary["ratio_sem"], relative * summary["ratio"])
    summary["ratio_sigmas_from_1"] = (summary["ratio"] - 1) / summary["ratio_error"] \
        if summary["ratio_error"] > 0 else float("nan")
    summary["laplace_sigma_sigmas_from_surface"] = (summary["sigma_laplace"] - sigma) / math.hypot(
        summary["sigma_laplace_sem"], sigma_error) if len(rows) > 1 else float("nan")
    print("\n%4s %6s %8s %8s %9s %7s %7s %9s %8s %9s %7s %8s %6s"
          % ("k", "seed", "period", "old est", "axes turn", "R", "rho", "P", "sigma_L", "predicted", "ratio",
             "ratio_L", "wall"))
    for k, r in enumerate(rows):
        print("%4d %6d %8.0f %8.0f %9.3f %7.3f %7.4f %9.6f %8.4f %9.0f %7.3f %8.3f %6.0f"
              % (k, r["seed"], r["period"], r["period_old_estimator"], r["rotation_rate"] * args.free, r["radius"],
                 r["density"], r["pressure"], r["sigma_laplace"], r["predicted"], r["ratio"], r["ratio_laplace"],
                 r["seconds"]))
    pm = lambda key, f="%.4g": (f + " +- " + f) % (summary[key], summary[key + "_sem"])
    print("\nOver %d realisations (mean +- standard error of the mean):" % len(rows))
    print("  period (both components of Q)  %s   [old <x^2>-<y^2> fit: %s]" % (pm("period", "%.0f"),
                                                                        pm("period_old_estimator", "%.0f")))
    print("  radius sqrt(2<r^2>)      %s,  rho = N/(pi R^2) = %s" % (pm("radius", "%.3f"), pm("density", "%.4f")))
    print("  central pressure         %s,  Laplace sigma = P R = %s" % (pm("pressure", "%.5f"),
                                                                       pm("sigma_laplace", "%.4f")))
    print("  sigma (surface energy)   %.4f +- %.4f  from %s" % (sigma, sigma_error, sigma_source))
    print("  Rayleigh 2 pi sqrt(rho R^3 / (6 sigma)): %s" % pm("predicted", "%.0f"))
    print("  observed / predicted     %.3f +- %.3f  (%.1f standard errors from 1)"
          % (summary["ratio"], summary["ratio_error"], summary["ratio_sigmas_from_1"]))
    print("  ... with the Laplace sigma of the same drops: %s" % pm("ratio_laplace", "%.3f"))
    print("  paper: N = 2107, R ~ 27, observed ~1400, predicted ~1260 (ratio ~1.11)")
    return summary


def figures(args, records, rows, summary, tag):
    plt = pc.pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7.5))
    for k, record in enumerate(records):
        t = np.array(record["t"])
        free = np.array(record["released"], bool)
        tf = t[free]
        x2, y2, xy = (np.array(record[key])[free] for key in ("x2", "y2", "xy"))
        mode = drop_modes.period_2d(tf, x2, y2, xy, rate=0.0)
        w, g, c = mode["fit"]
        c = c[:, 0]
        s0 = tf - tf[0]
        line, = axes[0].plot(tf, mode["signal"], lw=0.8, label="k = %d: period %.0f" % (k, rows[k]["period"])
                             if k < 8 else None)
        axes[0].plot(tf, c[0] + c[1] * s0 + np.exp(-g * s0) * (c[2] * np.cos(w * s0) + c[3] * np.sin(w * s0)),
                     "--", lw=0.8, color=line.get_color())
    axes[0].set_xlabel("time")
    axes[0].set_ylabel("<x$^2$> - <y$^2$> (axes of the release) and fit")
    axes[0].set_title("N = %d, free after t = %g: %d realisations%s" % (args.N, args.equilibrate, len(records),
                                                                       "  [--quick test run]" if args.quick else ""))
    axes[0].legend(fontsize=7, ncol=2)
    k = np.arange(len(rows))
    axes[1].plot(k, [r["period"] for r in rows], "o", color="tab:blue", label="observed (both quadrupole components)")
    axes[1].plot(k, [r["period_old_estimator"] for r in rows], "x", color="0.5", label="old <x$^2$>-<y$^2$> fit")
    axes[1].plot(k, [r["predicted"] for r in rows], "s", mfc="none", color="tab:red",
                 label="Rayleigh, sigma = %.4f" % summary["sigma_surface"])
    for key, colour in (("period", "tab:blue"), ("predicted", "tab:red")):
        axes[1].axhspan(summary[key] - summary[key + "_sem"], summary[key] + summary[key + "_sem"],
                        color=colour, alpha=0.15)
    axes[1].axhline(PAPER["period_observed"], color="tab:blue", ls=":", lw=1, label="paper: observed ~1400")
    axes[1].axhline(PAPER["period_predicted"], color="tab:red", ls=":", lw=1, label="paper: predicted ~1260")
    axes[1].set_xlabel("realisation")
    axes[1].set_ylabel("period")
    axes[1].set_title("observed / predicted = %.3f +- %.3f" % (summary["ratio"], summary["ratio_error"]))
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, tag + ".png"), dpi=120)
    first = records[0]
    if first.get("release_x") and first.get("final_x"):
        fig, axes = plt.subplots(1, 2, figsize=(11, 5))
        a, b = first["enclosure"]
        for ax, (title, x, rho) in zip(axes, (("at release, t = %g" % first["release_time"],
                                                np.array(first["release_x"]), np.array(first["release_rho"])),
                                               ("end of the free run, t = %g" % first["t"][-1],
                                                np.array(first["final_x"]), np.array(first["final_rho"])))):
            sc = ax.scatter(x[:, 0], x[:, 1], c=rho, s=4 if args.N > 1000 else 12, cmap="viridis", vmin=0.4, vmax=1.1)
            ax.set_aspect("equal")
            ax.set_title(title)
            if ax is axes[0]:
                th = np.linspace(0, 2 * math.pi, 200)
                ax.plot(a * np.cos(th), b * np.sin(th), "r-", lw=0.8, label="enclosure")
                ax.legend(loc="upper right", fontsize=8)
        fig.colorbar(sc, ax=axes, label="rho")
        fig.savefig(os.path.join(args.output, tag + "_snapshots.png"), dpi=120)


def main():
    args = parse_arguments()
    os.makedirs(args.output, exist_ok=True)
    tag = "rayleigh_drop_quick" if args.quick else "rayleigh_drop"
    if args.quick:
        print("*** --quick: a short TEST run (N = %d, t = %g + %g); its numbers are not the paper's "
              "experiment ***" % (args.N, args.equilibrate, args.free))
    path = os.path.join(args.output, tag + ".json")
    if args.reanalyse:
        saved, records = pc.load_realisations(path, args.merge)
        for key in ("N", "temperature", "quick", "equilibrate", "free", "realisations", "seed"):
            setattr(args, key, saved["arguments"][key])
        print("re-analysing the %d realisations saved in %s (N = %d, %s)"
              % (len(records), path, args.N, records[0]["machine"]))
        wall = saved.get("wall_seconds", float("nan"))
        for other in args.merge:   # runs merged in: their wall times add (they may have overlapped)
            with open(other) as handle:
                wall += json.load(handle).get("wall_seconds", float("nan"))
    else:
        platform = pc.choose_platform(args.platform)
        print("Hoover's 2D drop, N = %d, eps = %g, dt = %g, t = %g enclosed + %g free, %d realisations, platform %s"
              % (args.N, args.eps, args.dt, args.equilibrate, args.free, args.realisations, platform.getName()))
        print("machine: %s" % pc.machine_description())
        r0 = math.sqrt(args.N / math.pi)
        print("enclosure: ellipse a = %.3f, b = %.3f (a/b = %.4f), k = %g; R0 = sqrt(N/pi) = %.3f"
              % (args.aspect * r0, r0 / args.aspect, args.aspect ** 2, args.wall, r0))
        sys.stdout.flush()
        steps = int(round(args.equilibrate / args.dt)) + int(round(args.free / args.dt))
        progress = pc.Progress(args.realisations * steps * args.N, "rayleigh")
        start = time.time()
        records = []
        for k in range(args.realisations):
            records.append(simulate(args, args.seed + k, progress, label="[%d/%d] " % (k + 1, args.realisations)))
            with open(path, "w") as handle:   # what has finished so far (--reanalyse can use it)
                json.dump(dict(arguments=vars(args), records=records, wall_seconds=time.time() - start,
                               partial=True), handle)
        progress.finish()
        wall = time.time() - start
    sigma, sigma_error, sigma_source = surface_tension_from_file(args)
    rows = [analyse_one(args, record, sigma) for record in records]
    summary = summarise(args, rows, sigma, sigma_error, sigma_source)
    summary.update(wall_seconds=wall, platform=records[0]["platform"], machine=records[0]["machine"])
    print("\nrun time %.0f s wall for %d realisations, platform %s" % (wall, len(records), records[0]["platform"]))
    figures(args, records, rows, summary, tag)
    with open(path, "w") as handle:
        json.dump(dict(arguments=vars(args), summary=summary, realisations=rows, records=records,
                       wall_seconds=wall), handle)
    print("wrote %s.png, %s_snapshots.png, %s.json in %s" % (tag, tag, tag, args.output))


if __name__ == "__main__":
    main()
