"""openmmdensity: density-dependent many-body forces (EAM, SPH) for OpenMM.

The package gives OpenMM one new force, :class:`CustomDensityForce`, with energy

    E = sum_i F(rho_i, m_i) + sum_{i<j} phi(r_ij),
    rho_i = [self ? m_i f(0) : 0] + sum_{j != i, r_ij < rc} m_j f(r_ij),

where F (embedding), f (density) and phi (pair) are algebraic expressions, as in OpenMM's
Custom*Force classes.  ``help(openmmdensity.CustomDensityForce)`` documents every method.

Importing the package loads the plugin's platform kernels (Reference, and CPU / OpenCL
where built) from the package's own ``plugins`` folder, alongside the platforms OpenMM
already loaded (nothing is hidden; no environment variable is needed).

Helper modules (pure Python):

- :mod:`openmmdensity.integrators`: RK4, damped velocity-Verlet and Gaussian isokinetic
  CustomIntegrators, aware of 2D systems.
- :mod:`openmmdensity.reporters`: per-particle density and inertia-tensor reporters for
  ``openmm.app.Simulation``.
- :mod:`openmmdensity.sph`: 2D hexagonal patches and the SPH / embedded-atom model of
  W. G. Hoover, Physica A 260 (1998) 244, in one call.

Example::

    import openmm, openmmdensity
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("(rho-1)^2/2")
    force.setDensityFunction("lucy2d(r, 5)")
    force.setPairFunction("lucy2d(r, 1)")
    force.setNonbondedMethod(openmmdensity.CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(5.0)
"""
import importlib as _importlib
import os as _os
import warnings as _warnings

import openmm as _openmm

from ._version import __version__
from .openmmdensity import (CustomDensityForce, asCustomDensityForce, findCustomDensityForces,
                            isCustomDensityForce)

#: The folder from which the plugin's kernel libraries are loaded.
PLUGIN_DIRECTORY = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "plugins")

#: The plugin libraries loaded by this import (full paths).
loadedPlugins = []


def _loadPlugins():
    """Load the kernel plugins in PLUGIN_DIRECTORY into OpenMM, once per process."""
    # Platform.loadPluginsFromDirectory *adds* these libraries' kernels: the platforms
    # OpenMM loaded from its own plugin folder (CPU, OpenCL, ...) stay available.
    if getattr(_openmm, "_openmmdensity_loaded_plugins", None) is not None:
        loadedPlugins.extend(_openmm._openmmdensity_loaded_plugins)
        return
    if not _os.path.isdir(PLUGIN_DIRECTORY):
        _warnings.warn("openmmdensity: no plugin folder %s; CustomDensityForce will have no "
                       "kernels (is the package built/installed completely?)" % PLUGIN_DIRECTORY)
        names = []
    else:
        names = list(_openmm.Platform.loadPluginsFromDirectory(PLUGIN_DIRECTORY))
        failures = list(_openmm.Platform.getPluginLoadFailures())
        if failures:
            _warnings.warn("openmmdensity: some kernel plugins failed to load:\n  "
                           + "\n  ".join(failures))
    _openmm._openmmdensity_loaded_plugins = names
    loadedPlugins.extend(names)


_loadPlugins()

from . import integrators, reporters, sph  # noqa: E402  (they use the names above)


def cpuKernelInfo():
    """How the CPU platform's kernel evaluated the CustomDensityForce it ran last in this process.

    Returns a dict of strings (empty if no CPU-platform Context has evaluated one yet), e.g.
    ``isa`` (the pair loops' instruction set: avx512, avx2 or generic), ``threads`` (threads
    used: small systems run on one), ``tabulated`` ("1" when f and phi come from the tables),
    ``tables`` (the table grid and its largest error, relative to the bound 1e-10),
    ``listBuilds`` (neighbour-list builds so far), ``listEntries`` / ``listPadding``
    (listed pairs, padding included), ``exactPairs`` (pairs evaluated exactly in the last
    evaluation), ``memoryBytes`` (the kernel's buffers), ``embedding0`` ... (the F tables per
    type).  Useful to check that a model is tabulated, and how much each step rebuilds::

        context.getState(getEnergy=True)
        info = openmmdensity.cpuKernelInfo()
        print(info["isa"], info["tables"])
    """
    import ctypes
    for path in loadedPlugins:
        if "DensityCPU" in _os.path.basename(path):
            library = ctypes.CDLL(path)  # the library OpenMM loaded: the same handle
            library.openmmDensityCpuLastKernelInfo.restype = ctypes.c_char_p
            text = library.openmmDensityCpuLastKernelInfo().decode()
            return dict(line.split("=", 1) for line in text.splitlines() if "=" in line)
    return {}


def gpuKernelInfo(platform="OpenCL"):
    """How the GPU kernel (platform "OpenCL" or "CUDA") evaluated the CustomDensityForce it ran
    last in this process: a dict of strings (empty if none ran), ``precision``, ``atoms``,
    ``blocks`` (of 32 atoms), ``blockPairs`` (the 32x32 tiles each pass visits),
    ``maxBlockPairs`` (the list's capacity) and ``deviceBytes`` (the kernel's own buffers)."""
    import ctypes
    for path in loadedPlugins:
        if "Density" + platform in _os.path.basename(path):
            library = ctypes.CDLL(path)
            function = getattr(library, "openmmDensity%sLastKernelInfo" % platform)
            function.restype = ctypes.c_char_p
            text = function().decode()
            return dict(line.split("=", 1) for line in text.splitlines() if "=" in line)
    return {}


def __getattr__(name):
    # Other helper modules (e.g. openmmdensity.eam) are imported on first use.
    if not name.startswith("_") and _os.path.exists(
            _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), name + ".py")):
        return _importlib.import_module("." + name, __name__)
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


__all__ = ["CustomDensityForce", "isCustomDensityForce", "asCustomDensityForce",
           "findCustomDensityForces", "integrators", "reporters", "sph", "PLUGIN_DIRECTORY",
           "loadedPlugins", "cpuKernelInfo", "gpuKernelInfo", "__version__"]
