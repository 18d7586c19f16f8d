"""Python-side reliability (issue 12): a cast keeps its owner alive, bad tables and malformed
XML give an openmm.OpenMMException naming the problem, never a crash.  The crash-prone cases
run in a child process, so that a segfault fails the test instead of ending the suite."""
import gc
import os
import subprocess
import sys
import textwrap

import pytest

import openmm

from openmmdensity import CustomDensityForce


def _run_child(code):
    """Run code in a fresh interpreter with this one's module path; return (status, output)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    child = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, universal_newlines=True, timeout=300)
    return child.returncode, child.stdout


def _force_xml():
    force = CustomDensityForce()
    force.setEmbeddingFunction("0.5*(rho-1)^2")
    force.setDensityFunction("lucy3d(r,1)")
    force.setPairFunction("0.1*lucy3d(r,1)")
    force.setNonbondedMethod(CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(1.0)
    system = openmm.System()
    for _ in range(3):
        system.addParticle(1.0)
        force.addParticle(0, 1.0)
    system.addForce(force)
    return openmm.XmlSerializer.serialize(system)


def test_cast_of_a_temporary_systems_force_keeps_it_alive():
    xml = _force_xml()
    status, output = _run_child("""
        import gc, openmm, openmmdensity
        xml = %r
        force = openmmdensity.CustomDensityForce.cast(openmm.XmlSerializer.deserialize(xml).getForce(0))
        gc.collect()
        junk = [openmm.System() for _ in range(1000)]   # reuse the freed memory, if it was freed
        assert force.getNumParticles() == 3, force.getNumParticles()
        assert force.getEmbeddingFunction() == "0.5*(rho-1)^2"
        plain = openmm.XmlSerializer.deserialize(xml).getForce(0)
        gc.collect()
        assert openmmdensity.CustomDensityForce.isinstance(plain)
        print("ok")
    """ % xml)
    assert status == 0 and "ok" in output, output


def test_cast_of_an_owned_force_still_owns_it():
    force = CustomDensityForce()
    force.setEmbeddingFunction("rho")
    plain = openmm.XmlSerializer.clone(force)
    assert plain.thisown
    cast = CustomDensityForce.cast(plain)
    assert cast.thisown and not plain.thisown
    del plain
    gc.collect()
    assert cast.getEmbeddingFunction() == "rho"


def test_discrete_table_past_its_end_is_an_exception(platform):
    force = CustomDensityForce()
    force.setEmbeddingFunction("0.5*(rho-1)^2")
    force.setDensityFunction("lucy3d(r,1)")
    force.setPairFunction("disc(floor(r*4))")
    force.addTabulatedFunction("disc", openmm.Discrete1DFunction([1, 2, 3, 4, 5]))
    system = openmm.System()
    for _ in range(2):
        system.addParticle(1.0)
        force.addParticle(0, 1.0)
    system.addForce(force)
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), platform)
    context.setPositions([openmm.Vec3(0, 0, 0), openmm.Vec3(2, 0, 0)])
    with pytest.raises(openmm.OpenMMException, match="disc"):
        context.getState(getEnergy=True)


@pytest.mark.parametrize("attribute,value", [("m", "1,5"), ("m", "0.5x"), ("type", "0x10"), ("type", "inf"),
                                             ("includeSelfDensity", "NonbondedForce"), ("method", "9")])
def test_malformed_xml_attribute_is_refused(attribute, value):
    xml = _force_xml()
    start = xml.index("<Force ")
    if attribute in ("m", "type"):
        start = xml.index("<Particle ", xml.index("<Particles", xml.index("CustomDensityForce")))
    at = xml.index(" %s=\"" % attribute, start) + len(attribute) + 3
    bad = xml[:at] + value + xml[xml.index('"', at):]
    with pytest.raises(openmm.OpenMMException, match="%s=\"%s\"" % (attribute, value)):
        openmm.XmlSerializer.deserialize(bad)


def test_kernel_diagnostics_from_two_threads():
    import threading
    force = CustomDensityForce()
    force.setEmbeddingFunction("0.5*(rho-1)^2")
    force.setDensityFunction("lucy3d(r,1)")
    force.setNonbondedMethod(CustomDensityForce.CutoffNonPeriodic)
    force.setCutoffDistance(1.0)
    system = openmm.System()
    for _ in range(3):
        system.addParticle(1.0)
        force.addParticle(0, 1.0)
    system.addForce(force)
    context = openmm.Context(system, openmm.VerletIntegrator(0.001), openmm.Platform.getPlatformByName("CPU"))
    context.setPositions([openmm.Vec3(0, 0, 0), openmm.Vec3(0.5, 0, 0), openmm.Vec3(0, 0.5, 0)])
    context.getState(getEnergy=True)
    expected = force.getKernelDiagnostics(context)
    bad = []

    def ask():
        for _ in range(300):
            info = force.getKernelDiagnostics(context)
            if info.get("isa") != expected.get("isa") or info.get("particles") != expected.get("particles"):
                bad.append(info)

    threads = [threading.Thread(target=ask) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not bad, bad[:1]
