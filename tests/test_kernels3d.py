"""Every numba kernel of the engine in 3D against the slow, obvious versions in
tests/naive3d.py: the per-contact body (laws, springs kept in the tangent plane), the
neighbour lists (with periodic images), the forces with wall particles, planes and
history (also across the periodic seam), the body force of the container frame, one
Verlet and one Gear step, the history carried across a rebuild, Newton's third law.
Systems are small and seeded."""
import math

import numpy as np
import pytest
from numba import njit

import naive
import naive3d
from imsbc_tool.engine import EngineError, Kinematics, Simulation, Walls
from imsbc_tool.engine import config as C
from imsbc_tool.engine.forces import _compute_forces
from imsbc_tool.engine.integrators import _rebuild
from imsbc_tool.engine.touch import _touch

from kernel_scenes import (DENSITY, DT, MODELS, R_MEAN, STEP_MODELS, close, contact_model,
                           law_of, law_tuple, rotating_kinematics, slots)


def unit(v):
    return v / np.linalg.norm(v)


# =========================================================================================
# 1. the per-contact body
# =========================================================================================
@njit
def _one_contact_3d(n, ov, dv, ws, wr, sre, inv_m_t, inv_i_roll, s, m, law):
    return _touch(3, n[0], n[1], n[2], ov, dv[0], dv[1], dv[2], ws[0], ws[1], ws[2], wr[0],
                  wr[1], wr[2], sre, inv_m_t, inv_i_roll, s[0], s[1], s[2], m[0], m[1],
                  m[2], law)


def random_contact(rng, law_kw):
    """A random 3D contact reaching every branch: the normal force clamped, the sliding
    force above or below its cap, the rolling spring above or below its cap, springs
    with a component along n (they must be turned into the tangent plane)."""
    u = rng.uniform
    r_i, r_j = 10 ** u(-4, -2, 2)
    r_eff = r_i * r_j / (r_i + r_j)
    xi = r_eff * 10 ** u(-5, -1.5)
    e_star = 10 ** u(6, 10)
    a_damp = 10 ** u(-7, -4)
    f_el = 4.0 / 3.0 * e_star * math.sqrt(r_eff) * xi ** 1.5
    mu = u(0.05, 1.0)
    n = unit(rng.normal(size=3))
    dt = 10 ** u(-7, -5)
    g_star = e_star * u(0.3, 0.5)
    k_t = 8.0 * g_star * math.sqrt(r_eff * xi)
    v_i, v_j = rng.normal(size=(2, 3)) * 10 ** u(-3, 0)
    w_i, w_j = rng.normal(size=(2, 3)) * 10 ** u(-3, 0) / r_eff
    v_rel = (v_j + np.cross(w_j, -r_j * n)) - (v_i + np.cross(w_i, r_i * n))
    # the overlap rate: A xi_dot / xi in +-2; the slip: its spring-and-damper force
    # from 0.03 to 3 times the elastic Coulomb cap
    slip = v_rel - np.dot(v_rel, n) * n
    slip *= 10 ** u(-1.5, 0.5) * mu * f_el / ((2.0 / 3.0 * a_damp + dt) * k_t
                                              * np.linalg.norm(slip))
    v_rel = slip + u(-2.0, 2.0) * xi / a_damp * n
    v_j = v_rel + (v_i + np.cross(w_i, r_i * n)) - np.cross(w_j, -r_j * n)   # consistent
    gamma_s = 10 ** u(-1, 1) * mu * f_el / np.linalg.norm(slip)
    mu_roll = u(0.01, 0.3)
    law = naive.Law(e_star=e_star, g_star=g_star, damping_a=a_damp, mu=mu, gamma_s=gamma_s,
                    mu_roll=mu_roll, roll_damp=u(0.0, 1.0), dt=dt, **law_kw)
    return law, dict(n=n, xi=xi, r_eff=r_eff, v_i=v_i, v_j=v_j, w_i=w_i, w_j=w_j, r_i=r_i,
                     r_j=r_j, m_t=gamma_s * dt * 10 ** u(-1.5, 1.5), i_roll=10 ** u(-13, -8),
                     s=rng.normal(size=3) * 0.3 * mu * f_el / k_t,
                     m=rng.normal(size=3) * 0.5 * mu_roll * r_eff * f_el)


@pytest.mark.parametrize("hw_implicit", [False, True])
@pytest.mark.parametrize("rolling", [False, True])
@pytest.mark.parametrize("tangential", naive.TANGENTIAL)
def test_contact_body_3d_matches_naive(tangential, rolling, hw_implicit):
    rng = np.random.default_rng([61, naive.TANGENTIAL.index(tangential), rolling, hw_implicit])
    branches = {"f_n_clamped": 0, "capped": 0, "roll_capped": 0}
    n_cases = 300
    for _ in range(n_cases):
        law, x = random_contact(rng, dict(tangential=tangential, rolling=rolling,
                                          hw_implicit=hw_implicit, cs_implicit=hw_implicit))
        n = x["n"]
        v_rel = (x["v_j"] + np.cross(x["w_j"], -x["r_j"] * n)) - (
            x["v_i"] + np.cross(x["w_i"], x["r_i"] * n))
        info = {}
        f, tq, (s, m), info = naive3d._touch(law, x["r_i"], n, x["xi"], x["r_eff"], v_rel,
                                              x["w_i"], x["w_j"], x["m_t"], x["i_roll"],
                                              (x["s"], x["m"]))
        for b in branches:
            branches[b] += info[b]
        got = _one_contact_3d(n, x["xi"], x["v_j"] - x["v_i"],
                              x["r_i"] * x["w_i"] + x["r_j"] * x["w_j"], x["w_i"] - x["w_j"],
                              math.sqrt(x["r_eff"]), 1.0 / x["m_t"], 1.0 / x["i_roll"],
                              x["s"], x["m"], law_tuple(law))
        got = np.array(got)
        # natural magnitudes (terms that may cancel): every speed in the contact, the
        # normal force's two terms, the springs' and the dampers' forces
        v_scale = (np.linalg.norm(x["v_i"]) + np.linalg.norm(x["v_j"])
                   + x["r_i"] * np.linalg.norm(x["w_i"]) + x["r_j"] * np.linalg.norm(x["w_j"]))
        k = 4.0 / 3.0 * law.e_star * math.sqrt(x["r_eff"])
        xi_dot = -np.dot(v_rel, n)
        s_fn = k * math.sqrt(x["xi"]) * (x["xi"] + law.damping_a * (abs(xi_dot) + v_scale))
        k_t = 8.0 * law.g_star * math.sqrt(x["r_eff"] * x["xi"])
        f_scale = (1.0 + law.mu) * s_fn + k_t * (np.linalg.norm(x["s"]) + v_scale * law.dt) \
            + (2.0 / 3.0 * law.damping_a * k_t + law.gamma_s) * v_scale
        close(got[0:3], f, 1e-11, f_scale, "force")
        close(got[3:6], np.cross(n, info["f_t"]), 1e-11, f_scale, "n x F_t")
        k_r = 2.25 * 1.5 * k * math.sqrt(x["xi"]) * law.mu_roll ** 2 * x["r_eff"] ** 2
        w_scale = np.linalg.norm(x["w_i"]) + np.linalg.norm(x["w_j"])
        m_scale = (np.linalg.norm(x["m"]) + k_r * w_scale * law.dt
                   + law.mu_roll * x["r_eff"] * s_fn
                   + 2.0 * law.roll_damp * math.sqrt(x["i_roll"] * k_r) * w_scale)
        close(got[6:9], info["m_roll"], 1e-10, m_scale, "rolling moment")
        if tangential == "cundall_strack":
            s_scale = np.linalg.norm(x["s"]) + f_scale / k_t
            close(got[9:12], s, 1e-10, s_scale, "tangential spring")
            # the spring lies in the tangent plane, whatever it was before
            assert abs(np.dot(got[9:12], n)) < 1e-12 * s_scale
        else:
            np.testing.assert_array_equal(got[9:12], x["s"])       # no spring kept
        if rolling:
            close(got[12:15], m, 1e-10, m_scale, "rolling spring")
            assert abs(np.dot(got[12:15], n)) < 1e-12 * m_scale
        else:
            np.testing.assert_array_equal(got[12:15], x["m"])
            assert np.all(got[6:9] == 0.0)
    assert 0.1 * n_cases < branches["f_n_clamped"] < 0.5 * n_cases
    if tangential != "none":
        assert 0.1 * n_cases < branches["capped"] < 0.9 * n_cases
    if rolling:
        assert 0.1 * n_cases < branches["roll_capped"] < 0.9 * n_cases


# =========================================================================================
# 2. scenes: a jittered cubic patch of nearly touching spheres
# =========================================================================================
SQUEEZE = 0.98


def lattice3(rng, nx, ny, nz, poly=0.03, jitter=0.01):
    a = 2.0 * R_MEAN * SQUEEZE
    ijk = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"),
                   -1).reshape(-1, 3)
    pos = (ijk + 0.5) * a + np.array([0.97 * R_MEAN - 0.5 * a, 0.0, 0.0])
    pos += rng.normal(0.0, jitter * R_MEAN, pos.shape)
    rad = R_MEAN * (1.0 + poly * np.clip(rng.normal(size=len(pos)), -2, 2))
    return pos, rad, a


def dense_sim3(rng, model, nx=5, ny=4, nz=4, walls=True, periodic=False,
               integrator="verlet", gravity=9.81, kinematics=None, offset=(0.0, 0.0, 0.0)):
    """A cubic patch resting on a layer of wall particles, a plane at x = 0 touching the
    first column and a tilted plane touching the far top corner; with ``periodic`` the
    patch fills the period along z exactly (neighbours across the seam touch) and the
    tilted plane has n_z = 0."""
    pos, rad, a = lattice3(rng, nx, ny, nz)
    pos = pos + offset
    period = nz * a if periodic else None
    w = None
    if walls:
        gx, gz = np.meshgrid(pos[:, 0].min() + np.arange(nx) * a,
                             offset[2] + (np.arange(nz) + 0.5) * a, indexing="ij")
        wall_pos = np.column_stack([gx.ravel(), np.full(gx.size, pos[:, 1].min() - 1.97 * R_MEAN),
                                    gz.ravel()])
        normal = np.array([-1.0, -1.0, 0.0 if periodic else -1.0])
        top = pos[np.argmax(pos @ -normal)]
        c_tilt = float(normal @ top) - 0.98 * R_MEAN * np.linalg.norm(normal)
        x0 = pos[:, 0].min() - 0.97 * R_MEAN
        w = Walls(particle_positions_m=wall_pos, particle_radii_m=np.full(len(wall_pos), R_MEAN),
                  planes=np.array([[1.0, 0.0, 0.0, x0], [*normal, c_tilt]]))
    tang, rolling, hw = model
    kw = {}
    if periodic:
        lo = pos.min(0) - 0.05
        hi = pos.max(0) + 0.05
        kw = dict(period_z_m=period,
                  domain_m=(lo[0], lo[1], offset[2], hi[0], hi[1], offset[2] + period))
    return Simulation(pos, rad, DENSITY, contact_model(tang, rolling, hw), walls=w,
                      kinematics=kinematics, integrator=integrator, dt_s=DT, overlap_max=0.5,
                      gravity_m_per_s2=gravity, **kw)


def read_hist3(sim):
    """{key: (spring_t (3), spring_r (3))} of every listed slot (zero where not kept)."""
    h_t, h_r = sim.flg[C.F_H_T], sim.flg[C.F_H_R]
    out = {}
    for key, arr, row in slots(sim):
        out[key] = (arr[row, h_t:h_t + 3].copy() if h_t >= 0 else np.zeros(3),
                    arr[row, h_r:h_r + 3].copy() if h_r >= 0 else np.zeros(3))
    return out


def randomise_hist3(sim, rng):
    """Random spring vectors (not in any tangent plane) across the Coulomb caps, also on
    listed pairs not touching (the kernel must reset those)."""
    h_t, h_r = sim.flg[C.F_H_T], sim.flg[C.F_H_R]
    xi = 0.01 * R_MEAN
    f_n = 4.0 / 3.0 * 1e7 * math.sqrt(R_MEAN / 2) * xi ** 1.5
    k_t = 8.0 * 4e6 * math.sqrt(R_MEAN / 2 * xi)
    for _, arr, row in slots(sim):
        if h_t >= 0:
            arr[row, h_t:h_t + 3] = rng.uniform(-1.2, 1.2, 3) * 0.4 * f_n / k_t
        if h_r >= 0:
            arr[row, h_r:h_r + 3] = rng.uniform(-1.2, 1.2, 3) * 0.05 * R_MEAN / 2 * f_n


def randomise_motion(sim, rng, v=0.3, w=300.0):
    sim.vel[:] = rng.normal(0.0, v, sim.vel.shape)
    if sim.has_spin:
        sim.spin[:] = rng.normal(0.0, w, sim.spin.shape)


def kernel_forces(sim, t):
    force = np.zeros_like(sim.force)
    torque = np.zeros_like(sim.torque)
    P, L, _, W, M, B = sim.bundles()
    st, max_ov, contacts = _compute_forces(t, P._replace(force=force, torque=torque), L, W,
                                           M, B)
    return st, max_ov, contacts, force, torque


def naive_forces(sim, t, hist, pos=None, vel=None, spin=None):
    return naive3d.forces(law_of(sim), t, sim.pos if pos is None else pos,
                          sim.vel if vel is None else vel, sim.spin if spin is None else spin,
                          sim.rad, sim.mass, sim.inertia, sim.active, sim.wall_pos,
                          sim.wall_rad, sim.planes, sim.kinematics.table, sim.gravity, hist,
                          sim.period_z_m)


def rebuild(sim):
    return _rebuild(*sim.bundles())


# =========================================================================================
# 3. neighbour lists
# =========================================================================================
def rsa3(rng, n, box, r_lo, r_hi, period=0.0):
    """Random sequential addition of n non-overlapping spheres in box (x0, y0, z0, x1,
    y1, z1), overlap tested over the periodic images along z when ``period``."""
    pos, rad = [], []
    lo, hi = np.array(box[:3]), np.array(box[3:])
    while len(pos) < n:
        r = rng.uniform(r_lo, r_hi)
        p = rng.uniform(lo + r, hi - r)
        if period:
            p[2] = rng.uniform(lo[2], hi[2])
        if (TILT_C - p[0] - p[1]) / math.sqrt(2) < 0.3 * r:
            continue                           # the centre stays on the tilted plane's side
        ok = True
        for q, rq in zip(pos, rad):
            d = naive3d.nearest_image(q - p, period)
            if np.linalg.norm(d) <= r + rq:
                ok = False
                break
        if ok:
            pos.append(p)
            rad.append(r)
    return np.array(pos), np.array(rad)


TILT_C = 0.035            # the tilted plane x + y < TILT_C [m]


def loose_sim3(rng, periodic, escape="remove", n=250):
    """Polydisperse spheres in a 20 x 20 x 12 mm box (periodic along z, or closed by two
    z planes), a layer of wall particles below, planes left and right and a tilted one."""
    box = (0.0, 0.0, 0.0, 0.02, 0.02, 0.012)
    period = 0.012 if periodic else 0.0
    pos, rad = rsa3(rng, n, box, 0.6e-3, 1.4e-3, period)
    gx, gz = np.meshgrid(np.arange(0.0, 0.021, 2.2e-3), np.arange(0.0, 0.012, 2.2e-3),
                         indexing="ij")
    wall_pos = np.column_stack([gx.ravel(), np.full(gx.size, -0.3e-3), gz.ravel()])
    planes = [[1.0, 0.0, 0.0, -0.2e-3], [-1.0, 0.0, 0.0, -0.0202], [-1.0, -1.0, 0.0, -TILT_C]]
    if not periodic:
        planes += [[0.0, 0.0, 1.0, -0.2e-3], [0.0, 0.0, -1.0, -0.0122]]
    walls = Walls(particle_positions_m=wall_pos,
                  particle_radii_m=rng.uniform(0.8e-3, 1.6e-3, len(wall_pos)),
                  planes=np.array(planes))
    kw = dict(period_z_m=period) if periodic else {}
    domain = (-0.005, -0.003, -0.001 if not periodic else 0.0, 0.025, 0.025,
              0.013 if not periodic else 0.012)
    sim = Simulation(pos, rad, DENSITY, contact_model("cundall_strack", rolling=True),
                     walls=walls, domain_m=domain, dt_s=DT, escape=escape, overlap_max=0.9,
                     **kw)
    return sim, walls


def check_lists_brute_force(sim, walls):
    skin = sim.prm[C.P_SKIN]
    keys = [key for key, _, _ in slots(sim)]
    assert len(keys) == len(set(keys)), "a pair is listed twice"
    pp = {(i, j) for kind, i, j in keys if kind == "pp"}
    pw = {(i, j) for kind, i, j in keys if kind == "pw"}
    pl = {(i, j) for kind, i, j in keys if kind == "pl"}
    period = sim.period_z_m
    assert pp == naive3d.pair_set(sim.pos, sim.rad, sim.active, skin, period)
    assert pw == naive3d.wall_pair_set(sim.pos, sim.rad, sim.active, sim.wall_pos,
                                       sim.wall_rad, skin, period)
    assert pl == naive3d.plane_set(sim.pos, sim.rad, sim.active, walls.planes, skin)
    L = sim.lists
    for i in range(sim.n):
        for p in range(L.pp_start[i], L.pp_start[i + 1]):
            ri, rj = sim.rad[i], sim.rad[L.pp_j[p]]
            assert L.pp_sre[p] == pytest.approx(math.sqrt(ri * rj / (ri + rj)), rel=1e-14)
    return pp, pw, pl


@pytest.mark.parametrize("periodic", [False, True])
def test_lists_equal_brute_force_3d(periodic):
    rng = np.random.default_rng([71, periodic])
    sim, walls = loose_sim3(rng, periodic)
    pp, pw, pl = check_lists_brute_force(sim, walls)
    skin = sim.prm[C.P_SKIN]
    assert naive3d.pair_set(sim.pos, sim.rad, sim.active, 0.99 * skin, sim.period_z_m) != pp
    assert naive3d.pair_set(sim.pos, sim.rad, sim.active, 1.01 * skin, sim.period_z_m) != pp
    assert len(pp) > 150 and len(pw) > 10
    assert {q for _, q in pl} == set(range(len(walls.planes)))
    if periodic:
        # pairs that meet only across the seam are listed too
        seam = [(i, j) for i, j in pp
                if abs(sim.pos[j, 2] - sim.pos[i, 2]) > 0.5 * sim.period_z_m]
        assert len(seam) > 5


def test_list_cut_off_across_the_seam():
    """Pairs straddling the periodic seam a hair (1e-9 skin) inside and outside the
    cut-off gap: the inside ones are listed, the outside ones not."""
    rng = np.random.default_rng(72)
    sim, walls = loose_sim3(rng, periodic=True)
    skin = sim.prm[C.P_SKIN]
    L = sim.period_z_m
    inside, outside = set(), set()
    for k, (s, where) in enumerate(((-1, inside), (1, outside), (-1, inside), (1, outside))):
        i, j = 2 * k, 2 * k + 1
        e = unit(np.array([math.cos(k), math.sin(k), 1.5]))       # crosses z = L
        sim.pos[i] = (0.004 + 0.004 * k, 0.012, L - 0.3e-3)
        sim.pos[j] = sim.pos[i] + (sim.rad[i] + sim.rad[j] + skin * (1 + s * 1e-9)) * e
        sim.pos[j, 2] -= L                                          # stored wrapped
        where.add(("pp", i, j))
    assert rebuild(sim) == (C.ST_OK, 0)
    check_lists_brute_force(sim, walls)
    keys = {key for key, _, _ in slots(sim)}
    assert inside <= keys
    assert not outside & keys


def test_history_is_carried_across_a_rebuild_3d():
    """Every listed slot tagged; particles moved by less than skin / 2, some of them
    across the seam (wrapped at the rebuild, image counted): the tags follow the pairs."""
    rng = np.random.default_rng(73)
    sim, walls = loose_sim3(rng, periodic=True)
    skin = sim.prm[C.P_SKIN]
    assert sim.lists.pp_hist.shape[1] == 6          # two 3-vector springs
    tag = {}
    for s, (key, arr, row) in enumerate(slots(sim)):
        tag[key] = np.arange(6) + 10.0 * (s + 1)
        arr[row] = tag[key]
    step = rng.uniform(0.0, 0.49 * skin, sim.n)[:, None] * np.array(
        [unit(v) for v in rng.normal(size=(sim.n, 3))])
    sim.pos += step
    # push the particles nearest the upper seam across it
    near = np.argsort(sim.pos[:, 2])[-8:]
    sim.pos[near, 2] += 0.49 * skin - step[near, 2]
    z_before = sim.pos[:, 2].copy()
    st, removed = rebuild(sim)
    assert (st, removed) == (C.ST_OK, 0)
    crossed = sim.image != 0
    assert crossed.sum() > 0
    np.testing.assert_allclose(sim.pos[crossed, 2] + sim.period_z_m * sim.image[crossed],
                               z_before[crossed], rtol=0, atol=1e-15)
    assert np.all((sim.pos[:, 2] >= 0.0) & (sim.pos[:, 2] < sim.period_z_m))
    check_lists_brute_force(sim, walls)
    kept = new = 0
    for key, arr, row in slots(sim):
        if key in tag:
            np.testing.assert_array_equal(arr[row], tag[key])
            kept += 1
        else:
            np.testing.assert_array_equal(arr[row], np.zeros(6))
            new += 1
    assert kept > 150 and new > 0


def test_escape_and_wrap_3d():
    """Closed along z: leaving through z removes (or stops) as along x and y; periodic
    along z: never an escape, the position is wrapped and the image counted."""
    rng = np.random.default_rng(74)
    sim, _ = loose_sim3(rng, periodic=False)
    sim.pos[3, 2] = 0.02                     # beyond zmax = 13 mm (the planes are not crossed)
    sim.planes[3:] = [[0.0, 0.0, 1.0, -1.0], [0.0, 0.0, -1.0, -1.0]]
    assert rebuild(sim) == (C.ST_OK, 1) and sim.active[3] == 0
    sim, _ = loose_sim3(rng, periodic=False, escape="error")
    sim.planes[3:] = [[0.0, 0.0, 1.0, -1.0], [0.0, 0.0, -1.0, -1.0]]
    sim.pos[3, 2] = -0.01
    assert rebuild(sim)[0] == C.ST_ESCAPE
    sim, _ = loose_sim3(rng, periodic=True, escape="error")
    sim.pos[3, 2] += 2.5 * sim.period_z_m
    z = sim.pos[3, 2]
    assert rebuild(sim) == (C.ST_OK, 0)
    k = math.floor(z / sim.period_z_m)
    assert k >= 2 and sim.image[3] == k
    assert sim.pos[3, 2] == pytest.approx(z - k * sim.period_z_m, abs=1e-15)
    sim.pos[5] = (-0.3e-3, 0.01, 0.005)      # beyond the plane x > -0.2 mm
    assert rebuild(sim)[0] == C.ST_PLANE


# =========================================================================================
# 4. forces
# =========================================================================================
T_EVAL = 1.2345


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"{m[0]}-roll{int(m[1])}-imp{int(m[2])}")
def test_forces_3d_match_naive(model, periodic):
    rng = np.random.default_rng([81, MODELS.index(model), periodic])
    sim = dense_sim3(rng, model, periodic=periodic, kinematics=rotating_kinematics())
    sim.active[[13, 40]] = 0
    assert rebuild(sim)[0] == C.ST_OK
    randomise_motion(sim, rng)
    randomise_hist3(sim, rng)
    hist0 = read_hist3(sim)
    st, max_ov, contacts, force, torque = kernel_forces(sim, T_EVAL)
    f_ref, tq_ref, hist_ref, touching = naive_forces(sim, T_EVAL, hist0)
    assert st == C.ST_OK
    assert contacts == len(touching) > 120
    assert {key[0] for key, _ in touching} == {"pp", "pw", "pl"}
    if periodic:      # contacts across the seam are part of the check
        assert sum(abs(sim.pos[j, 2] - sim.pos[i, 2]) > 0.5 * sim.period_z_m
                   for (kind, i, j), _ in touching if kind == "pp") > 10
    close(force, f_ref, 1e-11, np.abs(f_ref).max(), "force")
    assert np.all(force[[13, 40]] == 0.0)
    act = sim.active == 1
    if sim.has_spin:
        close(torque[act], tq_ref[act], 1e-11, np.abs(tq_ref).max(), "torque")
    else:
        assert torque.shape == (0, 3)
    hist1 = read_hist3(sim)
    for c in range(2):
        want = np.array([hist_ref.get(key, (np.zeros(3), np.zeros(3)))[c] for key in hist1])
        got = np.array([h[c] for h in hist1.values()])
        close(got, want, 1e-10, np.abs(want).max() + 1e-300, f"spring {c}")
    if sim.flg[C.F_H_T] >= 0:
        capped = [info["capped"] for _, info in touching]
        assert 0 < sum(capped) < len(capped)
    if sim.flg[C.F_H_R] >= 0:
        capped = [info["roll_capped"] for _, info in touching]
        assert 0 < sum(capped) < len(capped)
    pair_d = [info["xi"] / ((sim.rad[i] + sim.rad[j]) if kind == "pp" else 2 * sim.rad[i])
              for (kind, i, j), info in touching]
    assert max_ov == pytest.approx(max(pair_d), rel=1e-12)


def test_seam_pair_feels_the_same_force_as_inside():
    """The same pair (same relative position, velocities, spins, springs) inside the
    period and straddling the seam: the same forces and moments, to round-off of the
    wrapped coordinates."""
    model = ("cundall_strack", True, False)
    period = 0.01
    rel = unit(np.array([0.3, -0.2, 0.9])) * 1.97 * R_MEAN
    out = []
    for z0 in (0.004, period - 0.2 * R_MEAN):
        pos = np.array([[0.0, 0.0, z0], [0.0, 0.0, z0] + rel])
        pos[:, 2] %= period
        sim = Simulation(pos, np.full(2, R_MEAN), DENSITY, contact_model(*model),
                         dt_s=DT, overlap_max=0.5, gravity_m_per_s2=0.0, period_z_m=period)
        sim.vel[:] = [[0.1, -0.2, 0.05], [-0.3, 0.1, 0.2]]
        sim.spin[:] = [[30.0, -10.0, 5.0], [-20.0, 40.0, 10.0]]
        L = sim.lists
        L.pp_hist[0] = [1e-7, -2e-7, 3e-8, 1e-9, 2e-9, -3e-9]
        st, _, contacts, force, torque = kernel_forces(sim, 0.0)
        assert st == C.ST_OK and contacts == 1
        out.append((force, torque, L.pp_hist[0].copy()))
    assert abs(sim.pos[1, 2] - sim.pos[0, 2]) > 0.5 * period     # the second one straddles
    for a, b in zip(out[0], out[1]):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(a).max())


@pytest.mark.parametrize("kin", ["rotating", "tilted", "static"])
def test_body_force_3d_matches_naive(kin):
    kinematics = {"rotating": rotating_kinematics(amp=0.4, rate=3.0),
                  "tilted": Kinematics.sample(lambda t: (0.4, 0.0, 0.0),
                                              lambda t: (1.0 + 0 * t, -2.0), 5.0, 11),
                  "static": Kinematics.static()}[kin]
    rng = np.random.default_rng(83)
    pos = rng.uniform(-0.5, 0.5, (40, 3))
    sim = Simulation(pos, np.full(len(pos), R_MEAN), DENSITY, contact_model("haff_werner"),
                     kinematics=kinematics, dt_s=DT)
    randomise_motion(sim, rng, v=2.0)
    for t in [-1.0, 0.0, 0.37, T_EVAL, 4.0, 11.0]:
        st, _, contacts, force, torque = kernel_forces(sim, t)
        assert st == C.ST_OK and contacts == 0
        f_ref, tq_ref, _, _ = naive_forces(sim, t, {})
        close(force, f_ref, 1e-12, np.abs(f_ref).max(), f"body force at t={t}")
        close(torque, tq_ref, 1e-12, np.abs(tq_ref).max() + 1e-300, f"torque at t={t}")
        assert np.all(force[:, 2] == 0.0)            # no frame term along the tilt axis


@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"{m[0]}-roll{int(m[1])}-imp{int(m[2])}")
def test_newton_third_law_3d(model):
    """Zero gravity, at rest, no walls: contact forces sum to zero, and the moments about
    the origin sum to the sum over contacts of xi n x F_t (lever arms R_i, R_j)."""
    rng = np.random.default_rng([84, MODELS.index(model)])
    sim = dense_sim3(rng, model, 5, 4, 4, walls=False, gravity=0.0, offset=(0.03, -0.02, 0.01))
    randomise_motion(sim, rng)
    randomise_hist3(sim, rng)
    hist0 = read_hist3(sim)
    st, _, contacts, force, torque = kernel_forces(sim, 0.0)
    assert st == C.ST_OK and contacts > 100
    f_abs = np.abs(force).sum()
    np.testing.assert_allclose(force.sum(0), 0.0, atol=1e-13 * f_abs)
    tq = torque if sim.has_spin else np.zeros((sim.n, 3))
    r_cross_f = np.cross(sim.pos, force)
    _, _, _, touching = naive_forces(sim, 0.0, hist0)
    defect = sum(info["xi"] * np.cross(info["n"], info["f_t"]) for _, info in touching)
    l_scale = np.abs(r_cross_f).sum() + np.abs(tq).sum()
    assert np.all(np.abs(r_cross_f.sum(0) + tq.sum(0) - defect) < 1e-12 * l_scale)
    if model[0] == "none":
        assert np.all(defect == 0.0)


# =========================================================================================
# 5. one integration step
# =========================================================================================
def small_sim3(model, integrator, seed, periodic=False):
    rng = np.random.default_rng(seed)
    sim = dense_sim3(rng, model, 3, 3, 3, integrator=integrator, periodic=periodic,
                     kinematics=rotating_kinematics())
    sim.t = 0.8
    randomise_motion(sim, rng)
    if sim.has_spin:
        sim.angle[:] = rng.uniform(-1, 1, sim.angle.shape)
    randomise_hist3(sim, rng)
    return sim, rng


def naive_force_fn(sim, hist):
    def fn(t, pos, vel, spin):
        f, tq, h1, touching = naive_forces(sim, t, hist, pos=pos, vel=vel, spin=spin)
        assert len(touching) > 30
        hist.clear()
        hist.update(h1)
        return f, tq
    return fn


def _check_hist(sim, hist):
    scale = 1e-300 + max(np.abs(np.concatenate(h)).max() for h in hist.values())
    for key, h in read_hist3(sim).items():
        want = hist.get(key, (np.zeros(3), np.zeros(3)))
        close(np.concatenate(h), np.concatenate(want), 1e-10, scale, f"history {key}")


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("model", STEP_MODELS, ids=lambda m: m[0])
def test_verlet_step_3d_matches_naive(model, periodic):
    sim, _ = small_sim3(model, "verlet", 91, periodic)
    hist = read_hist3(sim)
    P, L, _, W, M, B = sim.bundles()
    _compute_forces(sim.t, P, L, W, M, B)           # the entry force at t, from the kernel
    fn = naive_force_fn(sim, hist)
    f0, tq0 = fn(sim.t, sim.pos.copy(), sim.vel.copy(), sim.spin.copy())
    close(sim.force, f0, 1e-11, np.abs(f0).max(), "entry force")
    t0, pos0, vel0 = sim.t, sim.pos.copy(), sim.vel.copy()
    spin0, ang0 = sim.spin.copy(), sim.angle.copy()
    obs = sim.advance(1)
    pos1, vel1, spin1, ang1, f1, tq1 = naive3d.verlet_step(
        fn, t0, DT, pos0, vel0, spin0, ang0, f0, tq0 if sim.has_spin else np.zeros((0, 3)),
        sim.mass, sim.inertia)
    assert obs[C.O_REBUILDS] == 0
    close(sim.pos - pos0, pos1 - pos0, 1e-10, np.abs(pos1 - pos0).max(), "displacements")
    close(sim.vel - vel0, vel1 - vel0, 1e-10, np.abs(vel1 - vel0).max(), "velocity changes")
    close(sim.force, f1, 1e-11, np.abs(f1).max(), "force at t + dt")
    if sim.has_spin:
        close(sim.spin - spin0, spin1 - spin0, 1e-10, np.abs(spin1 - spin0).max(), "spins")
        close(sim.angle, ang1, 1e-12, 0.0, "rotation vectors")
    _check_hist(sim, hist)


@pytest.mark.parametrize("model", STEP_MODELS, ids=lambda m: m[0])
def test_gear_step_3d_matches_naive(model):
    sim, rng = small_sim3(model, "gear", 92)
    r2 = 0.5 * DT ** 2 * 3e4
    for k in range(4):
        sim.gpos[k] = rng.normal(0.0, r2 * 0.1 ** k, sim.gpos[k].shape)
        if sim.has_spin:
            sim.gang[k] = rng.normal(0.0, r2 / R_MEAN * 0.1 ** k, sim.gang[k].shape)
    hist = read_hist3(sim)
    x0 = np.concatenate([sim.pos[None], DT * sim.vel[None], sim.gpos])
    phi0 = (np.concatenate([sim.angle[None], DT * sim.spin[None], sim.gang]) if sim.has_spin
            else np.zeros((6, 0, 3)))
    t0 = sim.t
    sim.advance(1)
    x1, phi1, f1, tq1 = naive3d.gear_step(naive_force_fn(sim, hist), t0, DT, x0, phi0,
                                          sim.mass, sim.inertia)
    close(sim.pos - x0[0], x1[0] - x0[0], 1e-10, np.abs(x1[0] - x0[0]).max(), "displacements")
    close(sim.vel - x0[1] / DT, (x1[1] - x0[1]) / DT, 1e-10,
          np.abs(x1[1] - x0[1]).max() / DT, "velocity changes")
    for k in range(4):
        close(sim.gpos[k], x1[k + 2], 1e-10, np.abs(x1[k + 2]).max(), f"r{k + 2}")
    close(sim.force, f1, 1e-11, np.abs(f1).max(), "force at the predicted state")
    if sim.has_spin:
        close(sim.angle, phi1[0], 1e-12, 0.0, "rotation vectors")
        close(sim.spin - phi0[1] / DT, (phi1[1] - phi0[1]) / DT, 1e-10,
              np.abs(phi1[1] - phi0[1]).max() / DT, "spin changes")
        for k in range(4):
            close(sim.gang[k], phi1[k + 2], 1e-10, np.abs(phi1[k + 2]).max(), f"rot r{k + 2}")
    _check_hist(sim, hist)


# =========================================================================================
# 6. set-up checks
# =========================================================================================
def test_3d_setup_is_checked():
    r = np.full(2, R_MEAN)
    pos = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]])
    cm = contact_model("cundall_strack")
    with pytest.raises(ValueError, match="dimension"):
        Simulation(pos, r, DENSITY, cm, dimension=2)
    with pytest.raises(ValueError, match="planes must have shape"):
        Simulation(pos, r, DENSITY, cm, walls=Walls(planes=np.array([[0.0, 1.0, 0.0]])))
    with pytest.raises(ValueError, match="n_z = 0"):
        Simulation(pos, r, DENSITY, cm, period_z_m=0.02,
                   walls=Walls(planes=np.array([[0.0, 1.0, 0.1, -1.0]])))
    with pytest.raises(ValueError, match="twice the neighbour"):
        Simulation(pos, r, DENSITY, cm, period_z_m=3 * R_MEAN)
    with pytest.raises(ValueError, match="period_z_m needs 3D"):
        Simulation(pos[:, :2], r, DENSITY, cm, period_z_m=0.02)
    with pytest.raises(ValueError, match="one period"):
        Simulation(pos, r, DENSITY, cm, period_z_m=0.02, domain_m=(-1, -1, 0, 1, 1, 0.03))
    sim = Simulation(pos, r, DENSITY, cm, period_z_m=0.02)
    assert sim.dimension == 3 and sim.spin.shape == (2, 3) and sim.torque.shape == (2, 3)
    assert sim.lists.pp_hist.shape[1] == 3 and sim.force.shape == (2, 3)
    assert tuple(sim.domain[[2, 5]]) == (0.0, 0.02)
    obs = sim.observe()
    assert obs.shape == (C.N_OBS,) and len(C.OBSERVABLE_NAMES) == C.N_OBS
    with pytest.raises(EngineError, match="largest overlap"):
        Simulation(np.array([[0.0, 0.0, 0.0], [R_MEAN, 0.0, 0.0]]), r, DENSITY, cm)
