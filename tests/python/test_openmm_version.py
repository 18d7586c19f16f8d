"""Which OpenMM the package runs against: the one its build tree was configured for.

ctest passes that version in OPENMMDENSITY_EXPECTED_OPENMM_VERSION (build/TestEnvironment.cmake),
so running the 7.7 tree's package under the 8.6.1 interpreter (or the reverse), or a plugin
built for one OpenMM loaded into the other, fails here instead of passing silently.
"""
import os
import re

import pytest

import openmm

import openmmdensity
from openmmdensity import _version


def expected_openmm_version():
    expected = os.environ.get("OPENMMDENSITY_EXPECTED_OPENMM_VERSION")
    if expected is None:
        if os.environ.get("OPENMMDENSITY_EXPECTED_PACKAGE") is not None:
            pytest.fail("run by ctest without OPENMMDENSITY_EXPECTED_OPENMM_VERSION (TestEnvironment.cmake not read)")
        pytest.skip("not run by ctest (OPENMMDENSITY_EXPECTED_OPENMM_VERSION unset)")
    return expected


def test_openmm_is_the_configured_version():
    expected = expected_openmm_version()
    print("OpenMM %s from %s" % (openmm.__version__, os.path.dirname(openmm.__file__)))
    assert openmm.__version__ == expected
    assert openmm.Platform.getOpenMMVersion() == expected


def test_package_was_built_for_this_openmm():
    assert _version.openmm_version == openmm.__version__


def test_one_libOpenMM_in_the_process():
    # Our extension and plugins link libOpenMM by its soname: they must share the copy openmm's
    # own module loaded, never bring a second one (Debian's next to a wheel's, say).
    system = openmm.System()
    system.addParticle(1.0)
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("rho^2")
    force.setDensityFunction("exp(-r)")
    force.setPairFunction("0")
    force.addParticle()
    system.addForce(force)
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), openmm.Platform.getPlatformByName("CPU"))
    context.setPositions([openmm.Vec3(0, 0, 0)])
    context.getState(getEnergy=True)     # our CPU kernel ran: its plugin is mapped too
    with open("/proc/self/maps") as maps:
        mapped = {line.split()[-1] for line in maps if "/" in line}
    paths = {os.path.realpath(p) for p in mapped if re.fullmatch(r"libOpenMM\.so(\.[0-9.]+)?", os.path.basename(p))}
    assert len(paths) == 1, paths
    for plugin in openmmdensity.loadedPlugins:
        assert os.path.isfile(plugin)


def test_mismatched_openmm_is_refused(monkeypatch):
    # The import-time check names both versions.
    monkeypatch.setattr(_version, "openmm_version", "0.0")
    with pytest.raises(ImportError, match="built against OpenMM 0.0.*has OpenMM " + openmm.__version__.replace(".", r"\.")):
        _version._check_openmm()
