"""scikit-build-core metadata provider (pyproject.toml): the wheel's run-time requirements.

The wheel's C++ libraries are compiled against one OpenMM and work with that one only (OpenMM
keeps no binary compatibility between versions), so the wheel requires exactly the `openmm` of
the environment it is built in.  openmmdensity/_version.py checks the same at import time.
"""


def dynamic_metadata(field, settings=None):
    if field != "dependencies":
        raise ValueError("openmm_requirement provides only 'dependencies', not %r" % field)
    if settings:
        raise ValueError("openmm_requirement takes no settings (got %r)" % sorted(settings))
    try:
        import openmm
    except ImportError as error:
        raise RuntimeError("building openmmdensity needs the `openmm` package (8.x) in the build "
                           "environment: %s" % error)
    return ["openmm==%s" % openmm.__version__, "numpy"]
