#!/usr/bin/env python3
"""Surface energy and surface tension of Hoover's 2D SPH / embedded-atom drops.

W. G. Hoover, Physica A 260 (1998) 244: inviscid SPH with a specific energy e(rho) has an
artificial surface tension.  The 2D model (reduced units, m = 1, k_B = 1):

    Phi = sum_{i<j} eps lucy2d(r_ij, 1) + sum_i (rho_i - 1)^2 / 2,
    rho_i = sum_j lucy2d(r_ij, 5)   (j = i included),

started as a regular hexagonal patch of N = 1 + 3n(n+1) particles at number density 1.
For each N two runs to t = 1000:

  solid  damped dynamics, dv/dt = F/m - 0.1 v, from the lattice at rest: it settles into a
         minimum of Phi (the final kinetic energy is printed to show it);
  fluid  Gaussian isokinetic dynamics at T = KE/N = 0.01 from the lattice with random
         velocities; averages over the second half of the run.

Per particle: pair energy, many-body energy sum (rho_i-1)^2/2 and total potential energy.
The energies are fitted as E/N = e0 + c / sqrt(N).  For a disc of number density n,
E_surface = sigma 2 pi R and pi R^2 = N/n, so E_surface/N = 2 sqrt(pi/n) sigma / sqrt(N):

    sigma = c / (2 sqrt(pi))      (n = 1).

(The damped solid keeps the hexagonal outline of the starting patch; for a regular hexagon
of area N the perimeter is sqrt(8 sqrt(3) N) instead of 2 sqrt(pi N), so sigma_hex =
c / sqrt(8 sqrt(3)) is printed too.)

The time step is checked at the smallest N: the solid minimum and the fluid average at dt
and dt/2, and energy conservation of plain velocity Verlet from the fluid state at both.

The fluid runs are repeated for --realisations K independent thermal histories (realisation
k draws its initial velocities from seed + 1000 k); sigma and the many-body share are fitted
for each, and the headline is their mean with the standard error of the mean (spread over
the realisations / sqrt(K)), each realisation's fit in the JSON file.  (The damped solid is
deterministic and runs once.)

    surface_tension.py                 N = 217, 331, 469, 631, 4 realisations (a few minutes)
    surface_tension.py --full          all ten sizes, 217 ... 2107, 8 realisations
    surface_tension.py --jobs 2        run the cases in 2 processes
    surface_tension.py --quick         a short test run (N = 61, 91, 127, t = 100): NOT the result

Writes examples/output/surface_tension.{png,json}; the JSON's fluid sigma is what
rayleigh_drop.py compares its drop against.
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

DEFAULT_SIZES = [217, 331, 469, 631]
FULL_SIZES = [217, 331, 469, 631, 817, 1027, 1261, 1519, 1801, 2107]
QUICK_SIZES = [61, 91, 127]
PAPER_SIGMA = 0.075
PAPER_MANY_BODY_FRACTION = 0.9


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="all ten sizes 217 ... 2107, 8 realisations")
    parser.add_argument("--quick", action="store_true", help="a short test run (N = 61, 91, 127, t = 100): "
                                                             "NOT the paper's numbers")
    parser.add_argument("--sizes", type=int, nargs="+", help="the particle numbers (1 + 3n(n+1))")
    parser.add_argument("--time", type=float, help="length of each run (default 1000; --quick 100)")
    parser.add_argument("--dt", type=float, default=0.1, help="time step (default 0.1)")
    parser.add_argument("--gamma", type=float, default=0.1, help="damping rate of the solid runs (0.1)")
    parser.add_argument("--temperature", type=float, default=0.01, help="KE/N of the fluid runs (0.01)")
    parser.add_argument("--eps", type=float, default=1.0, help="strength of the pair term (1)")
    parser.add_argument("--kernel", default="lucy2d", help="lucy2d (default) or monaghan2d")
    parser.add_argument("--sample", type=float, default=10.0, help="sampling interval in time units (10)")
    parser.add_argument("--no-dt-check", action="store_true", help="skip the time-step check")
    parser.add_argument("--jobs", type=int, default=1, help="processes to run the cases in (default 1)")
    parser.add_argument("--platform", default="auto", help="OpenMM platform (default: CPU if it has "
                                                            "the kernel, else Reference)")
    parser.add_argument("--seed", type=int, default=1998)
    parser.add_argument("--realisations", type=int, help="independent fluid realisations (default 4; --full 8)")
    parser.add_argument("--threads", type=int, help="CPU platform threads per run (default: OpenMM's "
                                                     "choice; 1 with --jobs > 1)")
    parser.add_argument("--output", default=pc.OUTPUT_DIR, help="folder for the figure and JSON")
    args = parser.parse_args()
    if args.time is None:
        args.time = 100.0 if args.quick else 1000.0
    if args.quick and not args.sizes:
        args.sizes = QUICK_SIZES
    if args.realisations is None:
        args.realisations = 8 if args.full else 4
    if args.realisations < 1:
        parser.error("--realisations must be at least 1")
    return args


def run_case(case, progress=None):
    """One run: case = dict(N, phase, dt, time, ...).  Returns a dict of results."""
    n, phase, dt = case["N"], case["phase"], case["dt"]
    platform = pc.choose_platform(case["platform"])
    threads = case.get("threads") or (1 if case["jobs"] > 1 else None)
    properties = {"Threads": str(threads)} if platform.getName() == "CPU" and threads else None
    x0 = pc.hexagonal_patch(n)
    model = dict(kernel=case["kernel"], eps=case["eps"])
    if phase == "solid":
        drop = pc.Drop(x0, pc.damped_integrator(dt, case["gamma"]), platform, properties=properties, **model)
    else:
        v0 = pc.random_velocities(x0, case["temperature"], case["seed"] + 1000 * case.get("realisation", 0) + n)
        drop = pc.Drop(x0, pc.isokinetic_integrator(dt, case["temperature"]), platform, velocities=v0,
                       properties=properties, **model)
    steps = int(round(case["time"] / dt))
    every = max(1, int(round(case["sample"] / dt)))
    samples = []
    half = {}

    def sample(t):
        samples.append((t,) + tuple(drop.energies()))
        if "x" not in half and t >= 0.5 * case["time"] - 1e-9:
            half["x"] = drop.positions()

    start = time.time()
    cpu_start = time.process_time()
    sample(0.0)
    pc.run(drop, steps, every, sample, progress, weight=n,
           note=lambda: "N=%d %s t=%.0f PE/N=%.6f" % (n, phase, samples[-1][0], samples[-1][1] / n))
    seconds = time.time() - start
    cpu_seconds = time.process_time() - cpu_start
    data = np.array(samples)
    t = data[:, 0]
    second_half = t > 0.5 * case["time"] + 1e-9
    blocks = np.array_split(data[second_half, 1:], 5)
    if min(len(b) for b in blocks) > 0:
        block_means = np.array([b.mean(0) for b in blocks])
        block_errors = block_means.std(0, ddof=1) / math.sqrt(len(blocks))
    else:
        block_errors = np.full(4, float("nan"))
    final_x = drop.positions()
    # mean squared displacement over the second half, about the centre of mass
    com = lambda x: x - x.mean(0)
    msd = float((((com(final_x) - com(half["x"])) ** 2).sum(1)).mean())
    rho = drop.densities()
    r = np.sqrt(((final_x - final_x.mean(0)) ** 2).sum(1))
    result = dict(N=n, phase=phase, dt=dt, realisation=case.get("realisation", 0), time=case["time"], seconds=seconds, cpu_seconds=cpu_seconds,
                  platform=drop.platform,
                  steps=steps,
                  final=dict(zip(("potential", "pair", "many_body", "kinetic"), (data[-1, 1:] / n).tolist())),
                  mean=dict(zip(("potential", "pair", "many_body", "kinetic"), (data[second_half, 1:].mean(0) / n).tolist())),
                  error=dict(zip(("potential", "pair", "many_body", "kinetic"), (block_errors / n).tolist())),
                  # convergence of the damped run: change of PE/N over the last tenth
                  last_tenth_change=float(abs(data[-1, 1] - data[t >= 0.9 * case["time"] - 1e-9][0, 1]) / n),
                  msd=msd, rho_centre=float(rho[np.argsort(r)[:19]].mean()),
                  rho_min=float(rho.min()), radius_of_gyration=float(math.sqrt((r ** 2).mean())))
    if case.get("keep_state"):
        result["positions"] = final_x.tolist()
        result["velocities"] = drop.velocities().tolist()
    return result


def _worker(case):
    return run_case(case)


def nve_check(state, dt, args, platform_name):
    """Energy conservation of velocity Verlet (damped integrator with gamma = 0) over 100 time
    units from a fluid state: (std of E/N, drift of E/N)."""
    platform = pc.choose_platform(platform_name)
    x = np.array(state["positions"])
    v = np.array(state["velocities"])
    drop = pc.Drop(x, pc.damped_integrator(dt, 0.0), platform, velocities=v, kernel=args.kernel, eps=args.eps)
    n = len(x)
    energies = []
    every = max(1, int(round(2.0 / dt)))
    for _ in range(50):
        drop.integrator.step(every)
        potential, _, _, kinetic = drop.energies()
        energies.append((potential + kinetic) / n)
    energies = np.array(energies)
    return float(energies.std()), float(energies[-1] - energies[0]), float(kinetic / n)


def fit(results, phase, key, quantity, realisation=0):
    rows = sorted((r for r in results if r["phase"] == phase and r["realisation"] == realisation),
                  key=lambda r: r["N"])
    x = np.array([r["N"] ** -0.5 for r in rows])
    y = np.array([r[key][quantity] for r in rows])
    return pc.fit_line(x, y) if len(rows) >= 2 else (float("nan"),) * 4


def main():
    args = parse_arguments()
    sizes = args.sizes or (FULL_SIZES if args.full else DEFAULT_SIZES)
    for n in sizes:
        pc.shells_for(n)
    out = args.output
    os.makedirs(out, exist_ok=True)
    if args.quick:
        print("*** --quick: a short TEST run (N = %s, t = %g); its numbers are not the paper's ***"
              % (", ".join(map(str, sizes)), args.time))
    platform = pc.choose_platform(args.platform)
    print("Hoover's 2D drops: Phi = sum eps*lucy2d(r,1) + sum (rho-1)^2/2, rho = sum lucy2d(r,5)")
    print("eps = %g, kernel %s, dt = %g, t = %g, damping %g (solid), KE/N = %g (fluid), platform %s"
          % (args.eps, args.kernel, args.dt, args.time, args.gamma, args.temperature, platform.getName()))
    print("machine: %s" % pc.machine_description())
    sys.stdout.flush()

    base = dict(dt=args.dt, time=args.time, gamma=args.gamma, temperature=args.temperature, eps=args.eps,
                kernel=args.kernel, sample=args.sample, platform=args.platform, seed=args.seed, jobs=args.jobs,
                threads=args.threads)
    cases = [dict(base, N=n, phase="solid") for n in sizes]
    cases += [dict(base, N=n, phase="fluid", realisation=k, keep_state=(k == 0 and n == min(sizes)))
              for k in range(args.realisations) for n in sizes]
    if not args.no_dt_check:
        cases += [dict(base, N=min(sizes), phase=phase, dt=args.dt / 2, check=True) for phase in ("solid", "fluid")]
    total = sum(c["N"] * c["time"] / c["dt"] for c in cases)
    progress = pc.Progress(total, "runs")
    start = time.time()
    results = []
    if args.jobs > 1:
        import multiprocessing
        by_cost = sorted(cases, key=lambda c: -c["N"] / c["dt"])
        with multiprocessing.Pool(args.jobs) as pool:
            for case, result in zip(by_cost, pool.imap(_worker, by_cost)):
                result["check"] = case.get("check", False)
                results.append(result)
                progress.advance(case["N"] * case["time"] / case["dt"], "N=%d %s finished" % (case["N"], case["phase"]))
    else:
        for case in cases:
            result = run_case(case, progress)
            result["check"] = case.get("check", False)
            results.append(result)
    progress.finish()
    wall = time.time() - start
    main_results = [r for r in results if not r["check"]]

    # ---------------------------------------------------------------- table
    print("\nPer-particle energies.  solid: final state of the damped run (t = %g); fluid: averages over"
          " t > %g (+- standard error from 5 blocks) and the final potential energy." % (args.time, args.time / 2))
    print("msd: mean squared displacement over the second half (lattice spacing^2 = %.3f)."
          % openmmdensity_spacing() ** 2)
    header = "%6s %6s %11s %11s %11s %11s %10s %9s %8s %7s %7s %7s" % (
        "N", "phase", "pair/N", "manybody/N", "PE/N used", "PE/N final", "+-", "KE/N", "msd", "rho_c", "wall s", "cpu s")
    print(header)
    print("-" * len(header))
    for r in sorted(main_results, key=lambda r: (r["phase"], r["N"])):
        use = r["final"] if r["phase"] == "solid" else r["mean"]
        err = r["error"]["potential"] if r["phase"] == "fluid" else r["last_tenth_change"]
        print("%6d %6s %11.7f %11.7f %11.7f %11.7f %10.2e %9.2e %8.3f %7.4f %7.0f %7.0f" % (
            r["N"], r["phase"], use["pair"], use["many_body"], use["potential"], r["final"]["potential"], err,
            r["final"]["kinetic"], r["msd"], r["rho_centre"], r["seconds"], r["cpu_seconds"]))
    print("(+- column: solid = change of PE/N over the last tenth of the run; fluid = standard error.)")

    # ---------------------------------------------------------------- fits
    summary = {}
    print("\nFits E/N = e0 + c/sqrt(N); sigma = c / (2 sqrt(pi)) for a disc at number density 1:")
    for phase, key in (("solid", "final"), ("fluid", "mean")):
        per_realisation = []
        for k in range(args.realisations if phase == "fluid" else 1):
            e0, c, de0, dc = fit(main_results, phase, key, "potential", k)
            _, c_pair, _, dc_pair = fit(main_results, phase, key, "pair", k)
            _, c_mb, _, dc_mb = fit(main_results, phase, key, "many_body", k)
            sigma = pc.surface_tension_from_slope(c)
            sigma_err = pc.surface_tension_from_slope(dc)
            fraction = c_mb / c
            per_realisation.append(dict(
                realisation=k, e0=e0, c=c, e0_error=de0, c_error=dc, sigma=sigma, sigma_error=sigma_err,
                sigma_hexagon=c / math.sqrt(8 * math.sqrt(3)), c_pair=c_pair, c_many_body=c_mb,
                many_body_fraction=fraction))
            print("  %-5s%s e0 = %.6f +- %.1e   c = %.5f +- %.1e   sigma = %.4f +- %.4f (fit)   (hexagon: %.4f)"
                  % (phase, " k=%d" % k if phase == "fluid" else "", e0, de0, c, dc, sigma, sigma_err,
                     c / math.sqrt(8 * math.sqrt(3))))
            print("        pair slope %.5f, many-body slope %.5f: %.0f%% of the surface energy is many-body"
                  % (c_pair, c_mb, 100 * fraction))
        summary[phase] = dict(per_realisation[0])
        if phase == "fluid":
            # the headline: mean and standard error of the mean over the realisations
            for name in ("sigma", "e0", "c", "many_body_fraction", "sigma_hexagon"):
                mean, sem = drop_modes.mean_and_error([r[name] for r in per_realisation])
                summary[phase][name], summary[phase][name + "_sem"] = mean, sem
            summary[phase].update(realisations=len(per_realisation), per_realisation=per_realisation,
                                  sigma_fit_error_mean=float(np.mean([r["sigma_error"] for r in per_realisation])))
            s = summary[phase]
            print("  fluid over %d realisations: sigma = %.4f +- %.4f (standard error of the mean; the fits' own"
                  " errors average %.4f), many-body share %.1f%% +- %.1f%%"
                  % (s["realisations"], s["sigma"], s["sigma_sem"], s["sigma_fit_error_mean"],
                     100 * s["many_body_fraction"], 100 * s["many_body_fraction_sem"]))
    # The crystal's bulk energy can be computed: the minimum over the spacing of the infinite
    # triangular lattice's energy per particle (lattice sums).  With e0 fixed to it,
    # c_N = (E/N - e0) sqrt(N) for each N shows how far the two-parameter fit is from large N.
    e0_crystal, a_crystal = crystal_energy(args.kernel, args.eps)
    solid_rows = sorted((r for r in main_results if r["phase"] == "solid"), key=lambda r: r["N"])
    c_n = [(r["N"], (r["final"]["potential"] - e0_crystal) * math.sqrt(r["N"])) for r in solid_rows]
    summary["solid"].update(e0_crystal=e0_crystal, spacing_crystal=a_crystal, c_fixed_e0=c_n,
                            sigma_fixed_e0_largest_N=pc.surface_tension_from_slope(c_n[-1][1]))
    print("  infinite crystal (lattice sums): minimum energy per particle %.2e at spacing %.4f" % (e0_crystal, a_crystal))
    print("  solid with e0 fixed to it: c_N = (E/N - e0) sqrt(N) = %s"
          % ", ".join("%.4f (N=%d)" % (c, n) for n, c in c_n))
    print("        -> sigma = %.4f at the largest N (the two-parameter fit's e0 < 0 is unphysical: "
          "every energy term is >= 0)" % summary["solid"]["sigma_fixed_e0_largest_N"])
    if len(sizes) >= 5:   # a corner / curvature term: E/N = e0 + c/sqrt(N) + d/N
        for phase, key in (("solid", "final"), ("fluid", "mean")):
            rows = sorted((r for r in main_results if r["phase"] == phase and r["realisation"] == 0),
                          key=lambda r: r["N"])
            nn = np.array([r["N"] for r in rows], float)
            design = np.stack([np.ones_like(nn), nn ** -0.5, 1 / nn], 1)
            coefficients = np.linalg.lstsq(design, np.array([r[key]["potential"] for r in rows]), rcond=None)[0]
            summary[phase]["fit3"] = coefficients.tolist()
            print("  %-5s three-parameter fit e0 + c/sqrt(N) + d/N: e0 = %.6f, c = %.5f (sigma = %.4f), d = %.4f"
                  % (phase, coefficients[0], coefficients[1], pc.surface_tension_from_slope(coefficients[1]),
                     coefficients[2]))
    print("  paper: sigma ~ %.3f, ~%.0f%% of the surface energy from the many-body term"
          % (PAPER_SIGMA, 100 * PAPER_MANY_BODY_FRACTION))

    # ---------------------------------------------------------------- dt check
    dt_check = None
    if not args.no_dt_check:
        n0 = min(sizes)
        get = lambda phase, dt: next(r for r in results if r["N"] == n0 and r["phase"] == phase
                                     and r["realisation"] == 0 and abs(r["dt"] - dt) < 1e-12)
        s1, s2 = get("solid", args.dt), get("solid", args.dt / 2)
        f1, f2 = get("fluid", args.dt), get("fluid", args.dt / 2)
        sys.stderr.write("energy-conservation check (velocity Verlet, 100 time units, N = %d) ...\n" % n0)
        nve1 = nve_check(f1, args.dt, args, args.platform)
        nve2 = nve_check(f1, args.dt / 2, args, args.platform)
        spread = abs(summary["fluid"]["c"]) * (min(sizes) ** -0.5 - max(sizes) ** -0.5)
        print("\nTime-step check at N = %d (dt = %g vs dt/2 = %g):" % (n0, args.dt, args.dt / 2))
        print("  solid minimum PE/N        %.9f vs %.9f  (difference %.1e)"
              % (s1["final"]["potential"], s2["final"]["potential"],
                 abs(s1["final"]["potential"] - s2["final"]["potential"])))
        print("  fluid <PE/N>              %.6f +- %.1e vs %.6f +- %.1e  (difference %.1e)"
              % (f1["mean"]["potential"], f1["error"]["potential"], f2["mean"]["potential"],
                 f2["error"]["potential"], abs(f1["mean"]["potential"] - f2["mean"]["potential"])))
        print("  Verlet energy, std of E/N %.1e (dt) vs %.1e (dt/2); drift %.1e vs %.1e per 100 time units"
              % (nve1[0], nve2[0], nve1[1], nve2[1]))
        print("  for scale: the surface term c/sqrt(N) changes PE/N by %.1e across the sizes, KE/N = %g"
              % (spread, args.temperature))
        dt_check = dict(N=n0, dt=args.dt, solid=[s1["final"]["potential"], s2["final"]["potential"]],
                        fluid=[f1["mean"]["potential"], f2["mean"]["potential"]],
                        fluid_error=[f1["error"]["potential"], f2["error"]["potential"]],
                        verlet_std=[nve1[0], nve2[0]], verlet_drift=[nve1[1], nve2[1]], surface_spread=spread)

    # ---------------------------------------------------------------- figure
    plt = pc.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    styles = {"solid": ("tab:blue", "o"), "fluid": ("tab:red", "s")}
    for phase, key in (("solid", "final"), ("fluid", "mean")):
        rows = sorted((r for r in main_results if r["phase"] == phase), key=lambda r: r["N"])
        x = np.array([r["N"] ** -0.5 for r in rows])
        colour, marker = styles[phase]
        s = summary[phase]
        xx = np.linspace(0, x.max() * 1.05, 50)
        axes[0].plot(x, [r[key]["potential"] for r in rows], marker, color=colour, mfc="none" if phase == "fluid" else None,
                     label=("fluid, %d realisations: sigma = %.4f +- %.4f" % (s["realisations"], s["sigma"], s["sigma_sem"]))
                     if phase == "fluid" else "%s: sigma = %.4f" % (phase, s["sigma"]))
        axes[0].plot(xx, s["e0"] + s["c"] * xx, "-", color=colour, lw=0.8)
        axes[1].plot(x, [r[key]["many_body"] for r in rows], marker, color=colour, label=phase + " many-body")
        axes[1].plot(x, [r[key]["pair"] for r in rows], marker, color=colour, mfc="none", label=phase + " pair")
    axes[0].set_xlabel("N$^{-1/2}$")
    axes[0].set_ylabel("potential energy per particle")
    axes[0].set_title("E/N = e0 + c/sqrt(N),  sigma = c/(2 sqrt(pi))")
    axes[0].legend()
    axes[1].set_xlabel("N$^{-1/2}$")
    axes[1].set_ylabel("energy per particle")
    axes[1].set_title("many-body and pair parts")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    tag = "surface_tension_quick" if args.quick else "surface_tension"
    figure = os.path.join(out, tag + ".png")
    fig.savefig(figure, dpi=120)
    for r in results:
        r.pop("positions", None)
        r.pop("velocities", None)
    with open(os.path.join(out, tag + ".json"), "w") as handle:
        json.dump(dict(arguments=vars(args), sizes=sizes, results=results, fits=summary, dt_check=dt_check,
                       wall_seconds=wall, machine=pc.machine_description(), platform=platform.getName()),
                  handle, indent=1)
    cpu = sum(r["cpu_seconds"] for r in results)
    print("\nwall time %.0f s (%d processes), CPU time of the runs %.0f s; wrote %s and %s.json"
          % (wall, args.jobs, cpu, figure, tag))


def crystal_energy(kernel, eps):
    """Minimum over the spacing a of the energy per particle of the infinite triangular lattice,
    (rho(a) - 1)^2/2 + (1/2) sum_neighbours eps w(r; 1), by direct lattice sums (numpy)."""
    from numpy import pi
    def w(r, h):
        q = np.minimum(r / h, 1.0)
        if kernel == "lucy2d":
            return 5 / (pi * h * h) * (1 + 3 * q) * (1 - q) ** 3
        if kernel == "monaghan2d":
            return np.where(q < 0.5, 40 / (7 * pi * h * h) * (1 - 6 * q ** 2 + 6 * q ** 3),
                            80 / (7 * pi * h * h) * (1 - q) ** 3)
        raise ValueError("crystal_energy: unknown kernel %s" % kernel)
    k = np.arange(-12, 13)
    i, j = np.meshgrid(k, k)
    unit = np.stack([(i + 0.5 * j).ravel(), (0.5 * math.sqrt(3) * j).ravel()], 1)
    d = np.sqrt((unit ** 2).sum(1))

    def energy(a):
        rho = w(a * d, pc.H_DENSITY).sum()
        pair = 0.5 * eps * w(a * d[d > 0], pc.H_PAIR).sum()
        return 0.5 * (rho - 1) ** 2 + pair
    grid = np.linspace(0.8, 1.3, 2001)
    values = np.array([energy(a) for a in grid])
    best = int(values.argmin())
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    for _ in range(60):   # golden-section refinement
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        if energy(m1) < energy(m2):
            hi = m2
        else:
            lo = m1
    a = 0.5 * (lo + hi)
    return float(energy(a)), float(a)


def openmmdensity_spacing():
    return pc.openmmdensity.sph.LATTICE_SPACING


if __name__ == "__main__":
    main()
