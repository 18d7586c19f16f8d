"""Shared pieces of the examples that reproduce W. G. Hoover, "Isomorphism linking smooth
particles and embedded atoms", Physica A 260 (1998) 244.

The paper's 2D model, in reduced units (m = 1, k_B = 1):

    Phi = sum_{i<j} eps * w(r_ij; h_pair = 1)  +  sum_i (rho_i - 1)^2 / 2,
    rho_i = sum_j w(r_ij; h = 5)          (j = i included)

with w Lucy's (or Monaghan's) 2D kernel, started as a hexagonal patch of
N = 1 + 3 n (n + 1) particles at number density 1.  "Temperature" in 2D is KE/N.

The model, lattice and integrators come from the openmmdensity package (sph, integrators);
this file adds what the examples share on top: energy split, progress/ETA, fits, and an
independent numpy SPH integrator.

Units: OpenMM's (nm, ps, amu, kJ/mol) are used as the reduced units; 1 kJ/mol = 1 amu nm^2/ps^2,
so a mass of 1, an energy of 1 and a length of 1 make the time unit 1 ps.
"""
import math
import os
import sys
import time

import numpy as np

try:
    import openmm as mm
except ImportError:
    sys.exit("These examples need OpenMM's Python module: run them with /usr/bin/python3 "
             "(Debian's python3-openmm).")
try:
    import openmmdensity
except ImportError as error:
    sys.exit("Cannot import openmmdensity (%s).\nInstall the package (scripts/demo, or "
             "cmake --install on a build), or point PYTHONPATH at <build>/python." % error)

OUTPUT_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "output")

#: the support of the density kernel and of the pair kernel in the paper's model
H_DENSITY = 5.0
H_PAIR = 1.0


# ----------------------------------------------------------------------------- geometry
def shells_for(n_particles):
    """n with 1 + 3 n (n + 1) = N (an error if N is not a centred hexagonal number)."""
    return openmmdensity.sph.hexagonalPatchRings(n_particles)


def hexagonal_patch(n_particles):
    """(N, 2) positions of a regular hexagonal patch of the triangular lattice at number
    density 1, centred at 0 (openmmdensity.sph.hexagonalPatch)."""
    return np.asarray(openmmdensity.sph.hexagonalPatch(shells_for(n_particles)))[:, :2].copy()


def random_velocities(positions, temperature, seed, masses=None):
    """2D Gaussian velocities with zero linear and angular momentum and KE/N = temperature."""
    rng = np.random.default_rng(seed)
    n = len(positions)
    m = np.ones(n) if masses is None else np.asarray(masses, float)
    v = rng.normal(size=(n, 2)) / np.sqrt(m)[:, None]
    v -= (m[:, None] * v).sum(0) / m.sum()
    r = positions - (m[:, None] * positions).sum(0) / m.sum()
    angular = (m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])).sum()
    inertia = (m * (r ** 2).sum(1)).sum()
    omega = angular / inertia
    v -= omega * np.stack([-r[:, 1], r[:, 0]], 1)
    ke = 0.5 * (m[:, None] * v ** 2).sum()
    return v * math.sqrt(temperature * n / ke)


# ----------------------------------------------------------------------------- the model
def make_density_force(n_particles, kernel="lucy2d", h=H_DENSITY, eps=1.0, pair_kernel=None, h_pair=H_PAIR):
    """The paper's CustomDensityForce (openmmdensity.sph.createDensityForce):
    F = (rho-1)^2/2, f = w(r; h), phi = eps w(r; h_pair), eps the global parameter "eps"."""
    return openmmdensity.sph.createDensityForce(kernel=kernel, h=h, epsilon=eps, pairRange=h_pair,
                                                pairKernel=pair_kernel, numParticles=n_particles)


def embedding_energy(rho):
    """sum_i (rho_i - 1)^2 / 2 evaluated here from the densities (numpy)."""
    return 0.5 * ((np.asarray(rho) - 1.0) ** 2).sum()


def to_vec3(xy):
    return [mm.Vec3(float(p[0]), float(p[1]), 0.0) for p in xy]


def choose_platform(name):
    """The OpenMM platform to run on ("auto": CPU if it has our kernel, else Reference)."""
    names = [mm.Platform.getPlatform(i).getName() for i in range(mm.Platform.getNumPlatforms())]
    if name != "auto":
        if name not in names:
            sys.exit("platform %s is not available (have: %s)" % (name, ", ".join(names)))
        return mm.Platform.getPlatformByName(name)
    if "CPU" in names:
        try:   # does the CPU platform have a CustomDensityForce kernel?
            system = mm.System()
            system.addParticle(1.0)
            system.addForce(make_density_force(1))
            context = mm.Context(system, mm.VerletIntegrator(0.1), mm.Platform.getPlatformByName("CPU"))
            context.setPositions([mm.Vec3(0, 0, 0)])
            context.getState(getEnergy=True)
            del context
            return mm.Platform.getPlatformByName("CPU")
        except Exception:
            pass
    return mm.Platform.getPlatformByName("Reference")


class Drop:
    """A 2D drop: System (masses 1), the paper's CustomDensityForce (force group 0), an
    optional wall force (group 1), and a Context with the given integrator."""

    def __init__(self, positions, integrator, platform, velocities=None, wall=None, properties=None, **model):
        self.n = len(positions)
        self.system = mm.System()
        for _ in range(self.n):
            self.system.addParticle(1.0)
        self.force = make_density_force(self.n, **model)
        self.force.setForceGroup(0)
        self.system.addForce(self.force)
        self.wall = wall
        if wall is not None:
            wall.setForceGroup(1)
            self.system.addForce(wall)
        self.integrator = integrator
        if properties:
            self.context = mm.Context(self.system, integrator, platform, properties)
        else:
            self.context = mm.Context(self.system, integrator, platform)
        self.context.setPositions(to_vec3(positions))
        if velocities is not None:
            self.context.setVelocities(to_vec3(velocities))
        self.platform = platform.getName()

    def time(self):
        return self.context.getState().getTime()._value

    def positions(self):
        return self.context.getState(getPositions=True).getPositions(asNumpy=True)._value[:, :2].copy()

    def velocities(self):
        return self.context.getState(getVelocities=True).getVelocities(asNumpy=True)._value[:, :2].copy()

    def densities(self):
        return np.array(self.force.getDensities(self.context))

    def virials(self):
        """(N, 6) per-particle virials of the density force (xx, yy, zz, xy, xz, yz)."""
        return np.array(self.force.getParticleVirials(self.context))

    def energies(self):
        """(potential, pair, many-body) energies of the density force and the kinetic energy.

        many-body = sum_i (rho_i - 1)^2/2 from getDensities(); pair = potential - many-body."""
        state = self.context.getState(getEnergy=True, groups={0})
        potential = state.getPotentialEnergy()._value
        many_body = embedding_energy(self.densities())
        kinetic = self.context.getState(getEnergy=True).getKineticEnergy()._value
        return potential, potential - many_body, many_body, kinetic


# ----------------------------------------------------------------------------- integrators
def damped_integrator(dt, gamma):
    """Velocity Verlet with friction -gamma m v, kept in the plane (the package's)."""
    return openmmdensity.integrators.DampedVerletIntegrator(dt, gamma, dimensions=2)


def isokinetic_integrator(dt, temperature):
    """Gaussian isokinetic dynamics at KE/N = temperature, in the plane (the package's)."""
    return openmmdensity.integrators.IsokineticIntegrator(dt, temperature, dimensions=2)


# ----------------------------------------------------------------------------- running
class Progress:
    """Progress with an ETA on stderr: total work in arbitrary units (e.g. particle-steps)."""

    def __init__(self, total, label=""):
        self.total = float(total)
        self.done = 0.0
        self.start = time.time()
        self.label = label
        self.last = 0.0

    def advance(self, amount, note=""):
        self.done += amount
        now = time.time()
        if now - self.last < 1.0 and self.done < self.total:
            return
        self.last = now
        elapsed = now - self.start
        fraction = min(self.done / self.total, 1.0) if self.total else 1.0
        eta = elapsed * (1 - fraction) / fraction if fraction > 0 else float("nan")
        sys.stderr.write("\r%s %5.1f%%  elapsed %s  ETA %s  %s   " % (
            self.label, 100 * fraction, clock(elapsed), clock(eta), note))
        sys.stderr.flush()

    def finish(self, message=""):
        sys.stderr.write("\r%s done in %s. %s%s\n" % (self.label, clock(time.time() - self.start), message, " " * 30))
        sys.stderr.flush()


def clock(seconds):
    if not math.isfinite(seconds):
        return "--:--"
    seconds = int(round(seconds))
    return "%d:%02d:%02d" % (seconds // 3600, seconds // 60 % 60, seconds % 60) if seconds >= 3600 else \
        "%d:%02d" % (seconds // 60, seconds % 60)


def run(drop, steps, every, sample=None, progress=None, weight=1.0, note=None):
    """Advance `steps` steps in chunks of `every`, calling sample(time) after each chunk."""
    done = 0
    dt = drop.integrator.getStepSize()
    dt = dt._value if hasattr(dt, "_value") else dt
    while done < steps:
        k = min(every, steps - done)
        drop.integrator.step(k)
        done += k
        if sample is not None:
            sample(drop.context.getState().getTime()._value)
        if progress is not None:
            progress.advance(k * weight, note() if note else "")
    return done


def machine_description():
    import platform as _platform
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s, %d cores visible, %s, OpenMM %s" % (cpu, os.cpu_count() or 0, _platform.platform(terse=True),
                                                   mm.Platform.getOpenMMVersion())


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def fit_line(x, y):
    """Least-squares y = a + b x: (a, b, standard error of a, of b)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    design = np.stack([np.ones_like(x), x], 1)
    coefficients, residual, _, _ = np.linalg.lstsq(design, y, rcond=None)
    dof = len(x) - 2
    if dof > 0:
        s2 = ((y - design @ coefficients) ** 2).sum() / dof
        covariance = s2 * np.linalg.inv(design.T @ design)
        errors = np.sqrt(np.diag(covariance))
    else:
        errors = np.array([float("nan"), float("nan")])
    return coefficients[0], coefficients[1], errors[0], errors[1]


def surface_tension_from_slope(c, number_density=1.0):
    """sigma from E/N = e0 + c / sqrt(N) for a 2D disc of number density n:
    E_surface = sigma 2 pi R with pi R^2 = N / n, so E_surface / N = 2 sigma sqrt(pi / n) / sqrt(N),
    i.e. c = 2 sqrt(pi / n) sigma."""
    return c / (2.0 * math.sqrt(math.pi / number_density))


# ----------------------------------------------------------------------------- numpy SPH

def load_realisations(path, merge=()):
    """The saved JSON of an example (`path`) and its records, with the records of the runs in
    `merge` (other JSON files of the same example) appended.  A seed already in the set is an
    error: two runs of one seed are not independent realisations."""
    import json
    with open(path) as handle:
        saved = json.load(handle)
    records = saved["records"]

    def seed_of(record):
        return record["seed"] if "seed" in record else record["drop"]["seed"]

    seeds = {seed_of(r) for r in records}
    for other in merge:
        with open(other) as handle:
            more = json.load(handle)
        for record in more["records"]:
            if seed_of(record) in seeds:
                sys.exit("--merge: seed %d of %s is already in the set (not independent)" % (seed_of(record), other))
            records.append(record)
            seeds.add(seed_of(record))
    return saved, records


def lucy2d_numpy(r, h):
    """Lucy's 2D kernel 5/(pi h^2) (1 + 3q)(1 - q)^3 (q = r/h < 1) and dw/dr."""
    q = np.minimum(np.asarray(r, float) / h, 1.0)
    c = 5.0 / (math.pi * h * h)
    return c * (1 + 3 * q) * (1 - q) ** 3, -12.0 * c * q * (1 - q) ** 2 / h


class NumpySPH:
    """Inviscid SPH in 2D, written in the SPH form (no OpenMM):

        rho_i = sum_j m_j w_ij                       (summation density, j = i included), or
        drho_i/dt = sum_j m_j (v_i - v_j) . grad_i w_ij    (continuity equation)
        dv_i/dt = - sum_j m_j [P_i/rho_i^2 + P_j/rho_j^2] grad_i w_ij

    with an optional pair force from eps * w(r; h_pair) (the paper's anti-clumping term,
    potential energy per pair, force - d/dr).  Dense all-pairs arrays: for N up to ~2000."""

    def __init__(self, masses, pressure, h, eps=0.0, h_pair=1.0):
        self.m = np.asarray(masses, float)
        self.pressure = pressure
        self.h = h
        self.eps = eps
        self.h_pair = h_pair

    def geometry(self, x):
        d = x[:, None, :] - x[None, :, :]
        r = np.sqrt((d ** 2).sum(-1))
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = np.where(r[..., None] > 0, d / r[..., None], 0.0)
        return r, unit

    def summation_density(self, x):
        r, _ = self.geometry(x)
        w, _ = lucy2d_numpy(r, self.h)
        return (self.m[None, :] * w).sum(1)

    def gradients(self, x):
        """grad_i w_ij for every pair (N, N, 2)."""
        r, unit = self.geometry(x)
        _, dw = lucy2d_numpy(r, self.h)
        return dw[..., None] * unit

    def accelerations(self, x, rho):
        r, unit = self.geometry(x)
        _, dw = lucy2d_numpy(r, self.h)
        grad = dw[..., None] * unit                     # grad_i w_ij
        p_rho2 = self.pressure(rho) / rho ** 2
        c = self.m[None, :] * (p_rho2[:, None] + p_rho2[None, :])
        a = -(c[..., None] * grad).sum(1)
        if self.eps:
            _, dphi = lucy2d_numpy(r, self.h_pair)
            a += -(self.eps * dphi[..., None] * unit).sum(1) / self.m[:, None]
        return a, grad

    def continuity_rate(self, grad, v):
        dv = v[:, None, :] - v[None, :, :]
        return (self.m[None, :] * (dv * grad).sum(-1)).sum(1)
