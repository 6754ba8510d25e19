"""Slow, obvious 3D reference versions of the engine kernels (the 3D companion of
``tests/naive.py``).

Written from the physics in the engine's docstrings, not from the kernels: explicit
3-vectors, ``np.cross`` for every moment, every w x r and every z x r, a rotation matrix
for the container, a full O(n^2) loop over ordered pairs (i, j), i != j, over the nearest
periodic image, brute-force neighbour sets that try every image, ``np.interp`` for the
kinematics table. Speed is no concern (keep the systems small).

Conventions (see :mod:`imsbc_tool.engine.touch`): for a body ``a`` touching a partner
``b``, ``n`` is the unit vector from a to b, the overlap is ``xi > 0``, the slip ``u`` is
the tangential part of the velocity of b's contact point relative to a's, the force on a
is ``-f_n n + F_t`` and the moment on a is ``(R_a n) x F + M_r``. The springs (tangential
s [m], rolling M [N m]) are lab-frame vectors stored in the orientation of the first body
of a pair; the second body sees both reversed.
"""
import math

import numpy as np

from naive import body_frame, semi_implicit

Z = np.array([0.0, 0.0, 1.0])


def norm(v):
    return float(np.sqrt(np.dot(v, v)))


def to_tangent_plane(s, n):
    """s projected onto the plane normal to the unit vector n and rescaled to |s|."""
    if not np.any(s):
        return np.zeros(3)
    p = s - np.dot(s, n) * n
    return p * (norm(s) / norm(p)) if norm(p) > 0.0 else np.zeros(3)


def contact_law(law, xi, xi_dot, u, w_roll, r_eff, m_t, i_roll, spring_t, spring_r, n,
                info=None):
    """One touching 3D contact, from the laws of the contact module's docstring.

    xi [m] > 0, xi_dot [m/s], u (3) slip [m/s] (tangential), w_roll (3) the rolling part
    of w_a - w_b [rad/s] (tangential), r_eff [m], m_t [kg], i_roll [kg m^2], the springs
    spring_t (3) [m] and spring_r (3) [N m] before the step, n (3) the current normal.
    Returns (f_n, F_t (3), M_r (3), spring_t, spring_r) after the step."""
    s = np.asarray(spring_t, float)        # kept only by Cundall-Strack
    m = np.asarray(spring_r, float)        # kept only with rolling resistance
    k = 4.0 / 3.0 * law.e_star * math.sqrt(r_eff)
    f_n = max(0.0, k * (xi ** 1.5 + law.damping_a * xi ** 0.5 * xi_dot))
    cap = law.mu * f_n
    f_t = np.zeros(3)
    capped = False
    if law.tangential == "haff_werner":
        gamma = law.gamma_s
        if law.hw_implicit:
            gamma = semi_implicit(law.gamma_s, law.dt, m_t)
        speed = norm(u)
        if speed > 0.0:
            f_t = min(gamma * speed, cap) * u / speed
        capped = gamma * speed > cap
    elif law.tangential == "cundall_strack":
        k_t = 8.0 * law.g_star * math.sqrt(r_eff * xi)
        gamma_t = 2.0 / 3.0 * law.damping_a * k_t
        if law.cs_implicit:
            gamma_t = semi_implicit(gamma_t, law.dt, m_t)
        s = to_tangent_plane(s, n) + u * law.dt
        trial = k_t * s + gamma_t * u
        if norm(trial) > cap:
            capped = True
            f_t = cap * trial / norm(trial)
            s = (f_t - gamma_t * u) / k_t
        else:
            f_t = trial
    m_roll = np.zeros(3)
    roll_capped = False
    if law.rolling:
        k_n = 1.5 * k * math.sqrt(xi)
        k_r = 2.25 * k_n * law.mu_roll ** 2 * r_eff ** 2
        m = to_tangent_plane(m, n) - k_r * w_roll * law.dt
        cap_r = law.mu_roll * r_eff * f_n
        if norm(m) >= cap_r:
            roll_capped = True
            m = m * (cap_r / norm(m)) if norm(m) > 0 else np.zeros(3)
            m_roll = m
        else:
            m_roll = m - law.roll_damp * 2.0 * math.sqrt(i_roll * k_r) * w_roll
    if info is not None:
        info.update(f_n_clamped=f_n == 0.0, capped=capped, roll_capped=roll_capped)
    return f_n, f_t, m_roll, s, m


def _touch(law, r_a, n, xi, r_eff, v_rel, w_a, w_b, m_t, i_roll, hist):
    """Force and moment on body a from one contact; v_rel: velocity of b's surface point
    at the contact minus a's; hist = (spring_t, spring_r) in a's orientation."""
    v_n = float(np.dot(v_rel, n))
    u = v_rel - v_n * n
    w_rel = w_a - w_b
    w_roll = w_rel - np.dot(w_rel, n) * n
    info = {}
    f_n, f_t, m_r, s, m = contact_law(law, xi, -v_n, u, w_roll, r_eff, m_t, i_roll,
                                      hist[0], hist[1], n, info)
    f = -f_n * n + f_t
    tq = np.cross(r_a * n, f) + m_r
    info.update(xi=xi, f_n=f_n, f_t=f_t, m_roll=m_r, n=n)
    return f, tq, (s, m), info


def rotation_z(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def body_accel(table, t, gravity, r, v):
    """R^T (g - a_P) - theta'' z x r - theta' z x (theta' z x r) - 2 theta' z x v for
    the rotation theta about z and the pivot acceleration (a_Px, a_Py, 0)."""
    th, thd, thdd, apx, apy = body_frame(table, t)
    lab = np.array([0.0, -gravity, 0.0]) - np.array([apx, apy, 0.0])
    return (rotation_z(th).T @ lab - np.cross(thdd * Z, r)
            - np.cross(thd * Z, np.cross(thd * Z, r)) - 2.0 * np.cross(thd * Z, v))


def nearest_image(d, period):
    """The separation vector d with its z reduced to the nearest periodic image."""
    d = np.array(d, dtype=float)
    if period:
        d[2] -= period * round(d[2] / period)
    return d


def forces(law, t, pos, vel, spin, rad, mass, inertia, active, wall_pos, wall_rad, planes,
           table, gravity, hist, period=0.0):
    """Total force (n, 3) [N] and moment (n, 3) [N m] on every particle.

    ``spin`` (n, 3) or empty; planes (P, 4) rows (n_x, n_y, n_z, c), not necessarily
    normalised. ``hist`` maps ('pp', i, j) with i < j, ('pw', i, w) and ('pl', i, q) to
    (spring_t (3), spring_r (3)) in the orientation of i; missing keys are zero. Each pair
    is evaluated twice, once from each side (the second side sees the springs reversed).
    Returns (force, torque, new_hist, contacts) as :func:`naive.forces` does."""
    n = pos.shape[0]
    w = np.zeros((n, 3)) if len(spin) == 0 else np.asarray(spin, float)
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    new_hist = {}
    contacts = []
    zero = (np.zeros(3), np.zeros(3))
    act = [i for i in range(n) if active[i]]
    for i in act:
        force[i] = mass[i] * body_accel(table, t, gravity, pos[i], vel[i])
        _, thd, thdd, _, _ = body_frame(table, t)
        # J dw/dt = T - J theta'' z - J theta' z x w (w relative to the turning frame)
        torque[i] = -inertia[i] * (thdd * Z + np.cross(thd * Z, w[i]))
    for i in act:
        inv_m_i = 1.0 / mass[i] + rad[i] ** 2 / inertia[i]
        inv_ir_i = 1.0 / (inertia[i] + mass[i] * rad[i] ** 2)
        for j in act:
            if j == i:
                continue
            d = nearest_image(pos[j] - pos[i], period)
            dist = norm(d)
            xi = rad[i] + rad[j] - dist
            if xi <= 0.0:
                continue
            nv = d / dist
            v_ci = vel[i] + np.cross(w[i], rad[i] * nv)
            v_cj = vel[j] + np.cross(w[j], -rad[j] * nv)
            key = ("pp", min(i, j), max(i, j))
            h = hist.get(key, zero)
            sign = 1.0 if i < j else -1.0
            f, tq, h_new, info = _touch(
                law, rad[i], nv, xi, rad[i] * rad[j] / (rad[i] + rad[j]), v_cj - v_ci, w[i],
                w[j], 1.0 / (inv_m_i + 1.0 / mass[j] + rad[j] ** 2 / inertia[j]),
                1.0 / (inv_ir_i + 1.0 / (inertia[j] + mass[j] * rad[j] ** 2)),
                (sign * np.asarray(h[0]), sign * np.asarray(h[1])))
            force[i] += f
            torque[i] += tq
            if i < j:
                new_hist[key] = h_new
                contacts.append((key, info))
        for k in range(wall_pos.shape[0]):
            d = nearest_image(wall_pos[k] - pos[i], period)
            dist = norm(d)
            xi = rad[i] + wall_rad[k] - dist
            if xi <= 0.0:
                continue
            nv = d / dist
            key = ("pw", i, k)
            f, tq, h_new, info = _touch(
                law, rad[i], nv, xi, rad[i] * wall_rad[k] / (rad[i] + wall_rad[k]),
                -(vel[i] + np.cross(w[i], rad[i] * nv)), w[i], np.zeros(3), 1.0 / inv_m_i,
                1.0 / inv_ir_i, hist.get(key, zero))
            force[i] += f
            torque[i] += tq
            new_hist[key] = h_new
            contacts.append((key, info))
        for q in range(planes.shape[0]):
            length = norm(planes[q, :3])
            normal = planes[q, :3] / length
            dist = (float(np.dot(planes[q, :3], pos[i])) - planes[q, 3]) / length
            xi = rad[i] - dist
            if xi <= 0.0:
                continue
            nv = -normal
            key = ("pl", i, q)
            f, tq, h_new, info = _touch(
                law, rad[i], nv, xi, rad[i], -(vel[i] + np.cross(w[i], rad[i] * nv)), w[i],
                np.zeros(3), 1.0 / inv_m_i, 1.0 / inv_ir_i, hist.get(key, zero))
            force[i] += f
            torque[i] += tq
            new_hist[key] = h_new
            contacts.append((key, info))
    return force, torque, new_hist, contacts


# --- neighbour sets by brute force, trying every periodic image ---------------------------
def _gap_below(a, b, ra, rb, skin, period):
    shifts = (-1, 0, 1) if period else (0,)
    return any(norm(b + np.array([0.0, 0.0, k * period]) - a) < ra + rb + skin
               for k in shifts)


def pair_set(pos, rad, active, skin, period=0.0):
    """{(i, j): i < j, both active, some image of j within gap skin of i}."""
    n = pos.shape[0]
    return {(i, j) for i in range(n) for j in range(i + 1, n)
            if active[i] and active[j]
            and _gap_below(pos[i], pos[j], rad[i], rad[j], skin, period)}


def wall_pair_set(pos, rad, active, wall_pos, wall_rad, skin, period=0.0):
    return {(i, k) for i in range(pos.shape[0]) for k in range(wall_pos.shape[0])
            if active[i] and _gap_below(pos[i], wall_pos[k], rad[i], wall_rad[k], skin,
                                        period)}


def plane_set(pos, rad, active, planes, skin):
    out = set()
    for i in range(pos.shape[0]):
        for q in range(planes.shape[0]):
            length = norm(planes[q, :3])
            dist = (float(np.dot(planes[q, :3], pos[i])) - planes[q, 3]) / length
            if active[i] and dist < rad[i] + skin:
                out.add((i, q))
    return out


# --- integrators ---------------------------------------------------------------------------
def verlet_step(force_fn, t, dt, pos, vel, spin, angle, f0, tq0, mass, inertia):
    """Velocity Verlet (Swope et al. 1982), spins (n, 3) integrated like coordinates
    (J w' = T for a sphere). force_fn(t, pos, vel, spin) -> (force, torque)."""
    im = 1.0 / mass[:, None]
    ii = 1.0 / inertia[:, None]
    v_h = vel + 0.5 * dt * f0 * im
    w_h = spin + 0.5 * dt * tq0 * ii if len(spin) else spin
    pos1 = pos + dt * v_h
    ang1 = angle + dt * w_h if len(spin) else angle
    f1, tq1 = force_fn(t + dt, pos1, v_h, w_h)
    vel1 = v_h + 0.5 * dt * f1 * im
    spin1 = w_h + 0.5 * dt * tq1 * ii if len(spin) else spin
    return pos1, vel1, spin1, ang1, f1, tq1


GEAR_COEFFS = np.array([3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0])


def gear_step(force_fn, t, dt, x, phi, mass, inertia):
    """One Gear fifth-order predictor-corrector step (see :func:`naive.gear_step`) for
    x (6, n, 3) and the rotation phi (6, n, 3) (or (6, 0, 3) without spin)."""
    pascal = np.array([[math.comb(j, k) for j in range(6)] for k in range(6)], float)
    xp = np.einsum("kj,j...->k...", pascal, x)
    php = np.einsum("kj,j...->k...", pascal, phi)
    has_spin = phi.shape[1] > 0
    f, tq = force_fn(t + dt, xp[0], xp[1] / dt, php[1] / dt if has_spin else np.zeros((0, 3)))
    corr = 0.5 * dt * dt * f / mass[:, None] - xp[2]
    x1 = xp + GEAR_COEFFS[:, None, None] * corr[None]
    phi1 = php
    if has_spin:
        corr_w = 0.5 * dt * dt * tq / inertia[:, None] - php[2]
        phi1 = php + GEAR_COEFFS[:, None, None] * corr_w[None]
    return x1, phi1, f, tq
