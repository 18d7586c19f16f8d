"""The l = 2 shape mode of a drop, measured independently of the drop's orientation.

A free drop carries some angular momentum (thermal, and whatever removal at release leaves),
so the axes of its deformation turn while it oscillates.  In 2D the mode's complex amplitude

    Q(t) = <x^2> - <y^2> + 2i <xy>   (second moments about the centre of mass)

is A(t) exp(2i theta(t)) with theta the angle of the long principal axis of the inertia
tensor and |A| = lambda_max - lambda_min.  The old estimator q = Re Q = A cos(2 theta) mixes
the rotation into the oscillation (a beat at omega +- 2 dtheta/dt).  Here the principal axes
are followed continuously through their angle: Q^2 = A^2 exp(4i theta) does not change sign
when A passes through zero (the axes swap), so its phase gives theta(t) up to the pi/2 of the
swap (a free drop turns at a constant rate: the phase is fitted as theta0 + rate t from the
peak of Q^2's spectrum); the signed amplitude in that turning frame, s(t) = Re(Q exp(-2i theta)),
is A(t), whose period is the mode's.

In 3D the traceless second-moment tensor is a vector in the 5-dimensional space of l = 2
shapes; the oscillating mode's shape is its leading principal component over a window of
several periods (followed through the run), and the amplitude is the projection on it:
invariant under any rotation of the drop, and blind to the other four shapes' noise.

Both feed the damped-cosine fit s ~ B + C t + A0 exp(-g t) cos(w t + phi).
"""
import math

import numpy as np


def fit_damped_cosine(t, q):
    """q ~ B + C t + A exp(-g t) cos(w t + phi): grid over (w, g), linear least squares for the
    rest, then a local refinement.  Returns (period, damping g, residual rms, (w, g, coefficients)).
    q may have several columns: they are fitted with one w and g (own B, C, A, phi each)."""
    t = np.asarray(t, float) - t[0]
    q = np.asarray(q, float)
    span = t[-1]
    if len(t) < 8 or not span > 0:
        raise ValueError("fit_damped_cosine: need at least 8 samples over a positive time span")
    if not np.all(np.isfinite(q)):
        raise ValueError("fit_damped_cosine: the signal has non-finite values")

    def solve(w, g):
        e = np.exp(-g * t)
        design = np.stack([np.ones_like(t), t, e * np.cos(w * t), e * np.sin(w * t)], 1)
        coefficients, _, _, _ = np.linalg.lstsq(design, q, rcond=None)
        residual = q - design @ coefficients
        return float((residual ** 2).mean()), coefficients

    best = None
    for w in np.linspace(2 * math.pi / span, 2 * math.pi / (span / 30), 600):
        for g in (0.0, 0.1 / span, 0.3 / span, 1.0 / span, 3.0 / span):
            value, coefficients = solve(w, g)
            if best is None or value < best[0]:
                best = (value, w, g, coefficients)
    _, w, g, _ = best
    step_w, step_g = w * 0.01, max(g, 0.1 / span) * 0.5
    for _ in range(60):   # coordinate refinement
        improved = False
        for dw, dg in ((step_w, 0), (-step_w, 0), (0, step_g), (0, -step_g)):
            if g + dg < 0:
                continue
            value, coefficients = solve(w + dw, g + dg)
            if value < best[0]:
                best = (value, w + dw, g + dg, coefficients)
                w, g = w + dw, g + dg
                improved = True
        if not improved:
            step_w *= 0.5
            step_g *= 0.5
    value, w, g, coefficients = best
    return 2 * math.pi / w, g, math.sqrt(value), (w, g, coefficients)


def _moving_average(values, width):
    """Centred running mean over `width` samples, the window shortened at the ends."""
    if width <= 1:
        return np.asarray(values)
    kernel = np.ones(width)
    sums = np.convolve(values, kernel, mode="same")
    counts = np.convolve(np.ones(len(values)), kernel, mode="same")
    return sums / counts


def quadrupole_2d(x2, y2, xy):
    """The 2D l = 2 amplitude Q = <x^2> - <y^2> + 2i<xy> (complex array)."""
    return np.asarray(x2, float) - np.asarray(y2, float) + 2j * np.asarray(xy, float)


def principal_frame_amplitude(t, q, smooth=None):
    """Signed l = 2 amplitude in the frame of the principal axes, followed continuously.

    t: uniform times; q: complex Q(t).  The axes of a free drop turn at the constant rate
    L / I (its angular momentum over its moment of inertia), so theta(t) = theta0 + rate t:
    Q^2 = A^2 exp(4i theta) has, for any real A(t), its strongest Fourier component at the
    frequency 4 rate (A^2 = mean + oscillation at 2 w, whose side peaks are half as high),
    and that component's phase is 4 theta0.  A zero-padded FFT of Q^2 finds the peak, a
    parabola through its three highest bins refines it.  `smooth` (time units, optional)
    averages Q^2 first, for very noisy series.  Returns (s, theta, rate): s(t) real, theta(t)
    the principal-axis angle (radians, continuous), rate its rate of turn."""
    t = np.asarray(t, float)
    q = np.asarray(q, complex)
    if len(t) < 3 or len(t) != len(q):
        raise ValueError("principal_frame_amplitude: need matching t and Q with at least 3 samples")
    if not np.all(np.isfinite(q)):
        raise ValueError("principal_frame_amplitude: Q has non-finite values")
    dt = (t[-1] - t[0]) / (len(t) - 1)
    q2 = q * q
    if smooth:
        q2 = _moving_average(q2, max(1, int(round(smooth / dt))))
    pad = 16 * len(q2)
    spectrum = np.abs(np.fft.fft(q2, pad))
    k = int(spectrum.argmax())
    left, right = spectrum[k - 1], spectrum[(k + 1) % pad]
    curvature = left - 2 * spectrum[k] + right
    shift = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
    frequency = 2 * math.pi * np.fft.fftfreq(pad, dt)[k] + shift * 2 * math.pi / (pad * dt)
    tau = t - t[0]
    phase = np.angle((q2 * np.exp(-1j * frequency * tau)).sum())
    rate = frequency / 4.0
    theta = (phase + frequency * tau) / 4.0
    s = (q * np.exp(-2j * theta)).real
    return s, theta, float(rate)


def period_2d(t, x2, y2, xy, rate=None):
    """Period of the 2D l = 2 mode from the second moments, independent of the orientation.

    Q is taken into the frame turning at `rate` (rad per time unit): for a drop, its rigid
    rotation L / I (0 once the angular momentum is removed), known from the velocities; None
    estimates it from Q^2's spectrum (principal_frame_amplitude; right for a standing wave,
    whose axes turn with the matter).  In that frame both components of Q, the real one
    (along the axes) and the imaginary one (at 45 degrees), are fitted with one frequency and
    damping, each with its own amplitude and phase: a standing wave in any orientation and a
    travelling one (axes turning at w/2 while |Q| stays constant, which the real part alone
    would miss) give the same w.  Returns a dict: period, damping, rate, signal (the real
    part), signals (T, 2), theta(t), fit (w, g, coefficients), residual rms."""
    t = np.asarray(t, float)
    q = quadrupole_2d(x2, y2, xy)
    if rate is None:
        _, theta, rate = principal_frame_amplitude(t, q)
    else:
        theta = rate * (t - t[0])
    framed = q * np.exp(-2j * theta)
    signals = np.stack([framed.real, framed.imag], 1)
    period, damping, residual, fit = fit_damped_cosine(t, signals)
    return dict(period=period, damping=damping, rate=float(rate), signal=signals[:, 0], signals=signals,
                theta=theta, fit=fit, residual=residual)


def traceless_moments(positions, masses=None):
    """(3, 3) traceless second-moment tensor <r r> - <r^2>/3 about the centre of mass."""
    x = np.asarray(positions, float)
    m = np.ones(len(x)) if masses is None else np.asarray(masses, float)
    r = x - (m[:, None] * x).sum(0) / m.sum()
    tensor = (m[:, None, None] * r[:, :, None] * r[:, None, :]).sum(0) / m.sum()
    return tensor - np.trace(tensor) / 3.0 * np.eye(3)


def signed_amplitude_3d(tensors):
    """s = cbrt(det(Qt) / 2) for each traceless tensor Qt (array (T, 3, 3)): the signed
    amplitude a of an exactly axisymmetric l = 2 deformation a diag(2, -1, -1) (prolate a > 0,
    oblate a < 0), whatever the orientation of its axis.  (With a non-axisymmetric part e,
    diag(2a, -a + e, -a - e), det = 2a(a^2 - e^2) changes sign for |a| < |e|: thermal drops
    need mode_amplitude_3d.)"""
    tensors = _tensors(tensors)
    traceless = tensors - np.trace(tensors, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
    return np.cbrt(np.linalg.det(traceless) / 2.0)


def _tensors(tensors):
    tensors = np.asarray(tensors, float)
    if tensors.ndim != 3 or tensors.shape[1:] != (3, 3):
        raise ValueError("expected an array of 3x3 tensors, got shape %s" % (tensors.shape,))
    if not np.all(np.isfinite(tensors)):
        raise ValueError("the tensors have non-finite values")
    return tensors


def mode_amplitude_3d(t, tensors, window=None, release=False):
    """Amplitude of the dominant l = 2 mode of a 3D drop, followed continuously.

    The traceless second-moment tensor Q(t) is a vector q(t) in the 5-dimensional space of
    l = 2 shapes (components xx, yy, zz, sqrt2 xy, sqrt2 xz, sqrt2 yz: the Frobenius norm).
    The mode's shape U (a unit vector there: prolate along some axis, or any other l = 2
    shape) is the leading eigenvector of sum_tau w(t - tau) q(tau) q(tau)^T, its sign kept
    continuous; s(t) = U(t) . q(t).  By default (window None) w = 1: one shape for the whole
    run, right for a drop released without angular momentum (its axes stay put).  A Gaussian
    window of rms width `window` (a period or more: shorter windows lock onto the thermal
    shapes near the mode's zeros) follows axes that turn slowly.  Rotating the drop rotates
    U and q together, so s does not depend on the orientation; noise in the other four
    shapes is projected out (unlike signed_amplitude_3d).  With release=True, U is the shape
    at t[0] itself (the deformation the drop was released from, in whatever orientation): the
    principal component can lock onto a thermal l = 2 shape once the released one has decayed.
    Returns (s, U), U of shape (T, 6)."""
    t = np.asarray(t, float)
    tensors = _tensors(tensors)
    if len(t) != len(tensors) or len(t) < 3:
        raise ValueError("mode_amplitude_3d: need matching times and tensors, at least 3")
    traceless = tensors - np.trace(tensors, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
    r2 = math.sqrt(2.0)
    q = np.stack([traceless[:, 0, 0], traceless[:, 1, 1], traceless[:, 2, 2], r2 * traceless[:, 0, 1],
                  r2 * traceless[:, 0, 2], r2 * traceless[:, 1, 2]], 1)
    if release:
        u = q[0] / np.linalg.norm(q[0])
        return q @ u, np.tile(u, (len(t), 1))
    outer = q[:, :, None] * q[:, None, :]
    if window is None:
        values, vectors = np.linalg.eigh(outer.sum(0))
        u = vectors[:, -1] if vectors[:, -1] @ q[0] >= 0 else -vectors[:, -1]
        return q @ u, np.tile(u, (len(t), 1))
    shapes = np.empty_like(q)
    amplitude = np.empty(len(t))
    previous = None
    for k in range(len(t)):
        w = np.exp(-0.5 * ((t - t[k]) / window) ** 2)
        values, vectors = np.linalg.eigh(np.tensordot(w, outer, axes=1))
        u = vectors[:, -1]
        if previous is None:
            # start with the sign that makes the first amplitude positive
            if u @ q[0] < 0:
                u = -u
        elif u @ previous < 0:
            u = -u
        shapes[k] = u
        amplitude[k] = u @ q[k]
        previous = u
    return amplitude, shapes


def period_3d(t, tensors, window=None, release=False):
    """Period of the 3D l = 2 mode from the second-moment tensors (mode_amplitude_3d)."""
    s, shapes = mode_amplitude_3d(t, tensors, window, release)
    period, damping, residual, fit = fit_damped_cosine(t, s)
    return dict(period=period, damping=damping, signal=s, shapes=shapes, fit=fit, residual=residual)


def mean_and_error(values):
    """Mean and standard error of the mean over independent realisations (nan error for one)."""
    values = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if len(values) == 0:
        return float("nan"), float("nan")
    if len(values) == 1:
        return float(values[0]), float("nan")
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(len(values)))
