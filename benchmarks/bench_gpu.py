#!/usr/bin/python3
"""Side-by-side GPU benchmark of CustomDensityForce (openmm-density): our common-compute
kernel against the same model written as an OpenMM CustomGBForce (what a user without this
plugin writes), on the same platform, device and precision, in one run.

    python3 benchmarks/bench_gpu.py [--platform OpenCL|CUDA] [--precision mixed]
                                    [--models drop,drop3d,cu] [--sizes 32000,256000,2048000]
                                    [--quick] [--build-dir DIR] [--output FILE]

Models:
  * drop:   Hoover's 2D SPH drop, N = 2107 (F = (rho-1)^2/2, f = lucy2d(r,5) with the self
            term, phi = lucy2d(r,1)), no periodicity;
  * drop3d: the same in 3D with lucy3d(r, 2), a ball of --drop3d-size particles (10^6) on a
            simple cubic lattice of spacing 1/2;
  * cu:     FCC copper with Foiles' Cu_u3.eam (funcfl tables as Continuous1DFunction), at
            each of --sizes atoms (rounded to whole FCC cells), periodic, 300 K.
--quick (for PoCL, OpenCL on the CPU): the drop and Cu 32000 only, few steps.

For each (model, size) it checks that our energy agrees with CustomGBForce's, then times
both with a VerletIntegrator: time per particle-step, particle-steps per second, the
ratio, memory per particle (CUDA: the device memory the Context takes, from nvidia-smi;
OpenCL: the process's resident memory growth, which is where PoCL's buffers live), and the
fraction of the device's memory bandwidth our pair passes reach (bytes each tile pass must
move at least, over the measured time; --bandwidth GB/s, default by card name).
"CPU-time speed-up": the same ratio of the processes' CPU time (all threads), steadier than
the wall clock on a CPU device (PoCL) that other jobs share; on a GPU the wall clock counts.
Each timing runs in its own process; prints a Markdown table (also to --output).
"""
import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_cpu  # noqa: E402  (models and helpers shared with the CPU benchmark)

# Peak memory bandwidth (GB/s) of cards by name, for the bandwidth fraction.
BANDWIDTH = {"H100 80GB HBM3": 3350.0, "H100 PCIe": 2000.0, "H100": 3350.0, "H200": 4800.0, "A100": 2039.0}


def drop3d_positions(n):
    """A ball of about n points of a simple cubic lattice, spacing 0.5 (number density 8)."""
    import numpy
    radius = (3.0 * n / (4.0 * math.pi * 8.0)) ** (1.0 / 3.0)
    k = int(math.ceil(radius / 0.5)) + 1
    axis = numpy.arange(-k, k + 1) * 0.5
    grid = numpy.stack(numpy.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    d = numpy.sqrt((grid ** 2).sum(1))
    order = numpy.argsort(d, kind="stable")
    return grid[order[:n]]


def lucy3d_expression(h):
    c = 105.0 / (16.0 * math.pi * h ** 3)
    return "%.17g*(1+3*r/%.17g)*(1-r/%.17g)^3*step(%.17g-r)" % (c, h, h, h)


def make_model(openmm, od, name, size):
    """(build(kind), positions, meta): kind "density" (ours) or "gb" (CustomGBForce)."""
    if name == "cu":
        cells = max(2, int(round((size / 4.0) ** (1.0 / 3.0))))
        return bench_cpu.make_model(openmm, od, "cu", cells)
    if name == "drop":
        build_cpu, positions, box, meta = bench_cpu.make_model(openmm, od, "drop")
        h = meta["h"]

        def build(kind):
            if kind == "gb":
                return build_cpu("gb")
            # The same expressions as CustomGBForce (lucy2d written out), so that both sides
            # evaluate the same text.
            system = openmm.System()
            for _ in range(meta["n"]):
                system.addParticle(1.0)
            force = od.CustomDensityForce()
            force.setEmbeddingFunction("(rho-1)^2/2")
            force.setDensityFunction(bench_cpu.lucy2d_expression(h))
            force.setPairFunction(bench_cpu.lucy2d_expression(1.0))
            force.setIncludeSelfDensity(True)
            force.setNonbondedMethod(od.CustomDensityForce.CutoffNonPeriodic)
            force.setCutoffDistance(h)
            for _ in range(meta["n"]):
                force.addParticle(0, 1.0)
            system.addForce(force)
            return system
        return build, positions, None, meta
    # drop3d
    positions = drop3d_positions(size)
    n = len(positions)
    h = 2.0
    w0 = 105.0 / (16.0 * math.pi * h ** 3)

    def build(kind):
        system = openmm.System()
        for _ in range(n):
            system.addParticle(1.0)
        if kind == "density":
            force = od.CustomDensityForce()
            force.setEmbeddingFunction("(rho-8)^2/16")
            force.setDensityFunction(lucy3d_expression(h))
            force.setPairFunction(lucy3d_expression(0.5))
            force.setIncludeSelfDensity(True)
            force.setNonbondedMethod(od.CustomDensityForce.CutoffNonPeriodic)
            force.setCutoffDistance(h)
            for _ in range(n):
                force.addParticle(0, 1.0)
        else:
            force = bench_cpu.gb_force(openmm, n, lucy3d_expression(h), "(rho+%.17g-8)^2/16" % w0,
                                       lucy3d_expression(0.5), openmm.CustomGBForce.CutoffNonPeriodic, h)
        system.addForce(force)
        return system
    return build, positions, None, dict(n=n, dt=0.0005, temperature=None)


def device_memory_mib():
    try:
        out = subprocess.run(["nvidia-smi", "--query-gpu=memory.used", "--format=csv,noheader,nounits"],
                             capture_output=True, text=True, timeout=20)
        return float(out.stdout.split()[0])
    except Exception:
        return float("nan")


def run_worker(spec, build_dir):
    openmm, od = bench_cpu.import_openmmdensity(build_dir)
    build, positions, box, meta = make_model(openmm, od, spec["model"], spec["size"])
    n = meta["n"]
    system = build(spec["kind"])
    integrator = openmm.VerletIntegrator(meta["dt"])
    platform = openmm.Platform.getPlatformByName(spec["platform"])
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    gpu0 = device_memory_mib()
    context = openmm.Context(system, integrator, platform, {"Precision": spec["precision"]})
    context.setPositions(positions)
    if meta.get("temperature"):
        context.setVelocitiesToTemperature(meta["temperature"], 1)
    energy = context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(openmm.unit.kilojoule_per_mole)
    integrator.step(max(1, spec["steps"] // 5))
    context.getState(getEnergy=True)
    best = best_cpu = float("inf")
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        c0 = resource.getrusage(resource.RUSAGE_SELF)
        integrator.step(spec["steps"])
        context.getState(getEnergy=True)  # waits for the device
        best = min(best, time.perf_counter() - t0)
        c1 = resource.getrusage(resource.RUSAGE_SELF)
        best_cpu = min(best_cpu, c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    gpu1 = device_memory_mib()
    device = platform.getPropertyValue(context, "DeviceName") if "DeviceName" in platform.getPropertyNames() else ""
    # How the kernel of this Context evaluated the force (CustomDensityForce.getKernelDiagnostics).
    forces = od.findCustomDensityForces(system) if spec["kind"] == "density" else []
    info = forces[0].getKernelDiagnostics(context) if forces else {}
    print(json.dumps(dict(energy=energy, s_per_step=best / spec["steps"], cpu_s_per_step=best_cpu / spec["steps"], n=n, device=device,
                          host_bytes=(rss1 - rss0) / n, device_bytes=(gpu1 - gpu0) * 2 ** 20 / n,
                          info=info)))


def worker(spec, build_dir, timeout):
    command = [sys.executable, os.path.abspath(__file__), "--worker", json.dumps(spec)]
    if build_dir:
        command += ["--build-dir", build_dir]
    out = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    if out.returncode != 0:
        raise RuntimeError("worker %s failed:\n%s\n%s" % (spec, out.stdout[-2000:], out.stderr[-4000:]))
    return json.loads(out.stdout.strip().splitlines()[-1])


def pass_bytes(info, precision):
    """Bytes the two tile passes move at least per step: each tile reads 32 atoms' data of
    block y (position, weight, type, F') and adds 32+32 fixed-point results per pass."""
    tiles = float(info.get("blockPairs", "nan"))
    real = 8 if precision == "double" else 4
    per_atom_read = 4 * real + real + 4 + real
    return tiles * 32 * (2 * per_atom_read + 2 * 8 + 2 * 3 * 8)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--platform", default="OpenCL")
    parser.add_argument("--precision", default="mixed")
    parser.add_argument("--models", default="drop,drop3d,cu")
    parser.add_argument("--sizes", default="32000,256000,2048000")
    parser.add_argument("--drop3d-size", type=int, default=1000000)
    parser.add_argument("--steps", type=int, default=0, help="steps per timing (default by size)")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--no-gb", action="store_true", help="skip CustomGBForce (e.g. where it is too slow)")
    parser.add_argument("--gb-max", type=int, default=300000, help="largest N timed with CustomGBForce")
    parser.add_argument("--bandwidth", type=float, default=0.0, help="peak memory bandwidth, GB/s")
    parser.add_argument("--build-dir")
    parser.add_argument("--timeout", type=int, default=1800)
    parser.add_argument("--output", default=os.path.join(HERE, "output", "results_gpu.md"))
    parser.add_argument("--worker")
    args = parser.parse_args()
    if args.worker:
        run_worker(json.loads(args.worker), args.build_dir)
        return

    cases = []
    for model in args.models.split(","):
        if model == "drop":
            cases.append(("drop", 2107))
        elif model == "drop3d" and not args.quick:
            cases.append(("drop3d", args.drop3d_size))
        elif model == "cu":
            for size in ([32000] if args.quick else [int(s) for s in args.sizes.split(",")]):
                cases.append(("cu", size))
    rows = []
    for model, size in cases:
        steps = args.steps or (20 if args.quick else max(20, min(500, int(2e8 / (size * 60)))))
        result = {}
        for kind in ("density", "gb"):
            if kind == "gb" and (args.no_gb or size > args.gb_max):
                continue
            spec = dict(model=model, size=size, kind=kind, platform=args.platform, precision=args.precision,
                        steps=steps if kind == "density" else max(5, steps // 4), repeats=1 if args.quick else 3)
            result[kind] = worker(spec, args.build_dir, args.timeout)
            print("%s N=%d %s: %.3g s/step, energy %.10g" % (model, result[kind]["n"], kind,
                                                            result[kind]["s_per_step"], result[kind]["energy"]), flush=True)
        ours = result["density"]
        n = ours["n"]
        agree = ""
        if "gb" in result:
            agree = "%.1e" % (abs(ours["energy"] - result["gb"]["energy"]) / max(1e-30, abs(result["gb"]["energy"])))
        ns = ours["s_per_step"] / n * 1e9
        gb_ns = result["gb"]["s_per_step"] / n * 1e9 if "gb" in result else float("nan")
        # The process's CPU time (all its threads): on a CPU device shared with other jobs,
        # steadier than the wall clock, which counts the time other processes held the cores.
        cpu_ratio = result["gb"]["cpu_s_per_step"] / ours["cpu_s_per_step"] if "gb" in result else float("nan")
        memory = ours["device_bytes"] if args.platform == "CUDA" else ours["host_bytes"]
        bandwidth = args.bandwidth or next((v for k, v in BANDWIDTH.items() if k in ours["device"]), 0.0)
        moved = pass_bytes(ours["info"], args.precision) / ours["s_per_step"] / 1e9
        rows.append(dict(model=model, n=n, ns=ns, rate=1e9 / ns, gb_ns=gb_ns, ratio=gb_ns / ns, cpu_ratio=cpu_ratio, agree=agree,
                         memory=memory, gbs=moved, fraction=moved / bandwidth if bandwidth else float("nan"),
                         device=ours["device"]))
    device = rows[0]["device"] if rows else ""
    lines = ["Platform %s, precision %s, device: %s" % (args.platform, args.precision, device), "",
             "| model | N | ns / particle-step | particle-steps / s | CustomGBForce ns | speed-up | CPU-time speed-up | energy vs GB | bytes / particle | pass GB/s | of peak |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %d | %.4g | %.3g | %.4g | %.2f | %.2f | %s | %.0f | %.3g | %s |" % (
            r["model"], r["n"], r["ns"], r["rate"], r["gb_ns"], r["ratio"], r["cpu_ratio"], r["agree"] or "-", r["memory"], r["gbs"],
            "%.1f%%" % (100 * r["fraction"]) if r["fraction"] == r["fraction"] else "-"))
    text = "\n".join(lines)
    print(text)
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output, "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
