#!/usr/bin/env python3
"""Rayleigh oscillations and Laplace pressure of Hoover's 2D SPH / embedded-atom drop.

W. G. Hoover, Physica A 260 (1998) 244: a 2107-particle drop (radius ~27) of the 2D model

    Phi = sum_{i<j} eps lucy2d(r_ij, 1) + sum_i (rho_i - 1)^2 / 2,   rho_i = sum_j lucy2d(r_ij, 5),

equilibrated at T = KE/N = 0.01 inside an elliptical enclosure of width:height = 1.1^2 and
then released, oscillates with the period of Rayleigh's n = 2 mode of a 2D drop,

    omega^2 = n (n^2 - 1) sigma / (rho R^3) = 6 sigma / (rho R^3),

(paper: observed period ~1400 against ~1260 predicted), and its interior pressure is the
Laplace pressure Delta P = sigma / R.

This script:
  1. starts from the hexagonal patch (number density 1) with random velocities, inside the
     smooth wall  wall_k max(0, (x/a)^2 + (y/b)^2 - 1)^2  (a CustomExternalForce, global
     parameter wall_k), a = 1.1 R0, b = R0/1.1, pi a b = pi R0^2 = N (the drop's own area);
  2. runs Gaussian isokinetic dynamics (KE/N = 0.01) to t = 1000;
  3. releases the drop: wall_k = 0 and the integrator switched (CompoundIntegrator) to plain
     velocity Verlet, and runs it freely for --free time units;
  4. records <x^2>, <y^2>, <xy> about the centre of mass (openmmdensity.reporters.inertiaMoments)
     and measures the period of q(t) = <x^2> - <y^2> three ways: a damped-cosine fit, the
     turning points and the mean-level crossings of q smoothed over 1/12 of Rayleigh's period;
  5. measures the pressure near the centre from the per-particle virials of the
     CustomDensityForce (getParticleVirials): for the set S of the ~100 particles nearest
     the centre of mass, in 2D,
         P = sum_{i in S} (KE_i + (W_i,xx + W_i,yy)/2) / sum_{i in S} (1/rho_i),
     the local form of P A = 2 KE/2 + trace(W)/2 with each particle's own area 1/rho_i;
     averaged over the free run, it is compared with sigma / R;
  6. compares the period with Rayleigh's, using sigma measured by surface_tension.py
     (examples/output/surface_tension.json, fluid) if present, and the Laplace sigma = P R.

    rayleigh_drop.py            the paper's experiment (N = 2107, t = 1000 + 4000; ~6 CPU-minutes)
    rayleigh_drop.py --quick    a short test run (N = 331, t = 100 + 700): NOT the paper's numbers
    rayleigh_drop.py --reanalyse   redo analysis and figures from the saved JSON (no simulation)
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

import openmm as mm  # noqa: E402

PAPER = dict(N=2107, radius=27.0, period_observed=1400.0, period_predicted=1260.0, sigma=0.075)


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="a short test run (N = 331, t = 100 + 700)")
    parser.add_argument("--N", type=int, help="particles (1 + 3n(n+1); default 2107)")
    parser.add_argument("--equilibrate", type=float, help="isokinetic time in the enclosure (default 1000)")
    parser.add_argument("--free", type=float, help="free time after release (default 4000)")
    parser.add_argument("--dt", type=float, default=0.1, help="time step (default 0.1, see surface_tension.py)")
    parser.add_argument("--temperature", type=float, default=0.01, help="KE/N while enclosed (0.01)")
    parser.add_argument("--aspect", type=float, default=1.1, help="a/R0 = R0/b (default 1.1: width:height 1.21)")
    parser.add_argument("--wall", type=float, default=100.0, help="wall strength k (default 100)")
    parser.add_argument("--eps", type=float, default=1.0, help="strength of the pair term (1)")
    parser.add_argument("--centre", type=int, default=100, help="particles used for the central pressure (100)")
    parser.add_argument("--sigma", type=float, help="surface tension for the prediction (default: from "
                                                    "surface_tension.json, else the paper's 0.075)")
    parser.add_argument("--platform", default="auto")
    parser.add_argument("--seed", type=int, default=27)
    parser.add_argument("--output", default=pc.OUTPUT_DIR)
    parser.add_argument("--reanalyse", action="store_true",
                        help="redo the analysis and figures of the run saved in the output folder's JSON")
    args = parser.parse_args()
    if args.N is None:
        args.N = 331 if args.quick else 2107
    if args.equilibrate is None:
        args.equilibrate = 100.0 if args.quick else 1000.0
    if args.free is None:
        args.free = 700.0 if args.quick else 4000.0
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


def fit_damped_cosine(t, q):
    """q ~ B + C t + A exp(-g t) cos(w t + phi): grid over (w, g), linear least squares for the
    rest, then a local refinement.  Returns (period, damping g, residual rms, parameters).
    q may have several columns: they are fitted with one w and g (own B, C, A, phi each)."""
    t = np.asarray(t, float) - t[0]
    q = np.asarray(q, float)
    span = t[-1]

    def solve(w, g):
        e = np.exp(-g * t)
        design = np.stack([np.ones_like(t), t, e * np.cos(w * t), e * np.sin(w * t)], 1)
        coefficients, _, _, _ = np.linalg.lstsq(design, q, rcond=None)
        residual = q - design @ coefficients
        return float((residual ** 2).mean()), coefficients

    best = None
    for w in np.linspace(2 * math.pi / span, 2 * math.pi / (span / 30), 600):
        for g in (0.0, 0.1 / span, 0.3 / span, 1.0 / span, 3.0 / span):
            value, coefficients = solve(w, g)
            if best is None or value < best[0]:
                best = (value, w, g, coefficients)
    _, w, g, _ = best
    step_w, step_g = w * 0.01, max(g, 0.1 / span) * 0.5
    for _ in range(60):   # coordinate refinement
        improved = False
        for dw, dg in ((step_w, 0), (-step_w, 0), (0, step_g), (0, -step_g)):
            if g + dg < 0:
                continue
            value, coefficients = solve(w + dw, g + dg)
            if value < best[0]:
                best = (value, w + dw, g + dg, coefficients)
                w, g = w + dw, g + dg
                improved = True
        if not improved:
            step_w *= 0.5
            step_g *= 0.5
    value, w, g, coefficients = best
    return 2 * math.pi / w, g, math.sqrt(value), (w, g, coefficients)


def half_periods(t, q, smooth=100.0, separation=250.0):
    """Times of the successive extrema of q (smoothed over `smooth` time units, to remove the
    fast sound-wave ripple), no two closer than `separation`, and of the crossings of q
    through the mean of its extrema.  Each gives half-period estimates."""
    t = np.asarray(t, float)
    q = np.asarray(q, float)
    dt = t[1] - t[0]
    width = max(1, int(round(smooth / dt)))
    kernel = np.ones(width) / width
    padded = np.r_[np.full(width, q[0]), q, np.full(width, q[-1])]
    qs = np.convolve(padded, kernel, mode="same")[width:-width]
    extrema = [(t[0], qs[0])]        # released at rest at the extreme of the enclosed shape
    for k in range(1, len(qs) - 1):
        if (qs[k] - qs[k - 1]) * (qs[k + 1] - qs[k]) < 0 and t[k] - t[0] > 0.5 * separation:
            if t[k] - extrema[-1][0] < separation:
                continue   # a ripple within `separation` of the last turning point
            extrema.append((t[k], qs[k]))
    if t[-1] - extrema[-1][0] < 0.5 * separation:
        extrema = extrema[:-1]   # a turning point at the very end is not trusted
    level = np.mean([e[1] for e in extrema]) if len(extrema) > 1 else qs.mean()
    crossings = []
    for k in range(len(qs) - 1):
        if (qs[k] - level) * (qs[k + 1] - level) < 0:
            crossing = t[k] + (level - qs[k]) * (t[k + 1] - t[k]) / (qs[k + 1] - qs[k])
            if not crossings or crossing - crossings[-1] > 0.5 * separation:
                crossings.append(crossing)
    return extrema, crossings, qs


def period_statistics(times):
    """2 x the mean and the spread of the intervals between successive times (half-periods)."""
    if len(times) < 2:
        return float("nan"), float("nan"), []
    halves = np.diff(times)
    return float(2 * halves.mean()), float(2 * halves.std(ddof=1)) if len(halves) > 1 else float("nan"), \
        halves.tolist()


def simulate(args):
    """Run the experiment; return the raw record (also what the JSON file holds)."""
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
    v0 = pc.random_velocities(x0, args.temperature, args.seed)
    drop = pc.Drop(x0, integrator, platform, velocities=v0, wall=wall, eps=args.eps)
    print("Hoover's 2D drop, N = %d, eps = %g, dt = %g, platform %s" % (n, args.eps, args.dt, drop.platform))
    print("machine: %s" % pc.machine_description())
    print("enclosure: ellipse a = %.3f, b = %.3f (a/b = %.4f), k = %g; drop area radius R0 = sqrt(N/pi) = %.3f"
          % (a, b, a / b, args.wall, r0))
    sys.stdout.flush()

    every_moment = max(1, int(round(2.0 / args.dt)))       # moments every 2 time units
    pressure_every = 5                                     # pressure every 5th moment sample
    steps_eq = int(round(args.equilibrate / args.dt))
    steps_free = int(round(args.free / args.dt))
    progress = pc.Progress((steps_eq + steps_free) * n, "rayleigh")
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
           note=lambda: "enclosed t=%.0f <x2>=%.2f <y2>=%.2f" % (record["t"][-1], record["x2"][-1], record["y2"][-1]))
    potential, pair, many_body, kinetic = drop.energies()
    wall_energy = drop.context.getState(getEnergy=True, groups={1}).getPotentialEnergy()._value
    xr, vr = drop.positions(), drop.velocities()
    xr = xr - xr.mean(0)
    angular = float((xr[:, 0] * vr[:, 1] - xr[:, 1] * vr[:, 0]).sum())   # m = 1
    record.update(release_angular_momentum=angular, release_rotation_rate=angular / float((xr ** 2).sum()))
    record.update(release_time=drop.time(), release_x=drop.positions().tolist(),
                  release_rho=drop.densities().tolist(), release_energy=potential + kinetic,
                  release_kinetic=kinetic, release_potential=potential, release_wall_energy=wall_energy,
                  enclosure=[a, b], r0=r0)
    # release: wall_k = 0 (no wall), velocity Verlet (no thermostat)
    drop.context.setParameter("wall_k", 0.0)
    integrator.setCurrentIntegrator(1)
    released[0] = True

    def sample_free(t):
        sample(t)
        if len(record["t"]) % 25 == 0:
            p, _, _, ke = drop.energies()
            record["energies"].append((t, p + ke, ke))

    pc.run(drop, steps_free, every_moment, sample_free, progress, weight=n,
           note=lambda: "free t=%.0f <x2>-<y2>=%+.3f" % (record["t"][-1], record["x2"][-1] - record["y2"][-1]))
    progress.finish()
    record.update(seconds=time.time() - start, cpu_seconds=time.process_time() - cpu_start,
                  final_x=drop.positions().tolist(), final_rho=drop.densities().tolist(),
                  platform=drop.platform, machine=pc.machine_description())
    return record


def analyse(args, record, tag):
    n = args.N
    t = np.array(record["t"])
    x2 = np.array(record["x2"])
    y2 = np.array(record["y2"])
    xy = np.array(record["xy"])
    free = np.array(record["released"], bool)
    tf, qf = t[free], (x2 - y2)[free]
    print("at release (t = %g): PE/N = %.6f, KE/N = %.5f, wall energy %.3g, <x2> = %.3f, <y2> = %.3f"
          % (record["release_time"], record["release_potential"] / n, record["release_kinetic"] / n,
             record["release_wall_energy"], x2[~free][-1], y2[~free][-1]))
    if "release_angular_momentum" in record:
        print("angular momentum at release %.3g (rotation rate L/I = %.2e: the axes would turn by %.0f degrees"
              " over the free run)" % (record["release_angular_momentum"], record["release_rotation_rate"],
                                       math.degrees(record["release_rotation_rate"] * (tf[-1] - tf[0]))))
    period_fit, damping, residual, (w, g, coefficients) = fit_damped_cosine(tf, qf)
    # both quadrupole components, <x^2> - <y^2> and 2<xy>, with one frequency: the two
    # orientations of the n = 2 mode are degenerate, and the deformation's axes do turn
    q2 = 2 * xy[free]
    period_joint, damping_joint, residual_joint, _ = fit_damped_cosine(tf, np.c_[qf, q2])
    # the fit over the first and the second half of the free run, for its spread
    half = len(tf) // 2
    period_first = fit_damped_cosine(tf[:half + half // 2], qf[:half + half // 2])[0]
    period_last = fit_damped_cosine(tf[half // 2:], qf[half // 2:])[0]
    r2_mean = float((x2[free] + y2[free]).mean())
    radius_moment = math.sqrt(2 * r2_mean)             # uniform disc: <r^2> = R^2/2
    radius_area = record["r0"]                          # pi R^2 = N at number density 1
    final_x = np.array(record["final_x"])
    p = np.array(record["pressures"])
    p_mean, p_kin, p_vir = p[:, 1].mean(), p[:, 2].mean(), p[:, 3].mean()
    # samples 10 time units apart are correlated: standard error from 10 blocks
    blocks = np.array([b.mean() for b in np.array_split(p[:, 1], 10)])
    p_err = blocks.std(ddof=1) / math.sqrt(len(blocks))
    rho_centre = float(p[:, 4].mean())
    sigma_source = "--sigma"
    sigma = args.sigma
    if sigma is None:
        path = os.path.join(args.output, "surface_tension.json")
        try:
            with open(path) as handle:
                sigma = json.load(handle)["fits"]["fluid"]["sigma"]
            sigma_source = "surface_tension.json (fluid fit)"
        except (OSError, KeyError, ValueError):
            sigma, sigma_source = PAPER["sigma"], "the paper's value (no surface_tension.json)"
    sigma_laplace = p_mean * radius_moment
    mass_density = 1.0   # m = 1 at number density 1

    def rayleigh_period(s, radius, density=mass_density):
        return 2 * math.pi * math.sqrt(density * radius ** 3 / (6 * s))

    # turning points and crossings, with smoothing / separation scaled to the expected period
    expected = rayleigh_period(sigma, radius_moment)
    extrema, crossings, q_smooth = half_periods(tf, qf, smooth=expected / 12, separation=expected / 4)
    period_extrema, spread_extrema, halves_extrema = period_statistics([e[0] for e in extrema])
    period_crossings, spread_crossings, halves_crossings = period_statistics(crossings)
    energy = np.array(record["energies"])
    drift = (energy[-1, 1] - record["release_energy"]) / n if len(energy) else float("nan")

    print("\nFree oscillation of q = <x^2> - <y^2> over t = %g ... %g (%d samples):" % (tf[0], tf[-1], len(tf)))
    print("  damped-cosine fit:  period %.0f (first / last two thirds of the run: %.0f / %.0f), amplitude %.1f,"
          " damping rate %.1e (rms residual %.1f)"
          % (period_fit, period_first, period_last, math.hypot(coefficients[2], coefficients[3]), damping, residual))
    print("  turning points:     period %.0f +- %.0f from half-periods %s"
          % (period_extrema, spread_extrema, ", ".join("%.0f" % h for h in halves_extrema)))
    print("  mean-level crossings: period %.0f +- %.0f from half-periods %s"
          % (period_crossings, spread_crossings, ", ".join("%.0f" % h for h in halves_crossings)))
    print("  joint fit of <x^2> - <y^2> and 2<xy> (one frequency): period %.0f, damping rate %.1e"
          % (period_joint, damping_joint))
    print("  2<xy> reaches %.1f against %.1f for |<x^2> - <y^2>| after the first half-period: the axes of the"
          " deformation turn" % (np.abs(q2).max(), np.abs(qf[tf > tf[0] + 0.5 * period_fit]).max()))
    print("  energy drift of the free run: %.2e per particle (KE/N at the end %.5f)"
          % (drift, energy[-1, 2] / n if len(energy) else float("nan")))
    print("\nDrop radius: sqrt(2 <r^2>) = %.3f (uniform-disc equivalent); sqrt(N/pi) = %.3f; max r = %.3f"
          % (radius_moment, radius_area, float(np.sqrt(((final_x - final_x.mean(0)) ** 2).sum(1)).max())))
    print("\nPressure of the %d particles nearest the centre (virial, averaged over %d samples of the free run):"
          % (args.centre, len(p)))
    print("  P = %.5f +- %.5f  (kinetic %.5f, virial %.5f); central rho = %.4f"
          % (p_mean, p_err, p_kin, p_vir, rho_centre))
    print("  sigma/R with sigma = %.4f from %s: %.5f   ->  Laplace sigma = P R = %.4f +- %.4f"
          % (sigma, sigma_source, sigma / radius_moment, sigma_laplace, p_err * radius_moment))
    print("\nRayleigh's period 2 pi sqrt(rho R^3 / (6 sigma)), mass density rho = 1 (number density 1, m = 1)"
          "\nor the drop's mean, rho = N / (pi R^2):")
    short = sigma_source.split(" (")[0]
    mean_density = lambda radius: n / (math.pi * radius ** 2)
    rows = [("sigma %.4f (%s), R = %.2f, rho = 1" % (sigma, short, radius_moment),
             rayleigh_period(sigma, radius_moment)),
            ("sigma %.4f (%s), R = %.2f, rho = N/(pi R^2) = %.3f" % (sigma, short, radius_moment,
                                                                   mean_density(radius_moment)),
             rayleigh_period(sigma, radius_moment, mean_density(radius_moment))),
            ("sigma %.4f (%s), R = sqrt(N/pi) = %.2f, rho = 1" % (sigma, short, radius_area),
             rayleigh_period(sigma, radius_area)),
            ("sigma %.4f (Laplace, this run), R = %.2f, rho = 1" % (sigma_laplace, radius_moment),
             rayleigh_period(sigma_laplace, radius_moment) if sigma_laplace > 0 else float("nan")),
            ("paper's sigma 0.075, R = 27, rho = 1", rayleigh_period(0.075, 27.0)),
            ("paper's sigma 0.075, R = 27, rho = 2107/(pi R^2) = %.3f" % (2107 / (math.pi * 27.0 ** 2)),
             rayleigh_period(0.075, 27.0, 2107 / (math.pi * 27.0 ** 2)))]
    for label, value in rows:
        print("  %-70s %6.0f" % (label, value))
    print("  measured: fit %.0f, joint fit %.0f, turning points %.0f, crossings %.0f"
          % (period_fit, period_joint, period_extrema, period_crossings))
    print("  paper: N = 2107, R ~ 27, observed ~1400, predicted ~1260")
    print("\nrun time %.0f s wall, %.0f s CPU, platform %s" % (record["seconds"], record["cpu_seconds"], record["platform"]))

    # ------------------------------------------------------------- figures
    plt = pc.pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    axes[0].plot(t, x2, label="<x$^2$>", color="tab:blue")
    axes[0].plot(t, y2, label="<y$^2$>", color="tab:red")
    axes[0].axvline(record["release_time"], color="k", ls=":", lw=1)
    axes[0].set_ylabel("second moment about the COM")
    axes[0].legend()
    axes[0].set_title("N = %d: enclosed (isokinetic, T = %g) until t = %g, then free%s"
                      % (n, args.temperature, record["release_time"], "  [--quick test run]" if args.quick else ""))
    s0 = tf - tf[0]
    model = (coefficients[0] + coefficients[1] * s0
             + np.exp(-g * s0) * (coefficients[2] * np.cos(w * s0) + coefficients[3] * np.sin(w * s0)))
    axes[1].plot(t, x2 - y2, color="tab:purple", label="<x$^2$> - <y$^2$>")
    axes[1].plot(t, 2 * xy, color="0.6", lw=0.8, label="2<xy>")
    axes[1].plot(tf, model, "k--", lw=1, label="damped-cosine fit: period %.0f" % period_fit)
    axes[1].plot([e[0] for e in extrema], [e[1] for e in extrema], "ko", ms=4,
                 label="turning points: period %.0f" % period_extrema)
    axes[1].axvline(record["release_time"], color="k", ls=":", lw=1)
    axes[1].set_xlabel("time")
    axes[1].set_ylabel("<x$^2$> - <y$^2$>")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, tag + ".png"), dpi=120)

    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    a, b = record["enclosure"]
    for ax, (title, x, rho) in zip(axes, (("at release, t = %g" % record["release_time"], np.array(record["release_x"]),
                                            np.array(record["release_rho"])),
                                           ("end of the free run, t = %g" % t[-1], final_x, np.array(record["final_rho"])))):
        sc = ax.scatter(x[:, 0], x[:, 1], c=rho, s=4 if n > 1000 else 12, cmap="viridis", vmin=0.4, vmax=1.1)
        ax.set_aspect("equal")
        ax.set_title(title)
        if ax is axes[0]:
            th = np.linspace(0, 2 * math.pi, 200)
            ax.plot(a * np.cos(th), b * np.sin(th), "r-", lw=0.8, label="enclosure")
            ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(sc, ax=axes, label="rho")
    fig.savefig(os.path.join(args.output, tag + "_snapshots.png"), dpi=120)
    return dict(period_fit=period_fit, period_fit_first=period_first, period_fit_last=period_last,
                period_joint_fit=period_joint, damping_joint=damping_joint,
                period_turning_points=period_extrema, period_turning_points_spread=spread_extrema,
                half_periods_turning_points=halves_extrema, period_crossings=period_crossings,
                half_periods_crossings=halves_crossings, damping=damping, radius_moment=radius_moment,
                radius_area=radius_area, pressure=p_mean, pressure_error=p_err, pressure_kinetic=p_kin,
                pressure_virial=p_vir, rho_centre=rho_centre, sigma=sigma, sigma_source=sigma_source,
                sigma_laplace=sigma_laplace, predictions={label: value for label, value in rows},
                energy_drift=drift)


def main():
    args = parse_arguments()
    os.makedirs(args.output, exist_ok=True)
    tag = "rayleigh_drop_quick" if args.quick else "rayleigh_drop"
    if args.quick:
        print("*** --quick: a short TEST run (N = %d, t = %g + %g); its numbers are not the paper's "
              "experiment ***" % (args.N, args.equilibrate, args.free))
    path = os.path.join(args.output, tag + ".json")
    if args.reanalyse:
        with open(path) as handle:
            saved = json.load(handle)
        record = saved["record"]
        for key in ("N", "temperature", "quick"):
            setattr(args, key, saved["arguments"][key])
        print("re-analysing the run saved in %s (N = %d, %s)" % (path, args.N, record["machine"]))
    else:
        record = simulate(args)
    results = analyse(args, record, tag)
    with open(path, "w") as handle:
        json.dump(dict(arguments=vars(args), results=results, record=record), handle)
    print("wrote %s.png, %s_snapshots.png, %s.json in %s" % (tag, tag, tag, args.output))


if __name__ == "__main__":
    main()
