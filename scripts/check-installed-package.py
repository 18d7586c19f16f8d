"""A short check of an installed openmmdensity (scripts/test runs it in a clean venv that holds
only openmm and the wheel built by `pip wheel .`, from a folder outside the repository).

    python check-installed-package.py --openmm 8.6.1 [--site SITE_PACKAGES]

Checks: the package imports from the environment's site-packages (not from a source tree) with
its libraries, plugins and headers inside it; it runs against the expected OpenMM; on the
Reference and CPU platforms (our kernels, loaded by the import) the energy of a small model
equals a hand computation; XmlSerializer writes the force and reads it back (the serialization
proxy of the installed libOpenMMDensity) with the same energy.  Prints one line per check and
'N passed, N failed'; exits non-zero if any check fails.
"""
import argparse
import glob
import importlib
import math
import os
import sys
import traceback

CHECKS = []


def check(function):
    CHECKS.append(function)
    return function


def hand_energy(positions, types, weights):
    """E = sum_i F_t(rho_i) + sum_{i<j} phi(r_ij) for the model of small_system(), by hand.

    F_0(rho) = 2 (rho - 1)^2, F_1(rho) = -sqrt(rho); f(r) = exp(-r) (j's contribution, weight m_j),
    f(0) counted once with m_i (self density); phi(r) = 0.3 / r; no cutoff."""
    n = len(positions)
    rho = []
    for i in range(n):
        value = weights[i] * math.exp(-0.0)
        for j in range(n):
            if j != i:
                value += weights[j] * math.exp(-math.dist(positions[i], positions[j]))
        rho.append(value)
    embedding = sum(2 * (r - 1) ** 2 if t == 0 else -math.sqrt(r) for r, t in zip(rho, types))
    pair = sum(0.3 / math.dist(positions[i], positions[j]) for i in range(n) for j in range(i + 1, n))
    return embedding + pair


def small_system():
    import openmm
    import openmmdensity
    positions = [(0.0, 0.0, 0.0), (0.9, 0.1, 0.0), (0.2, 1.1, 0.3), (1.0, 1.0, 1.0)]
    types = [0, 1, 0, 1]
    weights = [1.0, 2.0, 0.5, 1.5]
    system = openmm.System()
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("2*(rho-1)^2", 0)
    force.setEmbeddingFunction("-sqrt(rho)", 1)
    force.setDensityFunction("exp(-r)")
    force.setPairFunction("0.3/r")
    force.setNonbondedMethod(openmmdensity.CustomDensityForce.NoCutoff)
    for t, m in zip(types, weights):
        system.addParticle(1.0)
        force.addParticle(t, m)
    system.addForce(force)
    return system, positions, types, weights


def energy(system, positions, platform_name):
    import openmm
    from openmm import unit
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), openmm.Platform.getPlatformByName(platform_name))
    context.setPositions([openmm.Vec3(*p) for p in positions])
    return context.getState(getEnergy=True).getPotentialEnergy().value_in_unit(unit.kilojoule_per_mole)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--openmm", required=True, help="the OpenMM version expected")
    parser.add_argument("--site", help="the site-packages folder the package must come from")
    args = parser.parse_args()

    import openmm
    import openmmdensity
    package = os.path.dirname(os.path.realpath(openmmdensity.__file__))

    @check
    def imported_from_site_packages():
        print("    openmmdensity %s from %s; OpenMM %s from %s" % (
            openmmdensity.__version__, package, openmm.__version__, os.path.dirname(openmm.__file__)))
        assert os.path.basename(os.path.dirname(package)) in ("site-packages", "dist-packages"), package
        if args.site:
            assert os.path.dirname(package) == os.path.realpath(args.site), (package, args.site)
        assert not os.path.exists(os.path.join(os.getcwd(), "openmmdensity"))

    @check
    def expected_openmm():
        assert openmm.__version__ == args.openmm, (openmm.__version__, args.openmm)
        assert openmmdensity._version.openmm_version == args.openmm

    @check
    def libraries_plugins_and_headers_in_the_package():
        for library in ("libOpenMMDensity.so", "libOpenMMDensityEAM.so"):
            assert os.path.isfile(os.path.join(package, library)), os.listdir(package)
        assert glob.glob(os.path.join(package, "_openmmdensity*.so")), os.listdir(package)
        plugins = sorted(os.path.basename(p) for p in glob.glob(os.path.join(package, "plugins", "*.so")))
        assert "libOpenMMDensityReference.so" in plugins and "libOpenMMDensityCPU.so" in plugins, plugins
        loaded = sorted(os.path.basename(p) for p in openmmdensity.loadedPlugins)
        # Our CUDA kernel loads only where OpenMM's CUDA platform does (NVIDIA driver and
        # openmm-cuda present); every other plugin must load.
        platforms = [openmm.Platform.getPlatform(i).getName() for i in range(openmm.Platform.getNumPlatforms())]
        expected = [p for p in plugins if "CUDA" in platforms or p != "libOpenMMDensityCUDA.so"]
        assert loaded == expected, (loaded, expected)
        assert not openmm.Platform.getPluginLoadFailures() or all(
            "CUDA" in f or "HIP" in f for f in openmm.Platform.getPluginLoadFailures()), openmm.Platform.getPluginLoadFailures()
        for header in ("CustomDensityForce.h", "EAMPotential.h"):
            assert os.path.isfile(os.path.join(package, "include", "openmmdensity", header)), header
        importlib.import_module("openmmdensity.eam")   # the EAM readers' library loads

    @check
    def energy_equals_hand_computation_on_reference_and_cpu():
        system, positions, types, weights = small_system()
        expected = hand_energy(positions, types, weights)
        for name in ("Reference", "CPU"):
            value = energy(system, positions, name)
            print("    %-9s E = %.15g kJ/mol (by hand %.15g)" % (name, value, expected))
            assert abs(value - expected) <= 1e-9 * abs(expected), (name, value, expected)

    @check
    def xml_serializer_round_trip():
        system, positions, types, weights = small_system()
        xml = openmm.XmlSerializer.serialize(system)
        assert 'type="CustomDensityForce"' in xml
        copy = openmm.XmlSerializer.deserialize(xml)
        force = openmmdensity.CustomDensityForce.cast(copy.getForce(0))
        assert force.getNumParticles() == 4
        assert tuple(force.getParticleParameters(1)) == (1, 2.0), force.getParticleParameters(1)
        assert force.getEmbeddingFunction(1) == "-sqrt(rho)"
        assert openmm.XmlSerializer.serialize(copy) == xml
        assert abs(energy(copy, positions, "CPU") - hand_energy(positions, types, weights)) <= 1e-9 * abs(
            hand_energy(positions, types, weights))

    passed = failed = 0
    for function in CHECKS:
        try:
            function()
            passed += 1
            print("PASS %s" % function.__name__)
        except Exception:
            failed += 1
            print("FAIL %s" % function.__name__)
            traceback.print_exc(file=sys.stdout)
    print("installed package: %d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
