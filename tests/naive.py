"""Slow, obvious reference versions of the engine kernels (in the manner of stumpy's
``tests/naive.py``).

Written from the physics in the engine's docstrings, not from the kernels: explicit
vectors, ``np.cross`` for every moment and every z x r, a full O(n^2) loop over ordered
pairs (i, j), i != j, that never looks at a neighbour list, brute-force neighbour sets and
``np.interp`` for the kinematics table. Everything here is plain Python and NumPy; speed
is no concern (keep the systems small).

Conventions restated (see :mod:`imsbc_tool.engine.contact`): for a body ``a`` touching a
partner ``b``, ``n`` is the unit vector from a to b, ``t = z x n``, the overlap is
``xi > 0``, and the force on a is ``-f_n n + f_t t``; the moment on a is
``(R_a n) x F + m_roll``.
"""
import math
from dataclasses import dataclass

import numpy as np

TANGENTIAL = ("none", "haff_werner", "cundall_strack")


def _v3(v):
    """A 2D vector as a 3D one in the plane z = 0."""
    return np.array([v[0], v[1], 0.0])


def z_cross(w, r):
    """(w z) x r for a scalar rate w and a 2D vector r, by np.cross in 3D."""
    return np.cross(np.array([0.0, 0.0, w]), _v3(r))[:2]


def moment(r, f):
    """z component of r x f for 2D vectors, by np.cross in 3D."""
    return float(np.cross(_v3(r), _v3(f))[2])


@dataclass(frozen=True)
class Law:
    """Physical contact constants (SI), as the user gives them.

    e_star [Pa], g_star [Pa], damping_a [s], mu [-], gamma_s [N s/m], mu_roll [-],
    roll_damp (eta_r) [-], dt [s], tangential in TANGENTIAL, rolling, hw_implicit,
    cs_implicit."""
    e_star: float
    g_star: float
    damping_a: float
    mu: float
    gamma_s: float
    mu_roll: float
    roll_damp: float
    dt: float
    tangential: str
    rolling: bool
    hw_implicit: bool
    cs_implicit: bool = False

    @staticmethod
    def from_contact(contact, dt, roll_damp):
        """From an engine ContactModel (physical inputs only)."""
        tang = "none" if contact.friction == 0.0 else contact.tangential
        return Law(e_star=contact.e_star_pa, g_star=contact.g_star_pa,
                   damping_a=contact.damping_a_s, mu=contact.friction,
                   gamma_s=contact.shear_damping_n_s_per_m or 0.0,
                   mu_roll=contact.rolling_friction, roll_damp=roll_damp, dt=dt,
                   tangential=tang, rolling=contact.rolling_friction > 0.0,
                   hw_implicit=bool(contact.hw_implicit),
                   cs_implicit=bool(contact.cs_implicit))


def semi_implicit(gamma, dt, m_t):
    """A tangential damping coefficient gamma [N s/m] taken semi-implicitly over dt [s]
    on the tangential mass m_t [kg]: gamma / (1 + gamma dt / m_t)."""
    return gamma / (1.0 + gamma * dt / m_t)


def contact_law(law, xi, xi_dot, u_t, w_rel, r_eff, m_t, i_roll, hist_t=0.0, hist_r=0.0,
                info=None):
    """One touching contact, from the formulas of the contact module's docstring.

    xi [m] > 0, xi_dot [m/s], u_t [m/s] slip, w_rel = w_a - w_b [rad/s], r_eff [m],
    m_t tangential effective mass [kg], i_roll rolling inertia [kg m^2], hist_t [m] and
    hist_r [N m] before the step. Returns (f_n, f_t, m_roll, hist_t, hist_r); when
    ``info`` is a dict it receives which branches were taken."""
    k = 4.0 / 3.0 * law.e_star * math.sqrt(r_eff)
    f_n = max(0.0, k * (xi ** 1.5 + law.damping_a * xi ** 0.5 * xi_dot))
    cap = law.mu * f_n
    f_t = 0.0
    capped = False
    if law.tangential == "haff_werner":
        gamma = law.gamma_s
        if law.hw_implicit:
            gamma = semi_implicit(law.gamma_s, law.dt, m_t)
        f_t = math.copysign(min(gamma * abs(u_t), cap), u_t) if u_t != 0.0 else 0.0
        capped = gamma * abs(u_t) > cap
    elif law.tangential == "cundall_strack":
        k_t = 8.0 * law.g_star * math.sqrt(r_eff * xi)
        gamma_t = 2.0 / 3.0 * law.damping_a * k_t
        if law.cs_implicit:
            gamma_t = semi_implicit(gamma_t, law.dt, m_t)
        hist_t = hist_t + u_t * law.dt
        trial = k_t * hist_t + gamma_t * u_t
        if abs(trial) > cap:
            capped = True
            f_t = math.copysign(cap, trial)
            hist_t = (f_t - gamma_t * u_t) / k_t
        else:
            f_t = trial
    m_roll = 0.0
    roll_capped = False
    if law.rolling:
        k_n = 1.5 * k * math.sqrt(xi)                 # Hertz tangent stiffness
        k_r = 2.25 * k_n * law.mu_roll ** 2 * r_eff ** 2
        hist_r = hist_r - k_r * w_rel * law.dt
        cap_r = law.mu_roll * r_eff * f_n
        if abs(hist_r) >= cap_r:
            roll_capped = True
            hist_r = math.copysign(cap_r, hist_r)
            m_roll = hist_r
        else:
            m_roll = hist_r - law.roll_damp * 2.0 * math.sqrt(i_roll * k_r) * w_rel
    if info is not None:
        info.update(f_n_clamped=f_n == 0.0, capped=capped, roll_capped=roll_capped)
    return f_n, f_t, m_roll, hist_t, hist_r


def _touch(law, a, n, xi, r_eff, v_rel, w_a, w_b, inv_m_t, inv_i_roll, hist):
    """Force vector and moment on body a from one contact. ``a`` = (r, v, w, R) of a;
    v_rel: velocity of b's surface point at the contact minus a's."""
    t = z_cross(1.0, n)
    xi_dot = -float(np.dot(v_rel, n))
    u_t = float(np.dot(v_rel, t))
    info = {}
    f_n, f_t, m_r, h_t, h_r = contact_law(law, xi, xi_dot, u_t, w_a - w_b, r_eff,
                                          1.0 / inv_m_t, 1.0 / inv_i_roll, hist[0],
                                          hist[1], info)
    f = -f_n * n + f_t * t
    tq = moment(a[3] * n, f) + m_r
    info.update(xi=xi, f_n=f_n, f_t=f_t, m_roll=m_r)
    return f, tq, (h_t, h_r), info


def body_frame(table, t):
    """(theta, theta', theta'', a_Px, a_Py) at t [s] by np.interp in the table columns."""
    return tuple(float(np.interp(t, table[:, 0], table[:, c])) for c in range(1, 6))


def lab_accel_in_frame(table, t, gravity):
    """R(theta)^T (g - a_P), g = (0, -gravity), with an explicit rotation matrix."""
    th, _, _, apx, apy = body_frame(table, t)
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    return rot.T @ (np.array([0.0, -gravity]) - np.array([apx, apy]))


def body_accel(table, t, gravity, r, v):
    """Acceleration [m/s^2] of a free particle at r [m] with velocity v [m/s] in the
    container frame:
    R^T (g - a_P) - theta'' z x r - theta' z x (theta' z x r) - 2 theta' z x v."""
    _, thd, thdd, _, _ = body_frame(table, t)
    return (lab_accel_in_frame(table, t, gravity) - z_cross(thdd, r)
            - z_cross(thd, z_cross(thd, r)) - 2.0 * z_cross(thd, v))


def forces(law, t, pos, vel, spin, rad, mass, inertia, active, wall_pos, wall_rad, planes,
           table, gravity, hist):
    """Total force (n, 2) [N] and moment (n) [N m] on every particle.

    ``spin`` may be empty (no spin: all zero). ``hist`` maps ('pp', i, j) with i < j,
    ('pw', i, w) and ('pl', i, q) to (hist_t, hist_r) stored in the orientation of the
    first body (i); missing keys are zero. The loop runs over all ordered pairs, so each
    pair is evaluated twice, once from each side, with the rolling history flipped for
    the second body. Returns (force, torque, new_hist, contacts): new_hist holds the
    touching contacts only, contacts is a list of (key, info) of every touching contact,
    pairs once (seen from i < j). Inactive particles feel and exert nothing (force and
    moment zero)."""
    n = pos.shape[0]
    w = np.zeros(n) if len(spin) == 0 else np.asarray(spin, float)
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    new_hist = {}
    contacts = []
    act = [i for i in range(n) if active[i]]
    for i in act:
        force[i] = mass[i] * body_accel(table, t, gravity, pos[i], vel[i])
        torque[i] = -inertia[i] * body_frame(table, t)[2]
    for i in act:
        a = (pos[i], vel[i], w[i], rad[i])
        inv_m_i = 1.0 / mass[i] + rad[i] ** 2 / inertia[i]
        inv_ir_i = 1.0 / (inertia[i] + mass[i] * rad[i] ** 2)
        for j in act:
            if j == i:
                continue
            d = pos[j] - pos[i]
            dist = math.hypot(d[0], d[1])
            xi = rad[i] + rad[j] - dist
            if xi <= 0.0:
                continue
            nv = d / dist
            # surface point velocities at the contact (i at +R_i n, j at -R_j n)
            v_ci = vel[i] + z_cross(w[i], rad[i] * nv)
            v_cj = vel[j] + z_cross(w[j], -rad[j] * nv)
            key = ("pp", min(i, j), max(i, j))
            h = hist.get(key, (0.0, 0.0))
            sign = 1.0 if i < j else -1.0      # the rolling torque of j's side is -M_r
            f, tq, h_new, info = _touch(
                law, a, nv, xi, rad[i] * rad[j] / (rad[i] + rad[j]), v_cj - v_ci, w[i],
                w[j], inv_m_i + 1.0 / mass[j] + rad[j] ** 2 / inertia[j],
                inv_ir_i + 1.0 / (inertia[j] + mass[j] * rad[j] ** 2),
                (h[0], sign * h[1]))
            force[i] += f
            torque[i] += tq
            if i < j:
                new_hist[key] = h_new
                contacts.append((key, info))
        for k in range(wall_pos.shape[0]):
            d = wall_pos[k] - pos[i]
            dist = math.hypot(d[0], d[1])
            xi = rad[i] + wall_rad[k] - dist
            if xi <= 0.0:
                continue
            nv = d / dist
            key = ("pw", i, k)
            f, tq, h_new, info = _touch(
                law, a, nv, xi, rad[i] * wall_rad[k] / (rad[i] + wall_rad[k]),
                -(vel[i] + z_cross(w[i], rad[i] * nv)), w[i], 0.0, inv_m_i, inv_ir_i,
                hist.get(key, (0.0, 0.0)))
            force[i] += f
            torque[i] += tq
            new_hist[key] = h_new
            contacts.append((key, info))
        for q in range(planes.shape[0]):
            normal = planes[q, :2] / math.hypot(planes[q, 0], planes[q, 1])
            dist = (float(np.dot(planes[q, :2], pos[i])) - planes[q, 2]) / math.hypot(
                planes[q, 0], planes[q, 1])
            xi = rad[i] - dist
            if xi <= 0.0:
                continue
            nv = -normal
            key = ("pl", i, q)
            f, tq, h_new, info = _touch(
                law, a, nv, xi, rad[i], -(vel[i] + z_cross(w[i], rad[i] * nv)), w[i], 0.0,
                inv_m_i, inv_ir_i, hist.get(key, (0.0, 0.0)))
            force[i] += f
            torque[i] += tq
            new_hist[key] = h_new
            contacts.append((key, info))
    return force, torque, new_hist, contacts


# --- neighbour sets by brute force -----------------------------------------------------
def pair_set(pos, rad, active, skin):
    """{(i, j): i < j, both active, |r_j - r_i| < R_i + R_j + skin}."""
    out = set()
    n = pos.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            if active[i] and active[j] and (
                    np.linalg.norm(pos[j] - pos[i]) < rad[i] + rad[j] + skin):
                out.add((i, j))
    return out


def wall_pair_set(pos, rad, active, wall_pos, wall_rad, skin):
    """{(i, w): i active, |r_w - r_i| < R_i + R_w + skin}."""
    return {(i, k) for i in range(pos.shape[0]) for k in range(wall_pos.shape[0])
            if active[i] and np.linalg.norm(wall_pos[k] - pos[i]) < rad[i] + wall_rad[k] + skin}


def plane_set(pos, rad, active, planes, skin):
    """{(i, q): i active, signed distance of centre i to plane q below R_i + skin}; the
    planes (n_x, n_y, c) need not be normalised."""
    out = set()
    for i in range(pos.shape[0]):
        for q in range(planes.shape[0]):
            norm = math.hypot(planes[q, 0], planes[q, 1])
            dist = (planes[q, 0] * pos[i, 0] + planes[q, 1] * pos[i, 1] - planes[q, 2]) / norm
            if active[i] and dist < rad[i] + skin:
                out.add((i, q))
    return out


# --- integrators -------------------------------------------------------------------------
def verlet_step(force_fn, t, dt, pos, vel, spin, angle, f0, tq0, mass, inertia):
    """Velocity Verlet (Swope et al. 1982) from the force f0/tq0 at t:
    v_h = v + a dt/2; r += v_h dt; a' = a(t + dt, r, v_h); v = v_h + a' dt/2.
    ``force_fn(t, pos, vel, spin) -> (force, torque)``. Returns (pos, vel, spin, angle,
    force, torque) at t + dt."""
    v_h = vel + 0.5 * dt * f0 / mass[:, None]
    w_h = spin + 0.5 * dt * tq0 / inertia if len(spin) else spin
    pos1 = pos + dt * v_h
    ang1 = angle + dt * w_h if len(spin) else angle
    f1, tq1 = force_fn(t + dt, pos1, v_h, w_h)
    vel1 = v_h + 0.5 * dt * f1 / mass[:, None]
    spin1 = w_h + 0.5 * dt * tq1 / inertia if len(spin) else spin
    return pos1, vel1, spin1, ang1, f1, tq1


GEAR_COEFFS = np.array([3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0])


def gear_step(force_fn, t, dt, x, phi, mass, inertia):
    """One Gear fifth-order predictor-corrector step for r'' = F(t, r, r')/m.

    x (6, n, 2) and phi (6, n) hold the scaled derivatives r_k = dt^k/k! d^k r/dt^k of
    the positions and rotation angles. Predictor: the Taylor (Pascal-triangle) matrix
    r_k^p = sum_{j >= k} C(j, k) r_j; force at (t + dt, r_0^p, r_1^p / dt); corrector
    r_k = r_k^p + c_k (dt^2/2 a - r_2^p) with the coefficients for velocity-dependent
    forces (3/16, 251/360, 1, 11/18, 1/6, 1/60). Returns (x, phi, force, torque)."""
    pascal = np.array([[math.comb(j, k) for j in range(6)] for k in range(6)], float)
    xp = np.einsum("kj,j...->k...", pascal, x)
    php = np.einsum("kj,j...->k...", pascal, phi)
    has_spin = phi.shape[1] > 0
    f, tq = force_fn(t + dt, xp[0], xp[1] / dt, php[1] / dt if has_spin else np.zeros(0))
    corr = 0.5 * dt * dt * f / mass[:, None] - xp[2]
    x1 = xp + GEAR_COEFFS[:, None, None] * corr[None]
    phi1 = php
    if has_spin:
        phi1 = php + GEAR_COEFFS[:, None] * (0.5 * dt * dt * tq / inertia - php[2])[None]
    return x1, phi1, f, tq
