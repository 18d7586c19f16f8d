#!/usr/bin/python3
"""Side-by-side CPU benchmark of CustomDensityForce (openmm-density).

One command:

    /usr/bin/python3 benchmarks/bench_cpu.py [--build-dir DIR] [--quick] [--output FILE]

For two models,

  * the 2D SPH / embedded-atom drop of W. G. Hoover (N = 2107 hexagonal patch, h = 5:
    F = (rho - 1)^2 / 2, f = lucy2d(r, 5) with the self term, phi = lucy2d(r, 1)), and
  * FCC copper with Foiles' Cu_u3.eam (LAMMPS funcfl) at 4000, 32000 and 256000 atoms,

it first checks that the energies agree (our CPU kernel against our Reference kernel, OpenMM's
CustomGBForce written for the same model, and LAMMPS), then times, in this one run and on this
machine: our CPU kernel with 1 and 2 threads on its Verlet half list and with 1 thread on its
cluster pairs (OPENMM_DENSITY_CPU_CLUSTERS=1, platforms/cpu/src/CpuClusterPairs.h), our Reference kernel, OpenMM's CustomGBForce on
OpenMM's CPU platform (1 thread) and LAMMPS (`lmp`, eam/opt or eam/alloy/opt, 1 process, 1
thread).  It prints microseconds per particle-step, the ratios, and peak memory per atom, as a
Markdown table (also written to --output, default benchmarks/output/results.md).

Every timing runs in its own process (so that its memory can be measured: ru_maxrss after the
Context was made and stepped, minus before, per atom), and is the best of a few repeats:
timings are only comparable within one run, on one machine.
"""
import argparse
import json
import math
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CU_FILE = "/usr/share/lammps/potentials/Cu_u3.eam"
EV = 96.48533212            # kJ/mol per eV
HARTREE_BOHR = 27.2 * 0.529  # eV Angstrom, LAMMPS' conversion of funcfl's Z(r)^2 / r


# ----------------------------------------------------------------------------- set-up

def import_openmmdensity(build_dir):
    """Import openmm and openmmdensity: from build_dir/python if given (or found), else installed."""
    candidates = [build_dir] if build_dir else []
    candidates += [os.path.join(ROOT, d) for d in sorted(os.listdir(ROOT)) if d.startswith("build")]
    candidates += [os.path.join(os.path.dirname(ROOT), d) for d in sorted(os.listdir(os.path.dirname(ROOT)))
                   if d.startswith("build")]
    for d in candidates:
        if d and os.path.isdir(os.path.join(d, "python", "openmmdensity")):
            sys.path.insert(0, os.path.join(d, "python"))
            break
    import openmm
    import openmmdensity
    return openmm, openmmdensity


# ----------------------------------------------------------------------------- models

def read_funcfl(path):
    """A LAMMPS funcfl file: F(rho) on a rho grid, Z(r) and rho(r) on an r grid (Angstrom, eV)."""
    with open(path) as f:
        lines = f.read().splitlines()
    fields = lines[1].split()
    mass, lattice = float(fields[1]), float(fields[2])
    nrho, drho, nr, dr, cutoff = lines[2].split()[:5]
    nrho, nr, drho, dr, cutoff = int(nrho), int(nr), float(drho), float(dr), float(cutoff)
    values = [float(x) for x in " ".join(lines[3:]).split()]
    return dict(mass=mass, lattice=lattice, nrho=nrho, drho=drho, nr=nr, dr=dr, cutoff=cutoff,
                F=values[:nrho], Z=values[nrho:nrho + nr], rho=values[nrho + nr:nrho + 2 * nr])


def fcc_positions(cells, a):
    """FCC lattice of cells^3 conventional cells (4 cells^3 atoms), numpy (n, 3)."""
    import numpy
    base = numpy.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = numpy.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)], float)
    return ((grid[:, None, :] + base[None, :, :]).reshape(-1, 3)) * a


def lucy2d_expression(h):
    """lucy2d(r, h) written out, for CustomGBForce (no built-in kernels there)."""
    c = 5.0 / (math.pi * h * h)
    return "%.17g*(1+3*r/%.17g)*(1-r/%.17g)^3*step(%.17g-r)" % (c, h, h, h)


def gb_force(openmm, n, density, embedding, pair, method, cutoff, tables=None):
    """The EAM / SPH energy as an OpenMM CustomGBForce: rho = sum_j density(r) (j != i), then
    embedding(rho) per particle and pair(r) per pair."""
    force = openmm.CustomGBForce()
    if tables:
        tables(force)
    force.addComputedValue("rho", density, openmm.CustomGBForce.ParticlePair)
    force.addEnergyTerm(embedding, openmm.CustomGBForce.SingleParticle)
    force.addEnergyTerm(pair, openmm.CustomGBForce.ParticlePair)
    force.setNonbondedMethod(method)
    force.setCutoffDistance(cutoff)
    for _ in range(n):
        force.addParticle([])
    return force


def make_model(openmm, od, name, n_cells=None):
    """(system-builder, positions (nm, numpy), box or None, meta) for the named model.
    system-builder(kind) makes a System with kind = "density" (our force) or "gb" (CustomGBForce)."""
    import numpy
    if name == "drop":
        positions = od.sph.hexagonalPatch(26)             # 2107 particles, number density 1
        n = len(positions)
        h, w0 = 5.0, 5.0 / (math.pi * 25.0)               # lucy2d(0, 5): the self term

        def build(kind):
            system = openmm.System()
            for _ in range(n):
                system.addParticle(1.0)
            if kind == "density":
                force = od.sph.createDensityForce(kernel="lucy2d", h=h, epsilon=1.0, pairRange=1.0,
                                                  embedding="(rho-1)^2/2", includeSelf=True, numParticles=n)
            else:  # the self term of rho goes into the embedding term
                force = gb_force(openmm, n, lucy2d_expression(h), "(rho+%.17g-1)^2/2" % w0, lucy2d_expression(1.0),
                                 openmm.CustomGBForce.CutoffNonPeriodic, h)
            system.addForce(force)
            return system
        return build, positions, None, dict(n=n, dt=0.001, temperature=None, h=h, w0=w0)

    pot = read_funcfl(CU_FILE)
    a = pot["lattice"] / 10.0
    positions = fcc_positions(n_cells, a)
    n = len(positions)
    L = n_cells * a
    box = [openmm.Vec3(L, 0, 0), openmm.Vec3(0, L, 0), openmm.Vec3(0, 0, L)]
    rmax = (pot["nr"] - 1) * pot["dr"] / 10.0
    rhomax = (pot["nrho"] - 1) * pot["drho"]
    cutoff = pot["cutoff"] / 10.0
    phi = "%.17g*zz(r)^2/r" % (EV * HARTREE_BOHR / 10.0)

    def tables(force):
        force.addTabulatedFunction("Femb", openmm.Continuous1DFunction([EV * x for x in pot["F"]], 0.0, rhomax))
        force.addTabulatedFunction("dens", openmm.Continuous1DFunction(pot["rho"], 0.0, rmax))
        force.addTabulatedFunction("zz", openmm.Continuous1DFunction(pot["Z"], 0.0, rmax))

    def build(kind):
        system = openmm.System()
        for _ in range(n):
            system.addParticle(pot["mass"])
        system.setDefaultPeriodicBoxVectors(*box)
        if kind == "density":
            force = od.CustomDensityForce()
            tables(force)
            force.setEmbeddingFunction("Femb(rho)")
            force.setDensityFunction("dens(r)")
            force.setPairFunction(phi)
            force.setIncludeSelfDensity(False)
            force.setNonbondedMethod(od.CustomDensityForce.CutoffPeriodic)
            force.setCutoffDistance(cutoff)
            for _ in range(n):
                force.addParticle(0, 1.0)
        else:
            force = gb_force(openmm, n, "dens(r)", "Femb(rho)", phi, openmm.CustomGBForce.CutoffPeriodic, cutoff, tables)
        system.addForce(force)
        return system
    return build, positions, box, dict(n=n, dt=0.002, temperature=300.0, L=L, pot=pot)


# ----------------------------------------------------------------------------- one timing (worker)

def rss_bytes():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def run_worker(spec, build_dir):
    """Time one (model, engine); print a JSON line with energy, us/particle-step and memory."""
    openmm, od = import_openmmdensity(build_dir)
    build, positions, box, meta = make_model(openmm, od, spec["model"], spec.get("cells"))
    n = meta["n"]
    engine = spec["engine"]
    kind = "gb" if engine == "gb" else "density"
    platform_name = "Reference" if engine == "reference" else "CPU"
    properties = {} if engine == "reference" else {"Threads": str(spec.get("threads", 1))}
    system = build(kind)
    integrator = openmm.VerletIntegrator(meta["dt"])
    before = rss_bytes()
    context = openmm.Context(system, integrator, openmm.Platform.getPlatformByName(platform_name), properties)
    context.setPositions(positions)
    if meta["temperature"]:
        context.setVelocitiesToTemperature(meta["temperature"], 1)
    t0 = time.perf_counter()
    energy = context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(openmm.unit.kilojoule_per_mole)
    first = time.perf_counter() - t0
    steps, repeats = spec["steps"], spec.get("repeats", 1)
    integrator.step(max(1, steps // 10))  # warm up (and the first list rebuilds)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        integrator.step(steps)
        best = min(best, time.perf_counter() - t0)
    after = rss_bytes()
    # How the kernel of this Context evaluated the force (CustomDensityForce.getKernelDiagnostics).
    forces = od.findCustomDensityForces(system) if engine == "cpu" else []
    info = forces[0].getKernelDiagnostics(context) if forces else {}
    print(json.dumps(dict(energy=energy, us=best / steps / n * 1e6, first_s=first, n=n, steps=steps,
                          memory_per_atom=(after - before) / n,
                          kernel_bytes_per_atom=float(info.get("memoryBytes", "nan")) / n,
                          tables=info.get("tables", ""), isa=info.get("isa", ""),
                          list_builds=info.get("listBuilds", ""),
                          pair_structure=info.get("pairStructure", ""),
                          cluster_width=info.get("clusterWidth", ""),
                          cluster_lanes=float(info.get("clusterLanes", "nan")),
                          cluster_lanes_within=float(info.get("clusterLanesWithinCutoff", "nan")),
                          pairs_per_atom=(float(info.get("listEntries", "nan")) - float(info.get("listPadding", "nan"))) / n)))


def worker(spec, build_dir, timeout=1800):
    command = [sys.executable, os.path.abspath(__file__), "--worker", json.dumps(spec)]
    if build_dir:
        command += ["--build-dir", build_dir]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if "clusters" in spec:  # the CPU kernel's pair structure: 1 cluster pairs, 0 Verlet half list
        env["OPENMM_DENSITY_CPU_CLUSTERS"] = str(spec["clusters"])
    out = subprocess.run(command, capture_output=True, text=True, env=env, timeout=timeout)
    if out.returncode != 0:
        raise RuntimeError("worker %s failed:\n%s\n%s" % (spec, out.stdout, out.stderr))
    return json.loads(out.stdout.strip().splitlines()[-1])


# ----------------------------------------------------------------------------- LAMMPS

def write_setfl_drop(path, meta):
    """The drop model as a LAMMPS setfl file (eam/alloy), in our units read as LAMMPS' numbers:
    F(rho) = (rho + w0 - 1)^2 / 2 (LAMMPS' rho has no self term), rho(r) = lucy2d(r, 5),
    r phi = r lucy2d(r, 1)."""
    h, w0 = meta["h"], meta["w0"]
    nrho, rhomax, nr = 4000, 4.0, 5000
    drho, dr = rhomax / (nrho - 1), h / (nr - 1)

    def lucy(r, hh):
        q = r / hh
        return 5.0 / (math.pi * hh * hh) * (1 + 3 * q) * (1 - q) ** 3 if q < 1 else 0.0

    def block(values):
        return "\n".join(" ".join("%.16e" % v for v in values[i:i + 5]) for i in range(0, len(values), 5))
    with open(path, "w") as f:
        f.write("openmm-density benchmark: Hoover's 2D drop\nF=(rho+w0-1)^2/2 f=lucy2d(r,5) phi=lucy2d(r,1)\n\n")
        f.write("1 X\n%d %.16e %d %.16e %.16e\n" % (nrho, drho, nr, dr, h))
        f.write("1 1.0 1.0 hex\n")
        f.write(block([(k * drho + w0 - 1) ** 2 / 2 for k in range(nrho)]) + "\n")
        f.write(block([lucy(k * dr, h) for k in range(nr)]) + "\n")
        f.write(block([k * dr * lucy(k * dr, 1.0) for k in range(nr)]) + "\n")


def run_lammps(model, positions, box, meta, steps, skin, workdir):
    """Run lmp (1 process, 1 thread) on the same configuration; returns (energy kJ/mol, us/atom-step, style)."""
    lmp = shutil.which("lmp")
    n = len(positions)
    data = os.path.join(workdir, "data.%s" % model)
    if model == "drop":
        xyz = positions                      # our nm read as LAMMPS Angstrom
        lo, hi = xyz.min(axis=0) - 20.0, xyz.max(axis=0) + 20.0
        bounds = [(lo[0], hi[0]), (lo[1], hi[1]), (-0.5, 0.5)]
        setfl = os.path.join(workdir, "drop.setfl")
        write_setfl_drop(setfl, meta)
        pair = "pair_style eam/alloy/opt\npair_coeff * * %s X" % setfl
        header = "dimension 2\nboundary f f p\n"
        mass, velocity = 1.0, ""
    else:
        xyz = positions * 10.0               # Angstrom
        L = meta["L"] * 10.0
        bounds = [(0.0, L)] * 3
        pair = "pair_style eam/opt\npair_coeff 1 1 %s" % CU_FILE
        header = "boundary p p p\n"
        mass = meta["pot"]["mass"]
        velocity = "velocity all create %g 4928459 mom yes rot no dist gaussian\n" % meta["temperature"]
    with open(data, "w") as f:
        f.write("openmm-density benchmark\n\n%d atoms\n1 atom types\n" % n)
        for (a, b), axis in zip(bounds, "xyz"):
            f.write("%.10f %.10f %slo %shi\n" % (a, b, axis, axis))
        f.write("\nMasses\n\n1 %g\n\nAtoms # atomic\n\n" % mass)
        for i, p in enumerate(xyz):
            f.write("%d 1 %.10f %.10f %.10f\n" % (i + 1, p[0], p[1], p[2]))
    script = os.path.join(workdir, "in.%s" % model)
    with open(script, "w") as f:
        f.write("units metal\natom_style atomic\n%sread_data %s\n%s\n" % (header, data, pair))
        f.write("neighbor %g bin\nneigh_modify every 1 delay 0 check yes\n%s" % (skin, velocity))
        f.write("fix 1 all nve\n%stimestep %g\n" % ("fix 2 all enforce2d\n" if model == "drop" else "", meta["dt"]))
        f.write("thermo_style custom step pe\nthermo %d\nrun %d\n" % (steps, steps))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run([lmp, "-in", script, "-log", os.path.join(workdir, "log.%s" % model), "-screen", "none"],
                         capture_output=True, text=True, env=env, cwd=workdir, timeout=3600)
    log = open(os.path.join(workdir, "log.%s" % model)).read()
    if out.returncode != 0:
        raise RuntimeError("lmp failed:\n" + log[-3000:] + out.stderr)
    energy, loop = None, None
    lines = log.splitlines()
    for k, line in enumerate(lines):
        if line.split()[:2] == ["Step", "PotEng"]:
            energy = float(lines[k + 1].split()[1])
        if line.startswith("Loop time of"):
            loop = float(line.split()[3])
    factor = 1.0 if model == "drop" else EV   # the drop's numbers are already ours
    style = pair.split()[1]
    return energy * factor, loop / steps / n * 1e6, style


# ----------------------------------------------------------------------------- driver

def machine_description():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return "%s, %d logical CPUs (nproc), %s, Python %s" % (model, os.cpu_count(), platform.platform(), platform.python_version())


def relative(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build-dir", help="a build tree of openmm-density (its python/ folder is used)")
    parser.add_argument("--quick", action="store_true", help="fewer steps and no 256000-atom system")
    parser.add_argument("--output", default=os.path.join(HERE, "output", "results.md"))
    parser.add_argument("--cases", help="comma-separated subset of drop, cu10, cu20, cu40 (default: all)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        run_worker(json.loads(args.worker), args.build_dir)
        return
    openmm, od = import_openmmdensity(args.build_dir)
    if not os.path.exists(CU_FILE):
        sys.exit("%s not found: apt-get install lammps-data" % CU_FILE)
    if shutil.which("lmp") is None:
        sys.exit("lmp not found: apt-get install lammps")

    # (model, cells, our steps, GB steps, Reference steps, LAMMPS steps)
    cases = [("drop", None, 400, 40, 10, 400), ("cu", 10, 300, 30, 5, 300), ("cu", 20, 100, 5, 2, 100),
             ("cu", 40, 30, 1, 1, 30)]
    if args.quick:
        cases = [(m, c, max(1, s // 4), max(1, g // 4), max(1, r // 2), max(1, l // 4)) for m, c, s, g, r, l in cases[:3]]
    if args.cases:
        wanted = args.cases.split(",")
        cases = [case for case in cases if (case[0] if case[1] is None else "%s%d" % case[:2]) in wanted]
    rows, notes = [], []
    workdir = tempfile.mkdtemp(prefix="bench_cpu_")
    for model, cells, steps, gb_steps, ref_steps, lmp_steps in cases:
        build, positions, box, meta = make_model(openmm, od, model, cells)
        n = meta["n"]
        label = "2D Lucy drop" if model == "drop" else "Cu FCC"
        print("== %s, N = %d" % (label, n), flush=True)
        spec = dict(model=model, cells=cells)
        cpu1 = worker(dict(spec, engine="cpu", threads=1, steps=steps, repeats=5, clusters=0), args.build_dir)
        cpu2 = worker(dict(spec, engine="cpu", threads=2, steps=steps, repeats=5, clusters=0), args.build_dir)
        cluster1 = worker(dict(spec, engine="cpu", threads=1, steps=steps, repeats=5, clusters=1), args.build_dir)
        ref = worker(dict(spec, engine="reference", steps=ref_steps, repeats=1), args.build_dir)
        gb = worker(dict(spec, engine="gb", threads=1, steps=gb_steps, repeats=1), args.build_dir)
        skins = [0.5, 1.0] * 2 if model == "drop" else [0.5, 1.0, 2.0] * 2   # each twice: the best of two
        lammps = [run_lammps(model, positions, box, meta, lmp_steps, s, workdir) for s in skins]
        lmp_energy, lmp_us, lmp_style = min(lammps, key=lambda x: x[1])
        lmp_skin = skins[lammps.index(min(lammps, key=lambda x: x[1]))]
        # Energies at the starting configuration.
        checks = dict(reference=relative(cpu1["energy"], ref["energy"]), gb=relative(cpu1["energy"], gb["energy"]),
                      cluster=relative(cluster1["energy"], ref["energy"]),
                      lammps=relative(cpu1["energy"], lmp_energy))
        print("   energy: CPU kernel %.12g kJ/mol; relative difference to Reference kernel %.2e, to CustomGBForce "
              "(CPU platform) %.2e, to LAMMPS %s %.2e" % (cpu1["energy"], checks["reference"], checks["gb"], lmp_style,
                                                           checks["lammps"]), flush=True)
        if checks["reference"] > 1e-8 or checks["cluster"] > 1e-8:
            raise SystemExit("the CPU and Reference kernels disagree: relative energy difference %.3g (half list), %.3g "
                             "(cluster pairs)" % (checks["reference"], checks["cluster"]))
        if checks["gb"] > 1e-5 or checks["lammps"] > 1e-4:
            notes.append("%s N=%d: energies differ more than expected (CustomGBForce %.2e, LAMMPS %.2e)"
                         % (label, n, checks["gb"], checks["lammps"]))
        print("   us/particle-step: CPU kernel 1 thread %.3f, 2 threads %.3f; Reference kernel %.3f; CustomGBForce %.3f; "
              "LAMMPS %s %.3f (skin %g)" % (cpu1["us"], cpu2["us"], ref["us"], gb["us"], lmp_style, lmp_us, lmp_skin),
              flush=True)
        print("   CPU kernel: %s; %s; list builds %s; %.1f listed pairs per atom (%.1f ns per pair and step, all "
              "included); memory %.0f bytes/atom (kernel's own %.0f)"
              % (cpu1["isa"], cpu1["tables"], cpu1["list_builds"], cpu1["pairs_per_atom"],
                 1000 * cpu1["us"] / cpu1["pairs_per_atom"], cpu1["memory_per_atom"], cpu1["kernel_bytes_per_atom"]),
              flush=True)
        masked = 1.0 - cluster1["cluster_lanes_within"] / cluster1["cluster_lanes"]
        print("   cluster pairs (%s, clusters of %s): %.3f us/particle-step (%.2fx the half list); %.0f%% of the lanes "
              "masked (beyond the cutoff, unlisted or padding); energy vs Reference %.1e; memory %.0f bytes/atom "
              "(kernel's own %.0f)" % (cluster1["isa"], cluster1["cluster_width"], cluster1["us"], cpu1["us"] / cluster1["us"],
                                       100 * masked, checks["cluster"], cluster1["memory_per_atom"],
                                       cluster1["kernel_bytes_per_atom"]), flush=True)
        rows.append(dict(label=label, n=n, cpu1=cpu1, cpu2=cpu2, cluster1=cluster1, masked=masked, ref=ref, gb=gb, lmp_us=lmp_us, lmp_style=lmp_style,
                         lmp_skin=lmp_skin, checks=checks))
    shutil.rmtree(workdir, ignore_errors=True)

    lines = ["Machine: " + machine_description(), "",
             "| model | N | CPU kernel 1 thread | 2 threads | Reference kernel | CustomGBForce (CPU, 1 thread) | LAMMPS (1 core) "
             "| GB / ours | LAMMPS / ours | Reference / ours | ns per listed pair | memory / atom | energy vs Reference, GB, LAMMPS "
             "| cluster pairs 1 thread | GB / clusters | LAMMPS / clusters | masked lanes | cluster memory / atom |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c = r["cpu1"]["us"]
        lines.append("| %s | %d | %.3f | %.3f | %.2f | %.2f | %.3f (%s, skin %g) | %.1fx | %.2fx | %.1fx | %.1f | %.0f B (kernel %.0f B) "
                     "| %.0e, %.0e, %.0e | %.3f | %.1fx | %.2fx | %.0f%% | %.0f B (kernel %.0f B) |" % (
                         r["label"], r["n"], c, r["cpu2"]["us"], r["ref"]["us"], r["gb"]["us"], r["lmp_us"], r["lmp_style"],
                         r["lmp_skin"], r["gb"]["us"] / c, r["lmp_us"] / c, r["ref"]["us"] / c,
                         1000 * c / r["cpu1"]["pairs_per_atom"], r["cpu1"]["memory_per_atom"],
                         r["cpu1"]["kernel_bytes_per_atom"], r["checks"]["reference"], r["checks"]["gb"],
                         r["checks"]["lammps"], r["cluster1"]["us"], r["gb"]["us"] / r["cluster1"]["us"],
                         r["lmp_us"] / r["cluster1"]["us"], 100 * r["masked"], r["cluster1"]["memory_per_atom"],
                         r["cluster1"]["kernel_bytes_per_atom"]))
    cu = [r for r in rows if r["label"] == "Cu FCC"]
    if len(cu) >= 2:
        costs = [r["cpu1"]["us"] for r in cu]
        lines += ["", "Cost per particle-step of the CPU kernel (1 thread) from N = %d to %d: %s (max/min %.2f)." % (
            cu[0]["n"], cu[-1]["n"], ", ".join("%.3f" % x for x in costs), max(costs) / min(costs))]
    lines += ["", "Times are microseconds per particle-step (wall clock, best of the repeats; neighbour-list rebuilds "
              "and integration included); the lattice starts perfect (Cu: velocities at 300 K; the drop: at rest).  "
              "ns per listed pair: the CPU kernel's time per step divided by the pairs in its neighbour list (within "
              "cutoff + skin, one way), 1 thread.  Memory: growth of the process's peak resident set from before the "
              "Context was made to after the timed steps, per atom (the kernel's own buffers in parentheses).  LAMMPS: "
              "the fastest of the neighbour skins tried.  Cluster pairs: the same kernel with both passes on its cluster-pair "
              "structure (1 thread); masked lanes: the share of the cluster pairs' lanes (width^2 each) that the density "
              "pass found outside the cutoff (or not listed, or padding)."]
    lines += [""] + ["Note: " + note for note in notes]
    text = "\n".join(lines) + "\n"
    print()
    print(text)
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    with open(args.output, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
