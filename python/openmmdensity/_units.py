"""Unit handling of the whole package, in one place (internal).

OpenMM's own Python wrapper strips openmm.unit quantities in generated code that Debian's
build does not expose to plugins, so openmmdensity does it here, for the SWIG wrapper and
for every helper module: lengths are converted to nm (and must be lengths), other
quantities to OpenMM's MD unit system (nm, ps, amu, kJ/mol, ...) or to the units a helper
names.  Plain numbers pass through unchanged.
"""
import numbers
import operator

from openmm import unit

#: kJ/mol per eV: e N_A / 1000 with the exact SI values e = 1.602176634e-19 C and
#: N_A = 6.02214076e23 /mol (the nearest double; C++: EAMPotential::KJPerEV).
KJ_PER_EV = 96.485332123310018


def _plain_number(value, what):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        try:
            return float(value)
        except (TypeError, ValueError):
            raise TypeError("%s must be a number or an openmm.unit Quantity, not %r"
                            % (what, value)) from None
    return float(value)


def length_value(value, what="length"):
    """A length in nm: a number (taken to be nm) or a Quantity with length units."""
    if unit.is_quantity(value):
        if not value.unit.is_compatible(unit.nanometer):
            raise TypeError("%s must be a length (e.g. 1.2*unit.nanometer), but %s has units "
                            "of %s" % (what, value, value.unit))
        return _plain_number(value.value_in_unit(unit.nanometer), what)
    return _plain_number(value, what)


def energy_value(value, what="energy"):
    """An energy in kJ/mol: a number or a Quantity with molar-energy units."""
    if unit.is_quantity(value):
        if not value.unit.is_compatible(unit.kilojoule_per_mole):
            raise TypeError("%s must be an energy (e.g. 2.5*unit.kilojoule_per_mole), but %s has "
                            "units of %s" % (what, value, value.unit))
        return _plain_number(value.value_in_unit(unit.kilojoule_per_mole), what)
    return _plain_number(value, what)


def value_in(value, units, what="value"):
    """A plain number in `units` from a number (taken to be in `units`) or a compatible Quantity."""
    if unit.is_quantity(value):
        if not value.unit.is_compatible(units):
            raise TypeError("%s must be in units compatible with %s, not %s" % (what, units, value.unit))
        value = value.value_in_unit(units)
    return _plain_number(value, what)


def nanometers(value):
    """A length in nm as the openmm.unit Quantity that OpenMM's getters return."""
    return value * unit.nanometer


def positions_nm(positions):
    """Positions (a list of Vec3 / an (N, 3) array, or a Quantity of them) without units, in nm."""
    if unit.is_quantity(positions):
        return positions.value_in_unit(unit.nanometer)
    return positions


def md_value(value, what="value"):
    """A number, or a Quantity converted to OpenMM's MD unit system (nm, ps, amu, kJ/mol)."""
    if unit.is_quantity(value):
        value = value.value_in_unit_system(unit.md_unit_system)
    return _plain_number(value, what)


def type_value(value):
    """A particle type: an integer."""
    if unit.is_quantity(value):
        raise TypeError("a particle type must be an integer, not the Quantity %s" % (value,))
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError("a particle type must be an integer, not %r" % (value,)) from None


def nonbonded_method_value(value):
    """One of CustomDensityForce.NoCutoff (0), CutoffNonPeriodic (1), CutoffPeriodic (2)."""
    try:
        method = operator.index(value)
    except TypeError:
        raise TypeError("the nonbonded method must be CustomDensityForce.NoCutoff, "
                        "CutoffNonPeriodic or CutoffPeriodic, not %r" % (value,)) from None
    if method not in (0, 1, 2):
        raise ValueError("unknown nonbonded method %d: use CustomDensityForce.NoCutoff (0), "
                         "CutoffNonPeriodic (1) or CutoffPeriodic (2)" % method)
    return method


def keep_alive(obj, owner):
    """Let `obj` (a view into `owner`'s C++ object) keep the Python `owner` alive."""
    try:
        obj._openmmdensity_owner = owner
    except AttributeError:
        pass


def force_class_name(force):
    return type(force).__name__
