#!/usr/bin/python3
"""What bitwise reproducibility costs on the CPU platform (openmm-density).

    /usr/bin/python3 benchmarks/bench_deterministic.py [--build-dir DIR] [--isa avx2,avx512]
                                                        [--steps 20] [--rounds 3] [--threads 1]

The CPU kernel's default neighbour list is canonical (CpuDensityNeighborList.h): the same
positions give the same forces to the last bit, wherever the list was built, so a run restored
from a checkpoint continues the original exactly.  OPENMM_DENSITY_CPU_DETERMINISTIC=0 selects
the fast list instead (sorted by cell, sums in that order).  This times both, side by side in
one process and interleaved (round after round, so that a noisy machine affects both alike),
for FCC copper (Cu_u3, 32000 atoms, 300 K) and Hoover's 2D drop (N = 2107), per instruction
set, and prints microseconds per atom-step (the best of the rounds; CPU time with one thread)
and their ratio.
"""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_cpu  # noqa: E402


def time_one(openmm, od, model, isa, deterministic, steps, threads):
    build, positions, box, meta = model
    os.environ["OPENMM_DENSITY_CPU_ISA"] = isa
    os.environ["OPENMM_DENSITY_CPU_DETERMINISTIC"] = "1" if deterministic else "0"
    system = build("density")
    integrator = openmm.VerletIntegrator(meta["dt"])
    context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName("CPU"), {"Threads": str(threads)})
    context.setPositions(positions)
    if meta["temperature"]:
        context.setVelocitiesToTemperature(meta["temperature"], 1)
    integrator.step(3)  # tables and the first list builds
    # One thread: the process's CPU time, which another load on the machine disturbs less than
    # the wall clock; more threads: the wall clock.
    clock = time.process_time if threads == 1 else time.perf_counter
    start = clock()
    integrator.step(steps)
    elapsed = clock() - start
    info = od.findCustomDensityForces(system)[0].getKernelDiagnostics(context)
    del context
    return elapsed / steps / meta["n"] * 1e6, info


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build-dir", default=None)
    parser.add_argument("--isa", default="avx2,avx512")
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    openmm, od = bench_cpu.import_openmmdensity(args.build_dir)
    isas = args.isa.split(",")
    print("| model | ISA | deterministic (us/atom-step) | fast list | ratio |")
    print("|---|---|---|---|---|")
    for name, cells in (("cu", 20), ("drop", None)):
        model = bench_cpu.make_model(openmm, od, name, cells)
        best = {}
        for round_ in range(args.rounds):
            for isa in isas:
                for deterministic in (True, False):
                    us, info = time_one(openmm, od, model, isa, deterministic, args.steps, args.threads)
                    if info.get("isa") != isa:
                        sys.exit("asked for ISA %s, the kernel ran %s (not supported here?)" % (isa, info.get("isa")))
                    key = (isa, deterministic)
                    best[key] = min(best.get(key, float("inf")), us)
            print("  (%s: round %d of %d done)" % (name, round_ + 1, args.rounds), file=sys.stderr)
        label = "Cu_u3 FCC 32000" if name == "cu" else "2D drop 2107"
        for isa in isas:
            a, b = best[(isa, True)], best[(isa, False)]
            print("| %s | %s | %.3f | %.3f | %.2f |" % (label, isa, a, b, a / b))


if __name__ == "__main__":
    main()
