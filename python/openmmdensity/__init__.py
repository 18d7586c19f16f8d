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
        # Our CUDA kernel cannot load where OpenMM's CUDA platform could not (no NVIDIA driver,
        # or no openmm-cuda package): expected there, not worth a warning.
        platforms = [_openmm.Platform.getPlatform(i).getName() for i in range(_openmm.Platform.getNumPlatforms())]
        failures = [f for f in _openmm.Platform.getPluginLoadFailures()
                    if "CUDA" in platforms or "OpenMMDensityCUDA" not in f]
        if failures:
            _warnings.warn("openmmdensity: some kernel plugins failed to load:\n  "
                           + "\n  ".join(failures))
    _openmm._openmmdensity_loaded_plugins = names
    loadedPlugins.extend(names)


_loadPlugins()

from . import integrators, reporters, sph  # noqa: E402  (they use the names above)


def __getattr__(name):
    # Other helper modules (e.g. openmmdensity.eam) are imported on first use.
    if not name.startswith("_") and _os.path.exists(
            _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), name + ".py")):
        return _importlib.import_module("." + name, __name__)
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


# isCustomDensityForce and asCustomDensityForce remain importable but are deprecated
# (CustomDensityForce.isinstance / CustomDensityForce.cast).
__all__ = ["CustomDensityForce",
           "findCustomDensityForces", "integrators", "reporters", "sph", "PLUGIN_DIRECTORY",
           "loadedPlugins", "__version__"]
