#!/usr/bin/python3
"""Where the GPU kernel's time goes: each device pass waited for and timed
(OPENMM_DENSITY_GPU_PROFILE=1, see CommonCalcCustomDensityForceKernel::runPasses), and how
many of the atom pairs the listed tiles visit are within the cutoff.

    python3 benchmarks/profile_gpu.py [--models drop,cu] [--size 32000] [--steps 20]
                                      [--precision mixed] [--platform OpenCL] [--build-dir DIR]

Prints one Markdown row per model: milliseconds per evaluation of each pass, the host's
neighbour rebuilds (total ms and count, set-up included), the listed tiles and candidate
block pairs, and the fractions of the tiles' atom pairs that the serial walk computes a
distance for (those on the tiles' pair lists, within cutoff + skin when the lists were
built) and that are inside the cutoff.  "tileLists" is the serial walk's list building,
which runs only when the candidates are new (its time is averaged over every evaluation).  The waits make
the total larger than an unprofiled step; the shares are what count.
"""
import argparse
import os
import sys

os.environ["OPENMM_DENSITY_GPU_PROFILE"] = "1"
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_cpu  # noqa: E402
import bench_gpu  # noqa: E402

PASSES = ["gather", "bounds", "tileLists", "blockPairs", "density", "embedding", "forces"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--models", default="drop,cu")
    parser.add_argument("--size", type=int, default=32000)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--precision", default="mixed")
    parser.add_argument("--platform", default="OpenCL")
    parser.add_argument("--build-dir")
    parser.add_argument("--setup", action="store_true",
                        help="Cu at --size only: the Context's set-up and first evaluation (time, memory), no steps")
    args = parser.parse_args()
    if args.setup:
        setup(args)
        return
    openmm, od = bench_cpu.import_openmmdensity(args.build_dir)
    print("| model | N | " + " | ".join("%s ms" % p for p in PASSES) +
          " | host rebuilds (ms, count) | tiles | candidates | tile pairs walked | in cutoff |")
    print("|---|---|" + "---|" * (len(PASSES) + 5))
    for model in args.models.split(","):
        build, positions, box, meta = bench_gpu.make_model(openmm, od, model, args.size if model != "drop" else 2107)
        system = build("density")
        integrator = openmm.VerletIntegrator(meta["dt"])
        platform = openmm.Platform.getPlatformByName(args.platform)
        context = openmm.Context(system, integrator, platform, {"Precision": args.precision})
        context.setPositions(positions)
        if meta.get("temperature"):
            context.setVelocitiesToTemperature(meta["temperature"], 1)
        force = od.findCustomDensityForces(system)[0]
        integrator.step(2)
        before = force.getKernelDiagnostics(context)
        integrator.step(args.steps)
        context.getState(getEnergy=True)
        info = force.getKernelDiagnostics(context)
        evaluations = float(info["ms.evaluations"]) - float(before["ms.evaluations"])
        ms = [(float(info.get("ms." + p, 0)) - float(before.get("ms." + p, 0))) / evaluations for p in PASSES]
        visited = max(1.0, float(info["tilePairsVisited"]))
        print("| %s | %d | %s | %.3g, %s | %s | %s | %.1f%% | %.1f%% |" % (
            model, meta["n"], " | ".join("%.3g" % m for m in ms), float(info.get("ms.hostRebuild", 0)),
            info.get("neighborRebuilds", "-"), info["blockPairs"], info.get("candidateBlockPairs", "-"),
            100 * float(info.get("tilePairsWalked", "nan")) / visited, 100 * float(info["tilePairsInCutoff"]) / visited), flush=True)


def setup(args):
    """Whether a large system sets up without O(N^2) host time or memory: the Context, its first
    evaluation (sort, candidate block pairs, compile), the kernel's device arrays per atom."""
    import resource
    import time
    openmm, od = bench_cpu.import_openmmdensity(args.build_dir)
    build, positions, box, meta = bench_gpu.make_model(openmm, od, "cu", args.size)
    system = build("density")
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    t0 = time.perf_counter()
    context = openmm.Context(system, openmm.VerletIntegrator(meta["dt"]), openmm.Platform.getPlatformByName(args.platform),
                             {"Precision": args.precision})
    context.setPositions(positions)
    t1 = time.perf_counter()
    energy = context.getState(getEnergy=True).getPotentialEnergy()
    t2 = time.perf_counter()
    info = od.findCustomDensityForces(system)[0].getKernelDiagnostics(context)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    n = meta["n"]
    print("Cu N=%d: Context %.1f s, first evaluation %.1f s (host rebuild %.0f ms), energy %s" % (
        n, t1 - t0, t2 - t1, float(info.get("ms.hostRebuild", "nan")), energy))
    print("  blocks %s, candidate block pairs %s (%.1f per block), kernel device arrays %.0f B/atom, process memory growth %.0f B/atom" % (
        info["blocks"], info["candidateBlockPairs"], float(info["candidateBlockPairs"]) / float(info["blocks"]),
        float(info["deviceBytes"]) / n, (rss1 - rss0) / n))


if __name__ == "__main__":
    main()
