"""The examples' orientation-independent period estimator (examples/drop_modes.py), on
synthetic drops whose period and rotation are known.

A 2D l = 2 oscillation of amplitude A cos(w t) whose axes turn at the rate Omega has second
moments <x^2> - <y^2> = A cos(w t) cos(2 Omega t) and 2<xy> = A cos(w t) sin(2 Omega t).  The
old estimator (a damped cosine fitted to <x^2> - <y^2>) sees the beat w +- 2 Omega; the
principal-axis estimator must see w.
"""
import math
import os
import sys

import numpy
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
import drop_modes  # noqa: E402

PERIOD = 1400.0
OMEGA = 2 * math.pi / PERIOD


def rotating_ellipse(rotation_rate, noise=0.0, seed=0, damping=2e-4, angle0=0.3, span=5000.0, dt=10.0):
    """Second moments of an elliptical drop, <r^2> = 2 R^2/4, oscillating and turning."""
    t = numpy.arange(0.0, span, dt)
    amplitude = 20.0 * numpy.exp(-damping * t) * numpy.cos(OMEGA * t)
    theta = angle0 + rotation_rate * t
    mean = 0.5 * 26.0 ** 2 / 2        # <x^2> = <y^2> of the round drop
    x2 = mean + 0.5 * amplitude * numpy.cos(2 * theta)
    y2 = mean - 0.5 * amplitude * numpy.cos(2 * theta)
    xy = 0.5 * amplitude * numpy.sin(2 * theta)
    if noise:
        rng = numpy.random.default_rng(seed)
        x2, y2, xy = (v + noise * rng.normal(size=len(t)) for v in (x2, y2, xy))
    return t, x2, y2, xy


def test_recovers_the_period_of_a_rotating_drop_where_the_old_estimator_fails():
    rate = 0.3 * OMEGA / 2       # the axes turn by 0.3 pi per period: about 110 degrees over the run
    t, x2, y2, xy = rotating_ellipse(rate)
    new = drop_modes.period_2d(t, x2, y2, xy)
    old = drop_modes.fit_damped_cosine(t, x2 - y2)[0]
    assert new["period"] == pytest.approx(PERIOD, rel=0.005)
    assert new["rate"] == pytest.approx(rate, rel=0.02)
    assert new["damping"] == pytest.approx(2e-4, rel=0.1)
    # the old one sees one of the beat frequencies w +- 2 Omega: 15% or more off
    assert abs(old / PERIOD - 1) > 0.15


def test_a_drop_at_rest_gives_the_same_period_as_the_old_estimator():
    t, x2, y2, xy = rotating_ellipse(0.0, angle0=0.0)
    new = drop_modes.period_2d(t, x2, y2, xy)["period"]
    old = drop_modes.fit_damped_cosine(t, x2 - y2)[0]
    assert new == pytest.approx(PERIOD, rel=0.002)
    assert old == pytest.approx(PERIOD, rel=0.002)


@pytest.mark.parametrize("angle0", [0.0, 0.7, 2.0])
def test_the_period_does_not_depend_on_the_orientation(angle0):
    periods = [drop_modes.period_2d(*rotating_ellipse(rate, angle0=angle0))["period"]
               for rate in (0.0, 2e-4, -5e-4)]
    assert numpy.ptp(periods) < 0.005 * PERIOD
    assert numpy.mean(periods) == pytest.approx(PERIOD, rel=0.005)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noisy_rotating_drop(seed):
    """Noise of a fifth of the initial amplitude (thermal fluctuations of the moments)."""
    t, x2, y2, xy = rotating_ellipse(3e-4, noise=4.0, seed=seed)
    result = drop_modes.period_2d(t, x2, y2, xy)
    assert result["period"] == pytest.approx(PERIOD, rel=0.03)
    assert result["rate"] == pytest.approx(3e-4, abs=1.5e-4)


def test_travelling_wave_with_the_known_rotation_rate():
    """Thermal noise can leave the two orientations of the mode out of phase: Q = A exp(i w t),
    a deformation of constant size whose axes turn at w/2 while the matter does not turn.
    Given the drop's own rotation rate (0), both components carry w."""
    t = numpy.arange(0.0, 5000.0, 10.0)
    for mix in (0.0, 0.5, 1.0):           # standing + mix * the other orientation, 90 degrees behind
        q = 20.0 * numpy.cos(OMEGA * t) + 1j * mix * 20.0 * numpy.sin(OMEGA * t)
        result = drop_modes.period_2d(t, 100 + 0.5 * q.real, 100 - 0.5 * q.real, 0.5 * q.imag, rate=0.0)
        assert result["period"] == pytest.approx(PERIOD, rel=0.002)


def test_known_rotation_rate_of_a_turning_drop():
    rate = 0.3 * OMEGA / 2
    result = drop_modes.period_2d(*rotating_ellipse(rate), rate=rate)
    assert result["period"] == pytest.approx(PERIOD, rel=0.002)
    wrong = drop_modes.period_2d(*rotating_ellipse(rate), rate=0.0)["period"]
    assert abs(wrong / PERIOD - 1) > 0.1          # the rotation must be taken out


def test_pure_noise_has_no_coherent_amplitude():
    """No oscillation at all: the fitted amplitude stays at the noise level (not a made-up
    mode of the size of a real one)."""
    rng = numpy.random.default_rng(7)
    t = numpy.arange(0.0, 5000.0, 10.0)
    x2, y2, xy = (169.0 + rng.normal(size=len(t)) for _ in range(3))
    result = drop_modes.period_2d(t, x2, y2, xy)
    coefficients = result["fit"][2]
    assert numpy.hypot(coefficients[2], coefficients[3]).max() < 1.0


def random_rotation(rng):
    q, r = numpy.linalg.qr(rng.normal(size=(3, 3)))
    q = q * numpy.sign(numpy.diag(r))
    return q if numpy.linalg.det(q) > 0 else -q


def rotation_about(axis, angle):
    axis = numpy.asarray(axis, float) / numpy.linalg.norm(axis)
    k = numpy.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return numpy.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def oscillating_spheroid(turn_rate, noise=0.0, seed=3, period=600.0, span=3000.0, dt=5.0):
    """Moment tensors of a drop oscillating prolate <-> oblate about an axis that starts in a
    random direction and turns at turn_rate (rad per time unit), plus noise in all shapes."""
    rng = numpy.random.default_rng(seed)
    t = numpy.arange(0.0, span, dt)
    a = 3.0 * numpy.exp(-1e-4 * t) * numpy.cos(2 * math.pi * t / period)
    base = random_rotation(rng)
    tensors = []
    for k, value in enumerate(a):
        turn = base @ rotation_about([1.0, 2.0, 0.5], turn_rate * t[k])
        body = numpy.diag([2 * value, -value, -value]) + 50.0 * numpy.eye(3)
        if noise:
            e = noise * rng.normal(size=(3, 3))
            body = body + 0.5 * (e + e.T)
        tensors.append(turn @ body @ turn.T)
    return t, a, numpy.array(tensors)


def test_3d_amplitude_is_rotation_invariant_and_gives_the_period():
    t, a, tensors = oscillating_spheroid(4e-4)        # the axis turns ~70 degrees over the run
    numpy.testing.assert_allclose(drop_modes.signed_amplitude_3d(tensors), a, atol=1e-9)
    window = 750.0                                    # follows the turning axis
    s, _ = drop_modes.mode_amplitude_3d(t, tensors, window)
    assert numpy.corrcoef(s, a)[0, 1] > 0.99
    # a fixed rotation of the whole history changes nothing
    turn = random_rotation(numpy.random.default_rng(11))
    s_turned, _ = drop_modes.mode_amplitude_3d(t, numpy.einsum("ij,tjk,lk->til", turn, tensors, turn), window)
    numpy.testing.assert_allclose(s_turned, s, atol=1e-9)
    assert drop_modes.period_3d(t, tensors, window)["period"] == pytest.approx(600.0, rel=0.005)
    # the old estimator, the zz component in the lab frame, loses the turning mode
    old = drop_modes.fit_damped_cosine(t, tensors[:, 2, 2] - numpy.trace(tensors, axis1=1, axis2=2) / 3)
    assert not (old[0] == pytest.approx(600.0, rel=0.005) and abs(complex(*old[3][2][2:])) > 0.9 * 2 * 3.0)


@pytest.mark.parametrize("seed", [1, 2])
def test_3d_noisy_non_axisymmetric_drop(seed):
    """Noise of a sixth of the amplitude in every component (non-axisymmetric too): the det
    estimator's sign flips near a = 0, the tracked mode does not care."""
    t, a, tensors = oscillating_spheroid(0.0, noise=0.5, seed=seed)     # axes at rest: one shape
    for release in (False, True):
        result = drop_modes.period_3d(t, tensors, release=release)
        assert result["period"] == pytest.approx(600.0, rel=0.02)
        assert numpy.corrcoef(result["signal"], a)[0, 1] > 0.95


def test_3d_fixed_axes_any_orientation():
    """A drop released without angular momentum: its axes stay put, in whatever direction."""
    for seed in (4, 5, 6):
        t, a, tensors = oscillating_spheroid(0.0, seed=seed)
        for release in (False, True):
            s, _ = drop_modes.mode_amplitude_3d(t, tensors, release=release)
            numpy.testing.assert_allclose(s, math.sqrt(6.0) * a, atol=1e-9)   # |diag(2,-1,-1)| = sqrt 6


def test_traceless_moments_of_points():
    rng = numpy.random.default_rng(5)
    x = rng.normal(size=(500, 3)) * [3.0, 1.0, 1.0] + [10.0, -2.0, 4.0]
    tensor = drop_modes.traceless_moments(x)
    r = x - x.mean(0)
    expected = r.T @ r / len(r)
    expected -= numpy.trace(expected) / 3 * numpy.eye(3)
    numpy.testing.assert_allclose(tensor, expected, rtol=1e-12, atol=1e-12)
    assert abs(numpy.trace(tensor)) < 1e-12


def test_mean_and_error():
    mean, error = drop_modes.mean_and_error([1.0, 2.0, 3.0, 4.0])
    assert mean == 2.5
    assert error == pytest.approx(numpy.std([1, 2, 3, 4], ddof=1) / 2)
    assert math.isnan(drop_modes.mean_and_error([5.0])[1])


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="fit_damped_cosine"):
        drop_modes.fit_damped_cosine(numpy.arange(4.0), numpy.zeros(4))
    with pytest.raises(ValueError, match="non-finite"):
        drop_modes.fit_damped_cosine(numpy.arange(20.0), numpy.full(20, numpy.nan))
    with pytest.raises(ValueError, match="3x3"):
        drop_modes.signed_amplitude_3d(numpy.zeros((5, 2, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        drop_modes.mode_amplitude_3d(numpy.arange(5.0), numpy.full((5, 3, 3), numpy.nan))
