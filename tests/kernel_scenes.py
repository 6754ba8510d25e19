"""Small engine scenes and checks shared by the kernel tests (tests/test_kernels.py,
tests/test_kernels3d.py), the shortcut tests (tests/test_shortcuts.py) and the physics
validation tests (tests/test_physics.py, tests/test_physics3d.py): a helper module like
tests/naive.py, so no test file imports another."""
import math

import numpy as np

import naive
from imsbc_tool.engine import ContactModel, Kinematics, Simulation, Walls
from imsbc_tool.engine import config as C

R_MEAN = 1e-3            # [m]
DENSITY = 2500.0         # [kg/m^3]
DT = 2e-6                # [s], well below the Hertz time (~1e-4 s) of contact_model() below
MODELS = [  # (tangential, rolling, implicit: the tangential damping semi-implicit)
    ("none", False, False), ("none", True, False),
    ("haff_werner", False, False), ("haff_werner", True, True),
    ("cundall_strack", False, False), ("cundall_strack", True, False),
    ("cundall_strack", True, True)]


def hertz_k(e_star, r_eff):
    """Hertz stiffness k = (4/3) E* sqrt(R_eff) [N m^-3/2]."""
    return 4.0 / 3.0 * e_star * math.sqrt(r_eff)


def report(record_property, **values):
    """Record each measured value with the test (plain Python values: numpy's do not cross
    to an xdist worker's controller) and print them on one line."""
    for key, value in values.items():
        record_property(key, value.item() if hasattr(value, "item") else value)
    print(" ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                   for k, v in values.items()))


def contact_model(tangential, rolling=False, hw_implicit=False):
    """The kernel tests' contact law; ``hw_implicit`` takes the tangential damping of
    either law (Haff-Werner, Cundall-Strack) semi-implicitly."""
    return ContactModel(e_star_pa=1e7, young_modulus_pa=1.8e7, poisson_ratio=0.3,
                        damping_a_s=1e-5, friction=0.4, tangential=tangential,
                        g_star_pa=4e6, shear_damping_n_s_per_m=0.02,
                        rolling_friction=0.05 if rolling else 0.0, hw_implicit=hw_implicit,
                        cs_implicit=hw_implicit)


def law_of(sim):
    return naive.Law.from_contact(sim.contact, sim.dt, C.ROLL_DAMPING_RATIO)


def rotating_kinematics(amp=0.3, rate=1.0):
    """theta = amp sin(rate t) with its exact derivatives, and a pivot acceleration."""
    return Kinematics.sample(
        lambda t: (amp * np.sin(rate * t), amp * rate * np.cos(rate * t),
                   -amp * rate ** 2 * np.sin(rate * t)),
        lambda t: (0.5 * np.cos(t), 0.2 * np.sin(2 * t) + 0.1), 10.0, 2001)


def lattice(rng, nx, ny, x0=0.97 * R_MEAN, y0=0.0, squeeze=0.99, poly=0.03, jitter=0.01):
    """A jittered triangular patch of nearly touching polydisperse disks: many contacts,
    overlaps up to a few per cent of the radius."""
    a = 2.0 * R_MEAN * squeeze
    pos = np.array([(x0 + a * (i + 0.5 * (j % 2)), y0 + a * math.sqrt(3) / 2 * j)
                    for j in range(ny) for i in range(nx)])
    pos += rng.normal(0.0, jitter * R_MEAN, pos.shape)
    rad = R_MEAN * (1.0 + poly * np.clip(rng.normal(size=len(pos)), -2, 2))
    return pos, rad


def dense_sim(rng, model, nx, ny, walls=True, integrator="verlet", gravity=9.81,
              kinematics=None, offset=(0.0, 0.0)):
    """A lattice patch resting on a row of wall particles, with a plane wall at x = 0
    (touching the first column) and a tilted plane touching the top-right corner."""
    pos, rad = lattice(rng, nx, ny)
    w = None
    if walls:
        wall_x = 0.97 * R_MEAN + np.arange(nx) * 2.0 * R_MEAN * 0.99
        wall_pos = np.column_stack([wall_x, np.full(len(wall_x), -1.97 * R_MEAN)])
        top = pos[np.argmax(pos.sum(1))]
        # (-1, -1) . r > c: the particles lie below-left of the line x + y = -c
        c_tilt = -(top.sum() + 0.98 * R_MEAN * math.sqrt(2))
        w = Walls(particle_positions_m=wall_pos, particle_radii_m=np.full(len(wall_x), R_MEAN),
                  planes=np.array([[1.0, 0.0, 0.0], [-1.0, -1.0, c_tilt]]))
    tang, rolling, hw = model
    return Simulation(pos + offset, rad, DENSITY, contact_model(tang, rolling, hw), walls=w,
                      kinematics=kinematics, integrator=integrator, dt_s=DT,
                      overlap_max=0.5, gravity_m_per_s2=gravity)


def slots(sim):
    """(key, history array, row) of every listed pair and plane candidate, keyed as in
    naive.forces: ('pp', i, j), ('pw', i, w), ('pl', i, q)."""
    L = sim.lists
    pp_start, pp_j, pp_hist, pw_start, pw_j, pw_hist = L[:6]
    pl_start, pl_q = L.pl_start, L.pl_q
    n_pl = sim.planes.shape[0]
    out = []
    for i in range(sim.n):
        out += [(("pp", i, int(pp_j[p])), pp_hist, p) for p in range(pp_start[i], pp_start[i + 1])]
        out += [(("pw", i, int(pw_j[p])), pw_hist, p) for p in range(pw_start[i], pw_start[i + 1])]
        out += [(("pl", i, int(pl_q[s])), sim.pl_hist, i * n_pl + int(pl_q[s]))
                for s in range(pl_start[i], pl_start[i + 1])]
    return out


def close(actual, expected, rtol, scale, what):
    """|actual - expected| <= rtol (|expected| + scale), elementwise; ``scale`` is the
    natural magnitude of the quantity (guards cancellation in sums)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    err = np.abs(actual - expected)
    bad = err > rtol * (np.abs(expected) + scale)
    assert not bad.any(), (f"{what}: {bad.sum()} of {bad.size} differ; worst "
                           f"{err.max():.3g} (scale {np.max(scale):.3g})")


STEP_MODELS = [("none", False, False), ("haff_werner", False, True),
               ("cundall_strack", True, False)]


def law_tuple(law):
    """The kernels' law constants (forces._law) from the physical constants."""
    return (4.0 / 3.0 * law.e_star, law.damping_a, law.mu, law.gamma_s,
            6.0 * law.g_star / law.e_star, law.mu_roll, law.roll_damp, law.dt,
            C.TANGENTIAL_MODELS[law.tangential], int(law.rolling), int(law.hw_implicit),
            0, 1, int(law.cs_implicit))
