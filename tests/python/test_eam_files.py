"""openmmdensity.eam: the file readers' refusals and the unit constant, from Python.

A funcfl file whose grid line's counts disagree with its tables is refused (LAMMPS would
read the tables shifted); a byte that is not UTF-8 in a file gives an error with a message
naming the file and line (not an empty one); 1 eV is e N_A with the exact SI values, in
Python as in C++; r tables that end short of the cutoff are warned about when the force is
built (LAMMPS holds their last value).
"""
from fractions import Fraction
import math

import openmm
import pytest

import openmmdensity.eam as eam
from openmmdensity import _units
from openmmdensity.openmmdensity import _EAMPotential

NRHO, NR = 50, 40


def write_funcfl(path, nrho=NRHO, nr=NR, bad_entry=None):
    """A small funcfl file (five values a line); header counts nrho, nr; the tables hold
    NRHO and 2 NR values.  bad_entry replaces the first value of the fifth table line."""
    values = ([-math.sqrt(0.01 * k) for k in range(NRHO)]
              + [2.0 * math.exp(-0.3 * k) for k in range(NR)]
              + [0.5 * math.exp(-0.2 * k) for k in range(NR)])
    words = [b"%.17g" % v for v in values]
    if bad_entry is not None:
        words[20] = bad_entry
    lines = [b"synthetic funcfl", b"29 63.55 3.61 FCC", b"%d 0.01 %d 0.1 3.9" % (nrho, nr)]
    lines += [b" ".join(words[k:k + 5]) for k in range(0, len(words), 5)]
    path.write_bytes(b"\n".join(lines) + b"\n")
    return str(path)


def test_consistent_funcfl_reads(tmp_path):
    potential = eam.EAMPotential(write_funcfl(tmp_path / "ok.eam"))
    assert potential.elements == ["Cu"]


@pytest.mark.parametrize("nrho, nr, extra", [(NRHO - 5, NR, 5), (NRHO, NR - 5, 10), (NRHO - 2, NR, 2)])
def test_funcfl_counts_disagreeing_with_tables_are_refused(tmp_path, nrho, nr, extra):
    path = write_funcfl(tmp_path / "shifted.eam", nrho=nrho, nr=nr)
    with pytest.raises(openmm.OpenMMException) as info:
        eam.EAMPotential(path)
    message = str(info.value)
    assert "shifted.eam" in message
    assert "Nrho = %d and Nr = %d" % (nrho, nr) in message
    assert "holds %d more" % extra in message
    assert "counts disagree" in message


def test_funcfl_count_too_large_is_a_truncated_table(tmp_path):
    path = write_funcfl(tmp_path / "long.eam", nr=NR + 5)
    with pytest.raises(openmm.OpenMMException, match="the table is truncated"):
        eam.EAMPotential(path)


def test_non_utf8_byte_gives_a_real_message(tmp_path):
    path = write_funcfl(tmp_path / "latin1.eam", bad_entry=b"0.5\xff")
    with pytest.raises(openmm.OpenMMException) as info:
        eam.EAMPotential(path)
    message = str(info.value)
    # Line 8: two header lines after the comment, then the fifth line of values.
    assert "latin1.eam', line 8: expected a number of the embedding function F(rho), found '0.5\\xff'" in message


def test_kj_per_ev_is_exact():
    exact = Fraction("1.602176634e-19") * Fraction("6.02214076e23") / 1000
    assert _units.KJ_PER_EV == 96.485332123310018
    assert eam.KJ_PER_EV == _units.KJ_PER_EV == _EAMPotential.KJPerEV
    import openmmdensity.lammps
    assert openmmdensity.lammps.KJ_PER_MOL_PER_EV == _units.KJ_PER_EV
    # The nearest double: within half a unit in the last place of the exact product.
    ulp = math.ulp(96.485332123310018) if hasattr(math, "ulp") else 2.0 ** -46
    assert abs(Fraction(eam.KJ_PER_EV) - exact) <= Fraction(ulp) / 2
    # The old value, 96.48533212, was 3.4e-11 relative off.
    assert abs(96.48533212 / eam.KJ_PER_EV - 1) > 3e-11


def write_setfl(path, names, cutoff=4.75):
    """A small setfl file for the elements named (bytes), same tables for each (r tables to
    4.75 Angstrom)."""
    n, nrho, nr = len(names), 20, 20
    lines = [b"synthetic setfl", b"", b"", b"%d %s" % (n, b" ".join(names)),
             b"%d 0.05 %d 0.25 %.17g" % (nrho, nr, cutoff)]
    for _ in names:
        lines.append(b"29 63.55 3.61 FCC")
        lines += [b"%.17g" % -math.sqrt(0.05 * k) for k in range(nrho)]
        lines += [b"%.17g" % math.exp(-0.5 * 0.25 * k) for k in range(nr)]
    for _ in range(n * (n + 1) // 2):
        lines += [b"%.17g" % (0.25 * k * 0.3 * math.exp(-0.25 * k)) for k in range(nr)]
    path.write_bytes(b"\n".join(lines) + b"\n")
    return str(path)


def test_element_names_that_are_not_utf8(tmp_path):
    # A name read from a file keeps its bytes (surrogateescape) and can be used again.
    potential = eam.EAMPotential(write_setfl(tmp_path / "odd.eam.alloy", [b"X\xff"]))
    assert potential.elements == ["X\udcff"]
    force = potential.createForce(["X\udcff", "X\udcff"], periodic=False)
    assert force.getNumParticles() == 2
    # An error that quotes such a name is readable.
    with pytest.raises(openmm.OpenMMException) as info:
        eam.EAMPotential(write_setfl(tmp_path / "twice.eam.alloy", [b"X\xff", b"X\xff"]))
    assert "line 4: element 'X\\xff' is named twice" in str(info.value)


def test_r_tables_short_of_the_cutoff_are_warned_about(tmp_path, capfd):
    # Tables to 4.75 Angstrom, cutoff 6: LAMMPS (and LammpsSplineFunction) hold the last value
    # over the gap; the force builder says so once, naming each table (not at every evaluation).
    capfd.readouterr()
    eam.EAMPotential(write_setfl(tmp_path / "ok.eam.alloy", [b"Cu"])).createForce(["Cu"], periodic=False)
    assert "short of the cutoff" not in capfd.readouterr().err
    short = eam.EAMPotential(write_setfl(tmp_path / "short.eam.alloy", [b"Cu"], cutoff=6.0))
    short.createForce(["Cu"], periodic=False)
    err = capfd.readouterr().err
    assert "'Cu: density rho(r)' ends at r = 4.75 Angstrom, more than a spacing short of the cutoff 6" in err
    assert "'Cu-Cu: r*phi(r) (eV Angstrom)'" in err
    assert "as LAMMPS does" in err
