#!/usr/bin/python3
"""Set-up cost of the CPU kernel against the number of particle types (openmm-density).

    /usr/bin/python3 benchmarks/bench_types.py [--build-dir DIR] [--types 1,10,100,200]

Every type gets the same functions (EAM-like: F = -sqrt(rho+0.1), f = exp(-3r) lucy3d(r, 0.9),
phi = 0.1 lucy3d(r, 0.9) / (r + 0.05)), so the type pairs can share one table block.  For each
number of types, in its own process: 1000 particles in a periodic box with types assigned in
turn, the seconds from Context creation to the first energy on the CPU platform (1 thread), the
peak memory added (ru_maxrss) and the kernel's own count of its memory and tables.  Timings are
only comparable within one run, on one machine.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bench_cpu import import_openmmdensity  # noqa: E402


def worker(types, build_dir):
    openmm, od = import_openmmdensity(build_dir)
    import random
    rng = random.Random(5)
    n, box = 1000, 2.5
    system = openmm.System()
    system.setDefaultPeriodicBoxVectors(openmm.Vec3(box, 0, 0), openmm.Vec3(0, box, 0), openmm.Vec3(0, 0, box))
    force = od.CustomDensityForce()
    force.setEmbeddingFunction("-sqrt(rho+0.1)")
    force.setDensityFunction("exp(-3*r)*lucy3d(r,0.9)")
    force.setPairFunction("0.1*lucy3d(r,0.9)/(r+0.05)")
    force.setNonbondedMethod(od.CustomDensityForce.CutoffPeriodic)
    force.setCutoffDistance(0.9)
    positions = []
    for i in range(n):
        system.addParticle(63.5)
        force.addParticle(i % types, 1.0)
        positions.append(openmm.Vec3(rng.random() * box, rng.random() * box, rng.random() * box))
    system.addForce(force)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    platform = openmm.Platform.getPlatformByName("CPU")
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), platform, {"Threads": "1"})
    context.setPositions(positions)
    energy = context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(openmm.unit.kilojoule_per_mole)
    seconds = time.perf_counter() - start
    info = dict(force.getKernelDiagnostics(context))
    added = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    print(json.dumps({"types": types, "seconds": seconds, "peakMiB": added / 1024.0, "energy": energy,
                      "kernelMiB": float(info.get("memoryBytes", "nan")) / 2**20, "tables": info.get("tables", "")}))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build-dir", help="a build tree of openmm-density (its python/ folder is used)")
    parser.add_argument("--types", default="1,10,100,200")
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker, args.build_dir)
        return
    print("| types | set-up s | peak MiB | kernel MiB | tables |")
    print("|---|---|---|---|---|")
    for types in [int(t) for t in args.types.split(",")]:
        command = [sys.executable, os.path.abspath(__file__), "--worker", str(types)]
        if args.build_dir:
            command += ["--build-dir", args.build_dir]
        try:
            out = subprocess.run(command, capture_output=True, text=True, timeout=args.timeout)
            lines = [line for line in out.stdout.splitlines() if line.startswith("{")]
            if not lines:
                print("| %d | failed: %s | | | |" % (types, (out.stderr.strip().splitlines() or ["?"])[-1]))
                continue
            r = json.loads(lines[-1])
            print("| %d | %.2f | %.0f | %.1f | %s |" % (types, r["seconds"], r["peakMiB"], r["kernelMiB"], r["tables"]))
        except subprocess.TimeoutExpired:
            print("| %d | over %.0f s | | | |" % (types, args.timeout))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
