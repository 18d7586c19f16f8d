"""openmmdensity.eam: embedded-atom-method potential files as OpenMM forces.

Reads the tabulated EAM formats of LAMMPS and of the NIST Interatomic Potentials
Repository and builds a :class:`~openmmdensity.CustomDensityForce` (or a whole
``openmm.System``) that gives LAMMPS' energies and forces to round-off:

- funcfl ``.eam`` (DYNAMO single element, LAMMPS ``pair_style eam``); several funcfl files
  combine as LAMMPS combines them (cross pairs from Z_i Z_j, one common grid);
- setfl ``.eam.alloy`` (``pair_style eam/alloy``);
- Finnis-Sinclair ``.eam.fs`` (``pair_style eam/fs``).

Units are converted exactly (files: eV and Angstrom; OpenMM: kJ/mol and nm, 1 eV =
96.485332123310018 kJ/mol, the product of the exact SI e and N_A); masses come from the file.  Example::

    from openmm import app, unit
    import openmm, openmmdensity.eam as eam

    pdb = app.PDBFile("copper.pdb")                   # a periodic box of Cu atoms
    potential = eam.EAMPotential("/usr/share/lammps/potentials/Cu_u3.eam")
    system = potential.createSystem(pdb.topology)     # masses, box, the EAM force
    integrator = openmm.LangevinMiddleIntegrator(300*unit.kelvin, 1/unit.picosecond,
                                                 2*unit.femtosecond)
    simulation = app.Simulation(pdb.topology, system, integrator)
    simulation.context.setPositions(pdb.positions)

Elements are matched by symbol (``atom.element.symbol``, or the atom name when a PDB atom
has no element); ``elementMap`` maps other names onto the potential's elements, like the
element list of LAMMPS' ``pair_coeff * * file.eam.alloy Cu Ni`` (any subset, any order).

Per-atom energies (LAMMPS' ``compute pe/atom``) and per-atom stresses (``compute
stress/atom``) are :func:`atomEnergies` and :func:`atomStresses`.  Densities above an
embedding table's end are continued as LAMMPS does and counted per Context:
:func:`numOutOfRange` (``numOutOfRange(simulation)``).
"""
import os as _os

import numpy as _np
import openmm as _openmm
from openmm import unit as _unit

from . import _units
from .openmmdensity import CustomDensityForce, LammpsSplineFunction, _EAMPotential

__all__ = ["EAMPotential", "LammpsSplineFunction", "atomEnergies", "atomStresses",
           "numOutOfRange", "resetOutOfRange", "KJ_PER_EV", "BAR_A3_PER_EV_LAMMPS"]

#: kJ/mol per eV, e N_A / 1000 with the exact SI e and N_A (the C++ EAMPotential.KJPerEV).
KJ_PER_EV = _units.KJ_PER_EV
#: LAMMPS' metal-units factor from eV to bar*Angstrom^3 (force->nktv2p), for stress/atom.
BAR_A3_PER_EV_LAMMPS = 1.6021765e6

_FORMATS = {"funcfl": _EAMPotential.Funcfl, "setfl": _EAMPotential.Setfl,
            "fs": _EAMPotential.FinnisSinclair, "finnis-sinclair": _EAMPotential.FinnisSinclair}
_FORMAT_NAMES = {_EAMPotential.Funcfl: "funcfl", _EAMPotential.Setfl: "setfl",
                 _EAMPotential.FinnisSinclair: "fs"}


def _isTopology(obj):
    return hasattr(obj, "atoms") and hasattr(obj, "getPeriodicBoxVectors")


class EAMPotential(object):
    """An EAM potential read from LAMMPS / NIST files.

    Parameters
    ----------
    path : str or path-like, or a list of them
        One file (format from its name: ``*.eam.fs`` Finnis-Sinclair, ``*.eam.alloy``
        setfl, otherwise funcfl), or several funcfl files (one element each, like several
        LAMMPS ``pair_coeff i i file.eam`` lines, in that order).
    format : str, optional
        ``"funcfl"``, ``"setfl"`` or ``"fs"`` to override the guess from the name.
    elementNames : list of str, optional
        funcfl only: names for the files' elements (default: the chemical symbol of the
        atomic number in each file).

    Errors in a file raise ``openmm.OpenMMException`` naming the file, line and what was
    expected.
    """

    def __init__(self, path, format=None, elementNames=None):
        paths = [path] if isinstance(path, (str, bytes, _os.PathLike)) else list(path)
        if not paths:
            raise ValueError("EAMPotential: no file given")
        paths = [_os.fspath(p) for p in paths]
        if elementNames is not None and len(elementNames) != len(paths):
            raise ValueError("EAMPotential: %d element names for %d files" % (len(elementNames), len(paths)))
        self._potential = _EAMPotential()
        for i, p in enumerate(paths):
            name = elementNames[i] if elementNames is not None else ""
            if format is None:
                self._potential.load(p, name)
            else:
                if format.lower() not in _FORMATS:
                    raise ValueError("EAMPotential: unknown format %r (use funcfl, setfl or fs)" % format)
                self._potential.load(p, _FORMATS[format.lower()], name)

    # ---- what the file gives ----
    @property
    def elements(self):
        """The element names, in file order (the particle types of the force)."""
        return list(self._potential.getElements())

    @property
    def cutoff(self):
        """The cutoff (a length Quantity, nm)."""
        return self._potential.getCutoff() * _unit.nanometer

    @property
    def masses(self):
        """{element: mass Quantity (daltons)} from the file."""
        return {e: m * _unit.dalton for e, m in zip(self.elements, self._potential.getMasses())}

    @property
    def format(self):
        """``"funcfl"``, ``"setfl"`` or ``"fs"``."""
        return _FORMAT_NAMES[self._potential.getFormat()]

    @property
    def files(self):
        return list(self._potential.getFiles())

    def latticeConstant(self, element):
        """The lattice constant the file gives for an element (Quantity, Angstrom)."""
        return self._potential.getLatticeConstant(self._index(element)) * _unit.angstrom

    def latticeType(self, element):
        """The lattice type the file gives for an element (e.g. 'FCC'), or ''."""
        return self._potential.getLatticeType(self._index(element))

    def _index(self, element):
        i = self._potential.getElementIndex(element)
        if i < 0:
            raise ValueError("the potential has no element %r (it has %s)" % (element, ", ".join(self.elements)))
        return i

    # ---- from topologies to elements ----
    def elementsOf(self, topologyOrElements, elementMap=None):
        """The potential's element of every atom.

        ``topologyOrElements`` is an ``openmm.app.Topology`` (each atom's element symbol,
        or its name if it has no element) or a sequence of names.  ``elementMap`` maps
        names onto the potential's elements (e.g. ``{"CU": "Cu"}``, or ``{"Ag": "Cu"}`` to
        run one element's atoms with another's functions).  Names match exactly, then
        ignoring case."""
        if _isTopology(topologyOrElements):
            names = []
            for atom in topologyOrElements.atoms():
                names.append(atom.element.symbol if atom.element is not None else atom.name)
        else:
            names = [str(n) for n in topologyOrElements]
        known = self.elements
        lower = {e.lower(): e for e in known}
        result = []
        missing = set()
        for name in names:
            mapped = elementMap.get(name, name) if elementMap else name
            if mapped in known:
                result.append(mapped)
            elif mapped.strip().lower() in lower:
                result.append(lower[mapped.strip().lower()])
            else:
                missing.add(mapped)
        if missing:
            raise ValueError("EAMPotential: atoms of element(s) %s, which the potential (%s) does not have; "
                             "map them with elementMap" % (", ".join(sorted(missing)), ", ".join(known)))
        return result

    # ---- forces and systems ----
    def createForce(self, topologyOrElements, lammpsInterpolation=True, periodic=None, elementMap=None):
        """A CustomDensityForce for these atoms (types = element indices of the file).

        Parameters
        ----------
        topologyOrElements : openmm.app.Topology or sequence of str
        lammpsInterpolation : bool
            True (default): LAMMPS' own interpolation of the tables, matching LAMMPS to
            round-off; False: OpenMM's natural splines (Continuous1DFunction).
        periodic : bool, optional
            CutoffPeriodic or CutoffNonPeriodic; default: whether the Topology has a box
            (True for a list of names).
        elementMap : dict, optional
            See :meth:`elementsOf`.
        """
        elements = self.elementsOf(topologyOrElements, elementMap)
        if periodic is None:
            periodic = (topologyOrElements.getPeriodicBoxVectors() is not None
                        if _isTopology(topologyOrElements) else True)
        method = CustomDensityForce.CutoffPeriodic if periodic else CustomDensityForce.CutoffNonPeriodic
        return self._potential.createForce(elements, bool(lammpsInterpolation), method)

    def createSystem(self, topology, lammpsInterpolation=True, elementMap=None, boxVectors=None):
        """An ``openmm.System`` for a Topology: one particle per atom with the file's mass,
        the Topology's periodic box (or ``boxVectors``), and the EAM force (periodic when
        there is a box)."""
        elements = self.elementsOf(topology, elementMap)
        masses = dict(zip(self.elements, self._potential.getMasses()))
        system = _openmm.System()
        for e in elements:
            system.addParticle(masses[e] * _unit.dalton)
        box = boxVectors if boxVectors is not None else topology.getPeriodicBoxVectors()
        if box is not None:
            system.setDefaultPeriodicBoxVectors(*box)
        system.addForce(self._potential.createForce(
            elements, bool(lammpsInterpolation),
            CustomDensityForce.CutoffPeriodic if box is not None else CustomDensityForce.CutoffNonPeriodic))
        return system

    def __repr__(self):
        return "<openmmdensity.eam.EAMPotential %s: %s, cutoff %g nm>" % (
            self.format, " ".join(self.elements), self._potential.getCutoff())


def _eamForce(forceOrSystem):
    """The CustomDensityForce given, or the first one of a System."""
    if isinstance(forceOrSystem, _openmm.System):
        for i in range(forceOrSystem.getNumForces()):
            if CustomDensityForce.isinstance(forceOrSystem.getForce(i)):
                return CustomDensityForce.cast(forceOrSystem.getForce(i))
        raise ValueError("the System has no CustomDensityForce")
    if isinstance(forceOrSystem, CustomDensityForce):
        return forceOrSystem
    if CustomDensityForce.isinstance(forceOrSystem):
        return CustomDensityForce.cast(forceOrSystem)
    raise TypeError("expected a CustomDensityForce or a System containing one")


def atomEnergies(context, forceOrSystem, eV=False):
    """Each atom's energy E_i = F(rho_i) + 1/2 sum_j phi_ij in the Context's current state
    (LAMMPS' compute pe/atom), a numpy array in kJ/mol (eV with ``eV=True``); they sum to
    the force's energy."""
    energies = _np.asarray(_eamForce(forceOrSystem).getParticleEnergies(context))
    return energies / KJ_PER_EV if eV else energies


def atomStresses(context, forceOrSystem, lammpsUnits=False):
    """Each atom's virial stress tensor, an (N, 6) numpy array (xx, yy, zz, xy, xz, yz).

    In OpenMM units (default) it is the force's per-particle virial W_i (kJ/mol), the sum of
    which gives the pressure P = (2 KE + trace W) / (3 V).  With ``lammpsUnits=True`` it is
    LAMMPS' ``compute stress/atom NULL virial``, -W_i in bar*Angstrom^3 (LAMMPS' factor
    1.6021765e6 bar A^3 per eV); divide by an atomic volume for a stress."""
    virials = _np.asarray(_eamForce(forceOrSystem).getParticleVirials(context))
    if lammpsUnits:
        return -virials / KJ_PER_EV * BAR_A3_PER_EV_LAMMPS
    return virials


def _contextAndForce(contextOrSimulation, forceOrSystem, name):
    """The Context (of a Simulation) and the CustomDensityForce (given, of a System, or the
    Context's System's first)."""
    context = getattr(contextOrSimulation, "context", contextOrSimulation)
    if not isinstance(context, _openmm.Context):
        if forceOrSystem is None and (isinstance(context, _openmm.System) or CustomDensityForce.isinstance(context)):
            # The form of release 0.1, when the counts were kept in the force's tables.
            raise TypeError("%s(forceOrSystem) is gone: the counts belong to a Context now; call "
                            "%s(context_or_simulation, force) (the force may be left out)" % (name, name))
        raise TypeError("%s: expected a Context or a Simulation, got %r" % (name, contextOrSimulation))
    return context, _eamForce(context.getSystem() if forceOrSystem is None else forceOrSystem)


def numOutOfRange(contextOrSimulation, forceOrSystem=None):
    """How many evaluations of the force's EAM embedding tables in this Context fell outside
    them (densities below 0 or above rho_max, continued as LAMMPS does) since the Context was
    made or :func:`resetOutOfRange` was called: each force evaluation (an energy or forces, a
    step, ``getDensities``) counts the atoms whose density is outside the table.  The count is
    the Context's own (``force.getNumTableEvaluationsOutOfRange(context)``); the first case
    prints a warning.  ``forceOrSystem`` defaults to the Context's System's first
    CustomDensityForce."""
    context, force = _contextAndForce(contextOrSimulation, forceOrSystem, "numOutOfRange")
    return force.getNumTableEvaluationsOutOfRange(context)


def resetOutOfRange(contextOrSimulation, forceOrSystem=None):
    """Set the Context's count of :func:`numOutOfRange` to 0 (and re-arm its warning)."""
    context, force = _contextAndForce(contextOrSimulation, forceOrSystem, "resetOutOfRange")
    force.resetTableEvaluationsOutOfRange(context)
