#!/usr/bin/env python3
"""Static and fluid structures of Hoover's 2D SPH / embedded-atom drops: surface layering.

W. G. Hoover, Physica A 260 (1998) 244, shows 1261-particle drops of the model

    Phi = sum_{i<j} eps w(r_ij; 1) + sum_i (rho_i - 1)^2 / 2,   rho_i = sum_j w(r_ij; h = 5),

with Monaghan's cubic-spline kernel (eps = 1/8 for the static structure, eps = 1 for the
fluid) and Lucy's kernel (eps = 1): the particles arrange themselves in layers (lamellae)
parallel to the surface.  Four runs of N = 1261, each from the hexagonal patch (number
density 1) with random velocities at KE/N = 0.01:

    Monaghan, eps = 1/8, damped  (dv/dt = F/m - 0.1 v, to t = 1000: a static structure)
    Monaghan, eps = 1,   fluid   (Gaussian isokinetic, KE/N = 0.01, snapshot at t = 1000)
    Lucy,     eps = 1,   damped
    Lucy,     eps = 1,   fluid

Each is drawn coloured by rho_i (CustomDensityForce.getDensities), with the number density
against depth below the surface (distance to the convex hull) below it: layers parallel to
the surface show as peaks, the depleted band behind the outer layers as a dip.

    structures.py                 N = 1261, t = 1000 per run (a few CPU-minutes)
    structures.py --time 200      shorter runs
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

RUNS = [
    dict(label="Monaghan h=5, eps=1/8, damped", kernel="monaghan2d", eps=0.125, mode="damped"),
    dict(label="Monaghan h=5, eps=1, fluid T=0.01", kernel="monaghan2d", eps=1.0, mode="fluid"),
    dict(label="Lucy h=5, eps=1, damped", kernel="lucy2d", eps=1.0, mode="damped"),
    dict(label="Lucy h=5, eps=1, fluid T=0.01", kernel="lucy2d", eps=1.0, mode="fluid"),
]


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--N", type=int, default=1261, help="particles, 1 + 3n(n+1) (default 1261)")
    parser.add_argument("--time", type=float, default=1000.0, help="length of each run (default 1000)")
    parser.add_argument("--dt", type=float, default=0.1, help="time step (default 0.1)")
    parser.add_argument("--gamma", type=float, default=0.1, help="damping rate of the static runs (0.1)")
    parser.add_argument("--temperature", type=float, default=0.01, help="KE/N (default 0.01)")
    parser.add_argument("--platform", default="auto")
    parser.add_argument("--seed", type=int, default=1261)
    parser.add_argument("--output", default=pc.OUTPUT_DIR)
    return parser.parse_args()


def convex_hull(points):
    """Vertices of the convex hull of 2D points, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(map(tuple, points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def depth_profile(x, bin_width=0.2, max_depth=12.0):
    """Each particle's depth below the surface (distance to the convex hull's boundary) and the
    number of particles per unit area against depth, n(d) = counts / (perimeter(d) * bin): layers
    parallel to the surface show as peaks, a depleted band as a dip."""
    hull = convex_hull(x)
    a, b = hull, np.roll(hull, -1, axis=0)
    edge = b - a
    length = np.sqrt((edge ** 2).sum(1))
    # distance of every particle to every edge segment
    rel = x[:, None, :] - a[None, :, :]
    s = np.clip((rel * edge[None]).sum(-1) / length[None] ** 2, 0, 1)
    nearest = a[None] + s[..., None] * edge[None]
    depth = np.sqrt(((x[:, None, :] - nearest) ** 2).sum(-1)).min(1)
    perimeter = length.sum()
    area = 0.5 * abs((a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]).sum())
    max_depth = min(max_depth, 0.8 * math.sqrt(area / math.pi))
    edges = np.arange(0, max_depth + bin_width, bin_width)
    counts, _ = np.histogram(depth, edges)
    centres = 0.5 * (edges[1:] + edges[:-1])
    # area of the region deeper than d inside a convex shape, A - P d + pi d^2 (Steiner; exact
    # for a disc, and for a convex polygon while its inner parallel body keeps every edge)
    inside = lambda d: area - perimeter * d + math.pi * d * d
    return centres, counts / (inside(edges[:-1]) - inside(edges[1:])), depth, area


def band_statistics(centres, density):
    """The lowest n(d) between depth 1.5 and 6 (the gap behind the surface layers), smoothed
    over 0.6, relative to the mean n(d) deeper than 6; and its depth."""
    interior = density[centres > 6].mean()
    window = (centres > 1.5) & (centres < 6)
    # smooth over 0.6 units so single empty bins between lattice rows do not count as a gap
    smooth = np.convolve(density, np.ones(3) / 3, mode="same")
    k = np.argmin(np.where(window, smooth, np.inf))
    return float(smooth[k] / interior), float(centres[k]), float(interior)


def main():
    args = parse_arguments()
    os.makedirs(args.output, exist_ok=True)
    platform = pc.choose_platform(args.platform)
    n = args.N
    x0 = pc.hexagonal_patch(n)
    print("Structures of 2D drops: N = %d, h = 5, pair range 1, dt = %g, t = %g per run, platform %s"
          % (n, args.dt, args.time, platform.getName()))
    print("machine: %s" % pc.machine_description())
    steps = int(round(args.time / args.dt))
    progress = pc.Progress(len(RUNS) * steps * n, "structures")
    results = []
    start = time.time()
    cpu_start = time.process_time()
    for run in RUNS:
        v0 = pc.random_velocities(x0, args.temperature, args.seed)
        if run["mode"] == "damped":
            integrator = pc.damped_integrator(args.dt, args.gamma)
        else:
            integrator = pc.isokinetic_integrator(args.dt, args.temperature)
        drop = pc.Drop(x0, integrator, platform, velocities=v0, kernel=run["kernel"], eps=run["eps"])
        began = time.time()
        last = {}

        def sample(t):
            last["t"] = t
        pc.run(drop, steps, max(1, int(round(10 / args.dt))), sample, progress, weight=n,
               note=lambda: "%s t=%.0f" % (run["label"], last.get("t", 0)))
        x = drop.positions()
        rho = drop.densities()
        potential, pair, many_body, kinetic = drop.energies()
        centres, density, depth, area = depth_profile(x)
        gap, gap_depth, interior = band_statistics(centres, density)
        r = np.sqrt(((x - x.mean(0)) ** 2).sum(1))
        distances = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
        np.fill_diagonal(distances, np.inf)
        nearest = distances.min(1)
        results.append(dict(run=run, x=x, rho=rho, centres=centres, density=density, r=r, depth=depth,
                            potential=potential / n, pair=pair / n, many_body=many_body / n, kinetic=kinetic / n,
                            gap=gap, gap_depth=gap_depth, interior=interior, area=area,
                            rho_surface=float(rho[depth < 0.5].mean()),
                            rho_band=float(rho[(depth > 0.5) & (depth < gap_depth - 0.5)].mean()),
                            nearest_mean=float(nearest.mean()),
                            nearest_min=float(nearest.min()), seconds=time.time() - began))
    progress.finish()

    print("\n%-34s %9s %9s %9s %8s %7s %7s %7s %7s %6s %6s %5s" % (
        "run", "PE/N", "pair/N", "manybd/N", "KE/N", "rho_s", "rho_b", "rho_c", "gap", "at d", "N/A", "s"))
    for res in results:
        central = res["rho"][np.argsort(res["r"])[:50]].mean()
        print("%-34s %9.6f %9.6f %9.6f %8.1e %7.4f %7.4f %7.4f %7.2f %6.2f %6.3f %5.0f" % (
            res["run"]["label"], res["potential"], res["pair"], res["many_body"], res["kinetic"], res["rho_surface"],
            res["rho_band"], central, res["gap"], res["gap_depth"], n / res["area"], res["seconds"]))
    print("rho_s, rho_b, rho_c: mean rho of the outermost layer (depth < 0.5), of the band between it and the gap,"
          " and of the 50 central particles.")
    print("gap: the lowest number density n(d) (smoothed over 0.6) at depth 1.5 < d < 6 below the surface, relative"
          " to its mean deeper than 6, and its depth d; N/A: N over the area of the convex hull (through the outer"
          " particles' centres, hence > 1).")
    print("nearest-neighbour distance, mean / min:")
    for res in results:
        print("  %-34s %.3f / %.3f" % (res["run"]["label"], res["nearest_mean"], res["nearest_min"]))

    plt = pc.pyplot()
    fig = plt.figure(figsize=(18, 8.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 4, height_ratios=[3.2, 1.2])
    vmin = min(res["rho"].min() for res in results)
    vmax = max(res["rho"].max() for res in results)
    for k, res in enumerate(results):
        ax = fig.add_subplot(grid[0, k])
        x = res["x"] - res["x"].mean(0)
        sc = ax.scatter(x[:, 0], x[:, 1], c=res["rho"], s=6000.0 / n, cmap="viridis", vmin=vmin, vmax=vmax, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(res["run"]["label"], fontsize=11)
        ax.set_xticks([])
        ax.set_yticks([])
        ax2 = fig.add_subplot(grid[1, k])
        ax2.step(res["centres"], res["density"], where="mid", lw=0.8)
        ax2.axhline(res["interior"], color="0.6", lw=0.6)
        ax2.plot([res["gap_depth"]], [res["gap"] * res["interior"]], "rv", ms=5)
        ax2.set_xlabel("depth below the surface")
        ax2.set_ylim(0, 6)
        if k == 0:
            ax2.set_ylabel("n(depth)")
    fig.colorbar(sc, ax=fig.axes[::2], label="rho", shrink=0.8)
    fig.suptitle("N = %d after t = %g, coloured by rho (getDensities); below: number density against depth below "
                 "the surface (convex hull)" % (n, args.time))
    path = os.path.join(args.output, "structures.png")
    fig.savefig(path, dpi=110)
    with open(os.path.join(args.output, "structures.json"), "w") as handle:
        json.dump(dict(arguments=vars(args), machine=pc.machine_description(), platform=platform.getName(),
                       wall_seconds=time.time() - start,
                       runs=[dict(label=res["run"]["label"], potential=res["potential"], pair=res["pair"],
                                  many_body=res["many_body"], kinetic=res["kinetic"],
                                  gap=res["gap"], gap_depth=res["gap_depth"], rho_surface=res["rho_surface"],
                                  rho_band=res["rho_band"],
                                  rho_min=float(res["rho"].min()), seconds=res["seconds"]) for res in results]),
                  handle, indent=1)
    print("\nwall time %.0f s, CPU time %.0f s; wrote %s and structures.json"
          % (time.time() - start, time.process_time() - cpu_start, path))


if __name__ == "__main__":
    main()
