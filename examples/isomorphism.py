#!/usr/bin/env python3
"""Hoover's isomorphism, demonstrated: inviscid SPH = embedded-atom dynamics.

W. G. Hoover, Physica A 260 (1998) 244.  Smooth-particle hydrodynamics with a specific
internal energy e(rho) moves particles by

    dv_i/dt = - sum_j m_j [P_i/rho_i^2 + P_j/rho_j^2] grad_i w(r_ij),   P = rho^2 de/drho,
    rho_i = sum_j m_j w(r_ij)   (summation density, j = i included);

an embedded-atom model with embedding energy F(rho) = m e(rho) and density function w gives
exactly these accelerations.  Part 1 integrates both, from the same start, with the same
leap-frog scheme:

  - "SPH": numpy, in the SPH form above (it is given only P(rho); paper_common.NumpySPH);
  - "EAM": OpenMM's VerletIntegrator with openmmdensity.CustomDensityForce (given only
    F = m e(rho)),

for two equations of state.  It checks the accelerations of the two at the same positions
(every saved frame: they agree to round-off, ~1e-15 relative), and plots the largest
position difference of the two trajectories against time.  That difference starts at
round-off and then grows exponentially, as any difference does in a many-body system
(Lyapunov instability): a control run, the numpy integration restarted from positions
moved by 1e-14, grows in the same way.  Identical equations of motion give trajectories
identical to round-off for as long as chaos allows, and no further.

  (a) polytropic gas   P = rho^2/2         e = rho/2         (no pair term; it expands)
  (b) the paper's drop P = rho^2 (rho-1)   e = (rho-1)^2/2   plus the pair term lucy2d(r,1)

Part 2: the continuity-equation variant, drho_i/dt = sum_j m_j (v_i - v_j) . grad_i w_ij,
integrated in numpy for the drop (b), with rho_i(0) from the summation.  The time derivative
of the summation density is exactly this sum, so rho_i(t) - sum_j m_j w_ij(t) stays at its
initial value: started from the summation, the continuity density keeps the surface
deficit (the low density of surface particles that is the source of SPH's surface
tension).  The script plots rho against the distance from the centre for both.

    isomorphism.py            N = 217, 400 steps of dt = 0.05 (about a minute on one core)
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paper_common as pc  # noqa: E402

import openmm as mm  # noqa: E402


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--N", type=int, default=217, help="particles, 1 + 3n(n+1) (default 217)")
    parser.add_argument("--steps", type=int, default=400, help="leap-frog steps (default 400)")
    parser.add_argument("--dt", type=float, default=0.05, help="time step (default 0.05)")
    parser.add_argument("--temperature", type=float, default=0.01, help="initial KE/N (default 0.01)")
    parser.add_argument("--output", default=pc.OUTPUT_DIR)
    return parser.parse_args()


CASES = [
    dict(name="(a) polytropic P = rho^2/2, e = rho/2", pressure=lambda rho: 0.5 * rho ** 2, energy="rho/2", eps=0.0),
    dict(name="(b) paper's drop P = rho^2 (rho-1), e = (rho-1)^2/2, pair lucy2d(r,1)",
         pressure=lambda rho: rho ** 2 * (rho - 1), energy="(rho-1)^2/2", eps=1.0),
]


def openmm_trajectory(x, v, case, dt, steps, every):
    n = len(x)
    system = mm.System()
    force = pc.openmmdensity.sph.createDensityForce(kernel="lucy2d", h=pc.H_DENSITY, epsilon=case["eps"],
                                                    pairRange=pc.H_PAIR, embedding="m*(%s)" % case["energy"],
                                                    numParticles=n)
    for _ in range(n):
        system.addParticle(1.0)
    system.addForce(force)
    integrator = mm.VerletIntegrator(dt)
    context = mm.Context(system, integrator, mm.Platform.getPlatformByName("Reference"))
    context.setPositions(pc.to_vec3(x))
    context.setVelocities(pc.to_vec3(v))   # leap-frog: the velocities at t - dt/2
    frames = [x.copy()]
    for _ in range(steps // every):
        integrator.step(every)
        frames.append(context.getState(getPositions=True).getPositions(asNumpy=True)._value[:, :2].copy())
    rho = np.array(force.getDensities(context))

    def accelerations(positions):   # OpenMM's forces / m at the given positions (m = 1)
        context.setPositions(pc.to_vec3(positions))
        return context.getState(getForces=True).getForces(asNumpy=True)._value[:, :2].copy()
    return np.array(frames), rho, accelerations


def numpy_trajectory(x, v, case, dt, steps, every):
    sph = pc.NumpySPH(np.ones(len(x)), case["pressure"], pc.H_DENSITY, eps=case["eps"], h_pair=pc.H_PAIR)
    x, v = x.copy(), v.copy()
    frames = [x.copy()]
    for step in range(1, steps + 1):
        a, _ = sph.accelerations(x, sph.summation_density(x))
        v = v + dt * a
        x = x + dt * v
        if step % every == 0:
            frames.append(x.copy())
    return np.array(frames), sph.summation_density(x)


def continuity_run(x, v, case, dt, steps):
    """Leap-frog for x, v and rho with drho/dt from the continuity equation (numpy)."""
    sph = pc.NumpySPH(np.ones(len(x)), case["pressure"], pc.H_DENSITY, eps=case["eps"], h_pair=pc.H_PAIR)
    x, v = x.copy(), v.copy()
    rho = sph.summation_density(x)
    offset0 = rho - sph.summation_density(x)
    a, grad = sph.accelerations(x, rho)
    for _ in range(steps):
        # velocity Verlet for x, v; trapezoidal rule for rho with the half-step velocities
        v_half = v + 0.5 * dt * a
        rate_start = sph.continuity_rate(grad, v_half)
        x = x + dt * v_half
        grad = sph.gradients(x)
        rho = rho + 0.5 * dt * (rate_start + sph.continuity_rate(grad, v_half))
        a, grad = sph.accelerations(x, rho)
        v = v_half + 0.5 * dt * a
    return x, rho, sph.summation_density(x), offset0


def main():
    args = parse_arguments()
    os.makedirs(args.output, exist_ok=True)
    x0 = pc.hexagonal_patch(args.N)
    v0 = pc.random_velocities(x0, args.temperature, seed=1998)
    every = max(1, args.steps // 100)
    print("Isomorphism SPH <-> EAM: N = %d, Lucy kernel h = %g, leap-frog dt = %g, %d steps, KE/N(0) = %g"
          % (args.N, pc.H_DENSITY, args.dt, args.steps, args.temperature))
    start = time.time()
    cpu_start = time.process_time()
    results = []
    for case in CASES:
        sys.stderr.write("%s: numpy SPH ...\n" % case["name"])
        sph_frames, sph_rho = numpy_trajectory(x0, v0, case, args.dt, args.steps, every)
        sys.stderr.write("%s: OpenMM CustomDensityForce ...\n" % case["name"])
        omm_frames, omm_rho, omm_accelerations = openmm_trajectory(x0, v0, case, args.dt, args.steps, every)
        sys.stderr.write("%s: control (numpy from positions moved by 1e-14) ...\n" % case["name"])
        nudge = 1e-14 * np.random.default_rng(5).choice([-1.0, 1.0], size=x0.shape)
        control_frames, _ = numpy_trajectory(x0 + nudge, v0, case, args.dt, args.steps, every)
        difference = np.abs(sph_frames - omm_frames).max(axis=(1, 2))
        control = np.abs(sph_frames - control_frames).max(axis=(1, 2))
        # accelerations of both codes at the same positions (the OpenMM frames)
        sph = pc.NumpySPH(np.ones(len(x0)), case["pressure"], pc.H_DENSITY, eps=case["eps"], h_pair=pc.H_PAIR)
        worst_a = 0.0
        for frame in omm_frames[::10]:
            a_sph, _ = sph.accelerations(frame, sph.summation_density(frame))
            a_omm = omm_accelerations(frame)
            worst_a = max(worst_a, np.abs(a_sph - a_omm).max() / np.abs(a_sph).max())
        moved = np.abs(sph_frames[-1] - sph_frames[0]).max()
        results.append(dict(case=case, difference=difference, control=control, moved=moved, worst_a=worst_a,
                            rho_difference=np.abs(sph_rho - omm_rho).max()))
        print("  %s" % case["name"])
        print("      accelerations at the same positions: max relative difference %.1e (%d frames)"
              % (worst_a, len(omm_frames[::10])))
        print("      max |x_SPH - x_EAM|: %.1e at t = %g, %.1e at the end (t = %g); control run: %.1e at the end"
              % (difference[len(difference) // 10], len(difference) // 10 * every * args.dt, difference[-1],
                 args.steps * args.dt, control[-1]))
        print("      largest displacement %.2f; final densities differ by %.1e"
              % (moved, results[-1]["rho_difference"]))

    sys.stderr.write("continuity-equation variant ...\n")
    case = CASES[1]
    x_c, rho_c, rho_sum_at_c, offset0 = continuity_run(x0, v0, case, args.dt, args.steps)
    sph_frames, rho_sum = numpy_trajectory(x0, v0, case, args.dt, args.steps, args.steps)
    x_s = sph_frames[-1]
    r_c = np.sqrt(((x_c - x_c.mean(0)) ** 2).sum(1))
    r_s = np.sqrt(((x_s - x_s.mean(0)) ** 2).sum(1))
    rho_lattice = pc.NumpySPH(np.ones(args.N), case["pressure"], pc.H_DENSITY).summation_density(x0)
    r_0 = np.sqrt((x0 ** 2).sum(1))
    drift = np.abs((rho_c - rho_sum_at_c) - offset0).max()
    outer_c, outer_s = rho_c[r_c > r_c.max() - 2].mean(), rho_sum[r_s > r_s.max() - 2].mean()
    inner_c, inner_s = rho_c[r_c < 4].mean(), rho_sum[r_s < 4].mean()
    print("\nContinuity-equation density (started from the summation) for drop (b), t = %g:" % (args.steps * args.dt))
    print("  |rho_continuity - rho_summation| at the end: %.2e (integration error; exactly 0 in continuous time)"
          % drift)
    print("  centre (r < 4) / outer 2 units: continuity %.4f / %.4f, summation %.4f / %.4f"
          % (inner_c, outer_c, inner_s, outer_s))
    print("  -> the surface density deficit remains (%.0f%% below the centre)" % (100 * (1 - outer_c / inner_c)))
    print("\nrun time %.1f s wall, %.1f s CPU" % (time.time() - start, time.process_time() - cpu_start))

    plt = pc.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    t = np.arange(len(results[0]["difference"])) * every * args.dt
    for r, colour in zip(results, ("tab:blue", "tab:red")):
        axes[0].semilogy(t, np.maximum(r["difference"], 1e-17), color=colour, label=r["case"]["name"][:3] + " numpy SPH vs OpenMM")
        axes[0].semilogy(t, np.maximum(r["control"], 1e-17), ":", color=colour,
                         label=r["case"]["name"][:3] + " control: numpy vs numpy moved 1e-14")
    axes[0].set_xlabel("time")
    axes[0].set_ylabel("max |x(numpy SPH) - x(OpenMM EAM)|")
    axes[0].set_title("trajectory difference: round-off, amplified by chaos (N = %d)" % args.N, fontsize=10)
    axes[0].legend(fontsize=7)
    axes[0].set_ylim(1e-17, 1e-3)
    axes[1].plot(r_s, rho_sum, "o", mfc="none", color="tab:blue", ms=4, label="t = %g, summation density" % (args.steps * args.dt))
    axes[1].plot(r_c, rho_c, "x", color="tab:red", ms=3, label="t = %g, continuity equation" % (args.steps * args.dt))
    order = np.argsort(r_0)
    axes[1].plot(r_0[order], rho_lattice[order], "k-", lw=0.8, zorder=3, label="t = 0 (the lattice), summation")
    axes[1].set_xlabel("distance from the centre of mass")
    axes[1].set_ylabel("rho")
    axes[1].set_title("drop (b): the surface density deficit remains")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(args.output, "isomorphism.png")
    fig.savefig(path, dpi=120)
    print("wrote %s" % path)
    worst = max(r["worst_a"] for r in results)
    if worst > 1e-12:
        sys.exit("FAILED: the accelerations differ by %.1e (relative)" % worst)
    for r in results:   # the trajectories differ no more than round-off amplified by the dynamics
        if r["difference"][-1] > 100 * max(r["control"][-1], 1e-13):
            sys.exit("FAILED: %s: trajectories differ by %.1e, control %.1e"
                     % (r["case"]["name"], r["difference"][-1], r["control"][-1]))


if __name__ == "__main__":
    main()
