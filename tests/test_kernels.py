"""Every numba kernel of the engine against the slow, obvious versions in tests/naive.py.

Kernels covered: the contact laws through the per-contact body touch._touch (2D),
neighbors._build_lists (through integrators._rebuild), forces._compute_forces,
forces._frame / _body_accel, and one step of integrators._advance_verlet /
_advance_gear (through Simulation.advance). The kernels take the bundles of
Simulation.bundles(); tests/test_kernels3d.py covers the same kernels in 3D.
Systems are small and seeded; the whole file runs in seconds once numba has compiled.
"""
import math

import numpy as np
import pytest

import naive
from imsbc_tool.engine import EngineError, Kinematics, Simulation, Walls
from imsbc_tool.engine import config as C
from numba import njit

from imsbc_tool.engine.bundles import Lists, Scratch
from imsbc_tool.engine.forces import _body_accel, _compute_forces, _frame
from imsbc_tool.engine.integrators import _rebuild
from imsbc_tool.engine.touch import _touch

from kernel_scenes import (DENSITY, DT, MODELS, R_MEAN, STEP_MODELS, close, contact_model,
                           dense_sim, law_of, law_tuple, rotating_kinematics, slots)

def read_hist(sim):
    """{key: (h_t, h_r)} of every listed slot (zero for a column the law does not keep)."""
    h_t, h_r = sim.flg[C.F_H_T], sim.flg[C.F_H_R]
    return {key: (arr[row, h_t] if h_t >= 0 else 0.0, arr[row, h_r] if h_r >= 0 else 0.0)
            for key, arr, row in slots(sim)}


def randomise_hist(sim, rng):
    """Random spring states across the Coulomb caps (tangential ~ mu f_n / k_t, rolling
    ~ mu_r R f_n at overlaps of ~1 % of R), also on listed pairs not touching (the kernel
    must reset those)."""
    h_t, h_r = sim.flg[C.F_H_T], sim.flg[C.F_H_R]
    xi = 0.01 * R_MEAN
    f_n = 4.0 / 3.0 * 1e7 * math.sqrt(R_MEAN / 2) * xi ** 1.5
    k_t = 8.0 * 4e6 * math.sqrt(R_MEAN / 2 * xi)
    for _, arr, row in slots(sim):
        if h_t >= 0:
            arr[row, h_t] = rng.uniform(-2, 2) * 0.4 * f_n / k_t
        if h_r >= 0:
            arr[row, h_r] = rng.uniform(-2, 2) * 0.05 * R_MEAN / 2 * f_n


def randomise_motion(sim, rng, v=0.3, w=300.0):
    sim.vel[:] = rng.normal(0.0, v, sim.vel.shape)
    if sim.has_spin:
        sim.spin[:] = rng.normal(0.0, w, sim.n)


def kernel_forces(sim, t):
    force = np.zeros_like(sim.force)
    torque = np.zeros_like(sim.torque)
    P, L, _, W, M, B = sim.bundles()
    P = P._replace(force=force, torque=torque.reshape(P.torque.shape))
    st, max_ov, contacts = _compute_forces(t, P, L, W, M, B)
    return st, max_ov, contacts, force, torque


def naive_forces(sim, t, hist, pos=None, vel=None, spin=None):
    return naive.forces(law_of(sim), t, sim.pos if pos is None else pos,
                        sim.vel if vel is None else vel, sim.spin if spin is None else spin,
                        sim.rad, sim.mass, sim.inertia, sim.active, sim.wall_pos,
                        sim.wall_rad, sim.planes, sim.kinematics.table, sim.gravity, hist)


def rebuild(sim):
    return _rebuild(*sim.bundles())


# =========================================================================================
# 1. the contact law
# =========================================================================================
def random_law_inputs(rng, tangential, rolling, hw_implicit):
    """One random contact with every branch reachable: the normal force clamped at 0 for
    A xi_dot < -xi, the sliding force above or below its Coulomb cap, the rolling spring
    above or below its cap."""
    u = rng.uniform
    r_eff = 10 ** u(-4, -2)
    xi = r_eff * 10 ** u(-5, -1.5)
    e_star = 10 ** u(6, 10)
    a_damp = 10 ** u(-7, -4)
    ratio = u(-2.0, 2.0)                        # A xi_dot / xi
    f_el = 4.0 / 3.0 * e_star * math.sqrt(r_eff) * xi ** 1.5
    mu = u(0.05, 1.0)
    u_t = u(-1, 1) * 10 ** u(-3, 1)
    gamma_s = 10 ** u(-1, 1) * mu * f_el / abs(u_t)
    dt = 10 ** u(-7, -5)
    g_star = e_star * u(0.3, 0.5)
    k_t = 8.0 * g_star * math.sqrt(r_eff * xi)
    mu_roll = u(0.01, 0.3)
    law = naive.Law(e_star=e_star, g_star=g_star, damping_a=a_damp, mu=mu, gamma_s=gamma_s,
                    mu_roll=mu_roll, roll_damp=u(0.0, 1.0), dt=dt, tangential=tangential,
                    rolling=rolling, hw_implicit=hw_implicit, cs_implicit=hw_implicit)
    return law, dict(xi=xi, xi_dot=ratio * xi / a_damp, u_t=u_t, w_rel=u(-1, 1) * 10 ** u(0, 4),
                     r_eff=r_eff, m_t=gamma_s * dt * 10 ** u(-1.5, 1.5),
                     i_roll=10 ** u(-13, -8),
                     hist_t=u(-2, 2) * mu * f_el / k_t,
                     hist_r=u(-2, 2) * mu_roll * r_eff * f_el)


@njit
def _one_contact_2d(xi, xi_dot, u_t, w_rel, sqrt_r_eff, inv_m_t, inv_i_roll, hist_t, hist_r,
                    law):
    """The 2D per-contact body for a contact along n = (1, 0) (so t = (0, 1)): a relative
    velocity dv = (-xi_dot, u_t) and no spin gives exactly that overlap rate and slip
    (only the difference w_rel of the spins enters the rolling law).
    Returns (f_n, f_t, m_roll, hist_t, hist_r) as the law's docstring defines them."""
    out = _touch(2, 1.0, 0.0, 0.0, xi, -xi_dot, u_t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w_rel,
                 sqrt_r_eff, inv_m_t, inv_i_roll, hist_t, 0.0, 0.0, hist_r, 0.0, 0.0, law)
    return -out[0], out[1], out[8], out[9], out[12]


def kernel_law(law, x):
    return _one_contact_2d(
        x["xi"], x["xi_dot"], x["u_t"], x["w_rel"], math.sqrt(x["r_eff"]), 1.0 / x["m_t"],
        1.0 / x["i_roll"], x["hist_t"], x["hist_r"], law_tuple(law))


@pytest.mark.parametrize("hw_implicit", [False, True])
@pytest.mark.parametrize("rolling", [False, True])
@pytest.mark.parametrize("tangential", naive.TANGENTIAL)
def test_contact_law_matches_naive(tangential, rolling, hw_implicit):
    rng = np.random.default_rng([11, naive.TANGENTIAL.index(tangential), rolling, hw_implicit])
    got, want, scale, given = [], [], [], []
    branches = {"f_n_clamped": 0, "capped": 0, "roll_capped": 0}
    n = 400
    for _ in range(n):
        law, x = random_law_inputs(rng, tangential, rolling, hw_implicit)
        info = {}
        want.append(naive.contact_law(law, x["xi"], x["xi_dot"], x["u_t"], x["w_rel"],
                                      x["r_eff"], x["m_t"], x["i_roll"], x["hist_t"],
                                      x["hist_r"], info))
        got.append(kernel_law(law, x))
        given.append((x["hist_t"], x["hist_r"], law.mu, law.mu_roll * x["r_eff"]))
        for b in branches:
            branches[b] += info[b]
        # natural magnitude of each output (terms that may cancel in it)
        k = 4.0 / 3.0 * law.e_star * math.sqrt(x["r_eff"])
        s_fn = k * math.sqrt(x["xi"]) * (x["xi"] + law.damping_a * abs(x["xi_dot"]))
        k_t = 8.0 * law.g_star * math.sqrt(x["r_eff"] * x["xi"])
        k_r = 2.25 * 1.5 * k * math.sqrt(x["xi"]) * law.mu_roll ** 2 * x["r_eff"] ** 2
        s_ht = abs(x["hist_t"]) + abs(x["u_t"]) * (law.dt + law.damping_a) + law.mu * s_fn / k_t
        s_hr = abs(x["hist_r"]) + k_r * abs(x["w_rel"]) * law.dt + law.mu_roll * x["r_eff"] * s_fn
        s_mr = s_hr + 2.0 * law.roll_damp * math.sqrt(x["i_roll"] * k_r) * abs(x["w_rel"])
        scale.append((s_fn, law.mu * s_fn + k_t * s_ht, s_mr, s_ht, s_hr))
    got, want, scale, given = np.array(got), np.array(want), np.array(scale), np.array(given)
    for c, name in enumerate(("f_n", "f_t", "m_roll", "hist_t", "hist_r")):
        close(got[:, c], want[:, c], 1e-12, scale[:, c], name)
    # the samples reach every branch of this model
    assert 0.1 * n < branches["f_n_clamped"] < 0.5 * n
    assert np.all(got[:, 0] >= 0.0)
    if tangential == "none":
        assert np.all(got[:, 1] == 0.0)
        np.testing.assert_array_equal(got[:, 3], given[:, 0])   # no spring kept
    else:
        assert 0.1 * n < branches["capped"] < 0.9 * n
        assert np.all(np.abs(got[:, 1]) <= (1 + 1e-12) * given[:, 2] * got[:, 0])
        if tangential == "haff_werner":
            np.testing.assert_array_equal(got[:, 3], given[:, 0])
    if rolling:
        assert 0.2 * n < branches["roll_capped"] < 0.9 * n
        assert np.all(np.abs(got[:, 4]) <= (1 + 1e-12) * given[:, 3] * got[:, 0])
    else:
        assert np.all(got[:, 2] == 0.0)
        np.testing.assert_array_equal(got[:, 4], given[:, 1])


@pytest.mark.parametrize("tangential", ["haff_werner", "cundall_strack"])
def test_contact_law_edge_values(tangential):
    """Zero slip and zero rolling: no tangential force from Haff-Werner, only the spring
    from Cundall-Strack; zero overlap rate and no history: the elastic Hertz force."""
    law = naive.Law(e_star=1e7, g_star=4e6, damping_a=1e-5, mu=0.4, gamma_s=0.02,
                    mu_roll=0.05, roll_damp=0.3, dt=DT, tangential=tangential, rolling=True,
                    hw_implicit=False)
    x = dict(xi=1e-5, xi_dot=0.0, u_t=0.0, w_rel=0.0, r_eff=5e-4, m_t=1e-6, i_roll=1e-12,
             hist_t=0.0, hist_r=0.0)
    f_n, f_t, m_r, h_t, h_r = kernel_law(law, x)
    assert f_n == pytest.approx(4.0 / 3.0 * 1e7 * math.sqrt(5e-4) * 1e-5 ** 1.5, rel=1e-14)
    assert (f_t, m_r, h_t, h_r) == (0.0, 0.0, 0.0, 0.0)
    x["hist_t"] = 1e-7
    got = kernel_law(law, x)
    want = naive.contact_law(law, **x)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0)
    if tangential == "cundall_strack":
        assert got[1] == pytest.approx(8 * 4e6 * math.sqrt(5e-4 * 1e-5) * 1e-7, rel=1e-13)


# =========================================================================================
# 2. neighbour lists
# =========================================================================================
def rsa(rng, n, box, r_lo, r_hi):
    """Random sequential addition of n non-overlapping disks in box = (x0, y0, x1, y1):
    a continuous spread of gaps, so many pairs sit near the skin threshold."""
    pos, rad = [], []
    while len(pos) < n:
        r = rng.uniform(r_lo, r_hi)
        p = rng.uniform((box[0] + r, box[1] + r), (box[2] - r, box[3] - r))
        if (TILT_C - p.sum()) / math.sqrt(2) < 0.3 * r:
            continue                           # the centre stays on the tilted plane's side
        if not pos or np.all(np.hypot(*(np.array(pos) - p).T) > np.array(rad) + r):
            pos.append(p)
            rad.append(r)
    return np.array(pos), np.array(rad)


BOX = (0.0, 0.0, 0.045, 0.045)
TILT_C = 0.08            # the tilted plane x + y < TILT_C [m]
DOMAIN = (-0.005, 0.0, 0.05, 0.05)      # the wall particles lie below it (edge cells)


def loose_sim(rng, escape="remove", n=300):
    """300 polydisperse disks in a 45 mm box, a row of wall particles below, and three
    planes (left, right, and a tilted one; the tilted one given unnormalised)."""
    pos, rad = rsa(rng, n, BOX, 0.6e-3, 1.4e-3)
    wall_x = np.arange(0.0, 0.046, 2.2e-3)
    walls = Walls(particle_positions_m=np.column_stack([wall_x, np.full(len(wall_x), -0.3e-3)]),
                  particle_radii_m=rng.uniform(0.8e-3, 1.6e-3, len(wall_x)),
                  planes=np.array([[1.0, 0.0, -0.2e-3], [-1.0, 0.0, -0.0452],
                                   [-1.0, -1.0, -TILT_C]]))
    # overlap_max: the wall particles overlap the bottom disks deeply; lists do not mind
    sim = Simulation(pos, rad, DENSITY, contact_model("cundall_strack", rolling=True),
                     walls=walls, domain_m=DOMAIN, dt_s=DT, escape=escape, overlap_max=0.9)
    return sim, walls


def listed(sim):
    keys = [key for key, _, _ in slots(sim)]
    assert len(keys) == len(set(keys)), "a pair is listed twice"
    pp = {(i, j) for kind, i, j in keys if kind == "pp"}
    pw = {(i, j) for kind, i, j in keys if kind == "pw"}
    pl = {(i, j) for kind, i, j in keys if kind == "pl"}
    return pp, pw, pl


def check_lists_brute_force(sim, walls):
    skin = sim.prm[C.P_SKIN]
    pp, pw, pl = listed(sim)
    assert pp == naive.pair_set(sim.pos, sim.rad, sim.active, skin)
    assert pw == naive.wall_pair_set(sim.pos, sim.rad, sim.active, sim.wall_pos,
                                     sim.wall_rad, skin)
    assert pl == naive.plane_set(sim.pos, sim.rad, sim.active, walls.planes, skin)
    # the half list: j > i
    assert all(i < j for i, j in pp)
    # sqrt(R_eff) of every listed pair
    pp_start, pp_j, _, pw_start, pw_j, _, pp_sre, pw_sre = sim.lists[:8]
    for i in range(sim.n):
        for p in range(pp_start[i], pp_start[i + 1]):
            ri, rj = sim.rad[i], sim.rad[pp_j[p]]
            assert pp_sre[p] == pytest.approx(math.sqrt(ri * rj / (ri + rj)), rel=1e-14)
        for p in range(pw_start[i], pw_start[i + 1]):
            ri, rj = sim.rad[i], sim.wall_rad[pw_j[p]]
            assert pw_sre[p] == pytest.approx(math.sqrt(ri * rj / (ri + rj)), rel=1e-14)
    return pp, pw, pl


def test_lists_equal_brute_force():
    rng = np.random.default_rng(21)
    sim, walls = loose_sim(rng)
    pp, pw, pl = check_lists_brute_force(sim, walls)
    skin = sim.prm[C.P_SKIN]
    # the configuration tests the threshold: pairs lie within 1 % of the cut-off
    assert naive.pair_set(sim.pos, sim.rad, sim.active, 0.99 * skin) != pp
    assert naive.pair_set(sim.pos, sim.rad, sim.active, 1.01 * skin) != pp
    assert len(pp) > 150 and len(pw) > 10
    assert np.all(sim.wall_pos[:, 1] < sim.domain[1])    # binned into the edge cells
    assert {q for _, q in pl} == {0, 1, 2}
    np.testing.assert_array_equal(sim.pos0, sim.pos)


def test_list_cut_off_is_gap_below_skin():
    """Pairs, wall pairs and plane candidates placed a hair (1e-9 skin) inside and outside
    the cut-off gap: the inside ones are listed, the outside ones not."""
    rng = np.random.default_rng(25)
    sim, walls = loose_sim(rng)
    skin = sim.prm[C.P_SKIN]
    eps = 1e-9
    inside, outside = set(), set()
    # planes: x > -0.2 mm, x < 45.2 mm, x + y < TILT_C (normal (-1, -1) / sqrt 2)
    feet = [((-0.2e-3, 0.01), (1.0, 0.0)), ((0.0452, 0.02), (-1.0, 0.0)),
            ((TILT_C / 2, TILT_C / 2), (-1 / math.sqrt(2), -1 / math.sqrt(2)))]
    k = 0
    for q, (foot, normal) in enumerate(feet):
        for s, where in ((-1, inside), (1, outside)):
            sim.pos[k] = (np.array(foot) + np.array(normal) * (sim.rad[k] + skin * (1 + s * eps))
                          + 0.004 * s * np.array((-normal[1], normal[0])))
            where.add(("pl", k, q))
            k += 1
    for s, where in ((-1, inside), (1, outside)):
        i, j = k, k + 1
        e = np.array((math.cos(k), math.sin(k)))
        sim.pos[i] = (0.02 + 0.005 * s, 0.02)
        sim.pos[j] = sim.pos[i] + (sim.rad[i] + sim.rad[j] + skin * (1 + s * eps)) * e
        where.add(("pp", i, j))
        w = 3 + k
        sim.pos[k + 2] = sim.wall_pos[w] + (0.0, sim.wall_rad[w] + sim.rad[k + 2]
                                            + skin * (1 + s * eps))
        where.add(("pw", k + 2, w))
        k += 3
    assert rebuild(sim) == (C.ST_OK, 0)
    check_lists_brute_force(sim, walls)
    keys = {key for key, _, _ in slots(sim)}
    assert inside <= keys
    assert not outside & keys


def test_history_is_carried_across_a_rebuild():
    rng = np.random.default_rng(22)
    sim, walls = loose_sim(rng)
    skin = sim.prm[C.P_SKIN]
    nh = sim.lists[2].shape[1]
    assert nh == 2                         # Cundall-Strack spring and rolling spring
    tag = {}
    for s, (key, arr, row) in enumerate(slots(sim)):
        tag[key] = np.array([s + 1.0, -(s + 1.0) * 1e-3])
        arr[row] = tag[key]
    pl_before = {key for key in tag if key[0] == "pl"}
    # displace every particle by less than skin / 2
    step = rng.uniform(0.0, 0.49 * skin, sim.n)
    ang = rng.uniform(0.0, 2 * np.pi, sim.n)
    sim.pos += np.column_stack([step * np.cos(ang), step * np.sin(ang)])
    st, removed = rebuild(sim)
    assert (st, removed) == (C.ST_OK, 0)
    check_lists_brute_force(sim, walls)
    kept = new = 0
    for key, arr, row in slots(sim):
        if key in tag:
            np.testing.assert_array_equal(arr[row], tag[key])
            kept += 1
        else:
            np.testing.assert_array_equal(arr[row], [0.0, 0.0])
            new += 1
    lost = len(set(tag) - {key for key, _, _ in slots(sim)})
    assert kept > 150 and new > 0 and lost > 0, (kept, new, lost)
    # plane history of a plane a particle left is cleared
    n_pl = sim.planes.shape[0]
    near_now = {key for key, _, _ in slots(sim) if key[0] == "pl"}
    for _, i, q in pl_before - near_now:
        np.testing.assert_array_equal(sim.pl_hist[i * n_pl + q], [0.0, 0.0])


@pytest.mark.parametrize("how", ["outside", "nan"])
def test_escape_remove_deactivates(how):
    rng = np.random.default_rng(23)
    sim, walls = loose_sim(rng)
    gone = [5, 77]
    above = (0.01, DOMAIN[3] + 1e-4)           # outside the domain, clear of every plane
    sim.pos[5] = above if how == "outside" else (np.nan, 0.02)
    sim.pos[77] = (0.02, DOMAIN[1] - 1e-4)
    st, removed = rebuild(sim)
    assert (st, removed) == (C.ST_OK, 2)
    assert sim.active[gone].tolist() == [0, 0] and sim.active.sum() == sim.n - 2
    sim.pos[5] = above                         # a NaN would make the brute force undefined
    pp, pw, pl = check_lists_brute_force(sim, walls)
    assert not any(i in gone or j in gone for i, j in pp) and not any(i in gone for i, _ in pw)
    # an inactive particle feels nothing
    _, _, _, force, _ = kernel_forces(sim, 0.0)
    assert np.all(force[gone] == 0.0) and np.all(force[sim.active == 1, 1] != 0.0)
    # at construction the same rule applies, and is counted
    again = Simulation(sim.pos, sim.rad, DENSITY, contact_model("none"), walls=walls,
                       domain_m=DOMAIN, dt_s=DT, overlap_max=0.9)
    assert again.removed == 2 and again.active[gone].tolist() == [0, 0]


def test_escape_error_stops():
    rng = np.random.default_rng(24)
    sim, walls = loose_sim(rng, escape="error")
    pos_before = sim.pos.copy()
    sim.pos[42] = (0.02, DOMAIN[3] + 1e-4)
    st, _ = rebuild(sim)
    assert st == C.ST_ESCAPE
    assert sim.active.all()
    # through the driver: the jump exceeds skin / 2, so the step rebuilds and stops
    sim.pos[:] = pos_before
    assert rebuild(sim) == (C.ST_OK, 0)
    sim.pos[42] = (0.02, DOMAIN[3] + 1e-4)
    with pytest.raises(EngineError, match="left the closed container"):
        sim.advance(1)


def test_list_overflow_is_reported():
    """Lists too short for the pairs within the skin: ST_OVERFLOW, not a silent cut."""
    rng = np.random.default_rng(27)
    sim, _ = loose_sim(rng)
    n, nh, n_pl = sim.n, sim.lists[2].shape[1], sim.planes.shape[0]
    listed_pairs = int(sim.lists[0][-1])
    P, _, S, W, M, B = sim.bundles()

    def short_lists(cap, cap_w):
        return (np.zeros(n + 1, np.int64), np.zeros(cap, np.int32), np.zeros((cap, nh)),
                np.zeros(n + 1, np.int64), np.zeros(cap_w, np.int32), np.zeros((cap_w, nh)),
                np.zeros(cap), np.zeros(cap_w), np.zeros(n + 1, np.int64),
                np.zeros(n * n_pl, np.int32), np.zeros((n * n_pl, nh)),
                np.zeros(n + 1, np.int64), np.zeros(cap, np.int64), np.zeros((cap, 4)))
    for cap, cap_w, st in ((listed_pairs - 1, 1000, C.ST_OVERFLOW),
                           (listed_pairs, 1000, C.ST_OK), (listed_pairs, 1, C.ST_OVERFLOW)):
        lists = Lists(*short_lists(cap, cap_w))
        tmp = Scratch(*short_lists(cap, cap_w)[:6], S.cell_start, S.cell_items)
        got, _ = _rebuild(P, lists, tmp, W, M, B)
        assert got == st, (cap, cap_w)


@pytest.mark.parametrize("escape", ["remove", "error"])
def test_plane_crossing_stops_the_rebuild(escape):
    """A centre on the wrong side of a plane wall is an error under either policy, never
    an ordinary removal."""
    rng = np.random.default_rng(26)
    sim, _ = loose_sim(rng, escape=escape)
    sim.pos[7] = (-0.3e-3, 0.02)          # beyond the plane x > -0.2 mm, inside the domain
    st, removed = rebuild(sim)
    assert (st, removed) == (C.ST_PLANE, 0)
    assert sim.active.all()


# =========================================================================================
# 3. forces
# =========================================================================================
T_EVAL = 1.2345          # [s]: theta, theta', theta'' and a_P all nonzero


@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"{m[0]}-roll{int(m[1])}-imp{int(m[2])}")
def test_forces_match_naive(model):
    rng = np.random.default_rng([31, MODELS.index(model)])
    sim = dense_sim(rng, model, 10, 9, kinematics=rotating_kinematics())
    sim.active[[13, 40]] = 0                  # two inactive particles inside the pack
    assert rebuild(sim)[0] == C.ST_OK
    randomise_motion(sim, rng)
    randomise_hist(sim, rng)
    hist0 = read_hist(sim)
    st, max_ov, contacts, force, torque = kernel_forces(sim, T_EVAL)
    f_ref, tq_ref, hist_ref, touching = naive_forces(sim, T_EVAL, hist0)
    assert st == C.ST_OK
    assert contacts == len(touching) > 150
    kinds = {key[0] for key, _ in touching}
    assert kinds == {"pp", "pw", "pl"}
    f_scale = np.abs(f_ref).max()
    close(force, f_ref, 1e-11, f_scale, "force")
    assert np.all(force[[13, 40]] == 0.0)
    act = sim.active == 1
    if sim.has_spin:
        close(torque[act], tq_ref[act], 1e-11, np.abs(tq_ref).max(), "torque")
    else:
        assert torque.shape == (0,)
    # largest overlap / pair diameter (R_i + R_j; 2 R_i against walls and planes)
    def pair_diameter(key):
        kind, i, _ = key
        return sim.rad[i] + sim.rad[key[2]] if kind == "pp" else 2.0 * sim.rad[i]
    ov = [info["xi"] / pair_diameter(key) for key, info in touching]
    assert max_ov == pytest.approx(max(ov), rel=1e-12) and max_ov > 0.01
    # the springs after the step: touching contacts updated, listed non-touching reset
    hist1 = read_hist(sim)
    want = np.array([hist_ref.get(key, (0.0, 0.0)) for key in hist1])
    got = np.array(list(hist1.values()))
    for c in range(2):
        close(got[:, c], want[:, c], 1e-11, np.abs(want[:, c]).max() + 1e-300, f"hist {c}")
    if sim.flg[C.F_H_T] >= 0:
        capped = [info["capped"] for _, info in touching]
        assert 0 < sum(capped) < len(capped)   # both branches of the Coulomb cap occur
    if sim.flg[C.F_H_R] >= 0:
        capped = [info["roll_capped"] for _, info in touching]
        assert 0 < sum(capped) < len(capped)


@pytest.mark.parametrize("kin", ["rotating", "tilted", "static"])
def test_body_force_matches_naive(kin):
    """No contacts: force = m (R^T (g - a_P) - theta'' z x r - theta'^2 z x (z x r)
    - 2 theta' z x v) and torque = -I theta'', at times inside and outside the table."""
    kinematics = {"rotating": rotating_kinematics(amp=0.4, rate=3.0),
                  "tilted": Kinematics.sample(lambda t: (0.4, 0.0, 0.0),
                                              lambda t: (1.0 + 0 * t, -2.0), 5.0, 11),
                  "static": Kinematics.static()}[kin]
    rng = np.random.default_rng(32)
    pos = rng.uniform(-0.5, 0.5, (40, 2))
    pos = pos[np.all(np.hypot(*(pos[:, None] - pos[None]).T) + 1.0 * np.eye(len(pos)) > 0.01,
                     axis=0)]
    sim = Simulation(pos, np.full(len(pos), R_MEAN), DENSITY, contact_model("haff_werner"),
                     kinematics=kinematics, dt_s=DT)
    randomise_motion(sim, rng, v=2.0)
    for t in [-1.0, 0.0, 0.37, T_EVAL, 4.0, 11.0]:
        st, _, contacts, force, torque = kernel_forces(sim, t)
        assert st == C.ST_OK and contacts == 0
        f_ref, tq_ref, _, _ = naive_forces(sim, t, {})
        close(force, f_ref, 1e-12, np.abs(f_ref).max(), f"body force at t={t}")
        close(torque, tq_ref, 1e-12, np.abs(tq_ref).max() + 1e-300, f"torque at t={t}")
    if kin == "rotating":
        # the frame terms matter here: they change the force by more than 10 %
        plain = sim.mass[:, None] * naive.lab_accel_in_frame(kinematics.table, T_EVAL, 9.80665)
        assert np.abs(kernel_forces(sim, T_EVAL)[3] - plain).max() > 0.1 * np.abs(plain).max()


@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"{m[0]}-roll{int(m[1])}-imp{int(m[2])}")
def test_newton_third_law(model):
    """Zero gravity, container at rest, no walls: contact forces sum to zero, and the
    moments about the origin sum to sum over contacts of xi f_t -- the lever arms are the
    radii R_i, R_j, not the distances to one contact point (see the report)."""
    rng = np.random.default_rng([33, MODELS.index(model)])
    sim = dense_sim(rng, model, 8, 8, walls=False, gravity=0.0, offset=(0.03, -0.02))
    randomise_motion(sim, rng)
    randomise_hist(sim, rng)
    hist0 = read_hist(sim)
    st, _, contacts, force, torque = kernel_forces(sim, 0.0)
    assert st == C.ST_OK and contacts > 80
    f_abs = np.abs(force).sum()
    assert f_abs > 0
    np.testing.assert_allclose(force.sum(0), 0.0, atol=1e-13 * f_abs)
    tq = torque if sim.has_spin else np.zeros(sim.n)
    r_cross_f = sim.pos[:, 0] * force[:, 1] - sim.pos[:, 1] * force[:, 0]
    _, _, _, touching = naive_forces(sim, 0.0, hist0)
    defect = sum(info["xi"] * info["f_t"] for _, info in touching)
    l_scale = (np.abs(r_cross_f).sum() + np.abs(tq).sum())
    assert abs(r_cross_f.sum() + tq.sum() - defect) < 1e-12 * l_scale
    if model[0] == "none":
        assert defect == 0.0


# =========================================================================================
# 4. container kinematics
# =========================================================================================
@pytest.mark.parametrize("samples", [2, 7, 1001])
def test_frame_matches_interp(samples):
    kin = Kinematics.sample(lambda t: (0.3 * np.sin(t), 0.3 * np.cos(t), -0.3 * np.sin(t)),
                            lambda t: (np.cos(2 * t), 0.5 * t), 6.0, samples)
    tab = kin.table
    rng = np.random.default_rng(41)
    times = np.concatenate([rng.uniform(-1.0, 7.0, 200), tab[:, 0], [-1e-9, 6.0 + 1e-9]])
    for t in times:
        got = _frame(tab, t)
        want = naive.body_frame(tab, t)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(tab[:, 1:]).max())
        bx, by, thd, thdd = _body_accel(tab, t, 9.80665)
        np.testing.assert_allclose((bx, by), naive.lab_accel_in_frame(tab, t, 9.80665),
                                   rtol=1e-12, atol=1e-12 * 10)
        assert (thd, thdd) == (got[1], got[2])
    static = Kinematics.static().table
    assert _frame(static, 3.0) == (0.0,) * 5
    assert _body_accel(static, 3.0, 9.80665) == (0.0, -9.80665, 0.0, 0.0)


# =========================================================================================
# 5. one integration step
# =========================================================================================
def small_sim(model, integrator, seed):
    rng = np.random.default_rng(seed)
    sim = dense_sim(rng, model, 5, 4, integrator=integrator, kinematics=rotating_kinematics())
    sim.t = 0.8
    randomise_motion(sim, rng)
    if sim.has_spin:
        sim.angle[:] = rng.uniform(-1, 1, sim.n)
    randomise_hist(sim, rng)
    return sim, rng


def naive_force_fn(sim, hist):
    """force_fn(t, pos, vel, spin) -> (force, torque) that advances the spring states in
    ``hist`` (a dict, updated in place) as the kernel does at each evaluation."""
    def fn(t, pos, vel, spin):
        f, tq, h1, touching = naive_forces(sim, t, hist, pos=pos, vel=vel, spin=spin)
        assert len(touching) > 15
        hist.clear()
        hist.update(h1)
        return f, tq
    return fn


@pytest.mark.parametrize("model", STEP_MODELS, ids=lambda m: m[0])
def test_verlet_step_matches_naive(model):
    sim, _ = small_sim(model, "verlet", 51)
    # the entry force at t (as Simulation primes it), from the kernel
    hist = read_hist(sim)
    P, L, _, W, M, B = sim.bundles()
    _compute_forces(sim.t, P, L, W, M, B)
    fn = naive_force_fn(sim, hist)
    f0, tq0 = fn(sim.t, sim.pos.copy(), sim.vel.copy(), sim.spin.copy())
    close(sim.force, f0, 1e-11, np.abs(f0).max(), "entry force")
    t0, pos0, vel0 = sim.t, sim.pos.copy(), sim.vel.copy()
    spin0, ang0 = sim.spin.copy(), sim.angle.copy()
    obs = sim.advance(1)
    pos1, vel1, spin1, ang1, f1, tq1 = naive.verlet_step(
        fn, t0, DT, pos0, vel0, spin0, ang0, f0, tq0 if sim.has_spin else np.zeros(0),
        sim.mass, sim.inertia)
    assert sim.t == pytest.approx(t0 + DT, rel=1e-15) and obs[C.O_REBUILDS] == 0
    close(sim.pos, pos1, 1e-12, 0.0, "positions")
    close(sim.vel, vel1, 1e-12, 0.0, "velocities")
    # the increments themselves, so force errors cannot hide under the large r and v
    close(sim.pos - pos0, pos1 - pos0, 1e-10, np.abs(pos1 - pos0).max(), "displacements")
    close(sim.vel - vel0, vel1 - vel0, 1e-10, np.abs(vel1 - vel0).max(), "velocity changes")
    close(sim.force, f1, 1e-11, np.abs(f1).max(), "force at t + dt")
    if sim.has_spin:
        close(sim.spin, spin1, 1e-12, 0.0, "spins")
        close(sim.spin - spin0, spin1 - spin0, 1e-10, np.abs(spin1 - spin0).max(), "spin changes")
        close(sim.angle, ang1, 1e-12, 0.0, "angles")
    got = read_hist(sim)
    for key, h in got.items():
        close(h, hist.get(key, (0.0, 0.0)), 1e-10, 1e-300 + np.abs(list(hist.values())).max(),
              f"history {key}")


@pytest.mark.parametrize("model", STEP_MODELS, ids=lambda m: m[0])
def test_gear_step_matches_naive(model):
    sim, rng = small_sim(model, "gear", 52)
    # random higher derivatives r2..r5, so every predictor term is exercised
    r2 = 0.5 * DT ** 2 * 3e4
    for k in range(4):
        sim.gpos[k] = rng.normal(0.0, r2 * 0.1 ** k, sim.gpos[k].shape)
        if sim.has_spin:
            sim.gang[k] = rng.normal(0.0, r2 / R_MEAN * 0.1 ** k, sim.n)
    hist = read_hist(sim)
    x0 = np.concatenate([sim.pos[None], DT * sim.vel[None], sim.gpos])
    phi0 = (np.concatenate([sim.angle[None], DT * sim.spin[None], sim.gang]) if sim.has_spin
            else np.zeros((6, 0)))
    t0 = sim.t
    sim.advance(1)
    x1, phi1, f1, tq1 = naive.gear_step(naive_force_fn(sim, hist), t0, DT, x0, phi0,
                                        sim.mass, sim.inertia)
    close(sim.pos, x1[0], 1e-12, 0.0, "positions")
    close(sim.vel, x1[1] / DT, 1e-12, 0.0, "velocities")
    close(sim.pos - x0[0], x1[0] - x0[0], 1e-10, np.abs(x1[0] - x0[0]).max(), "displacements")
    close(sim.vel - x0[1] / DT, (x1[1] - x0[1]) / DT, 1e-10,
          np.abs(x1[1] - x0[1]).max() / DT, "velocity changes")
    for k in range(4):
        close(sim.gpos[k], x1[k + 2], 1e-10, np.abs(x1[k + 2]).max(), f"r{k + 2}")
    close(sim.force, f1, 1e-11, np.abs(f1).max(), "force at the predicted state")
    if sim.has_spin:
        close(sim.angle, phi1[0], 1e-12, 0.0, "angles")
        close(sim.spin, phi1[1] / DT, 1e-12, 0.0, "spins")
        for k in range(4):
            close(sim.gang[k], phi1[k + 2], 1e-10, np.abs(phi1[k + 2]).max(), f"angle r{k + 2}")
    got = read_hist(sim)
    for key, h in got.items():
        close(h, hist.get(key, (0.0, 0.0)), 1e-10, 1e-300 + np.abs(list(hist.values())).max(),
              f"history {key}")
