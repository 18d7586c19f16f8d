"""The package itself: version, where it is imported from, plugin loading, documentation."""
import inspect
import os
import subprocess
import sys

import pytest

import openmm

import openmmdensity
from openmmdensity import CustomDensityForce


def project_version():
    """The version in the top-level CMakeLists.txt's project(): the one place it is set."""
    import re
    top = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "CMakeLists.txt")
    with open(top) as f:
        return re.search(r"project\(OpenMMDensity VERSION ([0-9.]+)", f.read()).group(1)


def test_version_is_the_project_version():
    assert openmmdensity.__version__ == project_version()


def test_imported_from_the_expected_package():
    # ctest sets OPENMMDENSITY_EXPECTED_PACKAGE to the build tree's package, so an older
    # installed copy cannot be tested by mistake.
    expected = os.environ.get("OPENMMDENSITY_EXPECTED_PACKAGE")
    if expected is None:
        pytest.skip("not run by ctest (OPENMMDENSITY_EXPECTED_PACKAGE unset)")
    assert os.path.realpath(os.path.dirname(openmmdensity.__file__)) == os.path.realpath(expected)


def test_plugins_loaded_from_the_package_folder():
    assert os.path.isdir(openmmdensity.PLUGIN_DIRECTORY)
    assert openmmdensity.PLUGIN_DIRECTORY == os.path.join(os.path.dirname(openmmdensity.__file__), "plugins")
    names = [os.path.basename(p) for p in openmmdensity.loadedPlugins]
    assert "libOpenMMDensityReference.so" in names
    for path in openmmdensity.loadedPlugins:
        assert os.path.dirname(path) == openmmdensity.PLUGIN_DIRECTORY


def test_debian_platforms_are_not_hidden():
    platforms = [openmm.Platform.getPlatform(i).getName() for i in range(openmm.Platform.getNumPlatforms())]
    assert "Reference" in platforms
    assert "CPU" in platforms


def test_import_from_a_fresh_process_in_another_folder(tmp_path):
    code = ("import openmm, openmmdensity; "
            "print(openmmdensity.__version__); "
            "print(sorted(openmm.Platform.getPlatform(i).getName() "
            "for i in range(openmm.Platform.getNumPlatforms())))")
    out = subprocess.run([sys.executable, "-c", code], cwd=str(tmp_path), capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")
    assert lines[0] == project_version()
    assert "CPU" in lines[1] and "Reference" in lines[1]
    assert "failed to load" not in out.stderr


def test_helpers_are_submodules():
    for name in ("integrators", "reporters", "sph"):
        module = getattr(openmmdensity, name)
        assert module.__doc__ and len(module.__doc__) > 200


def test_force_is_an_openmm_force():
    force = CustomDensityForce()
    assert isinstance(force, openmm.Force)
    assert CustomDensityForce.__mro__[1] is openmm.Force
    system = openmm.System()
    system.addForce(force)          # accepted by openmm's own wrapper
    assert system.getNumForces() == 1
    assert not force.thisown        # the System owns it now


PUBLIC_METHODS = [
    "setEmbeddingFunction", "getEmbeddingFunction", "setDensityFunction", "getDensityFunction",
    "setPairFunction", "getPairFunction", "getEmbeddingFunctionSettings",
    "getDensityFunctionSettings", "getPairFunctionSettings", "addGlobalParameter",
    "getNumGlobalParameters", "getGlobalParameterName", "setGlobalParameterName",
    "getGlobalParameterDefaultValue", "setGlobalParameterDefaultValue",
    "addEnergyParameterDerivative", "getNumEnergyParameterDerivatives",
    "getEnergyParameterDerivativeName", "addTabulatedFunction", "getNumTabulatedFunctions",
    "getTabulatedFunction", "getTabulatedFunctionName", "addParticle", "getNumParticles",
    "getParticleParameters", "setParticleParameters", "getNonbondedMethod", "setNonbondedMethod",
    "getCutoffDistance", "setCutoffDistance", "getIncludeSelfDensity", "setIncludeSelfDensity",
    "getDensities", "getParticleVirials", "getParticleEnergies", "updateParametersInContext",
    "usesPeriodicBoundaryConditions", "cast", "isinstance"]


@pytest.mark.parametrize("name", PUBLIC_METHODS)
def test_every_method_has_a_docstring_with_its_signature(name):
    doc = inspect.getdoc(getattr(CustomDensityForce, name))
    assert doc, name
    assert doc.splitlines()[0].startswith(name + "("), doc.splitlines()[0]
    assert len(doc) > len(name) + 30


def test_help_documents_the_class():
    text = inspect.getdoc(CustomDensityForce)
    for phrase in ("embedding", "density function", "pair function", "lucy2d", "kJ/mol"):
        assert phrase in text
    import pydoc
    rendered = pydoc.render_doc(CustomDensityForce, renderer=pydoc.plaintext)
    assert "getDensities(self, context) -> numpy.ndarray" in rendered
    assert "NoCutoff" in rendered


def test_kernel_diagnostics_report_the_kernel_of_a_context():
    od = openmmdensity
    # The CPU platform's kernel says how it evaluated the force: tabulated, which loops, threads.
    n = 61
    system = openmm.System()
    for _ in range(n):
        system.addParticle(1.0)
    force = od.sph.createDensityForce(kernel="lucy2d", h=3.0, epsilon=1.0, pairRange=1.0,
                                      embedding="(rho-1)^2/2", includeSelf=True, numParticles=n)
    system.addForce(force)
    context = openmm.Context(system, openmm.VerletIntegrator(0.01), openmm.Platform.getPlatformByName("CPU"),
                             {"Threads": "2"})
    context.setPositions(od.sph.hexagonalPatch(4))
    context.getState(getEnergy=True)
    info = force.getKernelDiagnostics(context)
    assert info["particles"] == str(n)
    assert info["tabulated"] == "1" and "intervals" in info["tables"]
    assert info["isa"] in ("avx512", "avx2", "generic")
    assert info["threads"] == "1"  # 61 particles: too few pairs to use the pool
    assert int(info["listBuilds"]) == 1
    assert info["platform"] == "CPU"
    assert "isa" in od.CustomDensityForce.getKernelDiagnostics.__doc__


def test_kernel_diagnostics_of_two_contexts_from_two_threads():
    # Diagnostics belong to a Context: two Contexts (different sizes) queried from two threads
    # at once each report their own kernel, every time.
    import threading
    od = openmmdensity
    runs = []
    for cells, platform in ((3, "CPU"), (5, "CPU"), (4, "Reference")):
        positions = od.sph.hexagonalPatch(cells)
        n = len(positions)
        system = openmm.System()
        for _ in range(n):
            system.addParticle(1.0)
        force = od.sph.createDensityForce(kernel="lucy2d", h=3.0, epsilon=1.0, pairRange=1.0,
                                          embedding="(rho-1)^2/2", includeSelf=True, numParticles=n)
        system.addForce(force)
        context = openmm.Context(system, openmm.VerletIntegrator(0.01), openmm.Platform.getPlatformByName(platform))
        context.setPositions(positions)
        context.getState(getEnergy=True)
        runs.append((force, context, n, platform))
    failures = []

    def query(run):
        force, context, n, platform = run
        for _ in range(200):
            info = force.getKernelDiagnostics(context)
            if info["particles"] != str(n) or info["platform"] != platform:
                failures.append(info)
    threads = [threading.Thread(target=query, args=(run,)) for run in runs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not failures
    assert int(runs[2][0].getKernelDiagnostics(runs[2][1])["pairs"]) > 0
