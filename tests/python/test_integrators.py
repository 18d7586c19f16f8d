"""Each integrator's defining property, measured on the Reference and CPU platforms."""
import math

import numpy
import pytest

import openmm
from openmm import unit

import openmmdensity
from openmmdensity import integrators, sph

from conftest import forces_of, make_context, smooth_cluster_system


def _run(system, integrator, platform, x, v, steps):
    context = make_context(system, platform, integrator)
    context.setPositions(x)
    context.setVelocities(v)
    integrator.step(steps)
    state = context.getState(getPositions=True, getVelocities=True, getEnergy=True)
    return context, state


def _positions(state):
    return state.getPositions(asNumpy=True).value_in_unit(unit.nanometer)


def _velocities(state):
    return state.getVelocities(asNumpy=True).value_in_unit(unit.nanometer / unit.picosecond)


def test_integrators_are_custom_integrators():
    for integrator in (integrators.RK4Integrator(0.01), integrators.DampedVerletIntegrator(0.01, 0.1),
                       integrators.IsokineticIntegrator(0.01, 1.0)):
        assert isinstance(integrator, openmm.CustomIntegrator)
        xml = openmm.XmlSerializer.serialize(integrator)
        assert "mask" in xml
    assert integrators.RK4Integrator(0.02 * unit.picosecond).getStepSize().value_in_unit(unit.picosecond) == 0.02
    assert integrators.RK4Integrator(20 * unit.femtosecond).getStepSize().value_in_unit(unit.picosecond) == pytest.approx(0.02)


def test_rk4_global_error_falls_16_fold_when_dt_halves(platform):
    # Smooth forces (no cutoffs, analytic functions): the asymptotic regime of RK4.
    system, x, v = smooth_cluster_system()
    total = 2.0
    reference = _positions(_run(system, integrators.RK4Integrator(total / 1280, 2), platform, x, v, 1280)[1])
    errors = []
    for steps in (20, 40):
        state = _run(system, integrators.RK4Integrator(total / steps, 2), platform, x, v, steps)[1]
        errors.append(numpy.abs(_positions(state) - reference).max())
    ratio = errors[0] / errors[1]
    print("RK4 errors at dt = 0.1, 0.05: %.3e %.3e, ratio %.2f" % (errors[0], errors[1], ratio))
    assert 12 < ratio < 20
    assert errors[1] > 1e-9                    # well above round-off: the ratio is meaningful


def test_rk4_conserves_energy_to_order_dt4(reference):
    system, x, v = smooth_cluster_system()
    context, start = _run(system, integrators.RK4Integrator(0.02, 2), reference, x, v, 0)
    e0 = start.getPotentialEnergy()._value + start.getKineticEnergy()._value
    drifts = []
    for dt in (0.04, 0.02):
        state = _run(system, integrators.RK4Integrator(dt, 2), reference, x, v, int(round(2.0 / dt)))[1]
        drifts.append(abs(state.getPotentialEnergy()._value + state.getKineticEnergy()._value - e0))
    assert drifts[1] < 1e-6
    assert drifts[0] / drifts[1] > 8           # ~16 (order 4); far from Euler's 2


def _drop(rings=3, seed=2, jitter=0.0, speed=0.1):
    system, positions, _ = sph.paperModel(rings=rings)
    rng = numpy.random.default_rng(seed)
    x = numpy.array(positions.value_in_unit(unit.nanometer))
    x[:, :2] += rng.normal(0, jitter, (len(x), 2)) if jitter else 0
    v = numpy.zeros_like(x)
    v[:, :2] = rng.normal(0, speed, (len(x), 2))
    return system, x, v


def test_isokinetic_holds_the_kinetic_energy(platform):
    system, x, v = _drop()
    v[:, 2] = 0.3                              # out-of-plane velocities are removed (2D mask)
    n = len(x)
    temperature = 0.01                         # KE/N, reduced units
    integrator = integrators.IsokineticIntegrator(0.05, temperature, dimensions=2)
    context = make_context(system, platform, integrator)
    context.setPositions(x)
    context.setVelocities(v)
    worst = 0.0
    potential = []
    for _ in range(20):
        integrator.step(100)
        state = context.getState(getVelocities=True, getPositions=True, getEnergy=True)
        velocities = _velocities(state)
        kinetic = 0.5 * (velocities * velocities).sum()             # masses are 1
        worst = max(worst, abs(kinetic / (n * temperature) - 1))
        potential.append(state.getPotentialEnergy()._value)
        assert numpy.all(_positions(state)[:, 2] == 0.0)
        assert numpy.all(velocities[:, 2] == 0.0)
    print("isokinetic: max relative KE deviation over 2000 steps %.2e" % worst)
    assert worst < 1e-10
    # Rescaled once (before the first step), never again: the equations hold KE by themselves.
    assert integrator.getGlobalVariableByName("rescaleCount") == 1
    assert numpy.ptp(potential) > 1e-4         # and the system did move


def test_isokinetic_follows_the_gaussian_equations_of_motion(reference):
    """Against an independent RK4 integration (numpy) of m dv/dt = F - alpha m v,
    alpha = sum F.v / sum m v.v: the error is second order in dt."""
    system, x, v = _drop(rings=2, jitter=0.1)
    n = len(x)
    temperature = 0.02
    v *= math.sqrt(n * temperature / (0.5 * (v * v).sum()))
    forces = make_context(system, reference)

    def acceleration(xx, vv):
        forces.setPositions(xx)
        f = forces_of(forces)
        return f - ((f * vv).sum() / (vv * vv).sum()) * vv

    xr, vr = x.copy(), v.copy()
    h = 0.01
    for _ in range(500):                       # to t = 5
        k1x, k1v = vr, acceleration(xr, vr)
        k2x = vr + 0.5 * h * k1v
        k2v = acceleration(xr + 0.5 * h * k1x, k2x)
        k3x = vr + 0.5 * h * k2v
        k3v = acceleration(xr + 0.5 * h * k2x, k3x)
        k4x = vr + h * k3v
        k4v = acceleration(xr + h * k3x, k4x)
        xr = xr + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vr = vr + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    errors = []
    for dt in (0.1, 0.05):
        integrator = integrators.IsokineticIntegrator(dt, temperature, dimensions=2)
        state = _run(system, integrator, reference, x, v, int(round(5.0 / dt)))[1]
        errors.append(numpy.abs(_positions(state) - xr).max())
    print("isokinetic vs the Gaussian ODE: errors %.2e %.2e, ratio %.2f" % (errors[0], errors[1], errors[0] / errors[1]))
    assert errors[1] < 5e-3
    assert 3.2 < errors[0] / errors[1] < 4.8


def test_isokinetic_temperature_conventions():
    integrator = integrators.IsokineticIntegrator(0.01, 0.5, dimensions=2)
    assert integrator.getTemperature() == 0.5
    integrator.setTemperature(2.0 * unit.kilojoule_per_mole)
    assert integrator.getTemperature() == 2.0
    # Kelvin: KE per particle = (d/2) R T.
    integrator.setTemperature(300 * unit.kelvin)
    assert integrator.getTemperature() == pytest.approx(300 * 8.314462618e-3, rel=1e-6)
    three = integrators.IsokineticIntegrator(0.01, 300 * unit.kelvin, dimensions=3)
    assert three.getTemperature() == pytest.approx(1.5 * 300 * 8.314462618e-3, rel=1e-6)


def test_isokinetic_rescales_after_a_velocity_change(reference):
    system, x, v = _drop(rings=1)
    integrator = integrators.IsokineticIntegrator(0.05, 0.01, dimensions=2)
    context, _ = _run(system, integrator, reference, x, v, 10)
    context.setVelocities(3 * v)
    integrator.step(1)
    state = context.getState(getVelocities=True)
    velocities = _velocities(state)
    assert 0.5 * (velocities * velocities).sum() == pytest.approx(len(x) * 0.01, rel=1e-12)
    assert integrator.getGlobalVariableByName("rescaleCount") == 2


def test_damped_verlet_reaches_a_minimum(platform):
    system, x, v = _drop(rings=3, seed=3, jitter=0.1, speed=0.0)
    integrator = integrators.DampedVerletIntegrator(0.1, 0.1, dimensions=2)
    context, state = _run(system, integrator, platform, x, v, 3000)
    f = forces_of(context)
    print("damped: max |F| after t = 300: %.2e" % numpy.abs(f).max())
    assert numpy.abs(f).max() < 1e-5
    assert numpy.all(f[:, 2] == 0) and numpy.all(_positions(state)[:, 2] == 0)
    # No lower energy nearby: OpenMM's minimiser, started there, finds no descent.
    relaxed = state.getPotentialEnergy()._value
    minimiser = make_context(system, platform)
    minimiser.setPositions(_positions(state))
    openmm.LocalEnergyMinimizer.minimize(minimiser, 1e-8, 0)
    assert minimiser.getState(getEnergy=True).getPotentialEnergy()._value > relaxed - 1e-9
    start = make_context(system, platform)
    start.setPositions(x)
    assert start.getState(getEnergy=True).getPotentialEnergy()._value > relaxed + 1e-3


def test_damping_rate(reference):
    """With no force, v(t) = v0 exp(-gamma t) exactly (the damping half-steps are exact)."""
    force = openmmdensity.CustomDensityForce()
    force.setEmbeddingFunction("rho")
    force.setDensityFunction("exp(-r)")
    force.addParticle()
    system = openmm.System()
    system.addParticle(2.0)
    system.addForce(force)
    gamma, dt, steps = 0.3, 0.01, 250
    integrator = integrators.DampedVerletIntegrator(dt, gamma, dimensions=2)
    v0 = numpy.array([[0.7, -0.4, 0.0]])
    state = _run(system, integrator, reference, numpy.zeros((1, 3)), v0, steps)[1]
    numpy.testing.assert_allclose(_velocities(state), v0 * math.exp(-gamma * dt * steps), rtol=1e-12)


@pytest.mark.parametrize("make", [lambda: integrators.RK4Integrator(0.02, dimensions=2),
                                  lambda: integrators.DampedVerletIntegrator(0.02, 0.1, dimensions=2),
                                  lambda: integrators.IsokineticIntegrator(0.02, 0.01, dimensions=2)])
def test_two_dimensional_mask_keeps_the_plane(platform, make):
    system, x, v = _drop(rings=1, jitter=0.05)
    v[:, 2] = 0.5
    state = _run(system, make(), platform, x, v, 50)[1]
    assert numpy.all(_positions(state)[:, 2] == 0.0)
    assert numpy.all(_velocities(state)[:, 2] == 0.0)
    assert numpy.abs(_positions(state) - x).max() > 1e-4


def test_three_dimensional_by_default(reference):
    system, x, v = _drop(rings=1)
    v[:, 2] = 0.2
    state = _run(system, integrators.RK4Integrator(0.02), reference, x, v, 10)[1]
    numpy.testing.assert_allclose(_positions(state)[:, 2], 0.2 * 0.2, rtol=1e-9)   # no z force
